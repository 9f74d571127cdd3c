"""A real (truncated, coarse) Vcr task end to end: the search's outcome is recorded as it is."""

from __future__ import annotations

import pytest

from csrom.campaign.execute import run_task
from csrom.campaign.tasks import Task
from csrom.feedstock import Feedstock


@pytest.mark.slow
def test_real_vcr_task_without_bonding_is_failed_with_the_search_message():
    fid = {
        "resolution": 4,
        "end_time_ns": 10.0,
        "vcr": {"mode": "bisect", "step": 100.0, "start": 300.0, "v_max": 500.0},
    }
    rec = run_task(Task("vcr", Feedstock(diameter_um=20.0), fid, "t").payload(hint=400.0))
    # 10 ns is far too short to bond: the search ends without Vcr, which is not data
    assert rec["status"] == "failed" and rec["outputs"] is None
    assert rec["error"].startswith("vcr search: no bonding up to 500")
    vs = [v["velocity_m_s"] for v in rec["detail"]["velocities"]]
    assert vs == [300.0, 400.0, 500.0] and rec["detail"]["hint_m_s"] == 400.0
