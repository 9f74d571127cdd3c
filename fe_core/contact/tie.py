"""Tied interface: nodes of a fine mesh region follow the faces of a coarser region.

A tie joins two non-conforming mesh regions of one body (the fine block under the impact and the
coarse far field of the substrate) without hanging-node elements. Each slave node ``s`` lies on
a master quad with bilinear shape-function weights ``N_k(xi, eta)``; the constraint
``u_s = sum_k N_k u_k`` is enforced kinematically, as LS-DYNA's ``*CONTACT_TIED_NODES_TO_SURFACE``
does in explicit dynamics (Belytschko, Liu & Moran 2000, sec. 10.3 on multi-point constraints
``u_s = T u_m``):

* set-up: the slave's lumped mass is spread over its masters, ``M_k += N_k M_s`` (row-sum of
  ``T^T M T``);
* every cycle, after all forces are in ``f``: ``f_k += N_k f_s``, ``f_s = 0`` (``tie_gather``);
* after the velocity update: ``a_s = sum N_k a_k``, ``v_s = sum N_k v_k`` (``tie_scatter``).

The constraint does no work, so the energy balance holds with the kinetic energy of the reduced
(master) system. Slave positions follow from their velocities: ``x_s = sum N_k x_k`` holds
initially (the slave is on the face) and the update is linear.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from fe_core.errors import InputError


@dataclass(frozen=True, eq=False)
class TieSet:
    """Slave nodes tied to master faces within one body (node ids local to its mesh).

    Parameters
    ----------
    slave_nodes : (ns,) int
        Nodes of the fine side of the interface.
    master_faces : (nf, 4) int
        Quads of the coarse side (any node order around the quad).
    """

    slave_nodes: np.ndarray
    master_faces: np.ndarray

    def __post_init__(self):
        s = np.asarray(self.slave_nodes)
        m = np.asarray(self.master_faces)
        if s.ndim != 1 or not np.issubdtype(s.dtype, np.integer):
            raise InputError("TieSet", "slave_nodes", s.shape, "a 1-D integer array")
        if m.ndim != 2 or m.shape[1:] != (4,) or not np.issubdtype(m.dtype, np.integer):
            raise InputError("TieSet", "master_faces", m.shape, "an (nf, 4) integer array")
        if s.size == 0 or m.shape[0] == 0:
            raise InputError("TieSet", "slave_nodes", s.size, "at least one slave and one face")
        if np.intersect1d(s, m.ravel()).size:
            raise InputError("TieSet", "slave_nodes", "shared with master faces", "disjoint sets")
        object.__setattr__(self, "slave_nodes", np.ascontiguousarray(s, dtype=np.int64))
        object.__setattr__(self, "master_faces", np.ascontiguousarray(m, dtype=np.int64))

    def offset(self, n: int) -> TieSet:
        """The same tie with node ids shifted by ``n`` (a body's offset in the global arrays)."""
        return TieSet(self.slave_nodes + n, self.master_faces + n)

    @property
    def nodes(self) -> np.ndarray:
        """All nodes of the interface (slaves and master-face nodes), sorted."""
        return np.union1d(self.slave_nodes, self.master_faces.ravel())


@njit(cache=True)
def _locate(x, slaves, faces, tol, masters, weights, dist):
    """Bilinear inverse map of each slave on the nearest master quad (Gauss-Newton, 3-D)."""
    ns = slaves.shape[0]
    nf = faces.shape[0]
    lo = np.empty((nf, 3))
    hi = np.empty((nf, 3))
    for f in range(nf):
        for k in range(3):
            a = x[faces[f, 0], k]
            b = a
            for j in range(1, 4):
                c = x[faces[f, j], k]
                a = min(a, c)
                b = max(b, c)
            lo[f, k] = a - tol
            hi[f, k] = b + tol
    sx = np.array([-1.0, 1.0, 1.0, -1.0])
    sy = np.array([-1.0, -1.0, 1.0, 1.0])
    for i in range(ns):
        p = x[slaves[i]]
        best = np.inf
        for f in range(nf):
            if (
                p[0] < lo[f, 0]
                or p[0] > hi[f, 0]
                or p[1] < lo[f, 1]
                or p[1] > hi[f, 1]
                or p[2] < lo[f, 2]
                or p[2] > hi[f, 2]
            ):
                continue
            xi = 0.0
            eta = 0.0
            n = np.zeros(4)
            for _ in range(20):
                r = np.zeros(3)
                jx = np.zeros(3)
                je = np.zeros(3)
                for k in range(4):
                    n[k] = 0.25 * (1.0 + sx[k] * xi) * (1.0 + sy[k] * eta)
                    dxi = 0.25 * sx[k] * (1.0 + sy[k] * eta)
                    deta = 0.25 * sy[k] * (1.0 + sx[k] * xi)
                    for c in range(3):
                        xc = x[faces[f, k], c]
                        r[c] += n[k] * xc
                        jx[c] += dxi * xc
                        je[c] += deta * xc
                for c in range(3):
                    r[c] -= p[c]
                a11 = jx[0] * jx[0] + jx[1] * jx[1] + jx[2] * jx[2]
                a12 = jx[0] * je[0] + jx[1] * je[1] + jx[2] * je[2]
                a22 = je[0] * je[0] + je[1] * je[1] + je[2] * je[2]
                b1 = jx[0] * r[0] + jx[1] * r[1] + jx[2] * r[2]
                b2 = je[0] * r[0] + je[1] * r[1] + je[2] * r[2]
                det = a11 * a22 - a12 * a12
                if not det > 0.0:
                    break
                dxi_ = (a22 * b1 - a12 * b2) / det
                deta_ = (a11 * b2 - a12 * b1) / det
                xi -= dxi_
                eta -= deta_
                if abs(dxi_) + abs(deta_) < 1e-13:
                    break
            if abs(xi) > 1.0 + 1e-6 or abs(eta) > 1.0 + 1e-6:
                continue
            xi = min(1.0, max(-1.0, xi))
            eta = min(1.0, max(-1.0, eta))
            d2 = 0.0
            for c in range(3):
                q = -p[c]
                for k in range(4):
                    n[k] = 0.25 * (1.0 + sx[k] * xi) * (1.0 + sy[k] * eta)
                    q += n[k] * x[faces[f, k], c]
                d2 += q * q
            if d2 < best:
                best = d2
                for k in range(4):
                    masters[i, k] = faces[f, k]
                    weights[i, k] = n[k]
        dist[i] = np.sqrt(best)


def tie_weights(x: np.ndarray, tie: TieSet, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Master nodes and bilinear weights of every slave node of ``tie``.

    Parameters
    ----------
    x : (n, 3) float64
        Node coordinates (m) in the numbering of ``tie``.
    tie : TieSet
    tol : float
        Largest allowed distance of a slave from its master face (m).

    Returns
    -------
    masters : (ns, 4) int64
    weights : (ns, 4) float64
        Rows sum to 1; weights below 1e-12 are set to 0.

    Raises
    ------
    InputError
        A slave node lies on no master face (the first such node and its distance are named).
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    ns = tie.slave_nodes.shape[0]
    masters = np.full((ns, 4), -1, dtype=np.int64)
    weights = np.zeros((ns, 4))
    dist = np.zeros(ns)
    _locate(x, tie.slave_nodes, tie.master_faces, float(tol), masters, weights, dist)
    bad = np.flatnonzero(~(dist <= tol))
    if bad.size:
        i = int(bad[0])
        raise InputError(
            "TieSet",
            "slave_nodes",
            f"node {int(tie.slave_nodes[i])} at {x[tie.slave_nodes[i]].tolist()} "
            f"(distance {dist[i]:.3e} m)",
            f"every slave on a master face (within {tol:.3e} m)",
        )
    weights[weights < 1e-12] = 0.0
    weights /= weights.sum(axis=1, keepdims=True)
    return masters, weights


def tie_masses(mass: np.ndarray, slaves, masters, weights) -> np.ndarray:
    """Lumped masses of the constrained system: slave masses spread over their masters.

    Returns a new (n,) array; slave entries keep their own mass (used only for contact
    prediction), the reduced system's kinetic energy uses ``reduced_mass``.
    """
    out = mass.copy()
    np.add.at(out, masters.ravel(), (weights * mass[slaves][:, None]).ravel())
    return out


def reduced_mass(tied_mass: np.ndarray, slaves) -> np.ndarray:
    """Masses of the reduced system for energies and momenta: slaves carry none."""
    out = tied_mass.copy()
    out[slaves] = 0.0
    return out


def system_masses(mass: np.ndarray, ties) -> tuple[np.ndarray, np.ndarray]:
    """``(tied, reduced)``: the masses of the accelerations (:func:`tie_masses`) and of the
    energies and momenta (:func:`reduced_mass`) for ``ties = (slaves, masters, weights)``; both
    ``mass`` itself without ties (None)."""
    if ties is None:
        return mass, mass
    tied = tie_masses(mass, *ties)
    return tied, reduced_mass(tied, ties[0])


@njit(cache=True)
def tie_gather(f, slaves, masters, weights):
    """``f_k += N_k f_s`` for the masters of every slave, then ``f_s = 0`` (in place)."""
    for i in range(slaves.shape[0]):
        s = slaves[i]
        for k in range(4):
            w = weights[i, k]
            if w != 0.0:
                m = masters[i, k]
                for c in range(3):
                    f[m, c] += w * f[s, c]
        for c in range(3):
            f[s, c] = 0.0


@njit(cache=True)
def tie_scatter(a, v, slaves, masters, weights):
    """``a_s = sum N_k a_k`` and ``v_s = sum N_k v_k`` for every slave (in place)."""
    for i in range(slaves.shape[0]):
        s = slaves[i]
        for c in range(3):
            aa = 0.0
            vv = 0.0
            for k in range(4):
                w = weights[i, k]
                aa += w * a[masters[i, k], c]
                vv += w * v[masters[i, k], c]
            a[s, c] = aa
            v[s, c] = vv


@njit(cache=True, parallel=True)
def tie_kick_drift(x, v, f, inv_mass, vmask, dt, dt_next, slaves, masters, weights):
    """The slaves' part of ``fe_core.solver.nodal.kick_drift``, before that sweep: each slave's
    acceleration and integer-step velocity interpolated from its masters' (computed here as
    ``half_kick`` computes them, so bitwise what ``tie_scatter`` gives), then its half kick of
    ``dt_next`` and drift; ``f_s = 0``. Like ``kick_drift`` it stores no acceleration."""
    h = 0.5 * dt
    h2 = 0.5 * dt_next
    # parallel: a slave writes only its own rows and reads only masters (never slaves)
    for i in prange(slaves.shape[0]):
        s = slaves[i]
        for c in range(3):
            aa = 0.0
            vv = 0.0
            for k in range(4):
                w = weights[i, k]
                m = masters[i, k]
                am = f[m, c] * inv_mass[m] * vmask[m, c]
                aa += w * am
                vv += w * (v[m, c] + h * am)
            vk = (vv + h2 * aa) * vmask[s, c]
            v[s, c] = vk
            x[s, c] += dt_next * vk
            f[s, c] = 0.0
