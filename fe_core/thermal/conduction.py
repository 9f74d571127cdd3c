"""Explicit cell-centred finite-volume heat conduction on the current (deformed) hex mesh.

One temperature per element (cell-centred), two-point flux across each interior face
(docs/thermal.md, eq. 1-4)::

    q_ij = k_ij A_ij (T_j - T_i) / d_ij                              (1)  W
    k_ij = 2 k_i k_j / (k_i + k_j),  k_i = k(T_i)                     (2)  harmonic mean
    A_ij = |S_ij|,  S_ij = (x2 - x0) x (x3 - x1) / 2                  (3)  vector area of the face
    d_ij = max(|(c_j - c_i) . S_ij / A_ij|, f_d |c_j - c_i|)          (4)  c = mean of the 8 nodes

Forward Euler: ``Q_i = h sum_j q_ij`` (J), ``T_i += Q_i / (m_i c_p(T_i))`` and
``e_i += Q_i / m_i``, so ``sum_i m_i e_i`` is conserved to round-off (heat is moved, never made).
With ``G_ij = k_ij A_ij / d_ij`` the scheme is stable and obeys the maximum principle for
``h <= dt_lim = min_i m_i c_i / sum_j G_ij`` (5); a mechanical step ``dt`` is split into
``n_sub = ceil(dt / (safety dt_lim))`` equal sub-steps (conductances and c_p re-evaluated at each).

Kernel layout: one njit(parallel) function; element loops gather over the element -> face CSR
(no scatter-add), face loops write per-face results. All work arrays live in a
:class:`ConductionWorkspace` made once by :func:`make_conduction_workspace`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from fe_core.errors import InputError, SimulationFailed
from fe_core.materials.tables import specific_heat
from fe_core.thermal.conductivity import ConductivityTable, check_conductivity, conductivity
from fe_core.thermal.topology import check_conn, element_face_csr, face_neighbours

_WHERE = "fe_core.thermal.conduction_step"
_ONE_LEVEL = np.ones(1)  # the level weights of a single-rate step


class LevelOrder(NamedTuple):
    """Faces and elements sorted by level (:func:`level_order`), so that a step conducting the
    levels ``<= d`` visits only those: ``face_order[:face_ptr[d + 1]]`` are the faces of level
    ``<= d`` and ``elem_order[:elem_ptr[d + 1]]`` the elements with such a face (each level in
    increasing index order). A subcycled impact conducts level 0 alone every other step, and
    most of its faces are on the higher levels.

    face_order : (nf,) int64, face_ptr : (n_levels + 1,) int64
    elem_order : (ne,) int64, elem_ptr : (n_levels + 1,) int64
    """

    face_order: np.ndarray
    face_ptr: np.ndarray
    elem_order: np.ndarray
    elem_ptr: np.ndarray


@dataclass
class ConductionWorkspace:
    """Topology and preallocated work arrays of :func:`conduction_step` (one per mesh).

    Attributes
    ----------
    n_elems, n_nodes : int
    pairs : (nf, 2) int64, faces : (nf, 4) int64
        Interior face pairs and their nodes (:func:`face_neighbours`).
    ptr : (ne + 1,) int64, adj : (2 nf,) int64
        Element -> face CSR (:func:`element_face_csr`).
    nbr : (2 nf,) int64
        The element across face ``adj[p]`` from the element that lists it.
    conductivity : ConductivityTable
    geo : (nf,) float64
        A_ij / d_ij (m), eq. (3)-(4), current geometry.
    cond : (nf,) float64
        G_ij = k_ij A_ij / d_ij (W/K).
    centroid : (ne, 3) float64
    kel, cap, flux, ratio : (ne,) float64
        k(T_i) (W/(m K)), m_i c_p(T_i) (J/K), sum_j G_ij (T_j - T_i) (W), m_i c_i / sum_j G_ij (s).
    t_prop : (ne,) float64
        Temperature at which ``kel`` and ``cap`` were last evaluated (NaN: never): most elements
        of an impact (the far substrate) keep their temperature, and the two table lookups are
        the costliest part of the rates.
    face_level0 : (nf,) int64
        All zeros: the face levels of a single-rate step (made once, not per call).
    order0 : LevelOrder
        Its order (every face and element on level 0).
    """

    n_elems: int
    n_nodes: int
    pairs: np.ndarray
    faces: np.ndarray
    ptr: np.ndarray
    adj: np.ndarray
    nbr: np.ndarray
    conductivity: ConductivityTable
    geo: np.ndarray
    cond: np.ndarray
    centroid: np.ndarray
    kel: np.ndarray
    cap: np.ndarray
    flux: np.ndarray
    ratio: np.ndarray
    t_prop: np.ndarray
    face_level0: np.ndarray
    order0: LevelOrder


class ConductionStats(NamedTuple):
    """Result of one :func:`conduction_step`.

    n_sub : int
        Sub-steps taken.
    dt_limit : float
        Stability limit (5) at the start of the step (s); ``inf`` without interior faces.
    heat_moved : float
        ``sum_i |Q_i| / 2`` over the step (J), a measure of activity.
    """

    n_sub: int
    dt_limit: float
    heat_moved: float


def make_conduction_workspace(
    conn: np.ndarray, n_nodes: int, conductivity: ConductivityTable
) -> ConductionWorkspace:
    """Build the face topology and allocate the work arrays (once per run).

    Parameters
    ----------
    conn : (ne, 8) int
        Connectivity of all bodies (disjoint node sets: no faces across bodies).
    n_nodes : int
        Rows of the nodal coordinate array ``x`` passed each cycle.
    conductivity : ConductivityTable
        :func:`~fe_core.thermal.conductivity.pack_conductivity` of the packed metals, same order.
    """
    where = "fe_core.thermal.make_conduction_workspace"
    c = check_conn(where, conn)
    if not isinstance(n_nodes, (int, np.integer)) or n_nodes <= 0:
        raise InputError(where, "n_nodes", n_nodes, "an int > 0")
    if c.size and c.max() >= n_nodes:
        raise InputError(where, "n_nodes", n_nodes, f"> largest node id {int(c.max())}")
    check_conductivity(where, conductivity, 1)
    pairs, faces = face_neighbours(c)
    ptr, adj = element_face_csr(pairs, c.shape[0])
    owner = np.repeat(np.arange(c.shape[0], dtype=np.int64), np.diff(ptr))
    nbr = np.where(pairs[adj, 0] == owner, pairs[adj, 1], pairs[adj, 0]).astype(np.int64)
    ne, nf = c.shape[0], pairs.shape[0]
    return ConductionWorkspace(
        n_elems=ne,
        n_nodes=int(n_nodes),
        pairs=pairs,
        faces=faces,
        ptr=ptr,
        adj=adj,
        nbr=nbr,
        conductivity=conductivity,
        geo=np.zeros(nf),
        cond=np.zeros(nf),
        centroid=np.zeros((ne, 3)),
        kel=np.zeros(ne),
        cap=np.zeros(ne),
        flux=np.zeros(ne),
        ratio=np.zeros(ne),
        t_prop=np.full(ne, np.nan),
        face_level0=np.zeros(nf, dtype=np.int64),
        order0=LevelOrder(
            np.arange(nf, dtype=np.int64),
            np.array([0, nf], dtype=np.int64),
            np.arange(ne, dtype=np.int64),
            np.array([0, ne], dtype=np.int64),
        ),
    )


@njit(cache=True)
def _order_by_level(level, n_levels, order, ptr):
    """The indices with ``level < n_levels`` sorted (stably) by level: ``ptr[k + 1]`` is the
    number of them with level ``<= k``. One sequential pass per level (a handful): four times
    faster than a counting sort, whose increments of one counter form a dependency chain."""
    p = 0
    ptr[0] = 0
    for k in range(n_levels):
        for i in range(level.shape[0]):
            if level[i] == k:
                order[p] = i
                p += 1
        ptr[k + 1] = p


def level_order(
    face_level: np.ndarray, elem_level: np.ndarray, n_levels: int, out: LevelOrder | None = None
) -> LevelOrder:
    """Sort the faces and elements by level for :func:`conduction_step` (once per level
    assignment, not per step).

    Parameters
    ----------
    face_level : (nf,) int64
        Level of each face of the workspace, ``>= 0``.
    elem_level : (ne,) int64
        Lowest level among each element's faces, ``>= 0`` (larger than every level for an
        element without faces: it is in no list).
    n_levels : int
        Number of levels (``len(level_weight)``), >= 1; faces of a higher level are in no list.
    out : LevelOrder, optional
        Arrays to fill (same sizes), e.g. the previous assignment's.
    """
    where = "fe_core.thermal.level_order"
    if not isinstance(n_levels, (int, np.integer)) or n_levels < 1:
        raise InputError(where, "n_levels", n_levels, "an int >= 1")
    for name, a in (("face_level", face_level), ("elem_level", elem_level)):
        if not isinstance(a, np.ndarray) or a.ndim != 1 or a.dtype != np.int64:
            raise InputError(where, name, getattr(a, "shape", a), "a 1-D int64 array")
        if a.size and a.min() < 0:
            raise InputError(where, name, int(a.min()), "levels >= 0")
    nf, ne = face_level.size, elem_level.size
    if out is None:
        out = LevelOrder(
            np.empty(nf, dtype=np.int64),
            np.empty(n_levels + 1, dtype=np.int64),
            np.empty(ne, dtype=np.int64),
            np.empty(n_levels + 1, dtype=np.int64),
        )
    else:
        _check_order(where, out, nf, ne, n_levels)
    _order_by_level(face_level, n_levels, out.face_order, out.face_ptr)
    _order_by_level(elem_level, n_levels, out.elem_order, out.elem_ptr)
    return out


def _check_order(where: str, order, nf: int, ne: int, n_levels: int) -> None:
    if not isinstance(order, LevelOrder):
        raise InputError(where, "order", type(order).__name__, "a LevelOrder (level_order)")
    for name, a, n in (
        ("order.face_order", order.face_order, nf),
        ("order.face_ptr", order.face_ptr, n_levels + 1),
        ("order.elem_order", order.elem_order, ne),
        ("order.elem_ptr", order.elem_ptr, n_levels + 1),
    ):
        check_array(where, name, a, (n,), np.int64)


@njit(cache=True, parallel=True)
def _geometry(x, conn, pairs, faces, d_floor, centroid, geo, face_order, nfd, elem_order, ned):
    """Centroids (ne, 3) and ``geo = A_ij / d_ij`` (nf,) on the current coordinates, eq. (3)-(4),
    of the faces due (``face_order[:nfd]``) and their elements (``elem_order[:ned]``)."""
    for i in prange(ned):
        e = elem_order[i]
        for c in range(3):
            s = 0.0
            for a in range(8):
                s += x[conn[e, a], c]
            centroid[e, c] = 0.125 * s
    for q in prange(nfd):
        f = face_order[q]
        n0, n1, n2, n3 = faces[f, 0], faces[f, 1], faces[f, 2], faces[f, 3]
        ax = x[n2, 0] - x[n0, 0]
        ay = x[n2, 1] - x[n0, 1]
        az = x[n2, 2] - x[n0, 2]
        bx = x[n3, 0] - x[n1, 0]
        by = x[n3, 1] - x[n1, 1]
        bz = x[n3, 2] - x[n1, 2]
        sx = 0.5 * (ay * bz - az * by)
        sy = 0.5 * (az * bx - ax * bz)
        sz = 0.5 * (ax * by - ay * bx)
        i, j = pairs[f, 0], pairs[f, 1]
        dx = centroid[j, 0] - centroid[i, 0]
        dy = centroid[j, 1] - centroid[i, 1]
        dz = centroid[j, 2] - centroid[i, 2]
        a2 = sx * sx + sy * sy + sz * sz
        d2 = dx * dx + dy * dy + dz * dz
        ds = abs(dx * sx + dy * sy + dz * sz)  # = d_n A
        if ds > 0.0 and ds * ds >= d_floor * d_floor * d2 * a2:
            # d_n >= f_d |d|: A / d_n = A^2 / (d_n A), no square root
            geo[f] = a2 / ds
        else:
            area = math.sqrt(a2)
            dn = ds / area if area > 0.0 else 0.0
            d = max(dn, d_floor * math.sqrt(d2))
            geo[f] = area / d if d > 0.0 else 0.0


@njit(cache=True, parallel=True)
def _rates(temp, elem_mass, elem_mat, params, tab_t, tab_v, tab_n, k_t, k_v, k_n, pairs, ptr,
           adj, nbr, geo, face_level, due, weight, face_order, nfd, elem_order, ned, kel, cap,
           cond, flux, ratio, t_prop):  # fmt: skip
    """Element k and m c_p of the elements due (re-evaluated only where the temperature changed
    since ``t_prop``), conductances G (2) of the faces due times the weight of their level, net
    flux (over their due faces) and m c / sum G of the elements due. The other elements and
    faces are not visited (their flux and ratio are stale: :func:`_apply` and the limit read the
    due elements only)."""
    for i in prange(ned):
        e = elem_order[i]
        te = temp[e]
        if te != t_prop[e]:  # NaN t_prop: first call
            m = elem_mat[e]
            kel[e] = conductivity(k_t, k_v, k_n, m, te)
            cap[e] = elem_mass[e] * specific_heat(params, tab_t, tab_v, tab_n, m, te)
            t_prop[e] = te
    for i in prange(nfd):
        f = face_order[i]
        lv = face_level[f]
        if lv > due:  # an order inconsistent with the levels: the face does not conduct
            cond[f] = 0.0
            continue
        ki = kel[pairs[f, 0]]
        kj = kel[pairs[f, 1]]
        s = ki + kj
        cond[f] = (2.0 * ki * kj / s) * geo[f] * weight[lv] if s > 0.0 else 0.0
    for i in prange(ned):
        e = elem_order[i]
        te = temp[e]
        q = 0.0
        g = 0.0
        for p in range(ptr[e], ptr[e + 1]):
            if face_level[adj[p]] > due:
                continue
            c = cond[adj[p]]
            q += c * (temp[nbr[p]] - te)
            g += c
        flux[e] = q
        ratio[e] = cap[e] / g if g > 0.0 else np.inf


@njit(cache=True, parallel=True)
def _apply(temp, e_int, elem_mass, cap, flux, h, elem_order, ned):
    """``Q = h flux``; ``T += Q / (m c_p)``, ``e += Q / m`` of the elements due; returns
    sum |Q| (J)."""
    moved = 0.0
    for i in prange(ned):
        e = elem_order[i]
        q = h * flux[e]
        if q != 0.0:  # also skips isolated elements of zero capacity
            temp[e] += q / cap[e]
            e_int[e] += q / elem_mass[e]
            moved += abs(q)
    return moved


@njit(cache=True)
def _conduct(x, conn, temp, e_int, elem_mass, elem_mat, params, tab_t, tab_v, tab_n, k_t, k_v,
             k_n, pairs, faces, ptr, adj, nbr, dt, safety, max_sub, d_floor, centroid, geo,
             face_level, due, weight, face_order, nfd, elem_order, ned, kel, cap, cond, flux,
             ratio, t_prop, out):  # fmt: skip
    """Whole step; ``out = (n_sub, dt_limit, heat_moved, element setting the limit)``;
    n_sub < 0: limit broken, no update."""
    _geometry(x, conn, pairs, faces, d_floor, centroid, geo, face_order, nfd, elem_order, ned)
    args = (params, tab_t, tab_v, tab_n, k_t, k_v, k_n, pairs, ptr, adj, nbr, geo, face_level,
            due, weight, face_order, nfd, elem_order, ned, kel, cap, cond)
    _rates(temp, elem_mass, elem_mat, *args, flux, ratio, t_prop)
    lim = np.inf
    out[3] = -1.0
    for i in range(ned):
        e = elem_order[i]
        r = ratio[e]
        if not r > 0.0:  # zero / negative / NaN capacity
            lim = r
            out[3] = e
            break
        if r < lim:
            lim = r
            out[3] = e
    out[1] = lim
    out[2] = 0.0
    if not lim > 0.0:
        out[0] = -1.0
        return
    n_sub = 1.0
    if np.isfinite(lim):
        n_sub = max(1.0, math.ceil(dt / (safety * lim)))
    out[0] = n_sub
    if n_sub > max_sub:
        out[0] = -n_sub
        return
    if not np.isfinite(lim):
        return  # no interior faces: nothing to conduct
    h = dt / n_sub
    moved = 0.0
    for k in range(int(n_sub)):
        if k > 0:
            _rates(temp, elem_mass, elem_mat, *args, flux, ratio, t_prop)
        moved += _apply(temp, e_int, elem_mass, cap, flux, h, elem_order, ned)
    out[2] = 0.5 * moved


def check_array(where: str, name: str, a, shape: tuple, dtype) -> None:
    """Raise ``InputError`` unless ``a`` is a C-contiguous ``dtype`` array of ``shape``."""
    if not isinstance(a, np.ndarray) or a.shape != shape or a.dtype != dtype:
        got = f"{getattr(a, 'dtype', type(a).__name__)} {getattr(a, 'shape', '')}"
        raise InputError(where, name, got, f"a C-contiguous {np.dtype(dtype)} {shape} array")
    if not a.flags.c_contiguous:
        raise InputError(where, name, "non-contiguous", "a C-contiguous array")


def conduction_step(
    x: np.ndarray,
    conn: np.ndarray,
    temp: np.ndarray,
    e_int: np.ndarray,
    elem_mass: np.ndarray,
    elem_mat: np.ndarray,
    mats,
    dt: float,
    work: ConductionWorkspace,
    *,
    safety: float = 0.9,
    max_substeps: int = 1000,
    distance_floor: float = 0.1,
    face_level: np.ndarray | None = None,
    elem_level: np.ndarray | None = None,
    due_level: int = 0,
    level_weight: np.ndarray | None = None,
    order: LevelOrder | None = None,
) -> ConductionStats:
    """Conduct heat for ``dt`` inside each body; updates ``temp`` and ``e_int`` in place.

    With element subcycling (``fe_core.solver.subcycling``) the faces have levels too: a face of
    level ``k`` (the lower level of its two elements) conducts only at the end of its window,
    the heat of the whole window in one go (its conductance times ``level_weight[k]``, the
    window over ``dt``); the stability limit and the sub-steps then include those weights.

    Parameters
    ----------
    x : (n_nodes, 3) float64
        Current nodal coordinates (m).
    conn : (ne, 8) int64
        Connectivity, the one ``work`` was made from.
    temp : (ne,) float64
        Element temperature (K), updated.
    e_int : (ne,) float64
        Specific internal energy (J/kg), updated by ``Q_i / m_i``.
    elem_mass : (ne,) float64
        Element mass (kg), > 0.
    elem_mat : (ne,) int64
        Material index into ``mats`` and ``work.conductivity``.
    mats : MaterialArrays
        ``pack_materials(...)``; only ``params``, ``tab_t``, ``tab_v``, ``tab_n`` are read (c_p(T)).
    dt : float
        Step (s), > 0; sub-cycled internally when above ``safety * dt_limit``.
    work : ConductionWorkspace
        ``make_conduction_workspace(conn, n_nodes, conductivity)``, same one every cycle.
    safety : float
        Fraction of the stability limit (5) used per sub-step, in (0, 1].
    max_substeps : int
        Guard: more sub-steps than this raise ``SimulationFailed`` (nothing is updated).
    distance_floor : float
        ``f_d`` of eq. (4), in (0, 1]: guards d_ij on very distorted / crushed elements.
    face_level : (nf,) int64, optional
        Level of each face of ``work.pairs`` (None: every face at level 0).
    elem_level : (ne,) int64, optional
        Lowest level among each element's faces (given with ``face_level``; an element whose
        faces are all above ``due_level`` is skipped). ``fe_core.solver.subcycling.heat_levels``
        makes both.
    due_level : int
        The faces of level ``<= due_level`` conduct in this call.
    level_weight : (n_levels,) float64, optional
        Weight of each level's conductances (None: 1 for level 0).
    order : LevelOrder, optional
        :func:`level_order` of ``face_level`` and ``elem_level`` (given with them; made here if
        not): a caller stepping many times with the same levels makes it once.

    Returns
    -------
    ConductionStats
    """
    ne = work.n_elems
    if not (isinstance(dt, (float, int, np.floating)) and math.isfinite(dt) and dt > 0.0):
        raise InputError(_WHERE, "dt", dt, "a finite time step > 0 s")
    if not (0.0 < safety <= 1.0):
        raise InputError(_WHERE, "safety", safety, "in (0, 1]")
    if not (0.0 < distance_floor <= 1.0):
        raise InputError(_WHERE, "distance_floor", distance_floor, "in (0, 1]")
    if not isinstance(max_substeps, (int, np.integer)) or max_substeps < 1:
        raise InputError(_WHERE, "max_substeps", max_substeps, "an int >= 1")
    if not isinstance(x, np.ndarray) or x.shape != (work.n_nodes, 3) or x.dtype != np.float64:
        raise InputError(
            _WHERE, "x", getattr(x, "shape", x), f"a float64 ({work.n_nodes}, 3) array"
        )
    if not isinstance(conn, np.ndarray) or conn.shape != (ne, 8) or conn.dtype != np.int64:
        raise InputError(_WHERE, "conn", getattr(conn, "shape", conn), f"an int64 ({ne}, 8) array")
    for name, a, dtp in (
        ("temp", temp, np.float64),
        ("e_int", e_int, np.float64),
        ("elem_mass", elem_mass, np.float64),
        ("elem_mat", elem_mat, np.int64),
    ):
        check_array(_WHERE, name, a, (ne,), dtp)
    nmat = mats.params.shape[0]
    if ne and (elem_mat.min() < 0 or elem_mat.max() >= nmat):
        raise InputError(_WHERE, "elem_mat", int(elem_mat.max()), f"indices in [0, {nmat})")
    check_conductivity(_WHERE, work.conductivity, nmat)
    nf = work.pairs.shape[0]
    if face_level is None:
        if order is not None:
            raise InputError(_WHERE, "order", "given", "only with face_level")
    else:
        check_array(_WHERE, "face_level", face_level, (nf,), np.int64)
        check_array(_WHERE, "elem_level", elem_level, (ne,), np.int64)
        if level_weight is None or not 0 <= due_level < len(level_weight):
            raise InputError(
                _WHERE, "due_level", due_level, "an index into level_weight (given with it)"
            )
        level_weight = np.asarray(level_weight, dtype=np.float64)
        if order is None:
            if nf and face_level.max() >= level_weight.size:
                raise InputError(
                    _WHERE, "face_level", int(face_level.max()), f"< {level_weight.size} levels"
                )
            order = level_order(face_level, elem_level, level_weight.size)
        else:
            _check_order(_WHERE, order, nf, ne, level_weight.size)
    return conduction_step_unchecked(
        x, conn, temp, e_int, elem_mass, elem_mat, mats, dt, work, safety=safety,
        max_substeps=max_substeps, distance_floor=distance_floor, face_level=face_level,
        due_level=due_level, level_weight=level_weight, order=order,
    )  # fmt: skip


def conduction_step_unchecked(
    x, conn, temp, e_int, elem_mass, elem_mat, mats, dt, work, *, safety=0.9, max_substeps=1000,
    distance_floor=0.1, face_level=None, elem_level=None, due_level=0, level_weight=None,
    order=None,
) -> ConductionStats:  # fmt: skip
    """:func:`conduction_step` without its input checks, for a caller that steps many times
    with arrays it has passed through :func:`conduction_step` once (the engine: the checks, two
    passes over the element materials among them, took 0.1 ms of the 0.5 ms of a subcycled
    step at 16 elements per radius). ``order`` must be given with ``face_level``."""
    if face_level is None:
        face_level, order = work.face_level0, work.order0
        due_level, level_weight = 0, _ONE_LEVEL
    nfd = int(order.face_ptr[due_level + 1])
    ned = int(order.elem_ptr[due_level + 1])
    k = work.conductivity
    out = np.zeros(4)
    _conduct(
        np.ascontiguousarray(x), conn, temp, e_int, elem_mass, elem_mat,
        mats.params, mats.tab_t, mats.tab_v, mats.tab_n, k.k_t, k.k_v, k.k_n,
        work.pairs, work.faces, work.ptr, work.adj, work.nbr, float(dt), float(safety),
        float(max_substeps), float(distance_floor), work.centroid, work.geo, face_level,
        int(due_level), level_weight, order.face_order, nfd, order.elem_order, ned, work.kel,
        work.cap, work.cond, work.flux, work.ratio, work.t_prop, out,
    )  # fmt: skip
    if out[0] == -1.0 and not out[1] > 0.0:
        bad = int(out[3])
        raise SimulationFailed(
            "conduction: non-positive heat capacity m c_p",
            {"element": bad, "mass": float(elem_mass[bad]), "temperature": float(temp[bad])},
        )
    if out[0] < 0.0:
        raise SimulationFailed(
            f"conduction: {int(-out[0])} sub-steps needed (> max_substeps = {max_substeps})",
            {"dt": float(dt), "dt_limit": float(out[1]), "element": int(out[3])},
        )
    return ConductionStats(int(out[0]), float(out[1]), float(out[2]))
