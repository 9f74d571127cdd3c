"""Unit tests of csrom.dashboard (no Streamlit)."""

from __future__ import annotations

import json
import sys
import time

import numpy as np
import pandas as pd
import pytest

from csrom.dashboard import accuracy, config, data, jobs, launch, plots, quality, query, runs
from csrom.dashboard.fe_job import app_spec, training_resolution
from csrom.dashboard.models import answer, load_set, sweep_range


def test_parse_form_defaults_and_hidden_fields():
    q, err = query.parse_form({})
    assert err is None and q["diameter_um"] == 40.0 and q["particle_material"] == "pure_aluminium"
    q, _ = query.parse_form({"aspect_ratio": 3.0, "orientation_deg": 40.0})  # sphere hides both
    assert q["aspect_ratio"] == 1.0 and q["orientation_deg"] == 0.0
    q, _ = query.parse_form({"morphology": "ellipsoid", "aspect_ratio": 2, "orientation_deg": 30})
    assert (q["aspect_ratio"], q["orientation_deg"]) == (2.0, 30.0)


@pytest.mark.parametrize(
    ("form", "text"),
    [
        ({"diameter_um": 0.0}, "Diameter (um): 0 is not allowed: a number in (0, 500] um"),
        ({"impact_angle_deg": 120.0}, "Impact angle (deg, 90 = normal): 120 is not allowed"),
        ({"particle_material": "unobtainium"}, "Particle material: unobtainium is not allowed"),
        ({"morphology": "ellipsoid", "aspect_ratio": 9.0}, "Aspect ratio"),
    ],
)
def test_parse_form_errors_are_plain(form, text):
    q, err = query.parse_form(form)
    assert q is None and text in err and "Traceback" not in err


def test_plain_reason_and_badge():
    r = "Vcr: diameter_um = 120 um is outside the training range 10-80 um for pure_aluminium on x"
    assert query.plain_reason(r) == (
        "Vcr: diameter 120 um is outside the training range 10-80 um for pure aluminium on x"
    )
    ok = query.badge({"needs_fe": False})
    assert ok["kind"] == "surrogate" and ok["title"].startswith("Surrogate answer")
    fe = query.badge(
        {
            "needs_fe": True,
            "reasons": [r],
            "fe_scene": {"commands": ["csrom vcr"], "fe_supported": False},
        }
    )
    assert fe["kind"] == "fe" and fe["title"].startswith("FE run needed")
    assert fe["commands"] == ["csrom vcr"] and not fe["fe_supported"]


def test_answer_text_handles_missing_predictions():
    t = query.answer_text({"vcr_m_s": 612.4, "vcr_lo_m_s": 590.0, "vcr_hi_m_s": 634.9, "dr": None})
    assert t["vcr"] == "612 m/s" and t["vcr_interval"] == "95 %: 590 to 635"
    assert t["dr"] == "no prediction" and t["dr_interval"] == "" and t["p_bond"] == "no prediction"


def test_answer_speed_and_sweeps(shared_store):
    sset = load_set(config.models_dir())
    q, _ = query.parse_form({"diameter_um": 40.0})
    answer(q, sset)
    t0 = time.perf_counter()
    for _ in range(20):
        ans = answer(q, sset)
    assert (time.perf_counter() - t0) / 20 < 0.2
    assert not ans["needs_fe"] and ans["vcr_lo_m_s"] < ans["vcr_m_s"] < ans["vcr_hi_m_s"]
    c = plots.vcr_vs_diameter(q, sset)
    assert len(c) == plots.N and (c["lo"] <= c["y"]).all() and (c["y"] <= c["hi"]).all()
    assert c["y"].iloc[0] > c["y"].iloc[-1]  # Vcr falls with diameter (the stand-in truth)
    d = plots.dr_vs_velocity(q, sset)
    assert d["y"].is_monotonic_increasing and d["x"].min() < 650 < d["x"].max()
    w = plots.deposition_window(q, sset, ans)
    assert w["p_bond"].iloc[0] < 0.01 and w["p_bond"].iloc[-1] > 0.99
    assert plots.deposition_window(q, sset, {"vcr_lo_m_s": None}).empty
    far = dict(q, diameter_um=200.0)
    c = plots.vcr_vs_diameter(far, sset)
    assert c["x"].max() >= 200 and c["needs_fe"].iloc[-1] and not c["needs_fe"].iloc[len(c) // 4]
    lo, hi = sweep_range(sset, "dr", ("a", "b", "c"), "velocity_m_s", 50.0, (300, 1000), (1, 3000))
    assert lo >= 1 and hi > 1000


def test_training_points_and_store_table(shared_store):
    df, msg = data.load_store(shared_store)
    assert msg is None and list(df.columns[:3]) == ["output", "status", "particle_material"]
    q, _ = query.parse_form({})
    assert len(plots.training_points(df, q, "vcr")) == 12
    assert len(plots.training_points(df, q, "dr")) == 16
    other = dict(q, particle_material="ofhc_copper")
    assert plots.training_points(df, other, "vcr").empty
    sub = data.filter_frame(df, outputs=["dr"], ranges={"velocity_m_s": (500, 1000)})
    assert (sub["output"] == "dr").all() and (sub["velocity_m_s"] >= 500).all()
    vcr_only = data.filter_frame(df, ranges={"velocity_m_s": (500, 1000)})
    assert (vcr_only["output"] == "vcr").sum() == 12  # NaN velocity passes a range filter
    tab = data.counts(df)
    assert tab["total"].sum() == 28 and set(tab["done"]) == {12, 16}
    back = pd.read_csv(pd.io.common.BytesIO(data.to_csv(sub)))
    assert len(back) == len(sub)
    assert data.range_of(df, "velocity_m_s")[0] >= 300 and data.range_of(df, "nope") is None


def test_store_messages(tmp_path):
    df, msg = data.load_store(tmp_path / "none")
    assert df.empty and "No training store" in msg
    (tmp_path / "empty").mkdir()
    df, msg = data.load_store(tmp_path / "empty")
    assert df.empty and "no runs yet" in msg
    assert data.counts(df).empty


def test_quality_tables(shared_store):
    folder = config.models_dir()
    cards = quality.cards(folder)
    assert set(cards) == {"vcr", "dr"}
    rep = quality.report(folder)
    tab = quality.metrics_table(rep, cards)
    assert set(tab["output"]) == {"vcr", "dr"} and tab["coverage_95"].between(0, 1).all()
    assert quality.metrics_table(None, cards).shape == tab.shape  # from the cards' cv block
    dom = quality.domain_table(cards)
    row = dom[(dom["output"] == "vcr") & (dom["input"] == "diameter_um")].iloc[0]
    assert row["varied"] and 10 <= row["low"] < row["high"] <= 80 and row["resolution"] == 8
    assert quality.parity_png(folder, "vcr") is not None
    assert len(quality.card_summary(cards)) == 2
    assert "calibrated" in quality.coverage_verdict(0.95)
    assert "over-confident" in quality.coverage_verdict(0.5)


def test_accuracy_cost(tmp_path):
    data_, msg = accuracy.load(tmp_path / "missing.json")
    assert data_ is None and "csrom accuracy-cost" in msg
    (tmp_path / "a.json").write_text(json.dumps({"levels": "x"}))
    assert "no 'levels' list" in accuracy.load(tmp_path / "a.json")[1]
    lv = [
        {"resolution": 8, "dr_diff_from_finest": -0.1, "wall_s_dr_run": 3.0, "wall_s_vcr": None},
        {
            "resolution": 16,
            "dr_diff_from_finest": 0.0,
            "wall_s_dr_run": 20.0,
            "vcr_diff_from_finest_m_s": 0.0,
            "wall_s_vcr": 200.0,
        },
    ]
    long = accuracy.error_vs_time({"levels": lv})
    assert len(long) == 3 and long["abs_error"].min() >= 0
    assert list(accuracy.table({"levels": lv}).columns[:1]) == ["resolution"]
    accuracy.chart(long).to_dict()


def test_jobs_status_progress_and_nearest(tmp_path):
    folder = tmp_path / "runs" / "20250101-000000-abcdef"
    folder.mkdir(parents=True)
    q, _ = query.parse_form({"diameter_um": 30.0})
    jobs.write_json(folder / jobs.JOB_FILE, {"id": folder.name, "query": q, "outputs": ["dr"]})
    (folder / "pid").write_text("999999999")
    jobs.write_json(folder / jobs.STATUS_FILE, {"state": "running", "message": "x"})
    st = jobs.status(folder)
    assert st["state"] == "failed" and "stopped unexpectedly" in st["message"]  # dead worker
    png = folder / "fe_00_v600" / "section_peeq.png"
    png.parent.mkdir()
    png.write_bytes(b"png")
    sec = {"png": str(png), "feedstock": dict(q, velocity_m_s=600.0)}
    jobs.write_json(folder / jobs.STATUS_FILE, {"state": "done", "message": "finished"})
    jobs.write_json(folder / jobs.RESULT_FILE, {"fe": [], "sections": [sec]})
    near = jobs.nearest_section(dict(q, diameter_um=32.0), tmp_path / "runs")
    assert near["png"] == str(png) and near["distance"] > 0
    assert jobs.nearest_section(dict(q, particle_material="ofhc_copper"), tmp_path / "runs") is None
    assert jobs.list_jobs(tmp_path / "nope") == []
    rows = runs.job_rows(jobs.list_jobs(tmp_path / "runs"))
    assert rows[0]["state"] == "done" and "30 um" in rows[0]["query"]
    frac, text = jobs.progress_text(
        {
            "state": "running",
            "stage": "deformation run",
            "analysis": "impact",
            "fraction": 0.5,
            "velocity_m_s": 650.0,
        }
    )
    assert frac == 0.5 and "impact analysis at 650 m/s, 50 %" in text


def test_comparison_table():
    st = {
        "result": {
            "old_answer": {"vcr_m_s": 700.0, "dr": 1.4},
            "fe": [
                {
                    "output": "vcr",
                    "status": "done",
                    "vcr_m_s": 725.0,
                    "resolution": 8,
                    "wall_s": 12.0,
                },
                {"output": "dr", "status": "failed", "resolution": 8},
            ],
        }
    }
    tab = runs.comparison(st, {"vcr_m_s": 722.0, "dr": None})
    assert (
        tab.iloc[0].to_dict()["FE"] == "725 m/s"
        and tab.iloc[0]["surrogate after refit"] == "722 m/s"
    )
    assert tab.iloc[1]["FE"] == "failed" and tab.iloc[1]["surrogate before"] == "1.400"
    assert runs.fe_support(dict(query.parse_form({})[0], oxide_thickness_um=0.5))[0] is False


def test_app_spec_uses_card_resolution_and_campaign(tmp_path):
    models = tmp_path / "models"
    models.mkdir()
    (models / "card_dr.json").write_text(json.dumps({"resolution": 12, "campaigns": ["c1"]}))
    camp = tmp_path / "data" / "campaigns"
    camp.mkdir(parents=True)
    (camp / "c1.toml").write_text(
        'name = "c1"\n[fidelity]\nresolution = 6\n[fidelity.vcr]\nstep = 10.0\n'
        '[outputs.dr]\nmethod = "sobol"\nn = 2\nseed = 1\n'
        "[outputs.dr.ranges]\nvelocity_m_s = [300.0, 900.0]\n"
    )
    spec = app_spec(tmp_path / "data", models, "dr")
    assert spec.name == "dashboard" and spec.fidelity.resolution == 12
    assert spec.fidelity.vcr_step == 10.0
    assert training_resolution(models, "vcr") == (None, [])
    assert app_spec(tmp_path / "none", tmp_path / "none", "vcr").fidelity.resolution == 8


def test_config_env(monkeypatch, tmp_path):
    monkeypatch.setenv("CSROM_DATA", str(tmp_path))
    monkeypatch.delenv("CSROM_MODELS", raising=False)
    monkeypatch.delenv("CSROM_APP_RUNS", raising=False)
    monkeypatch.delenv("CSROM_ACCURACY_COST", raising=False)
    assert config.models_dir() == tmp_path / "models" and not config.have_models()
    assert config.app_runs_dir() == tmp_path / "app_runs"
    monkeypatch.setenv("CSROM_MODELS", str(tmp_path / "m"))
    assert config.models_dir() == tmp_path / "m"
    assert "csrom train" in config.NO_MODELS


def test_launch_command(monkeypatch):
    cmd = launch.command(8600, headless=True)
    assert cmd[:4] == [sys.executable, "-m", "streamlit", "run"] and cmd[4].endswith("Home.py")
    joined = " ".join(cmd)
    assert "--server.port 8600" in joined and "--server.headless true" in joined
    assert "--browser.gatherUsageStats false" in joined
    assert "--server.headless false" in " ".join(launch.command(8501, headless=False))
    monkeypatch.setattr(sys, "stdin", open("/dev/null"))  # not a tty: headless
    assert "--server.headless true" in " ".join(launch.command())
    assert launch.run_app(port=0) == 2 and launch.run_app(port=True) == 2
    called = {}
    monkeypatch.setattr(launch.subprocess, "call", lambda c: called.setdefault("cmd", c) and 0)
    assert launch.main(["--port", "8555", "--headless"]) == 0
    assert "8555" in called["cmd"]


def test_sweep_keeps_other_fields(shared_store):
    from csrom.dashboard.models import sweep

    sset = load_set(config.models_dir())
    q, _ = query.parse_form({"particle_temperature_K": 400.0})
    df = sweep(q, sset, "velocity_m_s", np.array([400.0, 800.0]))
    assert (df["particle_temperature_K"] == 400.0).all() and list(df["velocity_m_s"]) == [400, 800]
