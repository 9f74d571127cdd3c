"""The ALE remap (fe_core.solver.ale): conservation to round-off on a patch, constant fields kept,
the move codes of the boundary, and the smoothing of a sheared sliver layer."""

import numpy as np
import pytest

from fe_core.mesh.structured import box_mesh
from fe_core.solver.ale import FREE, FROZEN, internal_faces, move_codes, node_elements
from fe_core.solver.ale_kernels import (
    corner_jacobians_of,
    remap_kernel,
    smooth_targets,
    swept_volume,
    untangle_moves,
)


def _patch(n=4, seed=0):
    g = np.linspace(0.0, 1e-6 * n, n + 1)
    mesh = box_mesh(g, g, g)
    rng = np.random.default_rng(seed)
    x = mesh.nodes.copy()
    interior = np.all((x > 1e-12) & (x < g[-1] - 1e-12), axis=1)
    x[interior] += rng.uniform(-0.15e-6, 0.15e-6, (interior.sum(), 3))
    return mesh.elements, x, interior, rng


def _state(conn, x, rng, uniform=False):
    ne, n = conn.shape[0], x.shape[0]
    vol = np.empty(ne)
    from fe_core.mesh._kernels import element_volumes_kernel

    element_volumes_kernel(x, conn, vol)
    rho = np.full(ne, 2700.0) if uniform else rng.uniform(2500.0, 2900.0, ne)
    mass = rho * vol
    node_mass = np.zeros(n)
    np.add.at(node_mass, conn.ravel(), np.repeat(mass / 8.0, 8))

    def field(lo, hi, shape=(ne,)):
        return np.full(shape, 0.5 * (lo + hi)) if uniform else rng.uniform(lo, hi, shape)

    st = dict(
        vol=vol, e_int=field(1e4, 1e5), s=field(-1e8, 1e8, (ne, 6)), p=field(-1e8, 1e9),
        eps_p=field(0.0, 2.0), epsdot_p=field(0.0, 1e7), temp=field(300.0, 900.0),
        dmg=field(0.0, 0.5), omega=field(0.0, 1.0),
    )
    v = field(-500.0, 500.0, (n, 3)) if not uniform else np.tile([120.0, -40.0, 300.0], (n, 1))
    return mass, node_mass, st, v


def _remap(conn, x_old, x_new, v, mass, node_mass, st):
    fa, fb, fnodes = internal_faces(conn, np.ones(len(conn), bool))
    ptr, idx = node_elements(conn, x_old.shape[0])
    faces = np.arange(len(fa), dtype=np.int64)
    elems = np.arange(len(conn), dtype=np.int64)
    nodes = np.arange(x_old.shape[0], dtype=np.int64)
    out = np.zeros(2)
    remap_kernel(
        x_old, x_new, v, np.zeros_like(v), conn, faces, fa, fb, fnodes, elems, nodes,
        np.any(x_new != x_old, axis=1), ptr, idx,
        np.ones_like(v), mass, node_mass, st["vol"], st["e_int"], st["s"], st["p"], st["eps_p"],
        st["epsdot_p"], st["temp"], st["dmg"], st["omega"], np.zeros((len(conn), 9)), out,
    )  # fmt: skip
    return out


def test_swept_volumes_add_up_to_the_volume_change():
    conn, x, interior, rng = _patch()
    x2 = x.copy()
    x2[interior] += rng.uniform(-0.05e-6, 0.05e-6, (interior.sum(), 3))
    fa, fb, fnodes = internal_faces(conn, np.ones(len(conn), bool))
    dv = np.array([swept_volume(x, x2, f) for f in fnodes])
    change = np.zeros(len(conn))
    np.add.at(change, fa, dv)
    np.add.at(change, fb, -dv)
    from fe_core.mesh._kernels import element_volumes_kernel

    a, b = np.empty(len(conn)), np.empty(len(conn))
    element_volumes_kernel(x, conn, a)
    element_volumes_kernel(x2, conn, b)
    np.testing.assert_allclose(change, b - a, rtol=0, atol=1e-12 * a.mean())


def test_remap_conserves_mass_momentum_and_energy_to_round_off():
    conn, x, interior, rng = _patch(seed=3)
    mass, node_mass, st, v = _state(conn, x, rng)
    x2 = x.copy()
    x2[interior] += rng.uniform(-0.05e-6, 0.05e-6, (interior.sum(), 3))
    m0, p0 = mass.sum(), node_mass @ v
    e0 = 0.5 * np.sum(node_mass * (v**2).sum(axis=1)) + mass @ st["e_int"]
    h0 = {k: mass @ st[k] for k in ("eps_p", "temp", "dmg", "omega")}
    out = _remap(conn, x, x2, v, mass, node_mass, st)
    assert out[0] < 1e-12  # new volume = old volume + face fluxes
    assert mass.sum() == pytest.approx(m0, rel=1e-14)
    np.testing.assert_allclose(node_mass.sum(), m0, rtol=1e-14)
    np.testing.assert_allclose(node_mass @ v, p0, rtol=0, atol=1e-13 * np.abs(p0).max())
    e1 = 0.5 * np.sum(node_mass * (v**2).sum(axis=1)) + mass @ st["e_int"]
    assert e1 == pytest.approx(e0, rel=1e-13)
    for k, h in h0.items():  # mass-weighted history is transported, not created
        assert mass @ st[k] == pytest.approx(h, rel=1e-13)
    vol = np.empty(len(conn))
    from fe_core.mesh._kernels import element_volumes_kernel

    element_volumes_kernel(x2, conn, vol)
    np.testing.assert_allclose(st["vol"], vol, rtol=1e-13)


def test_remap_keeps_constant_fields_constant():
    conn, x, interior, rng = _patch(seed=5)
    mass, node_mass, st, v = _state(conn, x, rng, uniform=True)
    x2 = x.copy()
    x2[interior] += rng.uniform(-0.05e-6, 0.05e-6, (interior.sum(), 3))
    keep = {k: st[k].copy() for k in ("e_int", "s", "p", "eps_p", "temp")}
    v0 = v.copy()
    out = _remap(conn, x, x2, v, mass, node_mass, st)
    assert abs(out[1]) < 1e-12 * mass.sum() * 1e5  # no kinetic energy lost: none to return
    for k, a in keep.items():
        np.testing.assert_allclose(st[k], a, rtol=1e-11)
    np.testing.assert_allclose(mass / st["vol"], 2700.0, rtol=1e-11)
    np.testing.assert_allclose(v, v0, rtol=1e-11)


def test_move_codes_keep_the_boundary_and_let_symmetry_nodes_slide():
    g = np.linspace(0.0, 3.0, 4)
    mesh = box_mesh(g, g, g)
    x = mesh.nodes
    vmask = np.ones_like(x)
    vmask[x[:, 0] == 0.0, 0] = 0.0  # symmetry plane x = 0
    code = move_codes(mesh.elements, np.arange(mesh.n_elems), vmask)
    inner = np.all((x > 0.0) & (x < 3.0), axis=1)
    assert np.all(code[inner] == FREE)
    on_plane = (x[:, 0] == 0.0) & np.all((x[:, 1:] > 0.0) & (x[:, 1:] < 3.0), axis=1)
    assert np.all(code[on_plane] == 1)
    outer = ~inner & ~on_plane
    assert np.all(code[outer] == FROZEN)


def test_smoothing_thickens_a_sliver_row_and_stays_in_its_plane():
    # a column of 3 elements whose bottom row is squeezed to 5 % of the others' height
    g = np.linspace(0.0, 3.0, 4)
    z = np.array([0.0, 0.05, 1.05, 2.05])
    mesh = box_mesh(g, g, z)
    x = mesh.nodes
    vmask = np.ones_like(x)
    vmask[x[:, 1] == 0.0, 1] = 0.0
    code = move_codes(mesh.elements, np.arange(mesh.n_elems), vmask)
    ptr, idx = node_elements(mesh.elements, len(x))
    nodes = np.flatnonzero(code != FROZEN)
    dx = np.zeros((len(nodes), 3))
    smooth_targets(x, mesh.elements, ptr, idx, nodes, code, 0.1, dx)
    low = nodes[np.isclose(x[nodes, 2], 0.05)]
    sel = np.isin(nodes, low)
    assert np.all(dx[sel, 2] > 0.0)  # the sliver's top moves up
    # by at most 10 % of the mean edge at the node (vertical 0.05 and 1, horizontal 1)
    assert np.all(np.linalg.norm(dx, axis=1) <= 0.1 * (4 * 1.0 + 0.05 + 1.0) / 6 + 1e-12)
    plane = code[nodes] == 2
    assert np.all(dx[plane, 1] == 0.0)


def test_untangling_unfolds_what_averaging_leaves_folded():
    # a 2x2x2 block whose centre node is pushed through a corner of its elements: the
    # untangling move raises the smallest corner Jacobian above the averaging move's, and a
    # node whose elements are sound is not made worse
    g = np.linspace(0.0, 2.0, 3)
    mesh = box_mesh(g, g, g)
    conn, x = mesh.elements, mesh.nodes.copy()
    centre = int(np.flatnonzero(np.all(np.isclose(x, 1.0), axis=1))[0])
    x[centre] += [0.75, 0.7, 0.65]  # folds the elements at the centre's far corner
    vmask = np.ones_like(x)
    code = move_codes(conn, np.arange(len(conn)), vmask)
    ptr, idx = node_elements(conn, len(x))
    nodes = np.array([centre], dtype=np.int64)

    def worst(disp):
        xt = x.copy()
        xt[centre] += disp
        out = np.empty(len(conn))
        corner_jacobians_of(xt, conn, np.arange(len(conn), dtype=np.int64), out)
        return out.min()

    assert worst(np.zeros(3)) < 0.0
    lap = np.zeros((1, 3))
    smooth_targets(x, conn, ptr, idx, nodes, code, 0.1, lap)
    dx = lap.copy()
    untangle_moves(x, conn, ptr, idx, nodes, np.array([True]), code, 0.5, dx)
    assert worst(dx[0]) > worst(lap[0]) and worst(dx[0]) > worst(np.zeros(3))
    # a sound node keeps its place or improves
    x[centre] = 1.0
    keep = np.zeros((1, 3))
    untangle_moves(x, conn, ptr, idx, nodes, np.array([True]), code, 0.5, keep)
    assert worst(keep[0]) >= worst(np.zeros(3)) - 1e-12


# -- in the engine ------------------------------------------------------------------------------


def _impact(**opts):
    from tests.fe.impact_models import sphere_impact

    opts.setdefault("speed", 600.0)
    return sphere_impact(res=6, **opts)


def test_ale_that_never_triggers_changes_nothing():
    from fe_core.solver.explicit import run

    off = run(_impact(subcycle_levels=2))
    on = run(_impact(subcycle_levels=2, ale_dt_fraction=0.01))
    assert off.ok and on.ok
    assert on.history["ale_events"].iloc[-1] == 0
    np.testing.assert_array_equal(on.nodes["u"], off.nodes["u"])
    np.testing.assert_array_equal(on.history["total"], off.history["total"])


@pytest.mark.parametrize("levels", [0, 2])
def test_remapping_everywhere_keeps_mass_energy_and_the_deformation(levels):
    # a trigger at 95 % of the initial step remaps nearly every element at every sample
    from fe_core.solver.explicit import run
    from fe_core.solver.setup import assemble

    model = _impact(subcycle_levels=levels, ale_dt_fraction=0.95, ale_jacobian_limit=0.5)
    asm = assemble(model)
    m0 = asm.elem_mass.sum()
    res = run(model, assembly=asm)
    ref = run(_impact(subcycle_levels=levels))
    assert res.ok, res.message
    h = res.history
    assert h["ale_events"].iloc[-1] > 10
    assert h["balance_error"].abs().max() < 0.005
    assert asm.elem_mass.sum() == pytest.approx(m0, rel=1e-12)
    assert asm.mass.sum() == pytest.approx(m0, rel=1e-12)
    # the material boundary is Lagrangian: the particle's lowest point moves as without ALE
    pn = res.body_nodes("particle")
    z = (res.nodes["x0"] + res.nodes["u"])[pn, 2]
    z_ref = (ref.nodes["x0"] + ref.nodes["u"])[pn, 2]
    h_p = z.max() - z.min()
    h_ref = z_ref.max() - z_ref.min()
    assert h_p == pytest.approx(h_ref, rel=0.01)


def test_erosion_counts_the_eroded_mass_and_closes_the_balance():
    from fe_core.solver.explicit import run
    from fe_core.solver.setup import assemble

    model = _impact(speed=900.0, erosion_dt_fraction=0.6, erosion_mass_limit=0.5)
    asm = assemble(model)
    res = run(model, assembly=asm)
    gone = res.elements["eroded"] != 0
    assert gone.any(), "the test needs elements that erode"
    h = res.history
    assert h["eroded_mass"].iloc[-1] == pytest.approx(asm.elem_mass[gone].sum(), rel=1e-12)
    assert h["n_eroded"].iloc[-1] == gone.sum()
    assert h["eroded"].iloc[-1] > 0.0  # their energy moved to the eroded term
    assert h["balance_error"].abs().max() < 0.05


def test_erosion_beyond_its_mass_limit_stops_the_run():
    from fe_core.solver.explicit import run

    res = run(_impact(speed=900.0, erosion_dt_fraction=0.6, erosion_mass_limit=1e-9))
    assert res.status == "failed"
    assert res.failure["guard"] == "erosion"
    assert "of the mass of body" in res.message
