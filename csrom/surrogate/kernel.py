"""Matern kernel and GP predictive in plain NumPy (what ``GPRegressor.predict`` runs).

scikit-learn's ``GaussianProcessRegressor.predict(return_std=True)`` spends a large fixed cost
per call in input validation and kernel object dispatch (docs/performance.md); the surrogate API
needs >= 100,000 predictions/s and <= 2 ms per single query, so the fitted quantities (training inputs over the
length scales, ``alpha_``, the inverse Cholesky factor) are kept as arrays and the predictive
is evaluated here. ``tests/surrogate/test_gp.py`` checks it against scikit-learn to 1e-8.
"""

from __future__ import annotations

import contextlib
import math

import numpy as np
from numba import njit, prange

from fe_core.errors import InputError

_CONTROLLER = None


def one_blas_thread() -> contextlib.AbstractContextManager:
    """One BLAS thread inside the context (``fe_core.solver.threads.one_blas_thread``), through
    one ``ThreadpoolController`` made at the first batch: finding the loaded libraries anew for
    every call cost ~7 ms, as much as a 10,000-row batch. The GP code has imported scipy's
    BLAS by then (scikit-learn's GP imports it)."""
    global _CONTROLLER
    if _CONTROLLER is None:
        from threadpoolctl import ThreadpoolController

        _CONTROLLER = ThreadpoolController()
    return _CONTROLLER.limit(limits=1, user_api="blas")


NUS = (0.5, 1.5, 2.5, np.inf)
_S3 = np.sqrt(3.0)
_S5 = np.sqrt(5.0)


def check_nu(nu: float) -> float:
    """Return ``nu`` if the closed-form Matern exists for it, else raise ``InputError``."""
    if nu not in NUS:
        raise InputError("GPRegressor", "nu", nu, "one of 0.5, 1.5, 2.5, inf")
    return float(nu)


def distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distances, shape (m, n), between rows of ``a`` (m, d) and ``b`` (n, d).

    Summed per dimension (not the ``|a|^2 + |b|^2 - 2ab`` expansion) so that small distances
    keep full relative accuracy.
    """
    r2 = np.zeros((a.shape[0], b.shape[0]))
    tmp = np.empty_like(r2)
    for k in range(a.shape[1]):
        np.subtract(a[:, k, None], b[None, :, k], out=tmp)
        tmp *= tmp
        r2 += tmp
    return np.sqrt(r2, out=r2)


def matern(r: np.ndarray, nu: float) -> np.ndarray:
    """Unit-amplitude Matern correlation of the scaled distance ``r`` (any shape).

    Overwrites ``r`` (in-place evaluation, fewer temporaries).
    """
    if nu == 0.5:
        return np.exp(np.negative(r, out=r), out=r)
    if nu == 1.5:
        r *= _S3
        e = np.exp(-r)
        r += 1.0
        r *= e
        return r
    if nu == 2.5:
        r *= _S5
        e = np.exp(-r)
        p = r * r
        p *= 1.0 / 3.0
        p += r
        p += 1.0
        p *= e
        return p
    r *= r
    r *= -0.5
    return np.exp(r, out=r)


_NU_CODE = {0.5: 0, 1.5: 1, 2.5: 2, np.inf: 3}


@njit(cache=True, parallel=True)
def correlation_block(a, b, nu_code, out):
    """Fused ``matern(distances(a, b), nu)`` into ``out`` (m, n), rows in parallel.

    The same sums in the same order as ``distances`` (per dimension, then the square root) and
    the closed forms of ``matern`` (Rasmussen & Williams 2006, eq. 4.17 for nu = p + 1/2):
    nu = 0.5 ``exp(-r)``; 1.5 ``(1 + sqrt(3) r) exp(-sqrt(3) r)``; 2.5
    ``(1 + sqrt(5) r + 5 r^2 / 3) exp(-sqrt(5) r)``; inf ``exp(-r^2 / 2)``. One pass over the
    block instead of numpy's seven, on every core.

    Parameters
    ----------
    a : ndarray, shape (m, d)
    b : ndarray, shape (n, d)
    nu_code : int
        0, 1, 2, 3 for nu = 0.5, 1.5, 2.5, inf.
    out : ndarray, shape (m, n)
        Written.
    """
    m, d = a.shape
    n = b.shape[0]
    s3 = math.sqrt(3.0)
    s5 = math.sqrt(5.0)
    for i in prange(m):
        for j in range(n):
            r2 = 0.0
            for k in range(d):
                t = a[i, k] - b[j, k]
                r2 += t * t
            r = math.sqrt(r2)
            if nu_code == 0:
                out[i, j] = math.exp(-r)
            elif nu_code == 1:
                x = s3 * r
                out[i, j] = (1.0 + x) * math.exp(-x)
            elif nu_code == 2:
                x = s5 * r
                out[i, j] = (1.0 + x + x * x / 3.0) * math.exp(-x)
            else:
                out[i, j] = math.exp(-0.5 * r2)


def predictive(
    u: np.ndarray,
    u_train: np.ndarray,
    alpha: np.ndarray,
    l_inv: np.ndarray,
    constant: float,
    noise: float,
    nu: float,
    chunk: int = 4096,
) -> tuple[np.ndarray, np.ndarray]:
    """Predictive mean and std (standardised target) at ``u``.

    Parameters
    ----------
    u : ndarray, shape (m, d)
        Query inputs, unit-box scaled and divided by the length scales.
    u_train : ndarray, shape (n, d)
        Training inputs, same scaling.
    alpha : ndarray, shape (n,)
        ``(K + sigma_n^2 I)^-1 y`` of the fit.
    l_inv : ndarray, shape (n, n)
        Inverse of the lower Cholesky factor of ``K + sigma_n^2 I``.
    constant, noise : float
        Signal variance and white-noise variance (standardised target units).
    nu : float
        Matern smoothness.
    chunk : int
        Rows per block (bounds memory at ``chunk * n`` floats).

    Returns
    -------
    mean, std : ndarray, shape (m,)
        The std includes the white noise (the spread of a new FE run), like scikit-learn's.
    """
    m = u.shape[0]
    mean = np.empty(m)
    var = np.empty(m)
    a = constant * alpha
    lt = constant * l_inv.T
    # multi-threaded BLAS on (chunk x n) @ (n x n) products loses to one thread on a loaded
    # 2-core machine by 4-6x (docs/surrogates.md); a single query never reaches this branch
    ctx = one_blas_thread() if m > 512 else contextlib.nullcontext()
    code = _NU_CODE[nu]
    block = np.empty((min(chunk, m), u_train.shape[0]))
    with ctx:
        for s in range(0, m, chunk):
            kc = block[: min(chunk, m - s)]
            if m > 512:
                correlation_block(u[s : s + chunk], u_train, code, kc)
            else:  # a few rows: numpy, no thread pool to wake
                kc[:] = matern(distances(u[s : s + chunk], u_train), nu)
            mean[s : s + chunk] = kc @ a
            v = kc @ lt
            var[s : s + chunk] = constant + noise - np.einsum("ij,ij->i", v, v)
    np.maximum(var, 0.0, out=var)
    return mean, np.sqrt(var)


def posterior_cov(
    u: np.ndarray, u_train: np.ndarray, l_inv: np.ndarray | None, constant: float, nu: float
) -> np.ndarray:
    """Latent posterior covariance, shape (m, m), among the rows of ``u`` (scaled as above).

    ``l_inv`` None (no training data) gives the prior covariance.
    """
    kuu = constant * matern(distances(u, u), nu)
    if l_inv is None or u_train.shape[0] == 0:
        return kuu
    v = (constant * matern(distances(u, u_train), nu)) @ l_inv.T
    return kuu - v @ v.T
