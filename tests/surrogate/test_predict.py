"""predict / predict_one: columns, vectorised == per-row, trust reasons, p_bond, errors."""

import json
import warnings

import numpy as np
import pandas as pd
import pytest

from csrom.feedstock import Feedstock
from csrom.surrogate.model_set import SurrogateSet
from csrom.surrogate.predict import COLUMNS, predict, predict_one
from csrom.surrogate.trust import TrustTolerance
from fe_core.errors import InputError


def test_columns_and_values(sset, inside):
    df = predict([inside, Feedstock(**inside)], sset)
    assert list(df.columns[: len(COLUMNS)]) == list(COLUMNS)
    assert len(df) == 2 and "diameter_um" in df
    r = df.iloc[0]
    assert r.vcr_lo_m_s < r.vcr_m_s < r.vcr_hi_m_s and r.dr_lo < r.dr < r.dr_hi
    assert not r.needs_fe and r.reasons == [] and r.fe_scene is None
    assert 0.0 <= r.p_bond <= 1.0
    assert r.v_over_vcr == pytest.approx(650.0 / r.vcr_m_s)


def test_p_bond_is_gaussian_in_velocity(sset, inside):
    from scipy.stats import norm

    r = predict_one(inside, sset)
    v = r["vcr_m_s"]
    for dv in (-30.0, 0.0, 30.0):
        p = predict_one(dict(inside, velocity_m_s=v + dv), sset)["p_bond"]
        assert p == pytest.approx(norm.cdf(dv / r["vcr_std_m_s"]), abs=1e-9)
    no_v = predict_one(dict(inside, velocity_m_s=None), sset)
    assert no_v["p_bond"] is None and no_v["dr"] is None and no_v["vcr_m_s"] is not None


def test_vectorised_equals_per_row(sset, inside):
    rng = np.random.default_rng(0)
    n = 60
    df = pd.DataFrame(
        {
            "diameter_um": rng.uniform(5, 100, n),
            "particle_temperature_K": np.where(
                rng.random(n) < 0.5, inside["particle_temperature_K"], 400.0
            ),
            "velocity_m_s": np.where(rng.random(n) < 0.2, np.nan, rng.uniform(250, 1100, n)),
            "morphology": rng.choice(["sphere", "ellipsoid"], n, p=[0.8, 0.2]),
        }
    )
    batch = predict(df, sset)
    for i in range(n):
        q = {k: v for k, v in df.iloc[i].to_dict().items()}
        if q["velocity_m_s"] != q["velocity_m_s"]:
            q["velocity_m_s"] = None
        one = predict_one(q, sset)
        for c in ("vcr_m_s", "vcr_std_m_s", "dr", "dr_hi", "p_bond"):
            b = batch[c].iloc[i]
            assert (one[c] is None and np.isnan(b)) or one[c] == pytest.approx(b, rel=1e-9)
        assert one["needs_fe"] == batch.needs_fe.iloc[i]
        assert one["reasons"] == batch.reasons.iloc[i]


def test_out_of_box_names_field_value_and_box(sset, inside):
    r = predict_one(dict(inside, diameter_um=120.0), sset)
    assert r["needs_fe"]
    text = " ".join(r["reasons"])
    assert "diameter_um = 120 um" in text and "outside the training range" in text
    assert r["vcr_m_s"] is not None  # extrapolated, flagged
    assert r["fe_scene"]["feedstock"]["diameter_um"] == 120.0
    assert r["fe_scene"]["resolution"] == 12
    assert any(c.startswith("csrom vcr --diameter 120") for c in r["fe_scene"]["commands"])


def test_constant_input_off_training_value_gives_nan(sset, inside):
    r = predict_one(dict(inside, impact_angle_deg=60.0), sset)
    assert r["needs_fe"] and r["vcr_m_s"] is None and r["dr"] is None
    assert any(
        "impact_angle_deg = 60 deg differs from the only trained value 90" in s
        for s in r["reasons"]
    )


def test_high_std_reason(sset, inside):
    tol = TrustTolerance(vcr_std_m_s=1e-6, dr_std=1e-9)
    r = predict_one(inside, sset, tolerance=tol)
    assert r["needs_fe"]
    assert any("Vcr: predictive std" in s and "above the tolerance" in s for s in r["reasons"])
    assert any(s.startswith("DR: predictive std") for s in r["reasons"])
    with pytest.raises(InputError):
        TrustTolerance(vcr_std_m_s=-1.0)


def test_unknown_category_and_unsupported_feature(sset, inside):
    r = predict_one(dict(inside, particle_material="ofhc_copper"), sset)
    assert r["needs_fe"] and r["vcr_m_s"] is None
    assert any("no surrogate for ofhc_copper on pure_aluminium, sphere" in s for s in r["reasons"])
    assert r["fe_scene"]["fe_supported"]
    e = predict_one(dict(inside, morphology="ellipsoid"), sset)
    assert e["needs_fe"] and e["vcr_m_s"] is None and not e["fe_scene"]["fe_supported"]
    assert "morphology 'ellipsoid' is not simulated by fe_core yet" in e["reasons"][0]
    o = predict_one(dict(inside, oxide_thickness_um=0.5), sset)
    assert o["needs_fe"] and "oxide shell of 0.5 um" in o["reasons"][0] and o["vcr_m_s"] is None
    assert o["fe_scene"]["commands"] == []


def _triangle_results():
    rows = []
    for d, t in [(10, 293), (80, 293), (10, 600), (45, 293), (10, 450), (30, 350), (20, 400)]:
        rows.append(
            dict(
                Feedstock(diameter_um=d, particle_temperature_K=t).to_dict(),
                output="vcr",
                vcr_m_s=900.0 - 2.0 * d - 0.4 * t,
                dr=np.nan,
                resolution=12,
            )
        )
    return pd.DataFrame(rows)


def test_out_of_hull_inside_box():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = SurrogateSet(outputs=("vcr",), n_restarts_optimizer=0).fit(_triangle_results())
    assert s.hulls_["vcr"][("pure_aluminium", "pure_aluminium", "sphere")].method == "delaunay"
    tol = TrustTolerance(vcr_std_m_s=1e6)
    inside = predict_one({"diameter_um": 20.0, "particle_temperature_K": 320.0}, s, tol)
    assert inside["needs_fe"] is False, inside["reasons"]
    r = predict_one({"diameter_um": 75.0, "particle_temperature_K": 590.0}, s, tol)
    assert r["needs_fe"] and "outside the convex hull" in r["reasons"][0]
    assert (
        predict_one(
            {"diameter_um": 75.0, "particle_temperature_K": 590.0},
            s,
            TrustTolerance(vcr_std_m_s=1e6, hull=False),
        )["needs_fe"]
        is False
    )
    # training points themselves are inside
    res = predict(_triangle_results()[["diameter_um", "particle_temperature_K"]], s, tol)
    assert not res.needs_fe.any()


def test_predict_one_is_json_ready(sset, inside):
    out = predict_one(dict(inside, diameter_um=150.0, velocity_m_s=2000.0), sset)
    json.loads(json.dumps(out, allow_nan=False))


@pytest.mark.parametrize(
    ("query", "where", "field"),
    [
        ([{"diameter_um": 30.0}, {"diameter_um": -2.0}], "query[1]", "diameter_um"),
        (pd.DataFrame({"diameter_um": [30.0, 20.0, 700.0]}), "query[2]", "diameter_um"),
        (
            pd.DataFrame({"diameter_um": [30.0], "particle_temperature_K": [2000.0]}),
            "query[0]",
            "particle_temperature_K",
        ),
        (pd.DataFrame({"diamter_um": [30.0]}), "predict", "queries"),
        ({"diameter_um": "big"}, "query[0]", "diameter_um"),
        ({"velocity": 3.0}, "query[0]", "velocity"),
        ("40 um", "predict", "queries"),
    ],
)
def test_bad_queries_name_the_row(sset, query, where, field):
    with pytest.raises(InputError) as e:
        predict(query, sset)
    assert e.value.where == where and e.value.field == field


def test_missing_models_folder(tmp_path):
    with pytest.raises(InputError) as e:
        predict({"diameter_um": 30.0}, tmp_path / "nothing")
    assert "csrom train" in str(e.value)


def test_batch_fe_scene_is_a_lazy_mapping_equal_to_the_single_answer(sset, inside):
    """Batch rows carry FEScene mappings (built on access); predict_one gives the same scene
    as a plain, JSON-ready dict."""
    from collections.abc import Mapping

    from csrom.surrogate.predict import FEScene

    qs = [dict(inside, diameter_um=120.0), dict(inside, diameter_um=130.0, velocity_m_s=None)]
    batch = predict(qs, sset)
    for i, q in enumerate(qs):
        lazy = batch.fe_scene.iloc[i]
        assert isinstance(lazy, FEScene) and isinstance(lazy, Mapping)
        assert lazy._dict is None  # nothing built until read
        one = predict_one(q, sset)["fe_scene"]
        assert type(one) is dict and json.loads(json.dumps(one)) == one
        assert dict(lazy) == one and lazy == one and lazy.to_dict() == one
        assert set(lazy) == {"feedstock", "outputs", "resolution", "fe_supported", "commands"}
    assert batch.fe_scene.iloc[1]["feedstock"]["velocity_m_s"] is None
    assert all(c.startswith("csrom vcr") for c in batch.fe_scene.iloc[1]["commands"])
