"""The Dask backend against a LocalCluster: one tiny real FE task."""

from __future__ import annotations

import pytest

from csrom.campaign.results import load_results
from csrom.campaign.runner import run_campaign
from csrom.campaign.spec import load_spec, spec_from_dict

from .helpers import TINY

distributed = pytest.importorskip("distributed")


def test_dask_local_cluster_one_task(tmp_path):
    spec = load_spec(TINY)
    one = {
        "name": "tiny_dask",
        "fidelity": {"resolution": 4, "end_time_ns": 4.0},
        "outputs": {
            "dr": {
                "method": "sobol",
                "n": 1,
                "seed": 3,
                "ranges": {"diameter_um": [19.0, 21.0], "velocity_m_s": [450.0, 550.0]},
            }
        },
    }
    spec = spec_from_dict(one)
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        out = run_campaign(spec, root=tmp_path, scheduler=cluster.scheduler_address, progress=False)
    assert out["done"] == 1 and out["failed"] == 0 and out["backend"].startswith("dask")
    df = load_results(tmp_path)
    assert len(df) == 1 and df["dr"].iloc[0] > 1.0
