"""Master-face selection of a slave node among its bucket candidates (node-to-surface contact).

Note on numba caching: ``cache=True`` keys a function's cache on its own source file only, so
after editing ``quad.py``, ``bucket.py`` or this file, delete ``fe_core/contact/__pycache__``
(stale inlined callees in ``_nts_kernel`` could otherwise index arrays with an old layout).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .bucket import point_bucket
from .quad import project_to_quad, shape4


@njit(cache=True)
def speed_bound(v, slave_nodes, faces):
    """``max |v|`` over the slave nodes plus ``max |v|`` over the face nodes (m/s)."""
    vs = 0.0
    for s in range(slave_nodes.shape[0]):
        p = slave_nodes[s]
        vs = max(vs, v[p, 0] * v[p, 0] + v[p, 1] * v[p, 1] + v[p, 2] * v[p, 2])
    vf = 0.0
    for k in range(faces.shape[0]):
        for a in range(4):
            p = faces[k, a]
            vf = max(vf, v[p, 0] * v[p, 0] + v[p, 1] * v[p, 1] + v[p, 2] * v[p, 2])
    return np.sqrt(vs) + np.sqrt(vf)


@njit(cache=True, inline="always")
def rel_kinematics(p, n0, n1, n2, n3, s0, s1, s2, s3, v, f, mass, c):
    """Relative velocity (c=0..2) or relative acceleration from f (c=3..5) of the contact point."""
    if c < 3:
        return v[p, c] - (s0 * v[n0, c] + s1 * v[n1, c] + s2 * v[n2, c] + s3 * v[n3, c])
    c -= 3
    return f[p, c] / mass[p] - (
        s0 * f[n0, c] / mass[n0]
        + s1 * f[n1, c] / mass[n1]
        + s2 * f[n2, c] / mass[n2]
        + s3 * f[n3, c] / mass[n3]
    )


@njit(cache=True)
def select_face(
    p, prev, x, v, f, mass, faces, face_bb, face_cap, face_pen, cell_start, cell_items, grid,
    tol, dt,
):  # fmt: skip
    """Master face of slave node ``p`` among the bucket candidates.

    Accepted candidates (projection within ``1 + tol``, ``|gap| <= face_cap``, and a
    penetration ``-gap <= face_pen``: not deeper behind the face than the limit the master
    element's thickness sets, ``bucket.face_boxes``) are ranked:
    (1) the face chosen at the previous call, if it still needs contact; then (2) strictly inside
    before tolerance band, (3) needing contact (``g < 0`` or predicted ``g + dt (v_n + dt a_n) <
    0``) before not, (4) smallest ``|g|``. Rule (1) resolves the classic node-to-surface
    ambiguity at a master edge whose side plane passes through the slave (two bars of equal
    section: the slave corner lies on both the end face and the side face, ``g_side = 0``);
    rule (2) keeps a node sliding down a side wall from snagging on the top face's tolerance band.

    Returns
    -------
    face, xi, eta, gap, nx, ny, nz, need
        ``face = -1`` when no candidate is accepted; ``xi, eta`` clamped to [-1, 1].
    """
    best = -1
    brank = 4
    bxi = 0.0
    beta = 0.0
    bg = np.inf
    bnx = 0.0
    bny = 0.0
    bnz = 0.0
    bneed = False
    px, py, pz = x[p, 0], x[p, 1], x[p, 2]
    b = point_bucket(px, py, pz, grid)
    if b < 0:
        return best, bxi, beta, bg, bnx, bny, bnz, bneed
    lim = 1.0 + tol
    for q in range(cell_start[b], cell_start[b + 1]):
        fc = cell_items[q]
        if (
            px < face_bb[fc, 0]
            or px > face_bb[fc, 3]
            or py < face_bb[fc, 1]
            or py > face_bb[fc, 4]
            or pz < face_bb[fc, 2]
            or pz > face_bb[fc, 5]
        ):
            continue
        n0, n1, n2, n3 = faces[fc, 0], faces[fc, 1], faces[fc, 2], faces[fc, 3]
        if p == n0 or p == n1 or p == n2 or p == n3:
            continue
        xi, eta, g, nx, ny, nz = project_to_quad(px, py, pz, x, n0, n1, n2, n3)
        if abs(xi) > lim or abs(eta) > lim or abs(g) > face_cap[fc] or -g > face_pen[fc]:
            continue
        inside = abs(xi) <= 1.0 + 1e-9 and abs(eta) <= 1.0 + 1e-9
        xi = min(1.0, max(-1.0, xi))  # clamp: the N_i stay a partition of unity >= 0
        eta = min(1.0, max(-1.0, eta))
        s0, s1, s2, s3 = shape4(xi, eta)
        vn = 0.0
        an = 0.0
        nrm = (nx, ny, nz)
        for c in range(3):
            vn += nrm[c] * rel_kinematics(p, n0, n1, n2, n3, s0, s1, s2, s3, v, f, mass, c)
            an += nrm[c] * rel_kinematics(p, n0, n1, n2, n3, s0, s1, s2, s3, v, f, mass, c + 3)
        need = g < 0.0 or g + dt * (vn + dt * an) < 0.0
        if need and fc == prev:
            return fc, xi, eta, g, nx, ny, nz, need
        rank = (0 if inside else 2) + (0 if need else 1)
        if rank < brank or (rank == brank and abs(g) < abs(bg)):
            best, brank, bxi, beta, bg, bnx, bny, bnz, bneed = (
                fc,
                rank,
                xi,
                eta,
                g,
                nx,
                ny,
                nz,
                need,
            )
    return best, bxi, beta, bg, bnx, bny, bnz, bneed
