"""The Run FE now page's estimate (measured cost of the fidelity) and queue."""

from __future__ import annotations

import time
import uuid

import pandas as pd

from csrom.dashboard import access, config, jobs, runs

from .test_pages import page


def frame(rows: list[tuple]) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=["output", "resolution", "wall_s", "status"])


STORE = frame(
    [("dr", 8, 1.0, "done"), ("dr", 8, 2.0, "done"), ("dr", 8, 4.0, "done")]
    + [("dr", 8, 99.0, "failed"), ("dr", 12, 50.0, "done"), ("vcr", 8, 40.0, "done")]
)


def test_fe_cost_is_the_median_and_range_of_the_same_fidelity():
    cost = runs.fe_cost(STORE, "dr", 8)
    assert (cost["n"], cost["median_s"], cost["min_s"], cost["max_s"]) == (3, 2.0, 1.0, 4.0)
    text = runs.cost_text(cost)
    assert text == (
        "Deformation run at R/8: about 2.0 s (median; 1.0 s to 4.0 s over 3 finished runs)."
    )
    assert runs.fe_cost(STORE, "vcr", 8)["n"] == 1
    none = runs.fe_cost(STORE, "vcr", 12)
    assert none["n"] == 0 and none["median_s"] is None
    assert "no finished run at this fidelity" in runs.cost_text(none)
    assert runs.fe_cost(pd.DataFrame(), "dr", 8)["n"] == 0
    assert runs.fe_cost(STORE, "dr", None)["n"] == 0


def test_durations_in_words():
    assert [runs.duration_text(s) for s in (1.44, 46.2, 185, 3900, None)] == [
        "1.4 s",
        "46 s",
        "3 min 05 s",
        "1 h 05 min",
        "unknown",
    ]


def _status(state: str, outputs, started=None, refit_s=None, user=None) -> dict:
    st = {
        "id": f"2099-{uuid.uuid4().hex[:6]}",
        "state": state,
        "job": {"outputs": list(outputs), "resolutions": {o: 8 for o in outputs}, "user": user},
    }
    if started is not None:
        st["run_started"] = started
    if refit_s is not None:
        st["result"] = {"refit_s": refit_s}
    return st


def test_queue_rows_and_text():
    now = 1000.0
    done = [_status("done", ["dr"], refit_s=r) for r in (10.0, 20.0, 30.0)]
    refit = runs.refit_cost(done)
    assert refit == 20.0
    assert runs.job_estimate_s(["vcr", "dr"], {"vcr": 8, "dr": 8}, STORE, refit) == 62.0
    assert runs.job_estimate_s(["vcr"], {"vcr": 12}, STORE, refit) is None
    running = _status("running", ["vcr"], started=now - 25.0, user="me")
    queued = _status("queued", ["dr"], user="other")
    rows = runs.queue_rows([queued, running], STORE, refit, user="me", now=now)
    by = {r["state"]: r for r in rows}
    assert by["running"]["remaining_s"] == 35.0 and by["running"]["by"] == "you"
    assert by["queued"]["remaining_s"] == 22.0 and by["queued"]["by"] == "another user"
    text = runs.queue_text(rows, 22.0)
    assert text.startswith("2 job(s) ahead of a new one (1 running, 1 queued)")
    assert "has about 35 s left" in text and "start in about 57 s" in text
    assert "done in about 79 s" in text
    late = runs.queue_rows([running], STORE, refit, now=now + 1000)
    assert late[0]["remaining_s"] == 0.0  # overdue: never negative
    assert "queue is empty" in runs.queue_text([], 3.0)
    unknown = runs.queue_rows([_status("queued", ["vcr"])], STORE.iloc[:0], None)
    assert "unknown" in runs.queue_text(unknown, None)


def test_page_shows_the_estimate_of_each_chosen_output(shared_store):
    at = page("run")  # the shared store's runs and models are at R/8
    at.checkbox[0].uncheck()
    at.checkbox[1].check().run()
    caps = [c.value for c in at.caption]
    dr = next(c for c in caps if c.startswith("Deformation run at R/8: about "))
    assert "over 16 finished runs" in dr
    assert not any(c.startswith("Critical-velocity search") for c in caps)
    assert any(c.startswith("Then the refit of the surrogates: not measured yet") for c in caps)
    at.checkbox[0].check().run()
    caps = [c.value for c in at.caption]
    vcr = next(c for c in caps if c.startswith("Critical-velocity search at R/8: about "))
    assert "over 12 finished runs" in vcr
    queue = next(m.value for m in at.markdown if m.value.startswith("**Queue.**"))
    assert "queue is empty" in queue
    assert any(c.startswith("Runs go to the store ") for c in caps)


def test_page_says_when_there_is_no_measured_cost(empty_store):
    at = page("run")
    caps = [c.value for c in at.caption]
    assert any("no finished run at this fidelity in the store, so no estimate" in c for c in caps)


def test_page_shows_the_queue_with_remaining_times(shared_store, clean_env):
    import subprocess

    proc = subprocess.Popen(["sleep", "300"], start_new_session=True)
    try:
        folder = config.app_runs_dir() / f"20990101-000000-{uuid.uuid4().hex[:6]}"
        folder.mkdir(parents=True)
        job = {"id": folder.name, "outputs": ["dr"], "resolutions": {"dr": 8}}
        job["user"] = access.user_key("192.0.2.1")
        jobs.write_json(folder / jobs.JOB_FILE, job)
        state = {"state": "running", "message": "x", "run_started": time.time() - 3600}
        jobs.write_json(folder / jobs.STATUS_FILE, state)
        (folder / "pid").write_text(str(proc.pid))
        at = page("run")
        queue = next(m.value for m in at.markdown if m.value.startswith("**Queue.**"))
        assert "1 job(s) ahead of a new one (1 running, 0 queued)" in queue
        assert f"job {folder.name} (dr) has about 0.0 s left" in queue
        line = next(m.value for m in at.markdown if folder.name in m.value and "`" in m.value)
        assert "running: dr (another user)" in line
        assert at.button(key=f"cancel_{folder.name}")
    finally:
        proc.kill()
        proc.wait()
