"""Element subcycling: elements whose stable step allows it are updated every 2, 4, ... cycles.

In an impact the global step is set by a few crushed elements; at 40 um, 600 m/s, R/12 the step
falls to a third of its initial value while 94 % of the elements could still take four times
the global step (``docs/performance.md``). Subcycling puts every chunk of ``CHUNK`` elements on
a level ``k = 0 .. K``: a level-``k`` chunk is updated every ``2^k`` cycles, over the window
``W_k = 2^k dt``, and its nodal forces act as impulses at the window ends.

Scheme: multiple time stepping with impulses (r-RESPA: Tuckerman, Berne & Martyna 1992, J. Chem.
Phys. 97, 1990), not the nodal partition of Belytschko, Yen & Mullen (1979, Comput. Methods Appl.
Mech. Eng. 17/18, 259): every node keeps the global step (the nodal update is cheap), only the
element updates are spread out (the nodes of top-level elements away from contact and ties take
their force-free drifts inside a window together, the same additions: :meth:`lazy_codes`). The
force of level ``k`` enters the two half kicks at the ends of its window with the weight
``W_k / dt = 2^k``::

    f_eff^n = f_0^n + sum_{k : n multiple of 2^k} 2^k f_k^n

which is the central-difference scheme itself for ``K = 0``. A level-``k`` element is updated
with the window's mean velocity ``(x^n - x^{n - 2^k}) / W_k`` over ``W_k`` (its strain increment
is the exact one of its nodes' displacement over the window, its mid-window configuration the
mean of the two ends), so its stress, internal energy, plastic work and heating follow from the
same point functions as at level 0. Heat conduction has levels of its own on the same windows
(:func:`heat_levels`): an element's by its heat stability limit, which is far above its
mechanical step except in crushed elements (``dt_heat ~ h^2`` against ``dt ~ h``); a face
conducts at the end of the shorter window of its two elements, the heat of the whole window at
once (``fe_core.thermal.conduction_step``, ``face_level``). The step is held constant within
the longest window and recomputed, with the levels, when all levels meet (every ``2^K``
cycles); an element is put on level ``k`` only if ``2^k dt * margin <= safety * dt_elem``.
The engine (``fe_core.solver.explicit``) drives it; docs/design.md, "Time integration".
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from fe_core.element.hex8_chunk import CHUNK
from fe_core.solver.nodal import NOT_LAZY
from fe_core.solver.topology import slots_for_threads, thread_slots
from fe_core.thermal.conduction import level_order


@njit(cache=True)
def chunk_levels(dt_elem, limit, max_level, chunk, out):
    """Subcycling level of each chunk: the largest ``k <= max_level`` with
    ``2^k limit <= dt_elem`` for every element of the chunk.

    Parameters
    ----------
    dt_elem : (ne,) float64
        Stable step of each element (s).
    limit : float
        Step a level-0 element is held to, times the margin over the safety factor (s).
    max_level : int
    chunk : int
        Elements per chunk (``hex8_chunk.CHUNK``).
    out : (ceil(ne / chunk),) int64
        Out: level per chunk.
    """
    ne = dt_elem.shape[0]
    for c in range(out.shape[0]):
        lo = dt_elem[c * chunk]
        for e in range(c * chunk + 1, min(ne, (c + 1) * chunk)):
            lo = min(lo, dt_elem[e])
        out[c] = _largest_level(limit, lo, max_level)


@njit(cache=True, inline="always")
def _largest_level(base, allowed, max_level):
    """The largest ``k <= max_level`` with ``2^k base <= allowed`` (0 if none)."""
    k = 0
    step = 2.0 * base
    while k < max_level and step <= allowed:
        k += 1
        step *= 2.0
    return k


def level_phases(
    chunk_level: np.ndarray,
    level: int,
    blk_elem: np.ndarray,
    phase_ptr: np.ndarray,
    phase_blocks: np.ndarray,
    chunk: int,
    n_slots: int = 1,
) -> tuple[np.ndarray, np.ndarray, int, int]:
    """The element pass's phases restricted to the blocks holding a chunk of ``level``, each
    split among ``n_slots`` threads by its chunks on the level.

    Returns ``(slot_ptr, blocks, n_elements, n_slots)``: the kept blocks by phase and the
    ``fe_core.solver.topology.thread_slots`` runs of them (a subset of a phase is still
    node-disjoint), the number of elements on the level and ``n_slots``.
    """
    on = chunk_level == level
    csum = np.concatenate(([0], np.cumsum(on)))
    first = blk_elem[:-1] // chunk
    last = -(-blk_elem[1:] // chunk)
    work = csum[last] - csum[first]
    keep = work[phase_blocks] > 0
    phase_of = np.repeat(np.arange(phase_ptr.shape[0] - 1), np.diff(phase_ptr))
    kept = phase_of[keep]
    ptr = np.searchsorted(kept, np.arange(phase_ptr.shape[0])).astype(np.int64)
    ne = int(blk_elem[-1])
    n_elems = int(csum[-1]) * chunk - (chunk * on.size - ne if on[-1] else 0)
    blocks = phase_blocks[keep].astype(np.int64)
    return thread_slots(ptr, blocks, work.astype(np.int64), n_slots), blocks, n_elems, n_slots


_NO_HEAT_LEVELS = np.zeros(0, dtype=np.int64)  # lazy_codes without heat levels

#: heat conduction's levels reach this many above the mechanical ones (``K``): the heat limit
#: scales as ``h^2`` and the mechanical step as ``h``, so at 25 elements per radius almost every
#: face could conduct every 32 steps or less often, and with its levels capped at ``K = 3`` the
#: conduction still visited an eighth of the faces every step
HEAT_EXTRA_LEVELS = 2

#: a face's heat window is at most this fraction of the heat stability limit (5) of
#: ``fe_core.thermal.conduction`` of its two elements (at half the limit the explicit update of
#: an element's own mode keeps half of its difference: no overshoot, little damping error)
HEAT_WINDOW_FRACTION = 0.5


@njit(cache=True, parallel=True)
def heat_levels(pairs, kel, cap, geo, ptr, adj, window, max_level, g_face, elem_heat,
                face_level, elem_level):  # fmt: skip
    """Levels of the conduction faces by the heat stability limit of their elements.

    An element's limit ``m c / sum_j G_ij`` (``fe_core.thermal.conduction`` eq. 5) from the
    conductivities, capacities and face geometry of its last conduction; its level is the
    largest ``k <= max_level`` with ``2^k window <= HEAT_WINDOW_FRACTION * limit`` (0 before
    any conduction, when the workspace holds zeros). A face's level is the lower one of its two
    elements. Only a choice of when to conduct: ``conduction_step`` still sub-steps any window
    above the limit at that time, so stability and the maximum principle hold for any levels.

    Parameters
    ----------
    pairs : (nf, 2) int64
        Face pairs of the conduction workspace.
    kel, cap : (ne,) float64, geo : (nf,) float64
        The workspace's k (W/(m K)), m c_p (J/K) and A / d (m) of the last conduction.
    ptr, adj : element -> face CSR of the workspace
    window : float
        The window of level 0 (the step) times the subcycling margin (s).
    max_level : int
    g_face : (nf,) float64
        Scratch: the faces' conductances G (W/K).
    elem_heat : (ne,) int64
        Out: the element levels.
    face_level : (nf,) int64
        Out.
    elem_level : (ne,) int64
        Out: lowest level among the element's faces (``2^62`` for an element without faces).

    Returns
    -------
    int
        Number of faces and elements whose level changed (0: their order stays valid).
    """
    for f in prange(pairs.shape[0]):
        ki = kel[pairs[f, 0]]
        kj = kel[pairs[f, 1]]
        s = ki + kj
        g_face[f] = 2.0 * ki * kj / s * geo[f] if s > 0.0 else 0.0
    for e in prange(cap.shape[0]):
        g = 0.0
        for p in range(ptr[e], ptr[e + 1]):
            g += g_face[adj[p]]
        lim = HEAT_WINDOW_FRACTION * cap[e] / g if g > 0.0 else 0.0
        elem_heat[e] = _largest_level(window, lim, max_level)
    changed = 0
    for f in prange(pairs.shape[0]):
        lv = min(elem_heat[pairs[f, 0]], elem_heat[pairs[f, 1]])
        if lv != face_level[f]:
            changed += 1
        face_level[f] = lv
    for e in prange(elem_level.shape[0]):
        lo = 1 << 62
        for p in range(ptr[e], ptr[e + 1]):
            lo = min(lo, face_level[adj[p]])
        if lo != elem_level[e]:
            changed += 1
        elem_level[e] = lo
    return changed


def level_nodes(
    conn: np.ndarray, n_nodes: int, chunk_level: np.ndarray, max_level: int, chunk: int
) -> list[np.ndarray]:
    """Nodes of the elements on each level ``1 .. max_level`` (entry 0 is empty: level 0 uses
    every node); a node shared by two levels is in both lists."""
    return [np.zeros(0, dtype=np.int64)] + [
        nodes_on_level(conn, n_nodes, chunk_level, k, chunk) for k in range(1, max_level + 1)
    ]


def nodes_on_level(
    conn: np.ndarray,
    n_nodes: int,
    chunk_level: np.ndarray,
    level: int,
    chunk: int,
    blocks: tuple | None = None,
) -> np.ndarray:
    """The nodes (sorted ids) of the elements on ``level``: entry ``level`` of
    :func:`level_nodes`. ``blocks = (blk_elem, slot_ptr, slot_blocks, n_slots)``, the level's
    blocks in the element pass's layout (:func:`level_phases`), marks them in parallel (the
    blocks of a phase share no node, so no two threads write one entry)."""
    mark = np.zeros(n_nodes, dtype=np.bool_)
    if blocks is None:
        _mark_level_nodes(conn, chunk_level, level, chunk, mark)
    else:
        _mark_block_nodes(conn, chunk_level, level, chunk, *blocks, mark)
    return np.flatnonzero(mark).astype(np.int64)


@njit(cache=True)
def _mark_level_nodes(conn, chunk_level, level, chunk, mark):
    ne = conn.shape[0]
    for c in range(chunk_level.shape[0]):
        if chunk_level[c] == level:
            for e in range(c * chunk, min(ne, (c + 1) * chunk)):
                for a in range(8):
                    mark[conn[e, a]] = True


@njit(cache=True, parallel=True)
def _mark_block_nodes(conn, chunk_level, level, chunk, blk_elem, slot_ptr, slot_blocks, n_slots,
                      mark):  # fmt: skip
    for ph in range((slot_ptr.shape[0] - 1) // n_slots):
        for t in prange(n_slots):
            k = ph * n_slots + t
            for ib in range(slot_ptr[k], slot_ptr[k + 1]):
                b = slot_blocks[ib]
                for e0 in range(blk_elem[b], blk_elem[b + 1], chunk):
                    if chunk_level[e0 // chunk] == level:
                        for e in range(e0, min(e0 + chunk, blk_elem[b + 1])):
                            for a in range(8):
                                mark[conn[e, a]] = True


@njit(cache=True, parallel=True)
def _clear_lazy(conn, chunk_level, top, chunk, heat_level, blk_elem, slot_ptr, slot_blocks,
                n_slots, code):  # fmt: skip
    """Clear ``nodal.NODE_LAZY`` on the nodes of every element below level ``top`` or
    conducting on a heat level below it (``heat_level`` empty: no heat levels); parallel over
    node-disjoint blocks."""
    with_heat = heat_level.shape[0] > 0
    for ph in range((slot_ptr.shape[0] - 1) // n_slots):
        for t in prange(n_slots):
            k = ph * n_slots + t
            for ib in range(slot_ptr[k], slot_ptr[k + 1]):
                b = slot_blocks[ib]
                for e in range(blk_elem[b], blk_elem[b + 1]):
                    if chunk_level[e // chunk] < top or (with_heat and heat_level[e] < top):
                        for a in range(8):
                            nd = conn[e, a]
                            code[nd] = code[nd] & NOT_LAZY


@njit(cache=True, parallel=True)
def window_velocity_restart(x, x_start, inv_window, nodes, out):
    """Mean velocity over a window ``(x - x_start) / W`` (m/s) of ``nodes``, into ``out``; then
    the next window's start ``x_start = x`` there, in the same pass (``x`` does not change
    between the two within a cycle)."""
    for p in prange(nodes.shape[0]):
        i = nodes[p]
        for k in range(3):
            xk = x[i, k]
            out[i, k] = (xk - x_start[i, k]) * inv_window
            x_start[i, k] = xk


@njit(cache=True, parallel=True)
def add_scaled(f, g, scale, nodes):
    """``f += scale * g`` at ``nodes`` (the weighted impulse force of a level), then ``g = 0``
    there (a level's force array stays zero outside the pass that fills it)."""
    for p in prange(nodes.shape[0]):
        i = nodes[p]
        for k in range(3):
            f[i, k] += scale * g[i, k]
            g[i, k] = 0.0


@njit(cache=True, parallel=True)
def copy_rows(dst, src, nodes):
    """``dst[nodes] = src[nodes]`` without a temporary."""
    for p in prange(nodes.shape[0]):
        i = nodes[p]
        for k in range(3):
            dst[i, k] = src[i, k]


class LevelSchedule:
    """The engine's subcycling state: levels of the chunks, the element pass's phases per level,
    each level's window (start positions and time) and scratch, and the heat levels of the
    conduction faces (:func:`heat_levels`) with their order.

    Parameters
    ----------
    levels : int
        ``K`` (``SolverOptions.subcycle_levels``); 0 keeps one level: every chunk every cycle.
    asm : Assembly
        The run's assembly (mesh, element blocks and phases, thermal workspace if any).
    x : (n, 3) float64
        Initial coordinates (every window starts there).
    """

    def __init__(self, levels: int, asm, x: np.ndarray):
        ne, n = asm.n_elements, asm.n_nodes
        self.levels = levels
        self.window = 1 << levels
        self.asm = asm
        self.chunk_level = np.zeros(-(-ne // CHUNK), dtype=np.int64)
        # per level: the element pass's phases split among the threads (level_phases), and the
        # nodes of its elements (level 0: every node, an empty list); every chunk on level 0
        # until assign
        self.n_slots = slots_for_threads(numba.get_num_threads())
        self.phases = [
            level_phases(self.chunk_level, k, asm.blk_elem, asm.phase_ptr, asm.phase_blocks,
                         CHUNK, self.n_slots)
            for k in range(levels + 1)
        ]  # fmt: skip
        self.nodes = [np.zeros(0, dtype=np.int64)] * (levels + 1)
        self.assigned = False
        self.changed = True  # the last assignment changed a level (mechanical or heat)
        # every block in one run per thread (lazy_codes)
        work = -(-np.diff(asm.blk_elem) // CHUNK)
        self.all_slots = (
            thread_slots(asm.phase_ptr, asm.phase_blocks, work, self.n_slots),
            asm.phase_blocks,
        )
        # levels 1..K (index k - 1): window start positions and times
        self.x_start = [x.copy() for _ in range(levels)]
        self.t_start = np.zeros(levels)
        if levels:
            self.v_window = np.zeros((n, 3))
            self.f_level = np.zeros((n, 3))  # zero outside the level pass that fills it
        # heat conduction on levels of its own, up to HEAT_EXTRA_LEVELS above K, on windows of
        # 2^k steps aligned like the mechanical ones: the highest level due this cycle, each
        # level's window over the step and start time, the face levels, each element's lowest
        # face level, and the heat_levels scratch (element levels, face conductances)
        self.heat_max = levels + HEAT_EXTRA_LEVELS if levels and asm.thermal is not None else 0
        self.due_level = 0
        self.level_weight = np.ones(self.heat_max + 1)
        self.t_heat = np.zeros(self.heat_max + 1)
        self.face_level = None
        if self.heat_max:
            nf = asm.thermal.workspace.pairs.shape[0]
            self.face_level = np.zeros(nf, dtype=np.int64)
            self.elem_level = np.zeros(ne, dtype=np.int64)
            self.elem_heat = np.zeros(ne, dtype=np.int64)
            self.g_face = np.zeros(nf)
            # faces and elements sorted by level: a step visits only those it conducts
            self.face_order = level_order(self.face_level, self.elem_level, self.heat_max + 1)

    def assign(
        self, dt_elem: np.ndarray, limit: float, x: np.ndarray, window: float, cycle: int
    ) -> None:
        """Put the chunks on levels for the next window (all levels just met, so every element is
        up to date whatever level it gets); ``limit`` is the step times the margin over the
        safety factor, ``window`` the step times the margin (the heat levels' window). The heat
        levels are assigned only where all heat windows meet (``cycle`` a multiple of
        ``2^heat_max``): a face changing level inside its window would lose or repeat heat."""
        asm = self.asm
        first, self.assigned = not self.assigned, True
        previous = self.chunk_level.copy()
        chunk_levels(dt_elem, limit, self.levels, CHUNK, self.chunk_level)
        self.changed = first
        # the phases and nodes of a level follow from its chunks alone (no level changes in
        # about half of the assignments of an impact, most keep their chunks in the others)
        for k in range(self.levels + 1):
            if not first and np.array_equal(previous == k, self.chunk_level == k):
                continue
            self.changed = True
            self.phases[k] = level_phases(
                self.chunk_level, k, asm.blk_elem, asm.phase_ptr, asm.phase_blocks, CHUNK,
                self.n_slots,
            )
            if k:
                self.nodes[k] = nodes_on_level(
                    asm.conn, asm.n_nodes, self.chunk_level, k, CHUNK,
                    (asm.blk_elem, *self.phases[k][:2], self.n_slots),
                )  # fmt: skip
                # a node new to the level starts its window here (the others' starts are x
                # already: every window ended with this cycle)
                copy_rows(self.x_start[k - 1], x, self.nodes[k])
        if self.face_level is not None and cycle % (1 << self.heat_max) == 0:
            ws = asm.thermal.workspace
            changed = heat_levels(
                ws.pairs, ws.kel, ws.cap, ws.geo, ws.ptr, ws.adj, window, self.heat_max,
                self.g_face, self.elem_heat, self.face_level, self.elem_level,
            )  # fmt: skip
            if changed:
                self.changed = True
                self.face_order = level_order(
                    self.face_level, self.elem_level, self.heat_max + 1, self.face_order
                )

    def lazy_codes(self, lazy_base: np.ndarray, code: np.ndarray) -> None:
        """Node codes of ``nodal.kick_drift`` for the levels just assigned, into ``code``:
        ``lazy_base`` (the codes with the lazy bit on every node that may be lazy: not in
        contact or a tie) without it on the nodes of every element below the top level ``K``
        or whose heat level is below ``K`` (its faces conduct inside the top level's windows
        and read its nodes' positions there). A lazy node's force is then zero except at the
        ends of the top level's windows. Recomputed only when a level changed."""
        if not self.changed:
            return
        code[:] = lazy_base
        heat = self.elem_level if self.face_level is not None else _NO_HEAT_LEVELS
        _clear_lazy(self.asm.conn, self.chunk_level, self.levels, CHUNK, heat, self.asm.blk_elem,
                    *self.all_slots, self.n_slots, code)  # fmt: skip

    def slow_forces(self, cycle: int, dt: float, t_new: float, x, f, element_forces) -> None:
        """The levels whose window ends with step ``cycle + 1`` (a multiple of ``2^k``): update
        their elements over the window with ``element_forces(window, v, level, f_level)`` and
        add their forces into ``f`` with the weight ``window / dt`` (their impulse, split over
        the two half kicks at the window's end)."""
        c1 = cycle + 1
        for k in range(1, self.levels + 1):
            if c1 % (1 << k):
                break
            win = t_new - self.t_start[k - 1]
            nodes = self.nodes[k]
            if self.phases[k][2]:
                # the window's velocity, and the next window starts here
                window_velocity_restart(x, self.x_start[k - 1], 1.0 / win, nodes, self.v_window)
                element_forces(win, self.v_window, k, self.f_level)
                add_scaled(f, self.f_level, win / dt, nodes)
            else:
                copy_rows(self.x_start[k - 1], x, nodes)
            self.t_start[k - 1] = t_new

    def heat_windows(self, cycle: int, dt: float, t_new: float, final: bool) -> None:
        """Close the heat windows that end with step ``cycle + 1`` (a multiple of ``2^k``; every
        one when ``final``, the run ending there): the faces of those levels conduct now, each
        the heat of its own window (weight: window over ``dt``)."""
        if self.face_level is None:
            return
        c1 = cycle + 1
        top = 0
        while top < self.heat_max and (final or c1 % (2 << top) == 0):
            top += 1
        self.due_level = top
        for k in range(1, top + 1):
            self.level_weight[k] = (t_new - self.t_heat[k]) / dt
            self.t_heat[k] = t_new

    def open_heat(self, t: float, dt: float) -> dict | None:
        """Conduction arguments that close every heat window still open at ``t`` (a run stopped
        by its kinetic energy between heat windows), weights relative to ``dt``; None when none
        is open. The levels already closed at ``t`` get weight 0, level 0 too."""
        if self.face_level is None or not (self.t_heat[1:] < t).any():
            return None
        kw = self.conduction_kwargs()
        weight = np.zeros_like(self.level_weight)
        for k in range(1, self.heat_max + 1):
            weight[k] = (t - self.t_heat[k]) / dt
            self.t_heat[k] = t
        kw.update(due_level=self.heat_max, level_weight=weight)
        return kw

    def conduction_kwargs(self) -> dict:
        """Face-level arguments of ``fe_core.thermal.conduction_step`` (empty: single rate)."""
        if self.face_level is None:
            return {}
        return {
            "face_level": self.face_level,
            "elem_level": self.elem_level,
            "due_level": self.due_level,
            "level_weight": self.level_weight,
            "order": self.face_order,
        }
