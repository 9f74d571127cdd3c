"""Kinematics of the one-point 8-node hexahedron (Flanagan & Belytschko 1981).

Node numbering follows VTK / Abaqus C3D8: in natural coordinates
0 (-1,-1,-1), 1 (1,-1,-1), 2 (1,1,-1), 3 (-1,1,-1), 4 (-1,-1,1), 5 (1,-1,1), 6 (1,1,1), 7 (-1,1,1).

The uniform (mean) strain gradient of Flanagan & Belytschko (1981, eq. 16) is used:
``b_iI = dV/dx_iI`` with V the exact volume of the trilinear hexahedron, so that
``B_iI = b_iI / V`` is the volume average of ``dN_I/dx_i``. Because V is a homogeneous cubic in
the coordinates, ``V = (1/3) sum_I b_iI x_iI`` exactly (Euler's theorem), and because the sum of
``dV_e/dx_I`` over the elements around an interior node is the derivative of the (unchanged) total
volume, a constant stress gives zero net force on interior nodes for any mesh: the patch test holds
to round-off. The eight closed forms below were derived symbolically (sympy) from
``V = int det J dxi deta dzeta`` and checked against it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Hourglass base vectors h_alpha (Flanagan & Belytschko 1981, eq. 40), rows alpha = 0..3.
HOURGLASS_BASE = np.array(
    [
        [1.0, 1.0, -1.0, -1.0, -1.0, -1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0, 1.0, -1.0, 1.0, 1.0, -1.0],
        [1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0],
        [-1.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0, -1.0],
    ]
)

# Faces with outward normals (right-hand rule), as node indices of the element.
HEX_FACES = np.array(
    [
        [0, 3, 2, 1],  # zeta = -1
        [4, 5, 6, 7],  # zeta = +1
        [0, 1, 5, 4],  # eta = -1
        [2, 3, 7, 6],  # eta = +1
        [0, 4, 7, 3],  # xi = -1
        [1, 2, 6, 5],  # xi = +1
    ],
    dtype=np.int64,
)


@njit(cache=True, inline="always")
def _bcomp(y, z, out, k):
    """One Cartesian component of b = dV/dx for all 8 nodes (FB 1981 eq. 79, sympy-derived).

    ``y`` and ``z`` are the two *other* coordinate components in cyclic order (for the x
    component pass y, z; for y pass z, x; for z pass x, y). Writes ``out[:, k]``.
    """
    y0, y1, y2, y3, y4, y5, y6, y7 = y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7]
    z0, z1, z2, z3, z4, z5, z6, z7 = z[0], z[1], z[2], z[3], z[4], z[5], z[6], z[7]
    c = 1.0 / 12.0
    out[0, k] = c * (
        y1 * (-z2 - z3 + z4 + z5) + y2 * (z1 - z3) + y3 * (z1 + z2 - z4 - z7)
        + y4 * (-z1 + z3 - z5 + z7) + y5 * (-z1 + z4) + y7 * (z3 - z4)
    )
    out[1, k] = c * (
        y0 * (z2 + z3 - z4 - z5) + y2 * (-z0 - z3 + z5 + z6) + y3 * (-z0 + z2)
        + y4 * (z0 - z5) + y5 * (z0 - z2 + z4 - z6) + y6 * (-z2 + z5)
    )
    out[2, k] = c * (
        y0 * (-z1 + z3) + y1 * (z0 + z3 - z5 - z6) + y3 * (-z0 - z1 + z6 + z7)
        + y5 * (z1 - z6) + y6 * (z1 - z3 + z5 - z7) + y7 * (-z3 + z6)
    )
    out[3, k] = c * (
        y0 * (-z1 - z2 + z4 + z7) + y1 * (z0 - z2) + y2 * (z0 + z1 - z6 - z7)
        + y4 * (-z0 + z7) + y6 * (z2 - z7) + y7 * (-z0 + z2 - z4 + z6)
    )
    out[4, k] = c * (
        y0 * (z1 - z3 + z5 - z7) + y1 * (-z0 + z5) + y3 * (z0 - z7)
        + y5 * (-z0 - z1 + z6 + z7) + y6 * (-z5 + z7) + y7 * (z0 + z3 - z5 - z6)
    )
    out[5, k] = c * (
        y0 * (z1 - z4) + y1 * (-z0 + z2 - z4 + z6) + y2 * (-z1 + z6)
        + y4 * (z0 + z1 - z6 - z7) + y6 * (-z1 - z2 + z4 + z7) + y7 * (z4 - z6)
    )
    out[6, k] = c * (
        y1 * (z2 - z5) + y2 * (-z1 + z3 - z5 + z7) + y3 * (-z2 + z7)
        + y4 * (z5 - z7) + y5 * (z1 + z2 - z4 - z7) + y7 * (-z2 - z3 + z4 + z5)
    )
    out[7, k] = c * (
        y0 * (-z3 + z4) + y2 * (z3 - z6) + y3 * (z0 - z2 + z4 - z6)
        + y4 * (-z0 - z3 + z5 + z6) + y5 * (-z4 + z6) + y6 * (z2 + z3 - z4 - z5)
    )


@njit(cache=True, inline="always")
def volume_gradient(xe, b):
    """Volume gradient ``b[I, i] = dV/dx_{iI}`` and exact volume of a trilinear hexahedron.

    Parameters
    ----------
    xe : (8, 3) float64
        Nodal coordinates (m).
    b : (8, 3) float64
        Output, ``dV/dx`` (m^2). ``B = b / V`` is the mean shape-function gradient (1/m).

    Returns
    -------
    float
        Element volume ``V = (1/3) sum_I b_I . x_I`` (m^3).
    """
    _bcomp(xe[:, 1], xe[:, 2], b, 0)
    _bcomp(xe[:, 2], xe[:, 0], b, 1)
    _bcomp(xe[:, 0], xe[:, 1], b, 2)
    v = 0.0
    for a in range(8):
        v += b[a, 0] * xe[a, 0] + b[a, 1] * xe[a, 1] + b[a, 2] * xe[a, 2]
    return v / 3.0


@njit(cache=True, inline="always")
def max_face_area(xe):
    """Largest face area (m^2) of a hexahedron, each face taken as half its diagonals' cross product."""
    amax = 0.0
    for f in range(6):
        a0 = HEX_FACES[f, 0]
        a1 = HEX_FACES[f, 1]
        a2 = HEX_FACES[f, 2]
        a3 = HEX_FACES[f, 3]
        d1x = xe[a2, 0] - xe[a0, 0]
        d1y = xe[a2, 1] - xe[a0, 1]
        d1z = xe[a2, 2] - xe[a0, 2]
        d2x = xe[a3, 0] - xe[a1, 0]
        d2y = xe[a3, 1] - xe[a1, 1]
        d2z = xe[a3, 2] - xe[a1, 2]
        cx = d1y * d2z - d1z * d2y
        cy = d1z * d2x - d1x * d2z
        cz = d1x * d2y - d1y * d2x
        a = 0.25 * (cx * cx + cy * cy + cz * cz)
        if a > amax:
            amax = a
    return np.sqrt(amax)


#: For each corner: its neighbours along xi, eta, zeta (mirrored on the + side), ordered so that a
#: regular element gives a right-handed, positive triple.
CORNER_NB = ((1, 3, 4), (2, 0, 5), (3, 1, 6), (0, 2, 7), (7, 5, 0), (4, 6, 1), (5, 7, 2), (6, 4, 3))


@njit(cache=True, inline="always")
def _corner_triple(xe, a):
    """Triple product of the three edges leaving corner ``a`` (m^3) and their squared lengths."""
    i, j, k = CORNER_NB[a]
    ax = xe[i, 0] - xe[a, 0]
    ay = xe[i, 1] - xe[a, 1]
    az = xe[i, 2] - xe[a, 2]
    bx = xe[j, 0] - xe[a, 0]
    by = xe[j, 1] - xe[a, 1]
    bz = xe[j, 2] - xe[a, 2]
    cx = xe[k, 0] - xe[a, 0]
    cy = xe[k, 1] - xe[a, 1]
    cz = xe[k, 2] - xe[a, 2]
    det = ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)
    return (
        det,
        ax * ax + ay * ay + az * az,
        bx * bx + by * by + bz * bz,
        cx * cx + cy * cy + cz * cz,
    )


@njit(cache=True)
def corner_jacobians(xe, out):
    """Determinant of the Jacobian at the 8 corners (m^3 per unit natural volume), written to out[8].

    A non-positive value means the element is inverted or collapsed at that corner.
    """
    for a in range(8):
        out[a] = _corner_triple(xe, a)[0]


@njit(cache=True)
def min_scaled_corner_jacobian(xe, collapsed=-1.0):
    """Smallest scaled corner Jacobian of a hex8 (-1..1; 1 for a cube).

    ``det(a, b, c) / (|a| |b| |c|)`` of the three edge vectors at each corner (Knupp 2000; the
    measure of ``fe_core.mesh.quality.scaled_jacobians`` and of the solver's inversion guard):
    <= 0 where the element folds over at that corner, -1 for a corner turned fully inside out.
    A corner with a zero-length edge (or NaN coordinates) counts as ``collapsed``.
    """
    worst = 1.0
    for a in range(8):
        det, la, lb, lc = _corner_triple(xe, a)
        ln = np.sqrt(la * lb * lc)
        sj = det / ln if ln > 0.0 else collapsed
        if not sj >= -1.0:  # NaN
            sj = collapsed
        if sj < worst:
            worst = sj
    return worst
