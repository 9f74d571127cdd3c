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
    # measured (R/6): max 5.0 K, rms 0.94 K in the heated elements, peaks 1.0 K apart (558 K);
    # 4.8 / 0.95 / 1.2 K with conduction on the mechanical levels; level weights of 1 instead of
    # the window over the step give 66 / 12.9 / 44 K
    assert np.abs(t1 - t0).max() < 8.0
    assert np.sqrt(np.mean((t1 - t0)[hot] ** 2)) < 1.5
    assert abs(t1.max() - t0.max()) < 2.0
    assert np.abs(sub.nodes["u"] - single.nodes["u"]).max() < 2e-3 * kw["diameter"]
