"""A real campaign killed with SIGKILL mid-run resumes without losing or duplicating a run.

Runs ``python -m csrom.campaign run`` on the tiny campaign (three truncated DR impacts, one
worker process), kills its whole process group once a run is done and the next is running,
then runs it again to the end.
"""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

from csrom.campaign.results import load_results, result_path
from csrom.campaign.spec import load_spec
from csrom.campaign.tasks import campaign_tasks
from csrom.campaign.workers import numba_threads_per_worker

from .helpers import TINY

REPO = Path(__file__).parents[2]


def _statuses(root: Path) -> dict:
    db = root / "manifest.sqlite"
    if not db.is_file():
        return {}
    try:
        conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
        try:
            return dict(conn.execute("SELECT key, status FROM runs").fetchall())
        finally:
            conn.close()
    except sqlite3.OperationalError:  # created but no schema yet, or briefly locked
        return {}


def _command(root: Path) -> list[str]:
    return [sys.executable, "-m", "csrom.campaign", "run", str(TINY), "--root", str(root),
            "--workers", "1"]  # fmt: skip


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def test_sigkill_then_resume(tmp_path):
    root = tmp_path / "store"
    keys = {t.key for t in campaign_tasks(load_spec(TINY))}
    assert len(keys) == 3
    with open(tmp_path / "first.err", "wb") as err:
        proc = subprocess.Popen(
            _command(root), cwd=REPO, env=_env(), stdout=err, stderr=err, start_new_session=True
        )
        try:
            deadline = time.monotonic() + 240
            while True:
                st = _statuses(root)
                vals = list(st.values())
                if vals.count("done") >= 1 and vals.count("running") >= 1:
                    break
                assert proc.poll() is None, (tmp_path / "first.err").read_text()
                assert time.monotonic() < deadline, f"no done + running run in time: {st}"
                time.sleep(0.1)
            os.killpg(proc.pid, signal.SIGKILL)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    killed = _statuses(root)
    finished_before = {k for k, s in killed.items() if s == "done"}
    assert finished_before and "running" in killed.values()
    mtimes = {k: result_path(root, "dr", k).stat().st_mtime_ns for k in finished_before}
    # a run killed after its result file was in place but before the manifest said so is
    # recovered as done, not run again (its file is kept whole); the others run once more
    rerun = {
        k for k, s in killed.items() if s == "running" and not result_path(root, "dr", k).is_file()
    }

    second = subprocess.run(
        _command(root), cwd=REPO, env=_env(), capture_output=True, text=True, timeout=300
    )
    assert second.returncode == 0, second.stderr
    st = _statuses(root)
    assert set(st) == keys and set(st.values()) == {"done"}
    files = {p.stem for p in (root / "results" / "dr").iterdir()}
    assert files == keys  # one file per run, no leftovers of the killed write
    for k, m in mtimes.items():
        assert result_path(root, "dr", k).stat().st_mtime_ns == m  # not run again
    conn = sqlite3.connect(root / "manifest.sqlite")
    attempts = dict(conn.execute("SELECT key, attempts FROM runs").fetchall())
    conn.close()
    assert all(attempts[k] == 1 for k in finished_before)
    assert sum(attempts.values()) == 3 + len(rerun)
    assert all(attempts[k] == 2 for k in rerun)
    df = load_results(root)
    assert len(df) == 3 and df["key"].is_unique and df["dr"].notna().all()
    # one worker on this machine: numba threads = cores // 1
    for k in df["key"]:
        from csrom.campaign.results import read_result

        detail = json.loads(read_result(result_path(root, "dr", k))["detail_json"])
        assert detail["numba_threads"] == numba_threads_per_worker(1)
        env = detail["thread_env"]  # set by the pool initializer before numba loaded
        assert env["NUMBA_NUM_THREADS"] == str(numba_threads_per_worker(1))
        assert (
            env["OMP_NUM_THREADS"] == env["OPENBLAS_NUM_THREADS"] == env["MKL_NUM_THREADS"] == "1"
        )
    log = json.loads((root / "campaigns" / "tiny.log.json").read_text())
    assert [e["status"] for e in log] == ["running", "finished"]  # the killed one stays open
    assert log[1]["counts"] == {"done": 3, "failed": 0, "pending": 0}
