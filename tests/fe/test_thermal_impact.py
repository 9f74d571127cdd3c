"""Heat conduction inside the time loop: on only when asked, energy-neutral, physically right."""

import numpy as np

from fe_core.materials.library import pure_aluminium
from fe_core.mesh.structured import box_mesh
from fe_core.solver.explicit import run
from fe_core.solver.model import Body, ContactPair, Model, SolverOptions
from fe_core.solver.setup import assemble
from fe_core.thermal import ThermalOptions
from tests.fe.impact_models import sphere_impact


def _two_blocks(thermal, t_end=2e-8):
    al = pure_aluminium()
    n = 4
    c = np.linspace(0.0, 4e-6, n + 1)
    lower = box_mesh(c, c, c - 4e-6)
    upper = box_mesh(c, c, c)
    return Model(
        bodies=(
            Body("hot", upper, al, temperature=600.0),
            Body("cold", lower, al, temperature=300.0),
        ),
        options=SolverOptions(end_time=t_end, history_interval=5),
        contacts=(ContactPair("hot", "cold"),),
        thermal=thermal,
    )


def test_no_thermal_setup_unless_asked():
    assert assemble(_two_blocks(None)).thermal is None
    assert assemble(_two_blocks(ThermalOptions(conduction=False))).thermal is None
    asm = assemble(_two_blocks(ThermalOptions(conduction=True)))
    assert asm.thermal is not None and len(asm.thermal.links) == 1


def test_conduction_cools_the_interface_of_an_impact():
    kw = dict(diameter=20e-6, res=6, speed=500.0, t_particle=473.0)
    adiabatic = run(sphere_impact(**kw))
    model = sphere_impact(**kw)
    from dataclasses import replace

    conducting = run(replace(model, thermal=ThermalOptions(conduction=True)))
    assert adiabatic.ok and conducting.ok, conducting.message
    t_a = adiabatic.elements["temperature"][adiabatic.body_elements("particle")].max()
    t_c = conducting.elements["temperature"][conducting.body_elements("particle")].max()
    assert t_c < t_a - 5.0
    # the hot particle (473 K) loses heat to the 293 K substrate through the contact
    sub_a = adiabatic.elements["temperature"][adiabatic.body_elements("substrate")]
    sub_c = conducting.elements["temperature"][conducting.body_elements("substrate")]
    m = conducting.elements["volume"][conducting.body_elements("substrate")]  # ~ mass weights
    assert (sub_c * m).sum() > (sub_a * m).sum()
    assert conducting.history["balance_error"].abs().max() < 0.01


def test_multi_rate_conduction_matches_every_step_conduction():
    """ThermalOptions.interval_fraction: the bulk conduction waits a few steps; the impact's
    temperatures and deformation stay those of conduction at every step, energy still balances,
    and heat pending at a kinetic-energy stop is conducted before the run returns."""
    from dataclasses import replace

    kw = dict(diameter=20e-6, res=6, speed=500.0, t_particle=473.0)
    out = {}
    for frac in (0.0, 0.25):
        model = replace(
            sphere_impact(**kw), thermal=ThermalOptions(conduction=True, interval_fraction=frac)
        )
        out[frac] = run(model)
        assert out[frac].ok, out[frac].message
        assert out[frac].history["balance_error"].abs().max() < 0.01
    every, batched = out[0.0], out[0.25]
    dt = np.abs(batched.elements["temperature"] - every.elements["temperature"])
    assert dt.max() < 2.0  # K, against a 180 K rise at the interface
    assert np.abs(batched.nodes["u"] - every.nodes["u"]).max() < 1e-3 * kw["diameter"]
    # a kinetic-energy stop mid-impact with heat pending: nothing is lost (sum m e conserved)
    stop = sphere_impact(**kw, ke_stop_fraction=0.5)
    r = run(replace(stop, thermal=ThermalOptions(conduction=True, interval_fraction=0.5)))
    assert r.ok and "kinetic energy below" in r.message
    assert r.history["balance_error"].abs().max() < 0.01


def test_interval_fraction_is_validated():
    import pytest

    from fe_core.errors import InputError

    for bad in (-0.1, 0.6, "x"):
        with pytest.raises(InputError, match="interval_fraction"):
            ThermalOptions(conduction=True, interval_fraction=bad)


def test_subcycled_conduction_matches_single_rate_conduction():
    """Element subcycling with conduction on its own heat levels (fe_core.solver.subcycling
    .heat_levels): the impact's temperatures and deformation stay those of the single-rate run,
    energy balances, and most faces conduct less often than every step."""
    from dataclasses import replace

    kw = dict(diameter=20e-6, res=6, speed=500.0, t_particle=473.0)
    out = {}
    for k in (0, 2):
        model = sphere_impact(**kw)
        model = replace(
            model,
            options=replace(model.options, subcycle_levels=k),
            thermal=ThermalOptions(conduction=True),
        )
        out[k] = run(model)
        assert out[k].ok, out[k].message
        assert out[k].history["balance_error"].abs().max() < 0.01
    single, sub = out[0], out[2]
    assert sub.stats["element_update_fraction"] < 0.8
    t0, t1 = single.elements["temperature"], sub.elements["temperature"]
    hot = t0 > 300.0
    # measured (R/6): max 5.8 K, rms 0.96 K in the heated elements, peaks 0.3 K apart (558 K)
    # with heat levels up to K + 2; 5.0 / 0.94 / 1.0 K with them capped at K, 4.8 / 0.95 / 1.2 K
    # with conduction on the mechanical levels; level weights of 1 instead of the window over
    # the step give 66 / 12.9 / 44 K
    assert np.abs(t1 - t0).max() < 8.0
    assert np.sqrt(np.mean((t1 - t0)[hot] ** 2)) < 1.5
    assert abs(t1.max() - t0.max()) < 2.0
    assert np.abs(sub.nodes["u"] - single.nodes["u"]).max() < 2e-3 * kw["diameter"]


def _subcycled_thermal_impact(levels, **opts):
    from dataclasses import replace

    model = sphere_impact(diameter=20e-6, res=6, speed=500.0, t_particle=473.0, **opts)
    return replace(
        model,
        options=replace(model.options, subcycle_levels=levels),
        thermal=ThermalOptions(conduction=True),
    )


def test_heat_windows_close_on_their_cycles_and_all_at_the_end():
    """Heat levels reach HEAT_EXTRA_LEVELS above the mechanical ones; level k closes every 2^k
    cycles with the heat of its whole window, every window closes at the run's last step, and
    a stop between heat windows gets the open ones (weights 0 for the closed levels)."""
    from fe_core.solver.subcycling import HEAT_EXTRA_LEVELS, LevelSchedule

    asm = assemble(_subcycled_thermal_impact(1))
    sched = LevelSchedule(1, asm, asm.x0)
    top = sched.heat_max
    assert top == 1 + HEAT_EXTRA_LEVELS >= 2
    n = 1 << top
    for cycle in range(n):  # dt = 1: the weights are cycle counts, exact
        sched.heat_windows(cycle, 1.0, cycle + 1.0, final=False)
        c1 = cycle + 1
        due = max(k for k in range(top + 1) if c1 % (1 << k) == 0)
        assert sched.due_level == due
        assert sched.level_weight[1 : due + 1].tolist() == [2.0**k for k in range(1, due + 1)]
    assert sched.open_heat(float(n), 1.0) is None  # all windows met at 2^top
    # a last step three cycles on closes every window with its own length
    for cycle in range(n, n + 3):
        sched.heat_windows(cycle, 1.0, cycle + 1.0, final=cycle == n + 2)
    assert sched.due_level == top
    assert sched.level_weight[1:].tolist() == [1.0] + [3.0] * (top - 1)
    # three cycles on (cycle counts 2^top + 4, + 5, + 6) levels 1 and 2 closed at + 4, level 1
    # again at + 6: a stop there flushes level 2 (2 cycles) and the higher ones (3 cycles);
    # levels 0 and 1 weigh nothing
    for cycle in range(n + 3, n + 6):
        sched.heat_windows(cycle, 1.0, cycle + 1.0, final=False)
    flush = sched.open_heat(n + 6.0, 1.0)
    assert flush["due_level"] == top
    assert flush["level_weight"].tolist() == [0.0, 0.0, 2.0] + [3.0] * (top - 2)
    assert sched.open_heat(n + 6.0, 1.0) is None
    # heat levels are reassigned only where every heat window meets
    sched.face_level[:] = 99
    sched.assign(np.full(asm.n_elements, 1.0), 1.0, asm.x0, 1.0, 2)
    assert (sched.face_level == 99).all()
    sched.assign(np.full(asm.n_elements, 1.0), 1.0, asm.x0, 1.0, n)
    assert sched.face_level.max() <= top


def test_kinetic_energy_stop_between_heat_windows_conducts_the_open_ones(monkeypatch):
    """A subcycled run stopped by its kinetic energy where the top heat windows are still open
    conducts them before it returns; that heat moves between elements, conserving sum m e."""
    from fe_core.solver.heat_coupling import HeatCoupling

    calls = []
    original = HeatCoupling.flush

    def flush(self, x, st, dt, level_kwargs):
        energy = float((self.asm.elem_mass * st.e_int).sum())
        before = st.temp.copy()
        original(self, x, st, dt, level_kwargs)
        calls.append((energy, float((self.asm.elem_mass * st.e_int).sum()), before, st.temp))

    monkeypatch.setattr(HeatCoupling, "flush", flush)
    r = run(_subcycled_thermal_impact(2, ke_stop_fraction=0.5, history_interval=4))
    assert r.ok and "kinetic energy below" in r.message
    assert r.cycles % 16 != 0  # stopped inside a level-4 heat window
    assert len(calls) == 1
    e0, e1, t_before, t_after = calls[0]
    assert abs(e1 - e0) <= 1e-12 * abs(e0)
    assert np.abs(t_after - t_before).max() > 0.01  # the open windows' heat did move
