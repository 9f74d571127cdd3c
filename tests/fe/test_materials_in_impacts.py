"""Materials are data: dissimilar pairs and the optional shear damage model in real impacts."""

import dataclasses

import numpy as np

from fe_core.materials.library import ofhc_copper, steel_4340
from fe_core.solver.explicit import run
from fe_core.solver.model import Body
from tests.fe.impact_models import sphere_impact


def test_copper_particle_on_steel_substrate():
    model = sphere_impact(res=6, speed=500.0, particle=ofhc_copper())
    sub = model.bodies[1]
    model = dataclasses.replace(
        model, bodies=(model.bodies[0], Body(sub.name, sub.mesh, steel_4340(), sub.velocity,
                                             sub.temperature)))
    res = run(model).raise_for_status()
    h = res.history
    assert h["balance_error"].abs().max() < 0.02
    pe_particle = res.elements["peeq"][res.body_elements("particle")].max()
    pe_substrate = res.elements["peeq"][res.body_elements("substrate")].max()
    # The soft particle flattens on the hard substrate, not the other way round.
    assert pe_particle > 0.5
    assert pe_substrate < 0.5 * pe_particle


def test_shear_damage_only_when_asked():
    off = run(sphere_impact(res=8, speed=600.0, t_particle=473.0)).raise_for_status()
    m = sphere_impact(res=8, speed=600.0, t_particle=473.0)
    p = m.bodies[0]
    m = dataclasses.replace(m, bodies=(dataclasses.replace(p, damage=True), m.bodies[1]))
    on = run(m).raise_for_status()
    part = on.body_elements("particle")
    assert np.all(off.elements["omega"] == 0.0) and np.all(off.elements["sdeg"] == 0.0)
    # Damage is evaluated in the particle only (the substrate did not ask for it).
    assert np.all(on.elements["omega"][on.body_elements("substrate")] == 0.0)
    omega = on.elements["omega"][part]
    assert omega.max() > 0.1
    assert np.all((on.elements["sdeg"][part] >= 0.0) & (on.elements["sdeg"][part] <= 0.99))


def test_fixed_damage_length_scales_sdeg_exactly():
    """With ShearDamage.characteristic_length set, dD = L d(eps_p) / u_f uses that L instead of
    each element's V / A_max: doubling L doubles SDEG (u_f so large that D never softens the
    stress, so both runs follow the same path), and the pattern differs from the element-length
    one (whose L varies with element shape and compression)."""

    def sdeg(length):
        m = sphere_impact(res=6, speed=600.0, t_particle=473.0)
        p = m.bodies[0]
        dmg = p.material.shear_damage.with_(displacement_at_failure=1.0,
                                            characteristic_length=length)
        p = dataclasses.replace(p, material=p.material.with_(shear_damage=dmg), damage=True)
        res = run(dataclasses.replace(m, bodies=(p, m.bodies[1]))).raise_for_status()
        return res.elements["sdeg"][res.body_elements("particle")]

    d1, d2, d_el = sdeg(1e-6), sdeg(2e-6), sdeg(0.0)
    hit = d1 > 0
    assert hit.sum() > 10
    np.testing.assert_allclose(d2[hit], 2.0 * d1[hit], rtol=2e-3)  # D ~ 1e-7 barely softens
    ratio = d_el[hit] / d1[hit]
    assert ratio.max() > 1.2 * ratio.min()
