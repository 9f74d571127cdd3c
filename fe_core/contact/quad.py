"""Bilinear quadrilateral geometry for node-to-surface contact.

A contact face is the 4-node bilinear patch ``x(xi, eta) = sum_i N_i(xi, eta) x_i`` with the node
order of ``docs/conventions.md`` (counter-clockwise seen from outside), natural coordinates
``0 (-1,-1), 1 (1,-1), 2 (1,1), 3 (-1,1)``, so ``x_xi x x_eta`` is the outward normal.
Written in the monomial form ``x = a + xi b + eta c + xi eta d`` the derivatives are
``x_xi = b + eta d``, ``x_eta = c + xi d`` and ``x_xi_eta = d`` (``x_xi_xi = x_eta_eta = 0``),
which keeps the closest-point Newton iteration (Belytschko, Liu & Moran 2000, sec. 10.4; the
LS-DYNA theory manual's contact search) to a few dozen flops per iteration.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Newton iterations of the closest-point projection: a parallelogram converges in one, a
# moderately warped face in three or four; the loop stops early on convergence.
MAX_NEWTON = 8
NEWTON_TOL = 1e-12


@njit(cache=True, inline="always")
def shape4(xi, eta):
    """Bilinear shape functions ``N_0..N_3`` at ``(xi, eta)`` (dimensionless)."""
    return (
        0.25 * (1.0 - xi) * (1.0 - eta),
        0.25 * (1.0 + xi) * (1.0 - eta),
        0.25 * (1.0 + xi) * (1.0 + eta),
        0.25 * (1.0 - xi) * (1.0 + eta),
    )


@njit(cache=True)
def project_to_quad(px, py, pz, x, n0, n1, n2, n3):
    """Closest point of a point on a bilinear quad (Newton on ``min 0.5 |p - x(xi, eta)|^2``).

    Parameters
    ----------
    px, py, pz : float
        Point (m).
    x : (n_nodes, 3) float64
        Nodal positions (m).
    n0, n1, n2, n3 : int
        Face node ids, counter-clockwise seen from outside.

    Returns
    -------
    xi, eta : float
        Natural coordinates of the (unclamped) projection; inside the face when both are in
        [-1, 1].
    gap : float
        Signed distance along the unit outward normal at the projection (m), negative when the
        point is behind the face (penetration).
    nx, ny, nz : float
        Unit outward normal at the projection.
    """
    # Monomial coefficients a, b, c, d (each a 3-vector).
    ax = 0.25 * (x[n0, 0] + x[n1, 0] + x[n2, 0] + x[n3, 0])
    ay = 0.25 * (x[n0, 1] + x[n1, 1] + x[n2, 1] + x[n3, 1])
    az = 0.25 * (x[n0, 2] + x[n1, 2] + x[n2, 2] + x[n3, 2])
    bx = 0.25 * (-x[n0, 0] + x[n1, 0] + x[n2, 0] - x[n3, 0])
    by = 0.25 * (-x[n0, 1] + x[n1, 1] + x[n2, 1] - x[n3, 1])
    bz = 0.25 * (-x[n0, 2] + x[n1, 2] + x[n2, 2] - x[n3, 2])
    cx = 0.25 * (-x[n0, 0] - x[n1, 0] + x[n2, 0] + x[n3, 0])
    cy = 0.25 * (-x[n0, 1] - x[n1, 1] + x[n2, 1] + x[n3, 1])
    cz = 0.25 * (-x[n0, 2] - x[n1, 2] + x[n2, 2] + x[n3, 2])
    dx = 0.25 * (x[n0, 0] - x[n1, 0] + x[n2, 0] - x[n3, 0])
    dy = 0.25 * (x[n0, 1] - x[n1, 1] + x[n2, 1] - x[n3, 1])
    dz = 0.25 * (x[n0, 2] - x[n1, 2] + x[n2, 2] - x[n3, 2])
    xi = 0.0
    eta = 0.0
    for _ in range(MAX_NEWTON):
        tx = bx + eta * dx  # x_xi
        ty = by + eta * dy
        tz = bz + eta * dz
        sx = cx + xi * dx  # x_eta
        sy = cy + xi * dy
        sz = cz + xi * dz
        rx = px - (ax + xi * bx + eta * cx + xi * eta * dx)
        ry = py - (ay + xi * by + eta * cy + xi * eta * dy)
        rz = pz - (az + xi * bz + eta * cz + xi * eta * dz)
        r1 = tx * rx + ty * ry + tz * rz
        r2 = sx * rx + sy * ry + sz * rz
        h11 = tx * tx + ty * ty + tz * tz
        h22 = sx * sx + sy * sy + sz * sz
        h12 = tx * sx + ty * sy + tz * sz
        # Full Newton Hessian has -r.x_xi_eta off the diagonal; fall back to Gauss-Newton
        # (always positive definite on a non-degenerate face) when it is not positive definite,
        # which only happens far from strongly warped faces.
        h12n = h12 - (dx * rx + dy * ry + dz * rz)
        det = h11 * h22 - h12n * h12n
        if det <= 1e-3 * h11 * h22:
            h12n = h12
            det = h11 * h22 - h12 * h12
            if det <= 0.0:
                break
        dxi = (h22 * r1 - h12n * r2) / det
        deta = (h11 * r2 - h12n * r1) / det
        xi += dxi
        eta += deta
        # Keep the iterate bounded: projections beyond +-2 are rejected anyway.
        xi = min(2.0, max(-2.0, xi))
        eta = min(2.0, max(-2.0, eta))
        if dxi * dxi + deta * deta < NEWTON_TOL * NEWTON_TOL:
            break
    tx = bx + eta * dx
    ty = by + eta * dy
    tz = bz + eta * dz
    sx = cx + xi * dx
    sy = cy + xi * dy
    sz = cz + xi * dz
    nx = ty * sz - tz * sy
    ny = tz * sx - tx * sz
    nz = tx * sy - ty * sx
    nn = np.sqrt(nx * nx + ny * ny + nz * nz)
    if nn > 0.0:
        nx /= nn
        ny /= nn
        nz /= nn
    rx = px - (ax + xi * bx + eta * cx + xi * eta * dx)
    ry = py - (ay + xi * by + eta * cy + xi * eta * dy)
    rz = pz - (az + xi * bz + eta * cz + xi * eta * dz)
    gap = rx * nx + ry * ny + rz * nz
    return xi, eta, gap, nx, ny, nz


@njit(cache=True, inline="always")
def diagonal_cross(x, n0, n1, n2, n3):
    """Cross product of a quad's diagonals ``(x2 - x0) x (x3 - x1)`` (m^2): twice its area
    vector, along its right-hand normal."""
    d1x = x[n2, 0] - x[n0, 0]
    d1y = x[n2, 1] - x[n0, 1]
    d1z = x[n2, 2] - x[n0, 2]
    d2x = x[n3, 0] - x[n1, 0]
    d2y = x[n3, 1] - x[n1, 1]
    d2z = x[n3, 2] - x[n1, 2]
    return d1y * d2z - d1z * d2y, d1z * d2x - d1x * d2z, d1x * d2y - d1y * d2x


@njit(cache=True, inline="always")
def quad_area(x, n0, n1, n2, n3):
    """Area of a quad as half the cross product of its diagonals (m^2), exact when planar."""
    cx, cy, cz = diagonal_cross(x, n0, n1, n2, n3)
    return 0.5 * np.sqrt(cx * cx + cy * cy + cz * cz)
