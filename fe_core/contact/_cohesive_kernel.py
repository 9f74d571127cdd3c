"""numba kernels of the cohesive bonding pass (method and formulas: ``cohesive.py``).

Note on numba caching: ``cache=True`` keys a function's cache on its own source file only, so
after editing ``quad.py``, ``selection.py`` or ``bucket.py`` delete ``fe_core/contact/__pycache__``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .quad import project_to_quad, quad_area, shape4
from .selection import select_face

# Layout of the packed law array (packing: cohesive.pack_cohesive_law).
(
    L_STIFFNESS,
    L_NORMAL_STRENGTH,
    L_SHEAR_STRENGTH,
    L_GIC,
    L_GIIC,
    L_BK_EXPONENT,
    L_TIE_TOL,
    L_SCALE_LIMIT,
    L_RETIE,
) = range(9)
N_LAW = 9

# Layout of the stats array returned by cohesive_pass (documented in cohesive.py).
(
    C_TIED,
    C_FAILED,
    C_BONDED_AREA,
    C_FORCE,
    C_ELASTIC_ENERGY,
    C_DISSIPATED,
    C_WORK,
    C_CAPPED,
    C_REDUCED,
    C_SOFTENING,
    C_MAX_SCALE,
) = range(11)
N_CSTATS = 11

# Slave states.
FREE, TIED, FAILED = 0, 1, 2

# Per-slave flags (bits).
FLAG_CAPPED, FLAG_REDUCED = 1, 2

# Per-slave contributions to the stats (columns of s_stat).
SC_WPREV, SC_WNOW, SC_ELASTIC, SC_DISS, SC_FORCE, SC_SCALE = range(6)
N_SCSTAT = 6

# Accepted overshoot of the natural coordinates at the tie test (round-off at master edges).
_TIE_INSIDE = 1e-3


@njit(cache=True, inline="always")
def face_normal(x, n0, n1, n2, n3, xi, eta):
    """Unit outward normal ``x_xi x x_eta / |.|`` of a bilinear face at ``(xi, eta)``."""
    bx = 0.25 * (-x[n0, 0] + x[n1, 0] + x[n2, 0] - x[n3, 0])
    by = 0.25 * (-x[n0, 1] + x[n1, 1] + x[n2, 1] - x[n3, 1])
    bz = 0.25 * (-x[n0, 2] + x[n1, 2] + x[n2, 2] - x[n3, 2])
    cx = 0.25 * (-x[n0, 0] - x[n1, 0] + x[n2, 0] + x[n3, 0])
    cy = 0.25 * (-x[n0, 1] - x[n1, 1] + x[n2, 1] + x[n3, 1])
    cz = 0.25 * (-x[n0, 2] - x[n1, 2] + x[n2, 2] + x[n3, 2])
    dx = 0.25 * (x[n0, 0] - x[n1, 0] + x[n2, 0] - x[n3, 0])
    dy = 0.25 * (x[n0, 1] - x[n1, 1] + x[n2, 1] - x[n3, 1])
    dz = 0.25 * (x[n0, 2] - x[n1, 2] + x[n2, 2] - x[n3, 2])
    tx, ty, tz = bx + eta * dx, by + eta * dy, bz + eta * dz
    sx, sy, sz = cx + xi * dx, cy + xi * dy, cz + xi * dz
    nx = ty * sz - tz * sy
    ny = tz * sx - tx * sz
    nz = tx * sy - ty * sx
    nn = np.sqrt(nx * nx + ny * ny + nz * nz)
    if nn > 0.0:
        return nx / nn, ny / nn, nz / nn
    return 0.0, 0.0, 0.0


@njit(cache=True)
def mixed_mode_law(dn, ds, d0n, d0s, k, g1, g2, eta):
    """Mixed-mode onset and final effective separations (Camanho & Davila 2002, BK law).

    Parameters
    ----------
    dn, ds : float
        Normal opening (only its positive part counts) and shear slip magnitude (m).
    d0n, d0s : float
        Pure-mode onset separations ``N / K`` and ``S / K`` (m).
    k : float
        Penalty stiffness (Pa/m).
    g1, g2, eta : float
        ``G_Ic``, ``G_IIc`` (J/m^2) and the BK exponent.

    Returns
    -------
    dm, dm0, dmf : float
        Effective separation ``sqrt(<dn>^2 + ds^2)``, its onset and final values (m).
    """
    dnp = max(dn, 0.0)
    dm = np.sqrt(dnp * dnp + ds * ds)
    if dnp > 0.0:
        # beta = ds / dn; B = beta^2 / (1 + beta^2) = ds^2 / dm^2 (TM-2002-211737 eqs. 39, 45).
        b = ds * ds / (dm * dm)
        dm0 = d0n * d0s * dm / np.sqrt(dnp * dnp * d0s * d0s + ds * ds * d0n * d0n)
        gc = g1 + (g2 - g1) * b**eta
        dmf = 2.0 * gc / (k * dm0)
    else:
        dm0 = d0s
        dmf = 2.0 * g2 / (k * d0s)
    return dm, dm0, dmf


@njit(cache=True, inline="always")
def _rel_velocity(p, n0, n1, n2, n3, s0, s1, s2, s3, v, c):
    return v[p, c] - (s0 * v[n0, c] + s1 * v[n1, c] + s2 * v[n2, c] + s3 * v[n3, c])


@njit(cache=True, parallel=True)
def free_candidates(
    x,
    v,
    f,
    mass,
    slave_nodes,
    faces,
    state,
    cand,
    face_bb,
    face_cap,
    face_pen,
    cell_start,
    cell_items,
    grid,
    tol,
    dt,
):
    """Own search (no contact workspace to read): nearest accepted master face of free slaves."""
    for s in prange(slave_nodes.shape[0]):
        if state[s] != FREE:
            cand[s] = -1
            continue
        fc, _, _, _, _, _, _, _ = select_face(
            slave_nodes[s],
            -1,
            x,
            v,
            f,
            mass,
            faces,
            face_bb,
            face_cap,
            face_pen,
            cell_start,
            cell_items,
            grid,
            tol,
            dt,
        )
        cand[s] = fc


@njit(cache=True)
def _tie(
    s,
    p,
    c,
    x,
    mass,
    faces,
    slave_ptr,
    slave_faces,
    elig_faces,
    law,
    dt,
    state,
    tie_face,
    tie_nat,
    tie_shape,
    g0,
    area,
    k_node,
    d0,
    flags,
):
    """Tie test of free slave ``s`` (node ``p``) on candidate face ``c``; ties it when it passes."""
    n0, n1, n2, n3 = faces[c, 0], faces[c, 1], faces[c, 2], faces[c, 3]
    if p == n0 or p == n1 or p == n2 or p == n3:
        return
    xi, eta, g, _, _, _ = project_to_quad(x[p, 0], x[p, 1], x[p, 2], x, n0, n1, n2, n3)
    a_face = quad_area(x, n0, n1, n2, n3)
    flen = np.sqrt(a_face)
    lim = 1.0 + _TIE_INSIDE
    if abs(xi) > lim or abs(eta) > lim or g > law[L_TIE_TOL] * flen or g < -flen:
        return
    xi = min(1.0, max(-1.0, xi))
    eta = min(1.0, max(-1.0, eta))
    s0, s1, s2, s3 = shape4(xi, eta)
    a = 0.0
    for q in range(slave_ptr[s], slave_ptr[s + 1]):
        e = slave_faces[q]
        a += 0.25 * quad_area(
            x, elig_faces[e, 0], elig_faces[e, 1], elig_faces[e, 2], elig_faces[e, 3]
        )
    if not a > 0.0:
        return
    # Reduced mass with the master nodes' mass shared by area (a master node of area ~ a_face
    # carries a_face / a slaves of area a once the whole interface is tied).
    r_inv = 1.0 / mass[p] + (a_face / a) * (
        s0 / mass[n0] + s1 / mass[n1] + s2 / mass[n2] + s3 / mass[n3]
    )
    k = law[L_STIFFNESS]
    fl = 0
    if r_inv > 0.0 and np.isfinite(r_inv):
        k_cap = law[L_SCALE_LIMIT] / (r_inv * dt * dt * a)
        if k_cap < k:
            k = k_cap
            fl |= FLAG_CAPPED
    dn0 = law[L_NORMAL_STRENGTH] / k
    ds0 = law[L_SHEAR_STRENGTH] / k
    # Keep G: the elastic energy at onset 0.5 k d0^2 must stay below G (else lower the strength).
    dn_max = np.sqrt(2.0 * law[L_GIC] / k)
    ds_max = np.sqrt(2.0 * law[L_GIIC] / k)
    if dn0 >= dn_max or ds0 >= ds_max:
        fl |= FLAG_REDUCED
        dn0 = min(dn0, dn_max)
        ds0 = min(ds0, ds_max)
    # A slave just past the face edge projects onto the clamped edge point: tie it only if that
    # leaves a tangential offset far below the shear onset (else it would start pre-loaded, or
    # fail at once and, with re-tying, release G_c every cycle without work done).
    nx, ny, nz = face_normal(x, n0, n1, n2, n3, xi, eta)
    ox = x[p, 0] - (s0 * x[n0, 0] + s1 * x[n1, 0] + s2 * x[n2, 0] + s3 * x[n3, 0])
    oy = x[p, 1] - (s0 * x[n0, 1] + s1 * x[n1, 1] + s2 * x[n2, 1] + s3 * x[n3, 1])
    oz = x[p, 2] - (s0 * x[n0, 2] + s1 * x[n1, 2] + s2 * x[n2, 2] + s3 * x[n3, 2])
    on = ox * nx + oy * ny + oz * nz
    ot = np.sqrt((ox - on * nx) ** 2 + (oy - on * ny) ** 2 + (oz - on * nz) ** 2)
    if ot > 0.01 * ds0:
        return
    state[s] = TIED
    tie_face[s] = c
    tie_nat[s, 0] = xi
    tie_nat[s, 1] = eta
    tie_shape[s, 0] = s0
    tie_shape[s, 1] = s1
    tie_shape[s, 2] = s2
    tie_shape[s, 3] = s3
    g0[s] = max(g, 0.0)
    area[s] = a
    k_node[s] = k
    d0[s, 0] = dn0
    d0[s, 1] = ds0
    flags[s] = fl


@njit(cache=True, parallel=True)
def _slave_pass(
    x,
    v,
    mass,
    slave_nodes,
    faces,
    slave_ptr,
    slave_faces,
    elig_faces,
    cand,
    law,
    dt,
    state,
    tie_face,
    tie_nat,
    tie_shape,
    g0,
    area,
    k_node,
    d0,
    dmax,
    dmg,
    flags,
    force,
    s_stat,
):
    """Per-slave phase (parallel, each slave writes only its own rows): work of last call's force,
    tie test, damage update and cohesive force at ``x^{n+1}``."""
    g1 = law[L_GIC]
    g2 = law[L_GIIC]
    eta_bk = law[L_BK_EXPONENT]
    for s in prange(slave_nodes.shape[0]):
        p = slave_nodes[s]
        for k in range(N_SCSTAT):
            s_stat[s, k] = 0.0
        fc = tie_face[s]
        if fc >= 0:
            n0, n1, n2, n3 = faces[fc, 0], faces[fc, 1], faces[fc, 2], faces[fc, 3]
            s0, s1, s2, s3 = tie_shape[s, 0], tie_shape[s, 1], tie_shape[s, 2], tie_shape[s, 3]
            w = 0.0
            for c in range(3):
                w += force[s, c] * _rel_velocity(p, n0, n1, n2, n3, s0, s1, s2, s3, v, c)
            s_stat[s, SC_WPREV] = dt * w
        force[s, 0] = 0.0
        force[s, 1] = 0.0
        force[s, 2] = 0.0
        if state[s] == FREE and cand[s] >= 0:
            _tie(
                s,
                p,
                cand[s],
                x,
                mass,
                faces,
                slave_ptr,
                slave_faces,
                elig_faces,
                law,
                dt,
                state,
                tie_face,
                tie_nat,
                tie_shape,
                g0,
                area,
                k_node,
                d0,
                flags,
            )
        if state[s] != TIED:
            continue
        fc = tie_face[s]
        n0, n1, n2, n3 = faces[fc, 0], faces[fc, 1], faces[fc, 2], faces[fc, 3]
        s0, s1, s2, s3 = tie_shape[s, 0], tie_shape[s, 1], tie_shape[s, 2], tie_shape[s, 3]
        nx, ny, nz = face_normal(x, n0, n1, n2, n3, tie_nat[s, 0], tie_nat[s, 1])
        dx = x[p, 0] - (s0 * x[n0, 0] + s1 * x[n1, 0] + s2 * x[n2, 0] + s3 * x[n3, 0])
        dy = x[p, 1] - (s0 * x[n0, 1] + s1 * x[n1, 1] + s2 * x[n2, 1] + s3 * x[n3, 1])
        dz = x[p, 2] - (s0 * x[n0, 2] + s1 * x[n1, 2] + s2 * x[n2, 2] + s3 * x[n3, 2])
        dnn = dx * nx + dy * ny + dz * nz
        dsx = dx - dnn * nx
        dsy = dy - dnn * ny
        dsz = dz - dnn * nz
        ds = np.sqrt(dsx * dsx + dsy * dsy + dsz * dsz)
        dn = dnn - g0[s]
        dnp = max(dn, 0.0)
        k = k_node[s]
        dm, dm0, dmf = mixed_mode_law(dn, ds, d0[s, 0], d0[s, 1], k, g1, g2, eta_bk)
        d_old = dmg[s]
        dmax_old = dmax[s]
        dmax_new = max(dmax_old, dm)
        d_try = 0.0
        if dmax_new > dm0:
            if dmf > dm0:
                d_try = min(1.0, dmf * (dmax_new - dm0) / (dmax_new * (dmf - dm0)))
            else:
                d_try = 1.0
        d_new = max(d_old, d_try)
        if d_new >= 1.0 - 1e-12:
            d_new = 1.0
        if d_new > d_old:
            # Y dd with Y = 0.5 k d_a d_b (geometric mean of the effective separations at the
            # ends of the increment, clipped to [dm0, dmf]): exact on the bilinear envelope.
            da = max(dmax_old, dm0)
            db = min(dmax_new, max(dmf, dm0))
            s_stat[s, SC_DISS] = 0.5 * area[s] * k * da * db * (d_new - d_old)
        dmax[s] = dmax_new
        dmg[s] = d_new
        if d_new >= 1.0:
            if law[L_RETIE] > 0.0:
                # a tie broken while the surfaces stay pressed together bonds again where it
                # now is (the next tie test finds it touching); one pulled apart stays free
                state[s] = FREE
                tie_face[s] = -1
                dmg[s] = 0.0
                dmax[s] = 0.0
            else:
                state[s] = FAILED
            continue
        kd = (1.0 - d_new) * k
        a = area[s]
        fx = -a * kd * (dnp * nx + dsx)
        fy = -a * kd * (dnp * ny + dsy)
        fz = -a * kd * (dnp * nz + dsz)
        force[s, 0] = fx
        force[s, 1] = fy
        force[s, 2] = fz
        w = (
            fx * _rel_velocity(p, n0, n1, n2, n3, s0, s1, s2, s3, v, 0)
            + fy * _rel_velocity(p, n0, n1, n2, n3, s0, s1, s2, s3, v, 1)
            + fz * _rel_velocity(p, n0, n1, n2, n3, s0, s1, s2, s3, v, 2)
        )
        s_stat[s, SC_WNOW] = dt * w
        s_stat[s, SC_ELASTIC] = 0.5 * a * kd * (dnp * dnp + ds * ds)
        s_stat[s, SC_FORCE] = np.sqrt(fx * fx + fy * fy + fz * fz)
        r_inv = 1.0 / mass[p] + (quad_area(x, n0, n1, n2, n3) / a) * (
            s0 / mass[n0] + s1 / mass[n1] + s2 / mass[n2] + s3 / mass[n3]
        )
        if np.isfinite(r_inv):
            s_stat[s, SC_SCALE] = k * a * dt * dt * r_inv


@njit(cache=True)
def cohesive_kernel(
    x,
    v,
    mass,
    slave_nodes,
    faces,
    slave_ptr,
    slave_faces,
    elig_faces,
    cand,
    law,
    dt,
    f,
    state,
    tie_face,
    tie_nat,
    tie_shape,
    g0,
    area,
    k_node,
    d0,
    dmax,
    dmg,
    flags,
    force,
    s_stat,
    dissipated,
    stats,
):
    """Whole pass: see ``cohesive.cohesive_pass`` for the arguments.

    Phases: (A) parallel per-slave update (``_slave_pass``); (B) serial scatter of the forces into
    ``f`` (slave ``+F``, master nodes ``-N_i F``) and reduction of the stats.
    """
    _slave_pass(
        x,
        v,
        mass,
        slave_nodes,
        faces,
        slave_ptr,
        slave_faces,
        elig_faces,
        cand,
        law,
        dt,
        state,
        tie_face,
        tie_nat,
        tie_shape,
        g0,
        area,
        k_node,
        d0,
        dmax,
        dmg,
        flags,
        force,
        s_stat,
    )
    for k in range(stats.shape[0]):
        stats[k] = 0.0
    work = 0.0
    for s in range(slave_nodes.shape[0]):
        st = state[s]
        work += s_stat[s, SC_WPREV] + s_stat[s, SC_WNOW]
        dissipated[0] += s_stat[s, SC_DISS]
        if st == FREE:
            continue
        if flags[s] & FLAG_CAPPED:
            stats[C_CAPPED] += 1.0
        if flags[s] & FLAG_REDUCED:
            stats[C_REDUCED] += 1.0
        if st == FAILED:
            stats[C_FAILED] += 1.0
            continue
        stats[C_TIED] += 1.0
        stats[C_BONDED_AREA] += area[s]
        if dmg[s] > 0.0:
            stats[C_SOFTENING] += 1.0
        stats[C_FORCE] += s_stat[s, SC_FORCE]
        stats[C_ELASTIC_ENERGY] += s_stat[s, SC_ELASTIC]
        stats[C_MAX_SCALE] = max(stats[C_MAX_SCALE], s_stat[s, SC_SCALE])
        p = slave_nodes[s]
        fc = tie_face[s]
        for c in range(3):
            fcomp = force[s, c]
            f[p, c] += fcomp
            for a in range(4):
                f[faces[fc, a], c] -= tie_shape[s, a] * fcomp
    stats[C_WORK] = 0.5 * work
    stats[C_DISSIPATED] = dissipated[0]
