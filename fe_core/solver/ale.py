"""Adaptive mesh smoothing of distorted regions with a conservative remap (ALE).

A Lagrangian mesh cannot follow the interfacial shear layer of a soft particle on a hard
substrate: the bottom row of particle elements is sheared into slivers a few percent of their
initial thickness, their stable step collapses and the run stops on a guard
(docs/verification.md, "Hard cases"). Explicit impact codes keep such runs alive by moving the
mesh inside the material (Abaqus/Explicit adaptive meshing, LS-DYNA ALE; Benson 1992,
Comput. Methods Appl. Mech. Eng. 99, 235-394). This module is that remedy, switched on by
``SolverOptions.ale_dt_fraction`` and acting only where a scene needs it:

1. **Trigger.** Every ``ale_interval`` cycles, at the end of a subcycling window (every
   element and node up to date), the elements whose stable step fell below ``ale_dt_fraction``
   of their own initial step, or whose smallest scaled corner Jacobian fell below
   ``ale_jacobian_limit`` (half its initial value for an element that started below it), are
   *distorted*. With none, nothing happens: a run that never triggers is bitwise the same.
2. **Smoothing.** The nodes of the distorted elements and of the elements around them (one ring)
   move toward the mean of the centroids of their elements (the simple-average smoother of
   LS-DYNA's ALE), by at most ``ale_step`` of the mean edge at the node. Nodes on a body's
   boundary (free and contact surfaces, tied and clamped faces) stay Lagrangian; nodes on a
   symmetry plane move within the plane (the mean over the mirrored elements has no normal
   part). The material boundary therefore never moves: only the mesh inside it. The move may
   not degrade: an element may not end shorter (volume over largest face) than the shortest
   element at any of its nodes was; the moves that would are taken back. The nodes of a
   folded element (corner Jacobian below the trigger) take instead the trial move that most
   raises the smallest corner Jacobian of their elements (``ale_kernels.untangle_moves``):
   averaging can leave an element folded next to an O-grid's irregular nodes.
3. **Remap** (first-order donor cell, Benson 1992 section 4): every internal face whose nodes
   moved sweeps the volume ``dV`` of the hexahedron between its old and new position (exact
   trilinear volume, ``hex8_kinematics.volume_gradient``); that volume of the upwind element's
   state crosses the face. Mass, internal energy and the mass-weighted history (plastic strain,
   its rate, temperature, damage, ``omega``) move with the swept mass; the stress deviator and
   pressure with the swept volume. The element volumes after the move equal the old ones plus
   their face fluxes to round-off.
4. **Nodes.** Lumped nodal masses are rebuilt from the new element masses. A moved node takes
   the old velocity field at its new place (``v + L dx``, ``L`` the mean velocity gradient of
   its elements), limited to the range of the old velocities around it; a uniform shift of the
   region's free components restores its momentum, and the kinetic energy the remap took is
   returned to the internal energy of the remapped elements by mass (DeBar's fix, Benson 1992
   section 4.4): mass, momentum and energy are conserved to round-off.

The engine (``_Engine._remap``) probes the element forces before and after (the element pass of
the remapped chunks, its state restored: ``probe_element_forces``) and gives the accelerations
the difference, moves the subcycling windows' start positions with the mesh and takes the
probe's stable step. Hourglass forces and the accumulated hourglass and viscous work stay with their elements (their
sums are unchanged). Mass scaling is not combined with it.
"""

from __future__ import annotations

import numpy as np

from fe_core.contact.surface import exterior_faces
from fe_core.contact.tie import system_masses, tie_gather, tie_scatter
from fe_core.element.hex8_chunk import CHUNK
from fe_core.element.hex8_kinematics import HEX_FACES
from fe_core.solver.ale_kernels import (
    corner_jacobians,
    corner_jacobians_of,
    distorted,
    lengths_of,
    remap_kernel,
    smooth_targets,
    untangle_moves,
)
from fe_core.solver.subcycling import level_phases

#: move code of a node: stays Lagrangian, moves freely, or moves within a symmetry plane
FROZEN = -1
FREE = 0
# 1 + axis: in the plane x[axis] = const


def internal_faces(
    conn: np.ndarray, elem_ok: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The faces shared by two elements of the ALE bodies.

    Parameters
    ----------
    conn : (ne, 8) int64
        Connectivity.
    elem_ok : (ne,) bool
        Elements of the bodies with ALE on.

    Returns
    -------
    face_a, face_b : (nif,) int64
        The two elements of every internal face.
    face_nodes : (nif, 4) int64
        Its nodes, ordered outward from ``face_a`` (right-hand rule).
    """
    fn, owner, key, order = _faces_by_key(conn, np.flatnonzero(elem_ok))
    ks = key[order]
    same = np.all(ks[1:] == ks[:-1], axis=1)
    i = np.flatnonzero(same)
    a, b = order[i], order[i + 1]
    return owner[a].astype(np.int64), owner[b].astype(np.int64), fn[a].astype(np.int64)


def node_elements(conn: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """CSR of the elements around every node: ``(ptr (n + 1,), elems)``."""
    flat = conn.ravel()
    order = np.argsort(flat, kind="stable")
    counts = np.bincount(flat, minlength=n_nodes)
    ptr = np.zeros(n_nodes + 1, dtype=np.int64)
    np.cumsum(counts, out=ptr[1:])
    return ptr, (order // 8).astype(np.int64)


def _faces_by_key(conn: np.ndarray, elems: np.ndarray):
    """Every face of ``elems`` with its owner, sorted by its node set (shared faces adjacent)."""
    fn = conn[elems][:, HEX_FACES].reshape(-1, 4)
    owner = np.repeat(elems, 6)
    key = np.sort(fn, axis=1)
    order = np.lexsort(key.T[::-1])
    return fn, owner, key, order


def move_codes(conn: np.ndarray, elems: np.ndarray, vmask: np.ndarray) -> np.ndarray:
    """``FROZEN``, ``FREE`` or ``1 + axis`` for every node (module docstring, point 2).

    A node on no exterior face of ``elems`` is free; one whose exterior faces all lie in the
    same symmetry plane (every face node has that velocity component masked) moves within it;
    any other boundary node, and every node outside ``elems``, stays Lagrangian.
    """
    n = vmask.shape[0]
    code = np.full(n, FROZEN, dtype=np.int64)
    code[np.unique(conn[elems])] = FREE
    ext, _ = exterior_faces(conn[elems])  # (nx, 4) exterior faces
    plane = -np.ones(len(ext), dtype=np.int64)
    for axis in range(3):
        on = np.all(vmask[ext, axis] == 0.0, axis=1)
        others = [a for a in range(3) if a != axis]
        free_others = np.all(vmask[ext][:, :, others] != 0.0, axis=(1, 2))
        plane[on & free_others & (plane < 0)] = axis
    # per node: the plane all its exterior faces lie in, -1 if they do not share one (or one
    # is not a symmetry face), -2 on no exterior face
    t = np.repeat(plane, 4)
    lo = np.full(n, 3, dtype=np.int64)
    hi = np.full(n, -2, dtype=np.int64)
    np.minimum.at(lo, ext.ravel(), t)
    np.maximum.at(hi, ext.ravel(), t)
    tag = np.where(hi == -2, -2, np.where(lo == hi, lo, -1))
    bnd = tag != -2
    code[bnd & (tag == -1)] = FROZEN
    for axis in range(3):
        sel = bnd & (tag == axis) & (code != FROZEN)
        code[sel] = 1 + axis
    return code


class AdaptiveMesh:
    """The ALE state of a run: topology built once, a smoothing-and-remap step on demand.

    Parameters
    ----------
    conn : (ne, 8) int64
        Connectivity of the assembly.
    x0 : (n, 3) float64
        Initial node positions (the elements' initial corner Jacobians).
    vmask : (n, 3) float64
        Velocity masks (symmetry planes and clamped faces).
    frozen : (n,) bool
        Nodes that must stay Lagrangian whatever their position (tie nodes, contact or cohesive
        constraints the caller knows of).
    dt_fraction : float
        Trigger: an element whose stable step is below this fraction of its initial one.
    step : float
        Largest node move of one remap, as a fraction of the mean edge at the node.
    sj_limit : float
        Trigger too: an element whose smallest scaled corner Jacobian is below this, or below
        half its initial value if it started below it (-1: off).
    """

    def __init__(self, conn, x0, vmask, frozen, dt_fraction: float, step: float, sj_limit: float):
        n = vmask.shape[0]
        elems = np.arange(conn.shape[0], dtype=np.int64)
        self.conn = conn
        self.vmask = vmask
        self.dt_fraction = dt_fraction
        self.step = step
        # the Jacobian trigger of every element: the limit, or half its initial value for an
        # element that starts below it (a mesh's own worst elements are not distortion)
        self.sj_floor = np.zeros(0)
        if sj_limit > -1.0:
            sj0 = np.empty(conn.shape[0])
            corner_jacobians(x0, conn, sj0)
            self.sj_floor = np.minimum(sj_limit, 0.5 * sj0)
        self.mark = np.zeros(conn.shape[0], dtype=np.int8)
        self.code = move_codes(conn, elems, vmask)
        self.code[frozen] = FROZEN
        self.ne_ptr, self.ne_idx = node_elements(conn, n)
        self.face_a, self.face_b, self.face_nodes = internal_faces(conn, np.ones(len(conn), bool))
        # internal faces around every node (CSR)
        flat = self.face_nodes.ravel()
        order = np.argsort(flat, kind="stable")
        self.nf_ptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(flat, minlength=n), out=self.nf_ptr[1:])
        self.nf_idx = (order // 4).astype(np.int64)
        self.acc = np.zeros((conn.shape[0], 9))
        self.out = np.zeros(2)
        #: remap events and the kinetic energy they returned as heat (J)
        self.events = 0
        self.heat = 0.0

    @staticmethod
    def _around(ptr, idx, items):
        """The sorted union of the CSR rows ``items`` of ``(ptr, idx)``."""
        starts = ptr[items]
        lens = ptr[items + 1] - starts
        if lens.sum() == 0:
            return np.zeros(0, dtype=np.int64)
        ends = np.cumsum(lens)
        pos = np.arange(ends[-1]) - np.repeat(ends - lens, lens) + np.repeat(starts, lens)
        return np.unique(idx[pos])

    def plan(self, x, st, dt_elem, dt_elem0):
        """The smoothing move of the regions of the distorted elements (module docstring): the
        nodes to move, their displacements and the elements around them ``(cand (k,),
        dx (k, 3), elems (ke,))``, or None when no element is distorted or no node can move."""
        distorted(
            x, self.conn, st.eroded, dt_elem, dt_elem0, self.dt_fraction, self.sj_floor,
            self.mark,
        )  # fmt: skip
        bad = np.flatnonzero(self.mark)
        if bad.size == 0:
            return None
        conn = self.conn
        ring = self._around(self.ne_ptr, self.ne_idx, np.unique(conn[bad]))
        cand = np.unique(conn[ring])
        cand = cand[self.code[cand] != FROZEN]
        gone = np.flatnonzero(st.eroded)
        if gone.size:  # an eroded element's nodes stay where they are (no flux through it)
            cand = cand[~np.isin(cand, conn[gone])]
        if cand.size == 0:
            return None
        dx = np.zeros((cand.size, 3))
        smooth_targets(x, conn, self.ne_ptr, self.ne_idx, cand, self.code, self.step, dx)
        if self.sj_floor.size:
            # the nodes of folded elements take the trial move that unfolds them most
            # (Laplacian averaging can leave them folded next to an O-grid's irregular nodes)
            sj = np.empty(bad.size)
            corner_jacobians_of(x, conn, bad, sj)
            folded = np.zeros(x.shape[0], dtype=bool)
            folded[conn[bad[sj < self.sj_floor[bad]]]] = True
            which = folded[cand]
            if which.any():
                untangle_moves(
                    x, conn, self.ne_ptr, self.ne_idx, cand, which, self.code, self.step, dx
                )
        moved = np.any(dx != 0.0, axis=1)
        cand, dx = cand[moved], dx[moved]
        if cand.size == 0:
            return None
        # smoothing may not degrade: an element may not end shorter (characteristic length, the
        # one the stable step scales with) than the shortest element at any of its nodes was;
        # the moved nodes of an element that would are put back, until none would. The run's
        # smallest length, hence its stable step, never shrinks by a remap.
        around = self._around(self.ne_ptr, self.ne_idx, cand)
        slot = np.full(conn.shape[0], -1, dtype=np.int64)
        slot[around] = np.arange(around.size)
        before = np.empty(around.size)
        lengths_of(x, conn, around, before)
        corner = conn[around]  # (k, 8)
        worst = np.full(x.shape[0], np.inf)
        np.minimum.at(worst, corner.ravel(), np.repeat(before, 8))
        floor = worst[corner].min(axis=1)  # per element: the shortest at any of its nodes
        trial = x.copy()
        after = np.empty(around.size)
        movable = np.zeros(x.shape[0], dtype=bool)
        while True:
            trial[cand] = x[cand] + dx
            lengths_of(trial, conn, around, after)
            bad_el = after < floor
            if not bad_el.any():
                break
            movable[:] = False
            movable[corner[bad_el].ravel()] = True
            back = movable[cand] & np.any(dx != 0.0, axis=1)
            if not back.any():
                return None
            dx[back] = 0.0
        keep = np.any(dx != 0.0, axis=1)
        cand, dx = cand[keep], dx[keep]
        if cand.size == 0:
            return None
        return cand, dx, self._around(self.ne_ptr, self.ne_idx, cand)

    def apply(self, move, x, v, a, st, elem_mass, node_mass) -> int:
        """Move the nodes by ``move`` (from :meth:`plan`) and remap elements and nodes in place
        (positions, velocities, accelerations to the new masses, element state, element and
        nodal masses); returns the number of nodes moved."""
        cand, dx, _ = move
        conn = self.conn
        faces = self._around(self.nf_ptr, self.nf_idx, cand)
        elems = np.unique(np.concatenate([self.face_a[faces], self.face_b[faces]]))
        elems = elems[st.eroded[elems] == 0]
        nodes = np.unique(conn[elems])
        x_old = x.copy()
        x[cand] += dx
        moved = np.zeros(x.shape[0], dtype=bool)
        moved[cand] = True
        remap_kernel(
            x_old, x, v, a, conn, faces, self.face_a, self.face_b, self.face_nodes, elems, nodes,
            moved[nodes], self.ne_ptr, self.ne_idx, self.vmask, elem_mass, node_mass, st.vol, st.e_int, st.s,
            st.p, st.eps_p, st.epsdot_p, st.temp, st.dmg, st.omega, self.acc, self.out,
        )  # fmt: skip
        self.events += 1
        self.heat += float(self.out[1])
        return int(cand.size)


#: the element state a force probe restores
PROBE_FIELDS = (
    "s", "p", "e_int", "vol", "eps_p", "epsdot_p", "temp", "omega", "dmg", "hg_q", "hg_f",
    "q_visc", "l_char", "e_hg", "e_visc", "e_plastic", "tab_cache", "eroded", "hist",
)  # fmt: skip


def probe_element_forces(st, shape, rows, element_forces) -> np.ndarray:
    """The element forces of the current state at the current positions, the state left as
    it was: ``element_forces(f)`` (an element pass adding into ``f`` that updates the elements
    ``rows`` only), then every field of ``PROBE_FIELDS`` restored at ``rows``. The remap needs
    the forces of the old and of the new mesh (``_Engine._remap``); the pass also leaves the
    stable steps of the probed state, which the engine uses for its next step.

    Returns
    -------
    (n, 3) float64
        Nodal element forces (N).
    """
    saved = {k: getattr(st, k)[rows] for k in PROBE_FIELDS if k != "hist"}
    h_rows = None
    if st.hist.size:
        h_rows = np.concatenate([np.arange(st.hist_ptr[e], st.hist_ptr[e + 1]) for e in rows])
        saved["hist"] = st.hist[h_rows]
    f = np.zeros(shape)
    element_forces(f)
    for k, arr in saved.items():
        if k == "hist":
            st.hist[h_rows] = arr
        else:
            getattr(st, k)[rows] = arr
    return f


def remap_step(ale: AdaptiveMesh, move, x, v, a, st, asm, sched, ties, element_pass):
    """The engine's ALE step by ``move`` (``AdaptiveMesh.plan``) at the end of a window (every
    element and node up to date); returns the new ``(dyn_mass, ke_mass)`` of the engine
    (``fe_core.contact.tie.system_masses``).

    The accelerations of this step were those of the old mesh and state: the element forces of
    the remapped chunks are probed before and after (``probe_element_forces`` with
    ``element_pass(f, (phase, chunk_level))``, the engine's pass of that phase adding into
    ``f``) and the accelerations take the difference; the subcycling windows' start positions
    follow the mesh move (a slow element's next increment is its nodes' material displacement
    only). The probe leaves the stable steps of the remapped state in the engine's ``dt_elem``.
    """
    cand, dx, elems = move
    chunks = np.unique(elems // CHUNK)
    lev = np.ones_like(sched.chunk_level)
    lev[chunks] = 0
    only = (
        level_phases(lev, 0, asm.blk_elem, asm.phase_ptr, asm.phase_blocks, CHUNK, sched.n_slots),
        lev,
    )
    rows = (chunks[:, None] * CHUNK + np.arange(CHUNK)).ravel()
    rows = rows[rows < asm.n_elements]
    f_old = probe_element_forces(st, x.shape, rows, lambda out: element_pass(out, only))
    ale.apply(move, x, v, a, st, asm.elem_mass, asm.mass)
    for x_start in sched.x_start:
        x_start[cand] += dx
    dyn, ke = system_masses(asm.mass, ties)
    df = probe_element_forces(st, x.shape, rows, lambda out: element_pass(out, only))
    df -= f_old
    if ties is not None:
        tie_gather(df, *ties)
    a += df / dyn[:, None]
    if ties is not None:
        tie_scatter(a, v, *ties)
    return dyn, ke
