"""Element subcycling (fe_core.solver.subcycling): levels, phases, and subcycled impacts that
conserve momentum, balance their energy and agree with the single-rate run."""

import dataclasses

import numpy as np
import pytest

from fe_core.element.hex8_chunk import CHUNK
from fe_core.errors import InputError
from fe_core.solver.explicit import run
from fe_core.solver.model import SolverOptions
from fe_core.solver.setup import assemble
from fe_core.solver.subcycling import (
    add_scaled,
    chunk_levels,
    copy_rows,
    heat_levels,
    level_nodes,
    level_phases,
    nodes_on_level,
    window_velocity_restart,
)
from fe_core.solver.topology import element_block_phases
from tests.fe.helpers import grid
from tests.fe.impact_models import sphere_impact


def test_chunk_level_is_the_largest_power_of_two_every_element_allows():
    ne = 4 * CHUNK + 5  # a short last chunk
    dt = np.full(ne, 100.0)
    dt[:CHUNK] = 1.9  # 2 x limit does not fit: level 0
    dt[CHUNK : 2 * CHUNK] = 4.5  # 4 fits, 8 does not: level 2
    dt[2 * CHUNK + 7] = 2.0  # one element holds its chunk to level 1 (2 <= 2.0 < 4)
    dt[4 * CHUNK + 2] = 0.5  # the short chunk: level 0
    out = np.full(5, -1, dtype=np.int64)
    chunk_levels(dt, 1.0, 3, CHUNK, out)
    assert out.tolist() == [0, 2, 1, 3, 0]  # chunk 3: capped at max_level
    chunk_levels(dt, 1.0, 1, CHUNK, out)
    assert out.tolist() == [0, 1, 1, 1, 0]


def test_level_phases_cover_every_chunk_once_with_node_disjoint_blocks():
    nodes, conn = grid(20, 12, 9)  # 2,160 elements, several blocks and phases
    ne = conn.shape[0]
    blk_elem, phase_ptr, phase_blocks = element_block_phases(conn, nodes.shape[0], 256)
    rng = np.random.default_rng(7)
    nch = -(-ne // CHUNK)
    levels = rng.integers(0, 3, nch)
    covered = np.zeros(nch, dtype=int)
    total = 0
    for k in range(3):
        ptr, blocks, n_el, n_slots = level_phases(
            levels, k, blk_elem, phase_ptr, phase_blocks, CHUNK, 2
        )
        total += n_el
        n_ph = phase_ptr.size - 1
        assert n_slots == 2 and ptr.shape == (2 * n_ph + 1,) and ptr[-1] == blocks.size
        for ph in range(n_ph):
            sel = blocks[ptr[2 * ph] : ptr[2 * ph + 2]]  # both threads' lists of the phase
            # a subset of the same phase: still node-disjoint
            assert set(sel.tolist()) <= set(phase_blocks[phase_ptr[ph] : phase_ptr[ph + 1]])
            for b in sel:
                chunks = np.arange(blk_elem[b] // CHUNK, -(-blk_elem[b + 1] // CHUNK))
                assert (levels[chunks] == k).any()
                covered[chunks[levels[chunks] == k]] += 1
    assert (covered == 1).all()
    assert total == ne


def test_window_kernels_touch_only_the_level_nodes():
    rng = np.random.default_rng(1)
    x0, x1 = rng.normal(size=(2, 7, 3))
    nodes = np.array([1, 4, 5], dtype=np.int64)
    v = np.full((7, 3), 9.0)
    start = x0.copy()
    window_velocity_restart(x1, start, 4.0, nodes, v)
    assert v[nodes] == pytest.approx(4.0 * (x1 - x0)[nodes], rel=1e-15)
    assert (np.delete(v, nodes, axis=0) == 9.0).all()
    # the next window starts at x1 on the nodes, the others keep theirs
    assert (start[nodes] == x1[nodes]).all()
    assert (np.delete(start, nodes, axis=0) == np.delete(x0, nodes, axis=0)).all()
    f = np.ones((7, 3))
    g = x1.copy()
    add_scaled(f, g, 4.0, nodes)
    assert f[nodes] == pytest.approx(1.0 + 4.0 * x1[nodes], rel=1e-15)
    assert (np.delete(f, nodes, axis=0) == 1.0).all()
    assert (g[nodes] == 0.0).all() and (
        np.delete(g, nodes, axis=0) == np.delete(x1, nodes, 0)
    ).all()
    dst = np.zeros((7, 3))
    copy_rows(dst, x1, nodes)
    assert (dst[nodes] == x1[nodes]).all() and not np.delete(dst, nodes, axis=0).any()


def test_level_nodes_are_the_nodes_of_each_levels_elements():
    nodes, conn = grid(6, 4, 5)
    nch = -(-conn.shape[0] // CHUNK)
    levels = np.arange(nch, dtype=np.int64) % 3
    out = level_nodes(conn, nodes.shape[0], levels, 2, CHUNK)
    assert out[0].size == 0
    elem_level = levels[np.arange(conn.shape[0]) // CHUNK]
    for k in (1, 2):
        assert set(out[k].tolist()) == set(conn[elem_level == k].ravel().tolist())
        assert np.array_equal(nodes_on_level(conn, nodes.shape[0], levels, k, CHUNK), out[k])


def test_level_nodes_marked_in_parallel_over_the_level_blocks_are_the_same():
    nodes, conn = grid(20, 12, 9)  # several blocks and phases
    blk_elem, phase_ptr, phase_blocks = element_block_phases(conn, nodes.shape[0], 256)
    levels = np.random.default_rng(2).integers(0, 3, -(-conn.shape[0] // CHUNK))
    for k in range(3):
        slot_ptr, slot_blocks, _, n_slots = level_phases(
            levels, k, blk_elem, phase_ptr, phase_blocks, CHUNK, 2
        )
        blocks = (blk_elem, slot_ptr, slot_blocks, n_slots)
        ref = nodes_on_level(conn, nodes.shape[0], levels, k, CHUNK)
        assert ref.size and np.array_equal(
            nodes_on_level(conn, nodes.shape[0], levels, k, CHUNK, blocks), ref
        )


def test_heat_levels_follow_each_elements_heat_stability_limit():
    """An element's heat level is the largest k <= K with 2^k window <= 0.5 m c / sum G (its
    limit from the workspace's k, m c and A / d), 0 before any conduction; a face takes the
    lower level of its two elements, an element the lowest of its faces."""
    from fe_core.materials import elastic_aluminium
    from fe_core.thermal import make_conduction_workspace, pack_conductivity

    nodes, conn = grid(6, 1, 1)
    ws = make_conduction_workspace(conn, nodes.shape[0], pack_conductivity([elastic_aluminium()]))
    ne, nf = conn.shape[0], ws.pairs.shape[0]
    out = [np.zeros(ne, dtype=np.int64), np.zeros(nf, dtype=np.int64), np.zeros(ne, dtype=np.int64)]
    # before any conduction the workspace holds zeros: every face on level 0 (no change)
    assert (
        heat_levels(ws.pairs, ws.kel, ws.cap, ws.geo, ws.ptr, ws.adj, 1.0, 3, np.zeros(nf), *out)
        == 0
    )
    assert (out[1] == 0).all() and (out[2] == 0).all()
    # G = k A / d = 1 on every face; capacities make the limits m c / sum G known
    ws.kel[:] = 1.0
    ws.geo[:] = 1.0
    n_faces = np.diff(ws.ptr)  # 1 at the two ends, 2 inside
    limit = np.array([1.0, 3.9, 4.0, 8.0, 100.0, 1e9])  # wanted m c / sum G (s)
    ws.cap[:] = limit * n_faces
    changed = heat_levels(
        ws.pairs, ws.kel, ws.cap, ws.geo, ws.ptr, ws.adj, 1.0, 3, np.zeros(nf), *out
    )
    assert changed == np.count_nonzero(out[1]) + np.count_nonzero(out[2])
    # 2^k <= 0.5 limit: 1 -> 0 (0.5), 3.9 -> 0 (1.95 < 2), 4 -> 1, 8 -> 2, 100 and 1e9 -> 3 (K)
    assert out[0].tolist() == [0, 0, 1, 2, 3, 3]
    assert out[1].tolist() == [min(out[0][i], out[0][j]) for i, j in ws.pairs]
    for e in range(ne):
        assert out[2][e] == out[1][ws.adj[ws.ptr[e] : ws.ptr[e + 1]]].min()
    # a larger window lowers every level by its power of two
    heat_levels(ws.pairs, ws.kel, ws.cap, ws.geo, ws.ptr, ws.adj, 2.0, 3, np.zeros(nf), *out)
    assert out[0].tolist() == [0, 0, 0, 1, 3, 3]


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"subcycle_levels": -1}, "subcycle_levels"),
        ({"subcycle_levels": 5}, "subcycle_levels"),
        ({"subcycle_levels": 1.5}, "subcycle_levels"),
        ({"subcycle_margin": 0.9}, "subcycle_margin"),
        ({"subcycle_margin": float("nan")}, "subcycle_margin"),
        ({"subcycle_levels": 2, "mass_scaling_floor": 0.5}, "subcycle_levels"),
    ],
)
def test_bad_subcycling_options_name_the_field(kwargs, field):
    with pytest.raises(InputError, match=field):
        SolverOptions(end_time=1e-9, **kwargs)


def _impact(levels, **opts):
    return sphere_impact(diameter=40e-6, res=6, speed=600.0, subcycle_levels=levels, **opts)


def _particle_extent(r):
    x = r.nodes["x0"] + r.nodes["u"]
    p = x[r.body_nodes("particle")]
    return p[:, 2].max() - p[:, 2].min(), p[:, 0].max()


@pytest.fixture(scope="module")
def single_and_subcycled():
    return run(_impact(0)), run(_impact(2))


def test_subcycled_impact_agrees_with_the_single_rate_run(single_and_subcycled):
    ref, sub = single_and_subcycled
    assert ref.ok and sub.ok, (ref.message, sub.message)
    # the point of it: most element updates are saved once the crushed elements set the step
    assert ref.stats["element_update_fraction"] == 1.0
    assert sub.stats["element_update_fraction"] < 0.7
    # same physics: flattened height and splat radius to 0.5 %, PEEQ and temperature peaks
    h0, w0 = _particle_extent(ref)
    h1, w1 = _particle_extent(sub)
    assert h1 == pytest.approx(h0, rel=5e-3) and w1 == pytest.approx(w0, rel=5e-3)
    for name in ("peeq", "temperature"):
        assert sub.elements[name].max() == pytest.approx(ref.elements[name].max(), rel=1e-2)
    assert sub.history["balance_error"].abs().max() < 5e-3
    # the history is sampled where all levels meet (every 4 cycles here, at or above 10)
    assert (sub.history["cycle"].iloc[1:-1] % 12 == 0).all()
    assert sub.cycles % 4 == 0


def test_subcycled_impact_conserves_momentum_normal_to_the_symmetry_planes():
    """Every level's impulses are internal forces: with the substrate free (no fixed face) the
    z-momentum of the two bodies stays at its initial value (the symmetry planes act in x, y)."""
    model = dataclasses.replace(_impact(2), fixed=())
    r = run(model)
    assert r.ok, r.message
    asm = assemble(model)
    mp = asm.mass[r.body_nodes("particle")].sum()
    ms = asm.mass[r.body_nodes("substrate")].sum()
    pz = mp * r.history["com_vz_particle"] + ms * r.history["com_vz_substrate"]
    assert np.abs(pz - pz.iloc[0]).max() < 1e-9 * abs(pz.iloc[0])
    assert r.stats["element_update_fraction"] < 0.7


def test_step_falling_inside_a_window_is_cut_there():
    """With no safety margin (dt_safety 1) any drop of the stable step inside a window exceeds
    it: the step is shortened at once and the run stays sound."""
    r = run(_impact(2, dt_safety=1.0, end_time=30e-9))
    assert r.ok, r.message
    assert r.stats["subcycle_step_cuts"] > 0
    assert r.history["balance_error"].abs().max() < 1e-2


def test_multi_rate_conduction_is_not_combined_with_subcycling():
    from fe_core.thermal import ThermalOptions

    model = _impact(2)
    with pytest.raises(InputError, match="interval_fraction"):
        dataclasses.replace(model, thermal=ThermalOptions(conduction=True, interval_fraction=0.25))
    # with conduction the faces follow the levels: the subcycled run stays close and balanced
    ref = run(dataclasses.replace(_impact(0), thermal=ThermalOptions(conduction=True)))
    sub = run(dataclasses.replace(model, thermal=ThermalOptions(conduction=True)))
    assert ref.ok and sub.ok, (ref.message, sub.message)
    assert sub.stats["element_update_fraction"] < 0.7
    assert sub.history["balance_error"].abs().max() < 5e-3
    t0, t1 = ref.elements["temperature"], sub.elements["temperature"]
    assert t1.max() == pytest.approx(t0.max(), abs=2.0)
    # heat left the hot spots in both (conduction ran): the peaks are below the adiabatic run's
    adiabatic = run(_impact(2))
    assert t1.max() < adiabatic.elements["temperature"].max()
