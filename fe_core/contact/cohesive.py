"""Surface-based cohesive bonding: node-to-surface ties with a bilinear mixed-mode damage law.

This is the interaction of the second analysis of the two-step bonding model
(``shared/reference/cold-spray-framework.md`` section 4), in the node-to-surface form of Abaqus'
"surface-based cohesive behavior": eligible *slave* nodes of body A (the nodes of the bondable
particle faces) stick to the *master* faces of body B (the substrate surface) where they touch
it, and the bond softens and breaks by a traction-separation law.

Tie rule
--------
An eligible slave node is tied the first time it touches the master surface: its projection on
a candidate face lies inside the face (``|xi|, |eta| <= 1`` up to round-off) and its gap is
``g <= tie_tolerance * sqrt(face area)`` (penetrations up to one face length count). Candidates
come from the contact pass of the same slave/master pair (its face choice of the previous call,
where the ordinary contact has just brought the node) or from an own bucket search. At the tie
the face, the natural coordinates and the four shape functions ``N_i`` of the projection are
stored, plus the positive part ``g_0 = max(g, 0)`` of the gap (so a node tied within the
tolerance starts stress-free). Afterwards the separation is ``delta = x_p - sum_i N_i x_i``
(current positions), split with the *current* unit normal ``n`` of the master face at the tie
point: ``delta_n = delta . n - g_0``, ``delta_s = delta - (delta . n) n``. A node whose damage
reaches ``d = 1`` is released for good (ordinary contact and friction still act on it).

Tributary area ``A`` of a slave: a quarter of the area of each of its eligible faces, taken in
the configuration at the tie and frozen afterwards (the bond forms on the surface as it is then;
a constant area keeps the cohesive force the gradient of a potential).

Law (bilinear, Camanho & Davila 2002, NASA/TM-2002-211737, eqs. 30-47)
---------------------------------------------------------------------
One penalty stiffness ``K`` (Pa/m) for all modes. Onset separations ``delta_n^0 = N / K``,
``delta_s^0 = S / K``; effective separation ``delta_m = sqrt(<delta_n>^2 + |delta_s|^2)``
(Macaulay bracket: compression gives *no* cohesive normal traction, the contact carries it).
Mode mixity ``beta = |delta_s| / delta_n``, ``B = beta^2 / (1 + beta^2)``.

- Damage initiation, quadratic nominal-stress criterion ``(<t_n>/N)^2 + (t_s/S)^2 = 1``, gives
  ``delta_m^0 = delta_n^0 delta_s^0 sqrt((1 + beta^2) / ((delta_s^0)^2 + (beta delta_n^0)^2))``
  for ``delta_n > 0`` and ``delta_m^0 = delta_s^0`` otherwise.
- Propagation, Benzeggagh-Kenane: ``G_c = G_Ic + (G_IIc - G_Ic) B^eta``, final separation
  ``delta_m^f = 2 G_c / (K delta_m^0)`` for ``delta_n > 0``, ``delta_m^f = 2 G_IIc / S`` otherwise.
- Damage ``d = delta_m^f (delta_m^max - delta_m^0) / (delta_m^max (delta_m^f - delta_m^0))``
  clamped to [0, 1], with ``delta_m^max`` the largest effective separation reached; ``d`` never
  decreases (also under a change of mode mix), so unloading and reloading follow the damaged
  secant ``(1 - d) K``.
- Traction ``t = (1 - d) K (<delta_n> n + delta_s)``; forces ``-A t`` on the slave and ``+N_i A t``
  on the master nodes: linear momentum is conserved exactly.

Energy
------
Stored (elastic) energy ``0.5 A (1 - d) K (<delta_n>^2 + |delta_s|^2)``. Dissipation is the damage
energy release ``A Y dd`` with ``Y = 0.5 K delta_a delta_b``, ``delta_a, delta_b`` the effective
separations at the start and end of the increment clipped to ``[delta_m^0, delta_m^f]``: on the
bilinear envelope ``Y dd = 0.5 K delta_m^0 delta_m^f d(delta_m^max) / (delta_m^f - delta_m^0)``
exactly, so a complete separation at fixed mode mix dissipates exactly ``G_c A`` whatever the
step size. The work of the cohesive forces for the energy audit is trapezoidal,
``0.5 dt v^{n+1/2} . (f_coh^n + f_coh^{n+1})`` summed over slaves (relative velocity of the pair),
the same convention as the contact work.

Stability cap
-------------
The cohesive spring of a node adds ``K A / m_r`` to the largest eigenvalue of ``M^-1 K`` of the
pair. It is limited at the tie to ``K A <= s_max m_r / dt^2`` (``s_max = stiffness_scale_limit``,
default 0.5; the contact penalty uses up to 0.25 but only in compression along ``n``, where the
cohesive normal spring is off, and the shear spring acts perpendicular to it, so the two never
add in one direction). The reduced mass uses the master nodes' mass shared by area,
``1/m_r = 1/m_p + (A_face / A) sum_i N_i / m_i``: a master node of area ``~A_face`` carries
``A_face / A`` tied slaves of area ``A`` once the interface is fully bonded (conservative at
the edges of the master surface). A capped node keeps the strengths and the fracture energies:
its onset and final separations grow as ``1 / K_node``. If the capped stiffness would store
more than ``G`` at onset (``0.5 N^2 / K_node >= G_Ic``, likewise for shear) the node's strength
is lowered to ``sqrt(2 K_node G)`` (perfectly brittle, still dissipating ``G``). The cap uses the
step size at the tie; in an impact the step is smallest while the contact is being made, and the
stats report the current largest ``s = K_node A dt^2 / m_r`` over tied nodes (``C_MAX_SCALE``).

Stats (``C_*`` constants): tied nodes (``d < 1``), failed nodes, bonded area (m^2, tied nodes),
total cohesive force ``sum |F|`` (N), stored elastic energy (J), dissipated energy (J,
cumulative), trapezoidal work of the cohesive forces this step (J, positive when they do work on
the bodies), nodes with a capped stiffness, nodes with a lowered strength, tied nodes with
``d > 0``, largest current stiffness scale ``s``.

The kernel runs ``prange`` over slaves writing per-slave results, then scatters serially (no
races). Cost is linear in the number of eligible slaves (plus the master faces for an own search).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from fe_core.errors import InputError

from ._cohesive_kernel import (  # noqa: F401  (C_* and L_* are re-exported)
    C_BONDED_AREA,
    C_CAPPED,
    C_DISSIPATED,
    C_ELASTIC_ENERGY,
    C_FAILED,
    C_FORCE,
    C_MAX_SCALE,
    C_REDUCED,
    C_SOFTENING,
    C_TIED,
    C_WORK,
    FAILED,
    FREE,
    L_BK_EXPONENT,
    L_GIC,
    L_GIIC,
    L_NORMAL_STRENGTH,
    L_RETIE,
    L_SCALE_LIMIT,
    L_SHEAR_STRENGTH,
    L_STIFFNESS,
    L_TIE_TOL,
    N_CSTATS,
    N_LAW,
    N_SCSTAT,
    TIED,
    cohesive_kernel,
    free_candidates,
    mixed_mode_law,
)
from .node_to_surface import (
    P_INSIDE_TOL,
    ContactParameters,
    ContactWorkspace,
    build_grid,
    make_contact_workspace,
    pack_contact_parameters,
)
from .surface import surface_nodes

_WHERE = "CohesiveLaw"


@dataclass(frozen=True)
class CohesiveLaw:
    """Bilinear mixed-mode traction-separation law (validated; pack with ``pack_cohesive_law``).

    Attributes
    ----------
    normal_strength, shear_strength : float
        Interface strengths ``N``, ``S`` (Pa), > 0.
    stiffness : float
        Penalty stiffness ``K`` per unit area (Pa/m), > 0, the same for normal and shear.
    fracture_energy_normal, fracture_energy_shear : float
        Critical energy release rates ``G_Ic``, ``G_IIc`` (J/m^2); each must exceed the elastic
        energy at onset, ``N^2 / (2 K)`` resp. ``S^2 / (2 K)``.
    bk_exponent : float
        Benzeggagh-Kenane exponent ``eta`` (-), in [0.1, 10].
    tie_tolerance : float
        Gap within which a slave counts as touching at the tie test, as a fraction of the local
        master face length ``sqrt(area)`` (-), in [0, 0.25].
    stiffness_scale_limit : float
        ``s_max`` of the stability cap ``K A <= s_max m_r / dt^2`` (-), in (0, 0.75].
    retie : bool
        A tie that fails while its slave still touches the master surface (within
        ``tie_tolerance``) ties again at its current place, with a fresh law (Abaqus' repeated
        post-failure bonding). False: a failed tie stays failed. The energy released by every
        failure is in ``C_DISSIPATED``.
    """

    normal_strength: float
    shear_strength: float
    stiffness: float
    fracture_energy_normal: float
    fracture_energy_shear: float
    bk_exponent: float = 2.0
    tie_tolerance: float = 0.05
    stiffness_scale_limit: float = 0.5
    retie: bool = False

    def __post_init__(self) -> None:
        ranges = {
            "normal_strength": (0.0, np.inf, True),
            "shear_strength": (0.0, np.inf, True),
            "stiffness": (0.0, np.inf, True),
            "fracture_energy_normal": (0.0, np.inf, True),
            "fracture_energy_shear": (0.0, np.inf, True),
            "bk_exponent": (0.1, 10.0, False),
            "tie_tolerance": (0.0, 0.25, False),
            "stiffness_scale_limit": (0.0, 0.75, True),
        }
        if not isinstance(self.retie, (bool, np.bool_)):
            raise InputError(_WHERE, "retie", self.retie, "True or False")
        for fld in fields(self):
            if fld.name == "retie":
                continue
            val = getattr(self, fld.name)
            lo, hi, open_lo = ranges[fld.name]
            ok = isinstance(val, (int, float, np.floating, np.integer)) and not isinstance(
                val, bool
            )
            if ok and np.isfinite(val):
                ok = (val > lo if open_lo else val >= lo) and val <= hi
            else:
                ok = False
            if not ok:
                bracket = "(" if open_lo else "["
                raise InputError(_WHERE, fld.name, val, f"a finite number in {bracket}{lo}, {hi}]")
        for g_name, strength in (
            ("fracture_energy_normal", self.normal_strength),
            ("fracture_energy_shear", self.shear_strength),
        ):
            g_min = strength * strength / (2.0 * self.stiffness)
            if not getattr(self, g_name) > g_min:
                raise InputError(
                    _WHERE,
                    g_name,
                    getattr(self, g_name),
                    f"> strength^2 / (2 stiffness) = {g_min:.4g} J/m^2 (else no softening branch)",
                )


def pack_cohesive_law(law: CohesiveLaw) -> np.ndarray:
    """Pack to the float64 ``(N_LAW,)`` array of the kernel (``L_*`` index constants)."""
    a = np.zeros(N_LAW)
    a[L_STIFFNESS] = law.stiffness
    a[L_NORMAL_STRENGTH] = law.normal_strength
    a[L_SHEAR_STRENGTH] = law.shear_strength
    a[L_GIC] = law.fracture_energy_normal
    a[L_GIIC] = law.fracture_energy_shear
    a[L_BK_EXPONENT] = law.bk_exponent
    a[L_TIE_TOL] = law.tie_tolerance
    a[L_SCALE_LIMIT] = law.stiffness_scale_limit
    a[L_RETIE] = 1.0 if law.retie else 0.0
    return a


def eligible_faces_of_elements(
    faces: np.ndarray, face_elem: np.ndarray, elem_mask: np.ndarray
) -> np.ndarray:
    """Faces of a surface whose element is flagged: ``faces[elem_mask[face_elem]]``.

    Parameters
    ----------
    faces, face_elem : (nf, 4) int64, (nf,) int64
        Surface faces (e.g. ``exterior_faces`` minus symmetry-plane faces) and their elements,
        numbered like ``elem_mask``.
    elem_mask : (n_elems,) bool
        Bondable elements.

    Returns
    -------
    (nfe, 4) int64
    """
    mask = np.asarray(elem_mask)
    if mask.dtype != np.bool_ or mask.ndim != 1:
        raise InputError("eligible_faces_of_elements", "elem_mask", mask.dtype, "a 1-D bool array")
    fe = np.asarray(face_elem, dtype=np.int64)
    if fe.size and (fe.min() < 0 or fe.max() >= mask.shape[0]):
        raise InputError(
            "eligible_faces_of_elements", "elem_mask", mask.shape[0], "one entry per element"
        )
    return np.ascontiguousarray(np.asarray(faces, dtype=np.int64)[mask[fe]])


@dataclass
class CohesiveWorkspace:
    """Slave set, tie state and preallocated arrays of one cohesive pass (made once per run).

    The per-slave state (``state``: 0 free, 1 tied, 2 failed; tie face, natural coordinates,
    shape functions, area, stiffness, onset separations, ``dmax``, damage ``dmg``) persists
    between calls; ``force`` holds the last call's force on each slave (N).
    """

    n_nodes: int
    n_faces: int
    slave_nodes: np.ndarray  # (ns,) eligible slave node ids, sorted
    slave_ptr: np.ndarray  # (ns + 1,) CSR offsets into slave_faces
    slave_faces: np.ndarray  # (sum,) eligible face ids of each slave
    elig_faces: np.ndarray  # (nfe, 4) eligible faces
    cand: np.ndarray  # (ns,) candidate master face of the tie test, -1 none
    state: np.ndarray  # (ns,) FREE / TIED / FAILED
    tie_face: np.ndarray  # (ns,) master face of the tie, -1 never tied
    tie_nat: np.ndarray  # (ns, 2) natural coordinates (xi, eta) of the tie point
    tie_shape: np.ndarray  # (ns, 4) shape functions at the tie point
    g0: np.ndarray  # (ns,) positive part of the gap at the tie (m)
    area: np.ndarray  # (ns,) tributary area (m^2)
    k_node: np.ndarray  # (ns,) stiffness after the stability cap (Pa/m)
    d0: np.ndarray  # (ns, 2) onset separations normal, shear (m)
    dmax: np.ndarray  # (ns,) largest effective separation reached (m)
    dmg: np.ndarray  # (ns,) damage d
    flags: np.ndarray  # (ns,) bit 1 stiffness capped, bit 2 strength lowered
    force: np.ndarray  # (ns, 3) cohesive force on the slave (N)
    s_stat: np.ndarray  # (ns, N_SCSTAT) per-slave contributions to the stats
    dissipated: np.ndarray  # (1,) cumulative dissipated energy (J)
    stats: np.ndarray  # (N_CSTATS,) output of the last call
    search: ContactWorkspace | None = None  # own bucket search (None: candidates are given)
    search_params: np.ndarray | None = None
    n_free: int = 0

    @property
    def n_slaves(self) -> int:
        return int(self.slave_nodes.shape[0])


def make_cohesive_workspace(
    n_nodes: int, eligible_faces: np.ndarray, master_faces: np.ndarray, own_search: bool = True
) -> CohesiveWorkspace:
    """Allocate the workspace of eligible faces (body A) against ``master_faces`` (body B).

    Parameters
    ----------
    n_nodes : int
        Number of nodes of the (global) arrays.
    eligible_faces : (nfe, 4) int
        Bondable faces of body A (global node ids, outward order); their nodes are the slaves.
    master_faces : (nf, 4) int
        Master faces of body B, outward order (the same array the contact pass uses when the
        candidates are read from it).
    own_search : bool
        Build a bucket-search workspace so ``cohesive_pass`` can find tie candidates itself
        (needed unless ``candidates`` are passed every call).
    """
    where = "make_cohesive_workspace"
    ef = np.ascontiguousarray(np.asarray(eligible_faces, dtype=np.int64).reshape(-1, 4))
    mf = np.ascontiguousarray(np.asarray(master_faces, dtype=np.int64).reshape(-1, 4))
    if n_nodes <= 0:
        raise InputError(where, "n_nodes", n_nodes, "> 0")
    for name, fa in (("eligible_faces", ef), ("master_faces", mf)):
        if fa.size and (fa.min() < 0 or fa.max() >= n_nodes):
            raise InputError(where, name, int(fa.max()), f"node ids in [0, {n_nodes})")
    slaves = surface_nodes(ef) if ef.size else np.zeros(0, dtype=np.int64)
    ns = slaves.shape[0]
    # CSR slave -> eligible faces (stable sort of the face corners by slave, set-up only).
    local = np.searchsorted(slaves, ef.ravel())
    order = np.argsort(local, kind="stable")
    ptr = np.zeros(ns + 1, dtype=np.int64)
    np.cumsum(np.bincount(local, minlength=ns), out=ptr[1:])
    sfaces = np.ascontiguousarray((order // 4).astype(np.int64))
    z = np.zeros
    work = CohesiveWorkspace(
        n_nodes=int(n_nodes),
        n_faces=int(mf.shape[0]),
        slave_nodes=slaves,
        slave_ptr=ptr,
        slave_faces=sfaces,
        elig_faces=ef,
        cand=np.full(ns, -1, dtype=np.int64),
        state=z(ns, dtype=np.int64),
        tie_face=np.full(ns, -1, dtype=np.int64),
        tie_nat=z((ns, 2)),
        tie_shape=z((ns, 4)),
        g0=z(ns),
        area=z(ns),
        k_node=z(ns),
        d0=z((ns, 2)),
        dmax=z(ns),
        dmg=z(ns),
        flags=z(ns, dtype=np.int64),
        force=z((ns, 3)),
        s_stat=z((ns, N_SCSTAT)),
        dissipated=z(1),
        stats=z(N_CSTATS),
        n_free=int(ns),
    )
    if own_search and ns and mf.shape[0]:
        work.search = make_contact_workspace(int(n_nodes), slaves, mf)
        work.search_params = pack_contact_parameters(ContactParameters(capture=0.3))
    return work


def contact_index_map(work: CohesiveWorkspace, contact_slave_nodes: np.ndarray) -> np.ndarray:
    """Position of each cohesive slave in a contact pass's (sorted) slave list, ``(ns,)`` int64.

    Raises ``InputError`` when an eligible node is not a slave of that contact pass.
    """
    cs = np.asarray(contact_slave_nodes, dtype=np.int64)
    idx = np.searchsorted(cs, work.slave_nodes)
    idx = np.minimum(idx, max(cs.shape[0] - 1, 0))
    if work.n_slaves and (cs.size == 0 or np.any(cs[idx] != work.slave_nodes)):
        raise InputError(
            "contact_index_map", "contact_slave_nodes", cs.shape[0], "all eligible slave nodes"
        )
    return np.ascontiguousarray(idx.astype(np.int64))


def candidates_from_contact(
    work: CohesiveWorkspace, contact_work: ContactWorkspace, index_map: np.ndarray
) -> np.ndarray:
    """Tie candidates from the contact pass of the same pair: its last face choice per slave.

    ``index_map`` comes from ``contact_index_map``; the contact pass must use the same master
    face array. Writes into ``work.cand`` (no allocation) and returns it.
    """
    np.take(contact_work.s_face, index_map, out=work.cand)
    return work.cand


def cohesive_pass(
    x: np.ndarray,
    v: np.ndarray,
    mass: np.ndarray,
    faces: np.ndarray,
    law_array: np.ndarray,
    dt: float,
    f: np.ndarray,
    work: CohesiveWorkspace,
    candidates: np.ndarray | None = None,
) -> np.ndarray:
    """One cohesive pass: tie new slaves, update damage, add cohesive forces into ``f``.

    Call it after the element forces and *before* the contact passes (the predictive contact
    must see the cohesive forces in ``f``).

    Parameters
    ----------
    x : (n_nodes, 3) float64
        Positions ``x^{n+1}`` (m).
    v : (n_nodes, 3) float64
        Mid-step velocities ``v^{n+1/2}`` (m/s).
    mass : (n_nodes,) float64
        Lumped nodal masses (kg) > 0, ``np.inf`` for nodes fixed in all directions.
    faces : (nf, 4) int64
        Master faces (body B), the array the workspace was made for.
    law_array : (N_LAW,) float64
        ``pack_cohesive_law(CohesiveLaw(...))``.
    dt : float
        Time step just used, ``t^{n+1} - t^n`` (s).
    f : (n_nodes, 3) float64
        Nodal forces (N); cohesive forces are added.
    work : CohesiveWorkspace
        From ``make_cohesive_workspace``, the same one every cycle.
    candidates : (ns,) int64, optional
        Master face to try for each free slave (``< 0``: none), e.g. ``candidates_from_contact``;
        when omitted the workspace's own bucket search finds them.

    Returns
    -------
    (N_CSTATS,) float64
        ``work.stats`` (overwritten by the next call): see the ``C_*`` constants.
    """
    where = "cohesive_pass"
    if not (dt > 0.0 and np.isfinite(dt)):
        raise InputError(where, "dt", dt, "a finite time step > 0")
    if x.shape[0] != work.n_nodes or faces.shape[0] != work.n_faces:
        raise InputError(
            where,
            "work",
            (work.n_nodes, work.n_faces),
            f"a workspace made for (n_nodes, nf) = {(x.shape[0], faces.shape[0])}",
        )
    if law_array.shape != (N_LAW,):
        raise InputError(where, "law_array", law_array.shape, f"({N_LAW},) from pack_cohesive_law")
    ns = work.n_slaves
    if candidates is None:
        if work.n_free > 0 and work.search is not None:
            build_grid(x, v, work.slave_nodes, faces, work.search_params, dt, work.search)
            sw = work.search
            free_candidates(
                x,
                v,
                f,
                mass,
                work.slave_nodes,
                faces,
                work.state,
                work.cand,
                sw.face_bb,
                sw.face_cap,
                sw.face_pen,
                sw.cell_start,
                sw.cell_items,
                sw.grid,
                work.search_params[P_INSIDE_TOL],
                float(dt),
            )
        elif work.n_free > 0 and work.search is None and ns:
            raise InputError(where, "candidates", None, "given when own_search=False")
        else:
            work.cand[:] = -1
        cand = work.cand
    else:
        cand = candidates
        if cand.shape != (ns,) or cand.dtype != np.int64:
            raise InputError(where, "candidates", (cand.dtype, cand.shape), f"int64 ({ns},)")
    cohesive_kernel(
        x,
        v,
        mass,
        work.slave_nodes,
        faces,
        work.slave_ptr,
        work.slave_faces,
        work.elig_faces,
        cand,
        law_array,
        float(dt),
        f,
        work.state,
        work.tie_face,
        work.tie_nat,
        work.tie_shape,
        work.g0,
        work.area,
        work.k_node,
        work.d0,
        work.dmax,
        work.dmg,
        work.flags,
        work.force,
        work.s_stat,
        work.dissipated,
        work.stats,
    )
    work.n_free = ns - int(work.stats[C_TIED]) - int(work.stats[C_FAILED])
    return work.stats
