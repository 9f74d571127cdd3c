"""campaign refine: picks spread in the design domain, runs them under the campaign, retrains."""

from __future__ import annotations

import json

import pytest

from csrom.campaign import execute, runner
from csrom.campaign.refine import design_domain, refine_campaign
from csrom.campaign.results import load_results
from csrom.campaign.spec import spec_from_dict
from csrom.cli import main
from fe_core.errors import InputError

from .helpers import fake_dr, fake_vcr, spec_dict


@pytest.fixture
def fake_fe(monkeypatch):
    monkeypatch.setattr(execute, "_run_dr", fake_dr)
    monkeypatch.setattr(execute, "_run_vcr", fake_vcr)


def test_design_domain_is_the_campaign_box():
    spec = spec_from_dict(spec_dict())
    dom = design_domain(spec, "dr")
    assert dom["diameter_um"] == (10.0, 80.0) and dom["velocity_m_s"] == (300.0, 1000.0)
    assert dom["particle_temperature_K"] == 473.0


def test_refine_adds_points_inside_the_domain_and_retrains(tmp_path, fake_fe):
    spec = spec_from_dict(spec_dict())
    runner.run_campaign(spec, root=tmp_path, workers=0, progress=False)
    before = load_results(tmp_path)
    out = refine_campaign(spec, add=2, root=tmp_path, outputs=("dr",), workers=0, progress=False)
    after = load_results(tmp_path)
    assert len(after) == len(before) + 2
    new = after[~after["key"].isin(before["key"])]
    assert (new["output"] == "dr").all() and (new["campaign"] == "unit").all()
    assert new["diameter_um"].between(10.0, 80.0).all()
    assert new["velocity_m_s"].between(300.0, 1000.0).all()
    assert out["outputs"]["dr"]["done"] == 2
    assert (tmp_path / "models" / "surrogates.joblib").exists()
    assert (tmp_path / "models" / "report.json").exists()


def test_refine_cli_and_errors(tmp_path, fake_fe, capsys, monkeypatch):
    spec_file = tmp_path / "unit.toml"
    import tomllib  # noqa: F401 - the campaign reader

    lines = [
        'name = "unit"',
        "[fidelity]",
        "resolution = 4",
        "[fixed]",
        'particle_material = "pure_aluminium"',
        "[outputs.dr]",
        'method = "lhs"',
        "n = 5",
        "seed = 2",
        "[outputs.dr.ranges]",
        "diameter_um = [10.0, 80.0]",
        "velocity_m_s = [300.0, 1000.0]",
        "[outputs.dr.fixed]",
        "particle_temperature_K = 473.0",
    ]
    spec_file.write_text("\n".join(lines) + "\n")
    root = tmp_path / "store"
    with pytest.raises(InputError, match="manifest"):
        refine_campaign(spec_file, add=1, root=root)
    runner.run_campaign(spec_file, root=root, workers=0, progress=False)
    rc = main(
        [
            "campaign",
            "refine",
            str(spec_file),
            "--root",
            str(root),
            "--add",
            "1",
            "--workers",
            "0",
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["outputs"]["dr"]["done"] == 1
    assert main(["campaign", "refine", str(spec_file), "--root", str(root), "--add", "0"]) == 2
