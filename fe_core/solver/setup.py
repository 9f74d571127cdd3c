"""Starter: turn a validated ``Model`` into flat arrays (``Assembly``) for the time loop.

Geometry, node sets, masses, boundary masks and contact surfaces are all built here, once, so
that the time loop touches nothing but arrays.
"""

from __future__ import annotations

import numpy as np

from fe_core.element.hex8_kinematics import HEX_FACES
from fe_core.element.hex8_update import BLOCK_ELEMENTS
from fe_core.errors import InputError
from fe_core.materials.packing import P_HAS_DAMAGE, initial_density, pack_materials
from fe_core.mesh.hexmesh import HexMesh, element_volumes
from fe_core.solver.model import Model
from fe_core.solver.state import Assembly, CohesivePass, ContactPass, ThermalSetup
from fe_core.solver.topology import element_block_phases


def _plane_tolerance(x: np.ndarray) -> float:
    span = float(np.max(np.ptp(x, axis=0))) if x.size else 1.0
    return 1e-9 * max(span, 1e-30)


def assemble(model: Model) -> Assembly:
    """Build the global arrays of ``model``.

    Every material of every body (``Body.materials``: its material, then those of its element
    sets) gets its own row in the packed material table, bodies in order, so per-body switches
    such as the damage model are material flags and cost nothing elsewhere; ``elem_mat`` is the
    row of each element (row ``ib`` for every element of body ``ib`` when no body has set
    materials).
    """
    nodes, conns, vels, n_off, e_off = [], [], [], [0], [0]
    elem_mat, elem_body, node_body, temps, rho0 = [], [], [], [], []
    mats, mat_temps, mat_damage = [], [], []
    for ib, body in enumerate(model.bodies):
        mesh = body.mesh
        row0 = len(mats)
        for mat in body.materials:
            mats.append(mat)
            mat_temps.append(body.temperature)
            mat_damage.append(body.damage)
            rho0.append(initial_density(mat, body.temperature))
        nodes.append(np.asarray(mesh.nodes, dtype=np.float64))
        conns.append(np.asarray(mesh.elements, dtype=np.int64) + n_off[-1])
        vels.append(np.tile(np.asarray(body.velocity, dtype=np.float64), (mesh.nodes.shape[0], 1)))
        ne = mesh.elements.shape[0]
        elem_mat.append(body.element_materials() + row0)
        elem_body.append(np.full(ne, ib, dtype=np.int64))
        node_body.append(np.full(mesh.nodes.shape[0], ib, dtype=np.int64))
        temps.append(np.full(ne, float(body.temperature)))
        n_off.append(n_off[-1] + mesh.nodes.shape[0])
        e_off.append(e_off[-1] + ne)

    x0 = np.ascontiguousarray(np.concatenate(nodes))
    conn = np.ascontiguousarray(np.concatenate(conns))
    v0 = np.ascontiguousarray(np.concatenate(vels))
    elem_mat_a = np.concatenate(elem_mat)
    elem_body_a = np.concatenate(elem_body)
    node_body_a = np.concatenate(node_body)
    temp0 = np.concatenate(temps)
    n = x0.shape[0]

    materials = pack_materials(mats, initial_temperatures=mat_temps)
    for row, damage in enumerate(mat_damage):
        if not damage:
            materials.params[row, P_HAS_DAMAGE] = 0.0
    do_damage = any(b.damage for b in model.bodies)

    vol0 = element_volumes(HexMesh(x0, conn))
    bad = np.flatnonzero(vol0 <= 0.0)
    if bad.size:
        e = int(bad[0])
        ib = int(elem_body_a[e])
        raise InputError(
            f"Body({model.bodies[ib].name!r})",
            "mesh",
            f"element {e - e_off[ib]} volume {vol0[e]:.3e}",
            "positive element volumes (check the node order)",
        )
    rho_e = np.asarray(rho0)[elem_mat_a]
    elem_mass = rho_e * vol0
    mass = np.zeros(n)
    np.add.at(mass, conn.ravel(), np.repeat(elem_mass / 8.0, 8))

    vmask = np.ones((n, 3))
    tol = _plane_tolerance(x0)
    for sp in model.symmetry_planes:
        if sp.face_set is None:
            on = np.abs(x0[:, sp.axis] - sp.value) <= tol
            vmask[on, sp.axis] = 0.0
            continue
        for ib, body in enumerate(model.bodies):
            if sp.face_set in body.mesh.face_sets:
                vmask[body.mesh.set_face_nodes(sp.face_set) + n_off[ib], sp.axis] = 0.0
    for fx in model.fixed:
        ib = model.body_index(fx.body)
        if fx.face_set is not None:
            on = model.bodies[ib].mesh.set_face_nodes(fx.face_set) + n_off[ib]
        else:
            sl = slice(n_off[ib], n_off[ib + 1])
            coord = x0[sl, fx.axis]
            target = coord.min() if fx.side == "min" else coord.max()
            on = np.flatnonzero(np.abs(coord - target) <= tol) + n_off[ib]
        for c in fx.components:
            vmask[on, c] = 0.0
    v0 = v0 * vmask

    blk_elem, phase_ptr, phase_blocks = element_block_phases(conn, n, BLOCK_ELEMENTS)
    t_s, t_m, t_w, t_mass = _ties(model, x0, n_off, mass, 1e-6 * float(np.ptp(x0, axis=0).max()))

    surf = _Surfaces(model, x0, conn, n_off, e_off, tol)
    passes, keys = _contact_passes(model, x0, conn, surf) if model.contacts else ([], [])
    cohesive = (
        _cohesive_passes(model, x0.shape[0], e_off, surf, passes, keys) if model.cohesive else []
    )
    thermal = None
    if model.thermal is not None and model.thermal.conduction:
        thermal = _thermal_setup(model, mats, conn, x0.shape[0], surf, passes, keys)

    return Assembly(
        body_names=[b.name for b in model.bodies],
        x0=x0,
        v0=v0,
        mass=mass,
        vmask=vmask,
        node_body=node_body_a,
        conn=conn,
        elem_body=elem_body_a,
        elem_mat=elem_mat_a,
        elem_mass=elem_mass,
        vol0=vol0,
        temp0=temp0,
        blk_elem=blk_elem,
        phase_ptr=phase_ptr,
        phase_blocks=phase_blocks,
        materials=materials,
        do_damage=do_damage,
        contact_passes=passes,
        cohesive_passes=cohesive,
        thermal=thermal,
        tie_slaves=t_s,
        tie_masters=t_m,
        tie_weights=t_w,
        dyn_mass=None if t_mass is None else t_mass[1],
        tied_mass=None if t_mass is None else t_mass[0],
        node_offsets=np.asarray(n_off, dtype=np.int64),
        elem_offsets=np.asarray(e_off, dtype=np.int64),
    )


def _thermal_setup(
    model: Model,
    mats: list,
    conn: np.ndarray,
    n_nodes: int,
    surf: _Surfaces,
    passes: list[ContactPass],
    keys: list,
) -> ThermalSetup:
    """Conduction workspace and one contact-conductance link per contact pair."""
    from fe_core.thermal import (
        make_conduction_workspace,
        make_contact_heat_workspace,
        pack_conductivity,
    )

    opts = model.thermal
    ktab = pack_conductivity(mats)
    cw = make_conduction_workspace(conn, n_nodes, ktab)
    links = []
    if opts.contact_enabled:
        # passes come in pairs (a on b, then b on a): conduct once per pair, through the first
        for ip in range(0, len(passes), 2):
            cp = passes[ip]
            hw = make_contact_heat_workspace(conn.shape[0], cp.slave_nodes.shape[0])
            links.append((ip, surf.get(*keys[ip][0])[0], hw))
    return ThermalSetup(options=opts, conductivity=ktab, workspace=cw, links=links)


def _ties(model: Model, x0: np.ndarray, n_off: list[int], mass: np.ndarray, tol: float):
    """Global slave ids, master ids and weights of every body's tie, and the tied masses."""
    from fe_core.contact.tie import system_masses, tie_weights

    sl, ms, ws = [], [], []
    for ib, body in enumerate(model.bodies):
        if body.tie is None:
            continue
        tie = body.tie.offset(n_off[ib])
        m, w = tie_weights(x0, tie, tol)
        sl.append(tie.slave_nodes)
        ms.append(m)
        ws.append(w)
    if not sl:
        return None, None, None, None
    slaves = np.ascontiguousarray(np.concatenate(sl))
    masters = np.ascontiguousarray(np.concatenate(ms))
    weights = np.ascontiguousarray(np.concatenate(ws))
    return slaves, masters, weights, system_masses(mass, (slaves, masters, weights))


class _Surfaces:
    """Contact surfaces of the bodies, built on first use: ``get(ib, name)`` is the face set
    ``name`` of body ``ib`` (None: its exterior faces minus symmetry-plane and tied faces),
    as ``(faces (k, 4), face_elem (k,))`` in global numbering."""

    def __init__(self, model, x0, conn, n_off, e_off, tol):
        self.model, self.x0, self.conn = model, x0, conn
        self.n_off, self.e_off, self.tol = n_off, e_off, tol
        self._cache: dict = {}

    def get(self, ib: int, name: str | None) -> tuple[np.ndarray, np.ndarray]:
        key = (ib, name)
        if key not in self._cache:
            self._cache[key] = self._build(ib, name)
        return self._cache[key]

    def _build(self, ib: int, name: str | None) -> tuple[np.ndarray, np.ndarray]:
        from fe_core.contact.surface import exterior_face_ids, faces_on_plane

        body = self.model.bodies[ib]
        lo, hi, off = self.e_off[ib], self.e_off[ib + 1], self.n_off[ib]
        if name is not None:
            faces, face_elem = body.mesh.set_faces(name)
            return np.ascontiguousarray(faces + off), np.ascontiguousarray(face_elem + lo)
        ids = exterior_face_ids(self.conn[lo:hi])
        keep = np.ones(ids.shape[0], dtype=bool)
        faces = self.conn[lo:hi][(ids // 6)[:, None], HEX_FACES[ids % 6]]
        for sp in self.model.symmetry_planes:
            if sp.face_set is None:
                keep &= ~faces_on_plane(self.x0, faces, sp.axis, sp.value, self.tol)
            elif sp.face_set in body.mesh.face_sets:
                on = body.mesh.face_set(sp.face_set)
                keep &= ~np.isin(ids, on[:, 0] * 6 + on[:, 1])
        if body.tie is not None:
            # the two sides of a tied interface are inside the body, not on its surface
            tied = body.tie.offset(int(off)).nodes
            keep &= ~np.isin(faces, tied).all(axis=1)
        return np.ascontiguousarray(faces[keep]), np.ascontiguousarray(ids[keep] // 6 + lo)


def _contact_passes(
    model: Model, x0: np.ndarray, conn: np.ndarray, surf: _Surfaces
) -> tuple[list[ContactPass], list]:
    """Two passes per contact pair over the bodies' surfaces (``_Surfaces``), and the
    ``((slave body, surface), (master body, surface))`` of every pass."""
    from dataclasses import replace

    from fe_core.contact.node_to_surface import (
        ContactParameters,
        make_contact_workspace,
        pack_contact_parameters,
    )
    from fe_core.contact.surface import (
        local_faces,
        node_to_element,
        opposite_faces,
        surface_nodes,
    )

    passes: list[ContactPass] = []
    keys: list = []
    for cp in model.contacts:
        a = (model.body_index(cp.body_a), cp.surface_a)
        b = (model.body_index(cp.body_b), cp.surface_b)
        params = cp.parameters if cp.parameters is not None else ContactParameters()
        params = replace(params, frictional_heating=bool(cp.friction_heating))
        for slave, master in ((a, b), (b, a)):
            s_faces, _ = surf.get(*slave)
            m_faces, m_face_elem = surf.get(*master)
            s_nodes = surface_nodes(s_faces)
            s_elem = node_to_element(conn, s_nodes)
            opp = opposite_faces(conn, m_faces, m_face_elem) if params.thickness_limit else None
            ws = make_contact_workspace(x0.shape[0], s_nodes, m_faces, opp)
            passes.append(
                ContactPass(
                    slave_body=slave[0],
                    master_body=master[0],
                    slave_nodes=s_nodes,
                    faces=m_faces,
                    face_elem=m_face_elem,
                    slave_elem=s_elem,
                    params=pack_contact_parameters(params),
                    workspace=ws,
                    friction_heating=bool(cp.friction_heating),
                    slave_faces=(s_faces, local_faces(s_faces, s_nodes, x0.shape[0])),
                )
            )
            keys.append((slave, master))

    return passes, keys


def _cohesive_passes(
    model: Model,
    n_nodes: int,
    e_off: list[int],
    surf: _Surfaces,
    contact_passes: list[ContactPass],
    keys: list,
) -> list[CohesivePass]:
    """One pass per cohesive interface with at least one eligible face.

    The master faces are the master body's surface (the very array of the contact pass with the
    same slave/master bodies and surfaces, when there is one: its face choice gives the tie
    candidates after the first cycle). The own bucket search is always built: it finds the
    candidates of the first cycle (nodes touching at the start) and of interfaces without a
    contact pair.
    """
    from fe_core.contact.cohesive import (
        contact_index_map,
        eligible_faces_of_elements,
        make_cohesive_workspace,
        pack_cohesive_law,
    )

    out: list[CohesivePass] = []
    for ci in model.cohesive:
        ia, ib = model.body_index(ci.body_a), model.body_index(ci.body_b)
        # the contact pass of these bodies; None surfaces of the interface are the pass's
        pairs = [(cp.slave_body, cp.master_body) for cp in contact_passes]
        k = pairs.index((ia, ib)) if (ia, ib) in pairs else -1
        sa, sb = ci.surface_a, ci.surface_b
        if k >= 0:
            pa, pb = keys[k][0][1], keys[k][1][1]
            sa, sb = (pa if sa is None else sa), (pb if sb is None else sb)
            if (sa, sb) != (pa, pb):
                k = -1
        faces_a, felem_a = surf.get(ia, sa)
        ne_a = e_off[ia + 1] - e_off[ia]
        mask = (
            np.ones(ne_a, dtype=bool)
            if ci.eligible_elements is None
            else np.asarray(ci.eligible_elements, dtype=bool)
        )
        elig = eligible_faces_of_elements(faces_a, felem_a - e_off[ia], mask)
        if elig.shape[0] == 0:
            continue
        m_faces = contact_passes[k].faces if k >= 0 else surf.get(ib, sb)[0]
        ws = make_cohesive_workspace(n_nodes, elig, m_faces, own_search=True)
        imap = contact_index_map(ws, contact_passes[k].slave_nodes) if k >= 0 else None
        out.append(
            CohesivePass(
                slave_body=ia,
                master_body=ib,
                faces=m_faces,
                law=pack_cohesive_law(ci.law),
                workspace=ws,
                contact_pass=k,
                index_map=imap,
            )
        )
    return out
