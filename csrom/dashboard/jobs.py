"""Background FE jobs of the dashboard: one folder per job, a detached worker process each.

``submit`` writes ``job.json`` into a new folder under the app-runs folder and starts
``python -m csrom.dashboard.fe_job <folder>`` in its own session, so the Streamlit script
returns at once, other sessions are not blocked and the job outlives the browser tab. Workers
take a machine-wide queue lock (``.fe_queue.lock``, flock) before any FE: one FE job runs at a
time, later ones wait as ``queued``. The page polls ``status.json`` (written atomically by the
worker); ``result.json`` holds the FE values, the prediction before the run and the refit.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import signal
import subprocess
import sys
import uuid
from pathlib import Path

JOB_FILE, STATUS_FILE, RESULT_FILE, LOG_FILE = "job.json", "status.json", "result.json", "log.txt"
QUEUE_LOCK = ".fe_queue.lock"
ACTIVE = ("queued", "running", "refitting")


def write_json(path: Path, data) -> None:
    """Write JSON atomically (temporary file in the same folder, then ``os.replace``)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=2, default=str))
    os.replace(tmp, path)


def read_json(path: Path) -> dict | None:
    """The JSON of ``path`` or None (missing or being replaced)."""
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def submit(
    query: dict,
    outputs: list[str],
    old_answer: dict | None,
    runs_dir: str | Path,
    data_root: str | Path,
    models_dir: str | Path,
) -> Path:
    """Start a background FE job for ``query``; returns its folder.

    Parameters
    ----------
    query : dict
        Validated Feedstock fields (``velocity_m_s`` needed for ``dr``).
    outputs : list of "vcr" | "dr"
        What to run: a critical-velocity search and/or one deformation run.
    old_answer : dict, optional
        The surrogate answer before the run (shown beside the FE value).
    runs_dir, data_root, models_dir : path
        Job folders, training store root, surrogate model folder (refitted after the run).
    """
    runs_dir = Path(runs_dir)
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    folder = runs_dir / f"{stamp}-{uuid.uuid4().hex[:6]}"
    folder.mkdir(parents=True)
    job = {
        "id": folder.name,
        "query": query,
        "outputs": list(outputs),
        "old_answer": old_answer,
        "data_root": str(Path(data_root).resolve()),
        "models_dir": str(Path(models_dir).resolve()),
        "submitted": _dt.datetime.now().isoformat(timespec="seconds"),
    }
    write_json(folder / JOB_FILE, job)
    write_json(folder / STATUS_FILE, {"state": "queued", "message": "starting the worker"})
    with open(folder / LOG_FILE, "ab") as log:
        proc = subprocess.Popen(
            [sys.executable, "-m", "csrom.dashboard.fe_job", str(folder)],
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            cwd=os.getcwd(),
        )
    (folder / "pid").write_text(str(proc.pid))
    return folder


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - someone else's process
        return True
    try:  # a finished child of this process is a zombie until reaped
        done, _ = os.waitpid(pid, os.WNOHANG)
        return done == 0
    except ChildProcessError:
        return True


def status(folder: str | Path) -> dict:
    """State of a job: ``status.json`` plus ``id``, ``job`` and ``result`` (when done).

    A queued or running job whose worker process has gone is reported ``failed``.
    """
    folder = Path(folder)
    st = read_json(folder / STATUS_FILE) or {"state": "queued", "message": "starting"}
    st["id"] = folder.name
    st["folder"] = str(folder)
    st["job"] = read_json(folder / JOB_FILE) or {}
    if st["state"] in ACTIVE:
        try:
            pid = int((folder / "pid").read_text())
        except (OSError, ValueError):
            pid = None
        if pid is not None and not _alive(pid):
            st2 = read_json(folder / STATUS_FILE) or st  # it may have just finished
            if st2.get("state") in ACTIVE:
                st.update(
                    state="failed", message=f"the worker stopped unexpectedly: see {LOG_FILE}"
                )
            else:
                st.update(st2)
    if st["state"] == "done":
        st["result"] = read_json(folder / RESULT_FILE)
    return st


def list_jobs(runs_dir: str | Path) -> list[dict]:
    """Status of every job under ``runs_dir``, newest first."""
    runs_dir = Path(runs_dir)
    if not runs_dir.is_dir():
        return []
    folders = sorted((p for p in runs_dir.iterdir() if (p / JOB_FILE).is_file()), reverse=True)
    return [status(p) for p in folders]


def active_jobs(runs_dir: str | Path) -> list[dict]:
    """Jobs still queued, running or refitting."""
    return [j for j in list_jobs(runs_dir) if j["state"] in ACTIVE]


def cancel(folder: str | Path) -> bool:
    """Stop a job's worker (SIGTERM to the session it was started in); True if signalled."""
    folder = Path(folder)
    try:
        pid = int((folder / "pid").read_text())
    except (OSError, ValueError):
        return False
    if not _alive(pid):
        return False
    try:
        os.killpg(pid, signal.SIGTERM)
    except ProcessLookupError:
        return False
    write_json(folder / STATUS_FILE, {"state": "cancelled", "message": "cancelled by the user"})
    return True


def progress_text(st: dict) -> tuple[float | None, str]:
    """(fraction in [0, 1] or None, one-line text) of a job status for a progress bar."""
    state = st.get("state", "?")
    msg = st.get("message", "")
    frac = st.get("fraction")
    if state == "running" and st.get("analysis"):
        v = st.get("velocity_m_s")
        at = f" at {v:g} m/s" if v is not None else ""
        msg = (
            f"{st.get('stage', 'FE')}: {st['analysis']} analysis{at}, "
            f"{100 * (frac or 0):.0f} % of the simulated time"
        )
    return (None if frac is None else max(0.0, min(1.0, float(frac)))), f"{state}: {msg}".strip()


def _distance(a: dict, b: dict) -> float:
    d = abs(a["diameter_um"] - b["diameter_um"]) / max(a["diameter_um"], 1e-9)
    d += abs(a["particle_temperature_K"] - b["particle_temperature_K"]) / 300.0
    d += abs(a["impact_angle_deg"] - b["impact_angle_deg"]) / 90.0
    va, vb = a.get("velocity_m_s"), b.get("velocity_m_s")
    if va is not None and vb is not None:
        d += abs(va - vb) / max(va, 1.0)
    return d


def nearest_section(
    query: dict, runs_dir: str | Path, gallery: list[dict] | None = None
) -> dict | None:
    """The PEEQ cross-section of the FE run nearest to ``query`` (same material pair and
    morphology): app runs in ``runs_dir`` and the training-run gallery entries
    (``csrom.dashboard.gallery.gallery_sections``).

    Returns
    -------
    dict or None
        ``png`` (path), ``feedstock`` (of that run, with its velocity), ``job`` (app job id or
        None), ``source`` ("app run <id>" or "training run <key>"), ``distance`` (relative,
        summed over diameter, temperature, angle, velocity).
    """
    cands = []
    for st in list_jobs(runs_dir):
        res = st.get("result") or {}
        for sec in res.get("sections", []):
            cands.append((sec, st["id"], f"app run {st['id']}"))
    for sec in gallery or []:
        cands.append((sec, None, f"training run {str(sec.get('key', ''))[:12]}"))
    best = None
    for sec, job, source in cands:
        fs = sec.get("feedstock") or {}
        if not Path(sec.get("png", "")).is_file():
            continue
        same = all(
            fs.get(k) == query.get(k)
            for k in ("particle_material", "substrate_material", "morphology")
        )
        if not same:
            continue
        dist = _distance(query, fs)
        if best is None or dist < best["distance"]:
            best = {
                "png": sec["png"],
                "feedstock": fs,
                "job": job,
                "source": source,
                "distance": dist,
            }
    return best
