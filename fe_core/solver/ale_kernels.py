"""numba kernels of the ALE remedy (method and equations: ``fe_core.solver.ale``)."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from fe_core.element.hex8_kinematics import (
    max_face_area,
    min_scaled_corner_jacobian,
    volume_gradient,
)


@njit(cache=True)
def smooth_targets(x, conn, ne_ptr, ne_idx, nodes, code, step, out):
    """Displacement of every node of ``nodes`` toward the mean centroid of its elements.

    Parameters
    ----------
    x : (n, 3) float64
        Node positions (m).
    conn : (ne, 8) int64
    ne_ptr, ne_idx : CSR of the elements around every node (``node_elements``).
    nodes : (k,) int64
        Nodes to move (their ``code`` is not ``FROZEN``).
    code : (n,) int64
        Move code (``FREE``, or ``1 + axis`` for a node on the symmetry plane ``axis``).
    step : float
        Largest move as a fraction of the mean length of the element edges at the node (the
        shortest would freeze the very nodes of a sliver; the caller reverts a move that
        collapses an element, ``AdaptiveMesh.remap``).
    out : (k, 3) float64
        Displacements (m).
    """
    for i in range(nodes.shape[0]):
        p = nodes[i]
        cx = 0.0
        cy = 0.0
        cz = 0.0
        k0, k1 = ne_ptr[p], ne_ptr[p + 1]
        for k in range(k0, k1):
            e = ne_idx[k]
            for a in range(8):
                q = conn[e, a]
                cx += x[q, 0]
                cy += x[q, 1]
                cz += x[q, 2]
        n = 8.0 * (k1 - k0)
        dx = cx / n - x[p, 0]
        dy = cy / n - x[p, 1]
        dz = cz / n - x[p, 2]
        c = code[p]
        if c >= 1:
            if c == 1:
                dx = 0.0
            elif c == 2:
                dy = 0.0
            else:
                dz = 0.0
        dl = np.sqrt(dx * dx + dy * dy + dz * dz)
        lsum, nl = _edge_sum(x, conn, ne_ptr, ne_idx, p)
        cap = step * lsum / nl
        s = 1.0 if dl <= cap else cap / dl
        out[i, 0] = s * dx
        out[i, 1] = s * dy
        out[i, 2] = s * dz


@njit(cache=True, inline="always")
def _edge_sum(x, conn, ne_ptr, ne_idx, p):
    """Summed length (m) and number of the element edges at node ``p`` (each counted once per
    element): their mean is the scale of a node's move."""
    lsum = 0.0
    nl = 0
    for k in range(ne_ptr[p], ne_ptr[p + 1]):
        e = ne_idx[k]
        for a in range(8):
            if conn[e, a] == p:
                for b in range(8):
                    # the three edge neighbours of local node a: differ in one bit of the
                    # (xi, eta, zeta) corner index
                    if _edge(a, b):
                        q = conn[e, b]
                        dx = x[q, 0] - x[p, 0]
                        dy = x[q, 1] - x[p, 1]
                        dz = x[q, 2] - x[p, 2]
                        lsum += np.sqrt(dx * dx + dy * dy + dz * dz)
                        nl += 1
    return lsum, max(nl, 1)


@njit(cache=True)
def _worst_at(x, conn, ne_ptr, ne_idx, p, xe):
    """Smallest scaled corner Jacobian over the elements of node ``p`` at positions ``x``."""
    worst = 1.0
    for k in range(ne_ptr[p], ne_ptr[p + 1]):
        _gather(x, conn, ne_idx[k], xe)
        worst = min(worst, min_scaled_corner_jacobian(xe))
    return worst


@njit(cache=True)
def untangle_moves(x, conn, ne_ptr, ne_idx, nodes, which, code, step, dx):
    """Replace the smoothing move of the nodes ``which`` of ``nodes`` (the nodes of folded
    elements) by the trial move that most raises the smallest scaled corner Jacobian of their
    elements, if one does: the smoothing move, half of it, or ``+-step`` mean edges along
    each free axis (a greedy, derivative-free form of the optimisation-based untangling of
    Knupp 2001, Comput. Methods Appl. Mech. Eng. 190, 3389-3407). Laplacian averaging alone
    can leave a folded element folded, or fold it, next to the irregular nodes of an O-grid.

    Nodes are taken in order, each seeing the moves already chosen (Gauss-Seidel).

    Parameters
    ----------
    nodes : (k,) int64
        The nodes of the move, ``dx`` (k, 3) their smoothing displacements (m), in/out.
    which : (k,) bool
        The nodes to untangle.
    code : (n,) int64
        Move codes (``FREE`` or ``1 + axis``; no others reach here).
    step : float
        Trial length, as a fraction of the mean edge at the node.
    """
    xt = x.copy()
    for i in range(nodes.shape[0]):
        p = nodes[i]
        for c in range(3):
            xt[p, c] = x[p, c] + dx[i, c]
    xe = np.empty((8, 3))
    trial = np.empty((9, 3))
    for i in range(nodes.shape[0]):
        if not which[i]:
            continue
        p = nodes[i]
        lsum, nl = _edge_sum(x, conn, ne_ptr, ne_idx, p)
        h = step * lsum / nl
        for c in range(3):
            trial[0, c] = 0.0
            trial[1, c] = dx[i, c]
            trial[2, c] = 0.5 * dx[i, c]
        nt = 3
        fixed_axis = code[p] - 1 if code[p] >= 1 else -1
        for c in range(3):
            if c == fixed_axis:
                continue
            for sgn in (-1.0, 1.0):
                for cc in range(3):
                    trial[nt, cc] = 0.0
                trial[nt, c] = sgn * h
                nt += 1
        best = -2.0
        bt = 1
        for t in range(nt):
            for c in range(3):
                xt[p, c] = x[p, c] + trial[t, c]
            w = _worst_at(xt, conn, ne_ptr, ne_idx, p, xe)
            if w > best + 1e-12:
                best = w
                bt = t
        for c in range(3):
            dx[i, c] = trial[bt, c]
            xt[p, c] = x[p, c] + trial[bt, c]


@njit(cache=True, inline="always")
def _gather(x, conn, e, xe):
    """The corner coordinates of element ``e`` into ``xe`` (8, 3)."""
    for a in range(8):
        for c in range(3):
            xe[a, c] = x[conn[e, a], c]


@njit(cache=True, inline="always")
def _edge(a, b):
    """Local nodes ``a`` and ``b`` of a hex8 share an edge (bottom 0-3, top 4-7, counter-
    clockwise)."""
    if a > b:
        a, b = b, a
    if b - a == 4:
        return True
    if a < 4 and b < 4:
        return (b - a) % 2 == 1
    if a >= 4 and b >= 4:
        return (b - a) % 2 == 1
    return False


@njit(cache=True, parallel=True)
def corner_jacobians(x, conn, out):
    """Smallest scaled corner Jacobian of every element into ``out`` (ne,)."""
    for e in prange(conn.shape[0]):
        xe = np.empty((8, 3))
        _gather(x, conn, e, xe)
        out[e] = min_scaled_corner_jacobian(xe)


@njit(cache=True)
def corner_jacobians_of(x, conn, elems, out):
    """Smallest scaled corner Jacobian of the elements ``elems`` into ``out`` (k,)."""
    xe = np.empty((8, 3))
    for i in range(elems.shape[0]):
        _gather(x, conn, elems[i], xe)
        out[i] = min_scaled_corner_jacobian(xe)


@njit(cache=True, parallel=True)
def distorted(x, conn, eroded, dt_elem, dt_elem0, dt_fraction, sj_floor, out):
    """Mark (``out[e] = 1``) the elements whose stable step is below ``dt_fraction`` of their
    initial one or whose smallest scaled corner Jacobian is below ``sj_floor[e]``; eroded ones
    are left out.

    Parameters
    ----------
    dt_elem, dt_elem0 : (ne,) float64
        Current and initial stable step of every element (s).
    sj_floor : (ne,) float64 or (0,) float64
        Per-element Jacobian trigger (empty: the step trigger only).
    out : (ne,) int8
    """
    check_sj = sj_floor.shape[0] > 0
    for e in prange(conn.shape[0]):
        out[e] = 0
        if eroded[e] != 0:
            continue
        if dt_elem[e] > 0.0 and dt_elem[e] < dt_fraction * dt_elem0[e]:
            out[e] = 1
            continue
        if check_sj:
            xe = np.empty((8, 3))
            _gather(x, conn, e, xe)
            if min_scaled_corner_jacobian(xe) < sj_floor[e]:
                out[e] = 1


@njit(cache=True)
def lengths_of(x, conn, elems, out):
    """Characteristic length (m), volume over largest face area, of the elements ``elems`` at
    ``x`` into ``out`` (k,): the length the stable step scales with."""
    xe = np.empty((8, 3))
    b = np.empty((8, 3))
    for i in range(elems.shape[0]):
        e = elems[i]
        _gather(x, conn, e, xe)
        out[i] = volume_gradient(xe, b) / max_face_area(xe)


@njit(cache=True, inline="always")
def v_old_of(v, v_keep, keep_slot, q, r):
    """Component ``r`` of node ``q``'s velocity before the remap's node loop changed it."""
    j = keep_slot[q]
    return v[q, r] if j < 0 else v_keep[j, r]


@njit(cache=True)
def swept_volume(x_old, x_new, nodes):
    """Exact volume (m^3) swept by the bilinear face ``nodes`` (4,) moving from ``x_old`` to
    ``x_new``: positive when it moves along its right-hand normal."""
    xe = np.empty((8, 3))
    b = np.empty((8, 3))
    for a in range(4):
        for c in range(3):
            xe[a, c] = x_old[nodes[a], c]
            xe[4 + a, c] = x_new[nodes[a], c]
    return volume_gradient(xe, b)


@njit(cache=True)
def remap_kernel(
    x_old,
    x_new,
    v,
    a_node,
    conn,
    faces,
    face_a,
    face_b,
    face_nodes,
    elems,
    nodes,
    moved,
    ne_ptr,
    ne_idx,
    vmask,
    elem_mass,
    node_mass,
    vol,
    e_int,
    s,
    p,
    eps_p,
    epsdot_p,
    temp,
    dmg,
    omega,
    acc,
    out,
):
    """Donor-cell remap of the elements ``elems`` across the internal faces ``faces`` and of the
    nodes ``nodes`` (every node of ``elems``), in place (method: module docstring).

    Parameters
    ----------
    x_old, x_new : (n, 3) float64
        Node positions before and after the smoothing (m).
    v : (n, 3) float64
        Node velocities (m/s), remapped in place.
    a_node : (n, 3) float64
        Node accelerations (m/s^2), rescaled to the new masses (the same force on a new mass).
    faces : (kf,) int64
        Internal faces (rows of ``face_a`` / ``face_b`` / ``face_nodes``) with a moved node.
    elems : (ke,) int64
        The elements of those faces.
    nodes : (kn,) int64
        The nodes of ``elems``.
    moved : (kn,) bool
        Which of ``nodes`` moved.
    vmask : (n, 3) float64
        1 where a velocity component is free, 0 where a boundary condition holds it.
    elem_mass, node_mass, vol, e_int, s, p, eps_p, epsdot_p, temp, dmg, omega
        Element masses (kg), lumped nodal masses (kg), element volumes (m^3), specific internal
        energy (J/kg), deviator (ne, 6) and pressure (Pa), and the history; in place.
    acc : (ne, 9) float64
        Scratch, zero at ``elems`` on entry and on exit.
    out : (2,) float64
        Largest relative mismatch of an element's new volume against its old volume plus its
        face fluxes (round-off), and the kinetic energy returned as heat (J).
    """
    ne_r = elems.shape[0]
    slot = np.full(conn.shape[0], -1, dtype=np.int64)
    for i in range(ne_r):
        slot[elems[i]] = i
    # velocity gradient of every element on the old mesh, L = (1/V) sum_a v_a (x) b_a
    grad = np.zeros((ne_r, 3, 3))
    xe = np.empty((8, 3))
    bg = np.empty((8, 3))
    for i in range(ne_r):
        e = elems[i]
        _gather(x_old, conn, e, xe)
        vv = volume_gradient(xe, bg)
        for a in range(8):
            q = conn[e, a]
            for r in range(3):
                for c in range(3):
                    grad[i, r, c] += v[q, r] * bg[a, c] / vv
    # face fluxes into acc columns: dV, dm, d(m e), d(m eps_p), d(m epsdot_p), d(m T),
    # d(m dmg), d(m omega), d(V p); the deviator in ds
    ds = np.zeros((ne_r, 6))
    vals = np.empty(9)
    for k in range(faces.shape[0]):
        f = faces[k]
        ea = face_a[f]
        eb = face_b[f]
        dv = swept_volume(x_old, x_new, face_nodes[f])
        if dv == 0.0:
            continue
        d = eb if dv > 0.0 else ea
        dm = dv * elem_mass[d] / vol[d]
        vals[0] = dv
        vals[1] = dm
        vals[2] = dm * e_int[d]
        vals[3] = dm * eps_p[d]
        vals[4] = dm * epsdot_p[d]
        vals[5] = dm * temp[d]
        vals[6] = dm * dmg[d]
        vals[7] = dm * omega[d]
        vals[8] = dv * p[d]
        for c in range(9):
            acc[ea, c] += vals[c]
            acc[eb, c] -= vals[c]
        ia = slot[ea]
        ib = slot[eb]
        for c in range(6):
            ds[ia, c] += dv * s[d, c]
            ds[ib, c] -= dv * s[d, c]
    # new element state
    m_tot = 0.0
    res_v = 0.0
    for i in range(ne_r):
        e = elems[i]
        _gather(x_new, conn, e, xe)
        v_new = volume_gradient(xe, bg)
        res_v = max(res_v, abs(v_new - vol[e] - acc[e, 0]) / vol[e])
        m_old = elem_mass[e]
        m_new = m_old + acc[e, 1]
        e_int[e] = (m_old * e_int[e] + acc[e, 2]) / m_new
        eps_p[e] = (m_old * eps_p[e] + acc[e, 3]) / m_new
        epsdot_p[e] = (m_old * epsdot_p[e] + acc[e, 4]) / m_new
        temp[e] = (m_old * temp[e] + acc[e, 5]) / m_new
        dmg[e] = (m_old * dmg[e] + acc[e, 6]) / m_new
        omega[e] = (m_old * omega[e] + acc[e, 7]) / m_new
        p[e] = (vol[e] * p[e] + acc[e, 8]) / v_new
        for c in range(6):
            s[e, c] = (vol[e] * s[e, c] + ds[i, c]) / v_new
        elem_mass[e] = m_new
        vol[e] = v_new
        m_tot += m_new
        for c in range(9):
            acc[e, c] = 0.0
    # nodes: a moved node takes the velocity of the old field where it now is (first order:
    # v + L dx with L the mean gradient of its elements), every node its re-lumped mass; a
    # uniform shift of the region's free components then restores its momentum, and the
    # kinetic energy the remap took goes back as internal energy by mass (DeBar)
    ke_old = 0.0
    p_old = np.zeros(3)
    p_new = np.zeros(3)
    m_free = np.zeros(3)
    # the old velocity of a node already updated in this loop (the limiter reads old values)
    v_keep = np.empty((nodes.shape[0], 3))
    keep_slot = np.full(v.shape[0], -1, dtype=np.int64)
    for i in range(nodes.shape[0]):
        q = nodes[i]
        for c in range(3):
            p_old[c] += node_mass[q] * v[q, c]
            ke_old += 0.5 * node_mass[q] * v[q, c] * v[q, c]
        m_new = 0.0
        lx = np.zeros((3, 3))
        nl = 0
        for k in range(ne_ptr[q], ne_ptr[q + 1]):
            e = ne_idx[k]
            m_new += 0.125 * elem_mass[e]
            j = slot[e]
            if moved[i] and j >= 0:
                lx += grad[j]
                nl += 1
        if moved[i] and nl > 0:
            # limited like a slope: the new velocity stays within the range of the old
            # velocities of the nodes around (a sliver's steep gradient times a move longer
            # than the sliver is thick would extrapolate far past them)
            for r in range(3):
                dvr = 0.0
                for c in range(3):
                    dvr += lx[r, c] / nl * (x_new[q, c] - x_old[q, c])
                lo = v[q, r]
                hi = v[q, r]
                for k in range(ne_ptr[q], ne_ptr[q + 1]):
                    e = ne_idx[k]
                    for a in range(8):
                        w = v_old_of(v, v_keep, keep_slot, conn[e, a], r)
                        lo = min(lo, w)
                        hi = max(hi, w)
                v_keep[i, r] = v[q, r]
                v[q, r] = vmask[q, r] * min(max(v[q, r] + dvr, lo), hi)
            keep_slot[q] = i
        ratio = node_mass[q] / m_new
        for c in range(3):
            a_node[q, c] *= ratio
            p_new[c] += m_new * v[q, c]
            m_free[c] += m_new * vmask[q, c]
        node_mass[q] = m_new
    ke_new = 0.0
    for i in range(nodes.shape[0]):
        q = nodes[i]
        for c in range(3):
            if m_free[c] > 0.0:
                v[q, c] += vmask[q, c] * (p_old[c] - p_new[c]) / m_free[c]
            ke_new += 0.5 * node_mass[q] * v[q, c] * v[q, c]
    heat = ke_old - ke_new
    for i in range(ne_r):
        e_int[elems[i]] += heat / m_tot
    out[0] = res_v
    out[1] = heat
