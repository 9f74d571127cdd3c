"""Hard cases stay numerically stable (issue: fe_core solver).

Each case either runs to its end time with no NaN, no undetected inversion (the engine checks
every corner Jacobian at the end) and an energy-balance error below 5 %, or, where a Lagrangian
mesh at this resolution truly cannot follow it, a guard stops it and the test asserts exactly
which guard and that its message says what, where and when. The guarded cases are open work
(docs/verification.md). Every case also runs with element subcycling (``subcycle_levels=2``),
which must keep all of this.
"""

import pytest

from fe_core.solver.explicit import run
from tests.fe.impact_models import cube_on_edge, sphere_impact

RUNS_TO_THE_END = {
    "coarse_8_per_radius": lambda **o: sphere_impact(res=8, speed=600.0, t_particle=473.0, **o),
    "oblique_60_full_model": lambda **o: sphere_impact(
        res=6, speed=600.0, angle=60.0, part="full", **o
    ),
    "cube_on_edge": lambda **o: cube_on_edge(n=6, speed=600.0, **o),
}

# Case -> (model, the guard that stops it, the body it names).
STOPPED_BY_A_GUARD = {
    # The jet at the contact edge folds an element: pure Lagrangian limit (no erosion or ALE).
    "sphere_1200_m_s": (lambda **o: sphere_impact(res=8, speed=1200.0, **o), "inverted",
                        "particle"),
    # The particle melts at the interface (T > 916 K): no shear stiffness is left against
    # hourglass modes, and hourglass work passes 10 % of the energy in the system.
    "particle_900_K": (lambda **o: sphere_impact(res=8, speed=600.0, t_particle=900.0, **o),
                       "hourglass", "particle"),
}


@pytest.mark.parametrize("levels", [0, 2])
@pytest.mark.parametrize("name", list(RUNS_TO_THE_END))
def test_hard_case_runs_to_the_end(name, levels):
    res = run(RUNS_TO_THE_END[name](subcycle_levels=levels))
    assert res.ok, res.message
    h = res.history
    assert res.time >= res.history["time"].iloc[-1] > 0.0
    assert h["balance_error"].abs().max() < 0.05
    assert h[["kinetic", "internal", "hourglass"]].notna().all().all()
    assert h["hourglass"].iloc[-1] < 0.10 * h["internal"].iloc[-1]
    # The particle gave its kinetic energy to the deformation (a real impact happened).
    assert h["kinetic"].iloc[-1] < 0.5 * h["kinetic"].iloc[0]
    if levels:
        assert res.stats["element_update_fraction"] < 1.0  # subcycling did take part


@pytest.mark.parametrize("levels", [0, 2])
@pytest.mark.parametrize("name", list(STOPPED_BY_A_GUARD))
def test_hard_case_stops_on_a_named_guard(name, levels):
    build, guard, body = STOPPED_BY_A_GUARD[name]
    res = run(build(subcycle_levels=levels))
    assert res.status == "failed"
    assert res.failure["guard"] == guard, res.message
    assert res.failure["body"] == body
    assert res.message.startswith(f"{guard} guard:")
    assert "t = " in res.message and f"body {body}" in res.message
    # It stopped at the guard, not after producing garbage.
    assert res.history[["kinetic", "internal"]].notna().all().all()
