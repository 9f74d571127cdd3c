"""The fused nodal update (fe_core.solver.nodal.kick_drift, fe_core.contact.tie.tie_kick_drift):
the closing half kick of a cycle and the next one's half kick and drift in one sweep, bitwise
the same as the separate passes, in the kernels and in whole tied and subcycled runs."""

import numpy as np
import pytest

from csrom.impact.model_setup import build_model
from csrom.impact.scene import Scene
from fe_core.contact.tie import tie_kick_drift, tie_scatter
from fe_core.solver.explicit import run
from fe_core.solver.nodal import half_kick, half_kick_drift, kick_drift, node_codes


def _nodal_state(n, seed):
    rng = np.random.default_rng(seed)
    x, v, a, f = rng.normal(size=(4, n, 3))
    inv_mass = rng.uniform(0.5, 2.0, n)
    vmask = np.ones((n, 3))
    vmask[rng.integers(0, n, n // 4), rng.integers(0, 3, n // 4)] = 0.0
    return x, v, a, f, inv_mass, vmask


def test_kick_drift_is_bitwise_the_two_half_kicks_and_leaves_skipped_nodes():
    n = 200
    x, v, a, f, im, vm = _nodal_state(n, 3)
    dt, dt_next = 3.1e-11, 2.7e-11  # a step change between the cycles
    skip = np.array([5, 77, 150])
    code = node_codes(vm, skip)
    assert (
        code[skip].tolist() == [1, 1, 1]
        and ((code == 2) == (vm != 1.0).any(axis=1))[code != 1].all()
    )
    ref = [q.copy() for q in (x, v, a, f)]
    half_kick(ref[1], ref[2], ref[3], im, vm, dt)
    half_kick_drift(ref[0], ref[1], ref[2], vm, dt_next)
    x1, v1, f1 = x.copy(), v.copy(), f.copy()
    kick_drift(x1, v1, f1, im, vm, dt, dt_next, code)
    on = code != 1
    assert np.array_equal(x1[on], ref[0][on]) and np.array_equal(v1[on], ref[1][on])
    assert (f1[on] == 0.0).all()
    # skipped nodes untouched (the tie slaves: tie_kick_drift has done them)
    assert np.array_equal(x1[~on], x[~on]) and np.array_equal(v1[~on], v[~on])
    assert np.array_equal(f1[~on], f[~on])
    # a masked component keeps zero velocity and its position
    fixed = (vm == 0.0) & on[:, None]
    assert (v1[fixed] == 0.0).all() and np.array_equal(x1[fixed], x[fixed])


def test_tie_kick_drift_is_bitwise_half_kick_tie_scatter_half_kick_drift():
    n = 60
    x, v, a, f, im, vm = _nodal_state(n, 4)
    rng = np.random.default_rng(5)
    slaves = np.arange(40, 52, dtype=np.int64)
    masters = rng.integers(0, 40, (12, 4)).astype(np.int64)
    weights = rng.dirichlet(np.ones(4), 12)
    weights[0, 3] = 0.0  # an edge slave with three masters
    f[slaves] = 0.0  # tie_gather has moved the slaves' forces to their masters
    dt, dt_next = 3.1e-11, 2.7e-11
    ref = [q.copy() for q in (x, v, a, f)]
    half_kick(ref[1], ref[2], ref[3], im, vm, dt)
    tie_scatter(ref[2], ref[1], slaves, masters, weights)
    half_kick_drift(ref[0], ref[1], ref[2], vm, dt_next)
    x1, v1, f1 = x.copy(), v.copy(), f.copy()
    tie_kick_drift(x1, v1, f1, im, vm, dt, dt_next, slaves, masters, weights)
    kick_drift(x1, v1, f1, im, vm, dt, dt_next, node_codes(vm, slaves))
    assert np.array_equal(x1, ref[0]) and np.array_equal(v1, ref[1])
    assert (f1 == 0.0).all()


@pytest.mark.parametrize(("levels", "often", "rarely"), [(0, 1, 7), (2, 4, 12)])
def test_runs_with_and_without_fused_cycles_are_bitwise_the_same(levels, often, rarely):
    """A cycle that ends with a history record is not fused: a record every cycle (``often`` =
    1, single rate) runs the separate passes throughout, sparser records fuse most cycles. The
    tied substrate and the thermal coupling are on, as in every impact scene."""
    scene = Scene(diameter=20e-6, velocity=600.0, resolution=4)
    out = []
    for every in (often, rarely):
        model, _ = build_model(
            scene, history_interval=every, end_time_scale=0.25, subcycle_levels=levels
        )
        r = run(model)
        assert r.status == "completed", r.message
        out.append(r)
    a, b = out
    assert a.cycles == b.cycles > 40
    for key in a.nodes:
        assert np.array_equal(a.nodes[key], b.nodes[key]), key
    for key in a.elements:
        assert np.array_equal(a.elements[key], b.elements[key]), key
