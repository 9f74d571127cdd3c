"""The top-level wiring: csrom.api's surrogate and FE entry points, csrom app/bench impact CLI."""

import json
from pathlib import Path

import pytest

from csrom.api import Feedstock, run_fe
from csrom.cli import build_parser, main
from fe_core.errors import InputError

TINY = Path(__file__).parents[1] / "campaign" / "data" / "tiny.toml"


def test_run_fe_adds_a_dr_run_to_the_store(tmp_path):
    q = Feedstock(diameter_um=20.0, velocity_m_s=500.0)
    rows = run_fe(q, outputs=("dr",), campaign=TINY, root=tmp_path)
    assert len(rows) == 1
    row = rows.iloc[0]
    assert row["output"] == "dr" and row["campaign"] == "tiny" and row["resolution"] == 4
    assert row["status"] == "done" and 1.0 < row["dr"] < 3.0
    # a second call finds the run done: no duplicate
    again = run_fe(q, outputs=("dr",), campaign=TINY, root=tmp_path)
    assert list(again["key"]) == list(rows["key"])


def test_run_fe_refuses_unsimulable_queries(tmp_path):
    with pytest.raises(InputError, match="not simulated"):
        run_fe({"morphology": "dodecahedron", "velocity_m_s": 600.0}, campaign=TINY, root=tmp_path)
    with pytest.raises(InputError, match="velocity"):
        run_fe(Feedstock(), outputs=("dr",), campaign=TINY, root=tmp_path)


def test_every_command_is_registered():
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert set(sub.choices) >= {
        "app",
        "bench",
        "demo",
        "simulate",
        "vcr",
        "accuracy-cost",
        "campaign",
        "train",
        "predict",
    }


def test_bench_impact_json_tiny(capsys):
    rc = main(["bench", "impact", "--resolution", "5", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["status"] == "completed"
    assert out["elements"] > 1000 and out["cycles"] > 50
    assert 0 < out["setup_s"] < out["reference_run_s"]
    assert out["ns_per_element_cycle"] > 0
