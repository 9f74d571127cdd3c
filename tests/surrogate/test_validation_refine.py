"""Cross-validation report, files beside the model, refinement points."""

import json

import numpy as np
import pytest

from csrom.feedstock import Feedstock
from csrom.surrogate.refine import select_refinement_points
from csrom.surrogate.validation import cross_validate, format_report, summary, write_report
from fe_core.errors import InputError


@pytest.fixture(scope="module")
def report(sset):
    return cross_validate(sset, seed=0)


def test_report_keys_and_quality(report):
    from csrom.surrogate.outputs import OUTPUTS

    assert set(report) == set(OUTPUTS)
    for out, rep in report.items():
        for key in ("rmse", "q2", "coverage_95", "coverage_95_total", "method", "n", "points"):
            assert key in rep
        assert rep["method"] == "leave-one-out"  # 16 and 24 points < 30
        assert rep["q2"] > 0.9, (out, rep["q2"])
        assert 0.5 <= rep["coverage_95"] <= rep["coverage_95_total"] <= 1.0
    assert report["vcr"]["rmse"] < 15.0
    # the bracket term widens the Vcr interval: half-width >= 1.96 * 25 / sqrt(12)
    assert report["vcr"]["mean_half_width_total"] >= 1.96 * 25.0 / 12**0.5


def test_report_files_and_text(report, tmp_path):
    paths = write_report(report, tmp_path)
    assert (tmp_path / "parity_vcr.png").stat().st_size > 1000
    assert json.loads((tmp_path / "report.json").read_text())["dr"]["n"] == 24
    assert "points" not in summary(report)["vcr"]
    text = format_report(report)
    assert "leave-one-out" in text and "vcr" in text and set(paths) >= {"report", "parity_dr"}


def test_refinement_points_spread_in_domain(sset):
    dom = {"diameter_um": (10.0, 120.0), "particle_temperature_K": (293.0, 600.0)}
    pts = select_refinement_points(sset, "vcr", dom, 4, seed=1)
    assert len(pts) == 4 and all(isinstance(p, Feedstock) for p in pts)
    d = np.array([p.diameter_um for p in pts])
    assert np.all((d >= 10) & (d <= 120)) and all(p.velocity_m_s is None for p in pts)
    assert np.mean(d > 80) >= 0.5  # the unexplored part of the box first
    xy = np.array([[p.diameter_um / 110, p.particle_temperature_K / 307] for p in pts])
    gaps = [np.linalg.norm(xy[i] - xy[j]) for i in range(4) for j in range(i)]
    assert min(gaps) > 0.05  # spread out, not piled at one maximum
    assert pts == select_refinement_points(sset, "vcr", dom, 4, seed=1)


def test_refinement_without_model_and_errors(sset):
    pts = select_refinement_points(
        sset, "dr", {"particle_material": "ofhc_copper", "velocity_m_s": (300.0, 900.0)}, 3
    )
    assert all(p.particle_material == "ofhc_copper" and p.velocity_m_s for p in pts)
    with pytest.raises(InputError):
        select_refinement_points(sset, "dr", {"diameter_um": (10.0, 80.0)}, 2)  # no velocity
    with pytest.raises(InputError):
        select_refinement_points(sset, "vcr", {"diameter_um": (80.0, 10.0)}, 2)
    with pytest.raises(InputError):
        select_refinement_points(sset, "vcr", {"diameter_um": (10.0, 80.0)}, 0)
