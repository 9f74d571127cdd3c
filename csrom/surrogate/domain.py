"""Training domain of one fitted GP: its box (all inputs) and hull (active inputs).

The hull test runs in the GP's unit-box coordinates of the active inputs:

* 1 active input: the hull is the box, no extra test;
* 2 to ``MAX_DELAUNAY_DIMS`` active inputs with more points than dimensions: a Delaunay
  triangulation of the training points (Qhull defaults, which handle grids; joggled ``QJ``
  only when that fails on a degenerate design, because the joggle is random); a query is
  outside when ``find_simplex`` < 0 (vectorised);
* otherwise a leverage test: outside when the query's leverage
  ``1/n + (u - ū)^T (U_c^T U_c)^+ (u - ū)`` exceeds the largest training leverage.

The triangulation is rebuilt lazily after unpickling (only the points are saved).
"""

from __future__ import annotations

import numpy as np

MAX_DELAUNAY_DIMS = 6
#: tolerance (unit-box units) of the box and hull tests
EPS = 1e-9


class Hull:
    """Convex-hull (or leverage) membership test of the training points ``u`` (n, d)."""

    def __init__(self, u: np.ndarray):
        u = np.asarray(u, dtype=float)
        self.points = u
        n, d = u.shape
        if d < 2:
            self.method = "none (one active input: the box is the hull)"
        elif d <= MAX_DELAUNAY_DIMS and n > d + 1:
            self.method = "delaunay"
        else:
            self.method = "leverage"
        self._tri = None
        if self.method == "leverage":
            self._mean = u.mean(axis=0)
            c = u - self._mean
            self._pinv = np.linalg.pinv(c.T @ c)
            self._hmax = float(self._leverage(u).max())

    def _leverage(self, u: np.ndarray) -> np.ndarray:
        c = u - self._mean
        return 1.0 / self.points.shape[0] + np.einsum("ij,jk,ik->i", c, self._pinv, c)

    def _triangulation(self):
        if self._tri is None:
            from scipy.spatial import Delaunay, QhullError

            try:
                self._tri = Delaunay(self.points)
            except QhullError:  # degenerate design: joggled (QJ is random, so only then)
                self._tri = Delaunay(self.points, qhull_options="QJ QR0 Qbb Qc Qz")
        return self._tri

    def outside(self, u: np.ndarray) -> np.ndarray:
        """Mask, shape (m,), of the rows of ``u`` (m, d) outside the hull."""
        u = np.asarray(u, dtype=float)
        if self.method.startswith("none"):
            return np.zeros(u.shape[0], dtype=bool)
        if self.method == "delaunay":
            # a query on a facet (or a joggled vertex) counts as inside
            return self._triangulation().find_simplex(u, tol=1e-8) < 0
        return self._leverage(u) > self._hmax * (1.0 + 1e-9)

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_tri"] = None
        return state
