"""Worker of one dashboard FE job: ``python -m csrom.dashboard.fe_job <job folder>``.

1. waits for the machine's FE queue lock (one app FE job at a time);
2. runs each requested output into the store written (the user store by default, layered over
   the read-only shipped store: a run the shipped store has is not repeated) with
   ``csrom.campaign.points.run_fe`` (the implementation behind ``csrom.api.run_fe``: same store,
   lock, keys, log and failure handling as a campaign), in this process, at the training
   fidelity of that output's model card and the fidelity settings of the campaign the card
   names (``<store>/campaigns/<name>.toml`` of the first store that has it), under the campaign
   name ``dashboard``; while a campaign runner holds the store
   (``csrom.campaign.store.StoreBusy``), it waits and says so;
3. refits the surrogates on every store read (``csrom.surrogate.train.train``) into the job's
   model folder (the user's models by default, never the shipped ones): the app's
   ``st.cache_resource`` is keyed on the model file, so every page sees the new models at its
   next run;
4. writes ``result.json``: FE values, the surrogate answer before the run, the PEEQ
   cross-sections written by the FE runs (``section_peeq.png``, one folder per velocity under
   ``<job folder>/fe``), the refit outcome and its wall time (``refit_s``, for the queue's
   estimates).

Progress: every FE analysis reports ``(analysis, t / t_end)`` into ``status.json`` through
``run_fe``'s ``fe_progress`` callback. ``$CSROM_DASHBOARD_REFIT_RESTARTS`` sets the optimiser
restarts of the refit (default 3, as ``csrom train``; 0 is faster).
"""

from __future__ import annotations

import dataclasses
import fcntl
import os
import sys
import time
import traceback
from pathlib import Path

from csrom.dashboard.jobs import QUEUE_LOCK, RESULT_FILE, STATUS_FILE, read_json, write_json
from csrom.paths import Layers, as_layers

APP_CAMPAIGN = "dashboard"
DEFAULT_RESOLUTION = 8
STORE_WAIT_S = 20.0
STORE_WAIT_MAX_S = 6 * 3600.0
_DEFAULT_SPEC = {
    "name": APP_CAMPAIGN,
    "description": "FE runs requested from the dashboard",
    "fidelity": {"resolution": DEFAULT_RESOLUTION},
    "outputs": {
        "dr": {"method": "sobol", "n": 1, "seed": 0, "ranges": {"velocity_m_s": [300, 1000]}}
    },
}


class Reporter:
    """Writes ``status.json`` (throttled for progress updates)."""

    def __init__(self, folder: Path, every_s: float = 0.5):
        self.path = folder / STATUS_FILE
        self.every_s = every_s
        self.state: dict = {"state": "queued", "started": time.time()}
        self._last = 0.0

    def update(self, force: bool = True, **changes) -> None:
        self.state.update(changes)
        now = time.time()
        if force or now - self._last >= self.every_s:
            self.state["updated"] = now
            write_json(self.path, self.state)
            self._last = now


def training_resolution(models_dir: Path, output: str) -> tuple[int | None, list[str]]:
    """Resolution and campaigns of ``output``'s model card (None, [] without a card)."""
    card = read_json(Path(models_dir) / f"card_{output}.json") or {}
    return card.get("resolution"), list(card.get("campaigns") or [])


def app_spec(data_root: Path | Layers, models_dir: Path, output: str):
    """Campaign spec of an app run of ``output``: the fidelity of the card's campaign (or of
    the first campaign file in the stores, or the default), at the card's resolution, named
    ``dashboard``. ``data_root``: a store or ``Layers`` (campaign files looked up in the store
    written first, then in the ones below)."""
    from csrom.campaign.spec import load_spec, spec_from_dict

    res, names = training_resolution(models_dir, output)
    folders = [Path(p) / "campaigns" for p in reversed(as_layers(data_root).stores)]
    files = [f / f"{n}.toml" for n in names for f in folders if (f / f"{n}.toml").is_file()]
    for folder in folders:
        files += sorted(folder.glob("*.toml")) if folder.is_dir() else []
    base = load_spec(files[0]) if files else spec_from_dict(_DEFAULT_SPEC)
    fid = base.fidelity
    if res is not None:
        fid = dataclasses.replace(fid, resolution=int(res))
    return dataclasses.replace(base, name=APP_CAMPAIGN, fidelity=fid)


def job_resolutions(data_root: Path | Layers, models_dir: Path, outputs) -> dict:
    """``{output: elements per radius}`` an app job of ``outputs`` runs at (``app_spec``)."""
    return {o: int(app_spec(data_root, models_dir, o).fidelity.resolution) for o in outputs}


def _progress(rep: Reporter):
    """An ``fe_progress`` callback that writes the analysis and its fraction (throttled)."""

    def show(velocity, name, t, te, cycle):
        rep.update(force=False, analysis=name, velocity_m_s=float(velocity), fraction=t / te)

    return show


def _sections(out_dir: Path, query: dict, rows: list[dict]) -> list[dict]:
    """The PEEQ cross-sections the FE runs wrote under ``out_dir``, with their outcomes.

    ``run_fe`` writes ``out_dir / <output>_<key[:12]> / v<velocity> / section_peeq.png``; the
    bonded flag and DR of each velocity come from the run's stored detail (a Vcr search
    records every velocity it ran).
    """
    from csrom.impact.vcr import velocity_folder

    by_folder = {f"{r['output']}_{r['key'][:12]}": r for r in rows}
    out = []
    for png in sorted(Path(out_dir).glob("*/v*/section_peeq.png")):
        row = by_folder.get(png.parent.parent.name, {})
        velocity = None
        for v in row.get("velocities") or []:
            if velocity_folder(v["velocity_m_s"]) == png.parent.name:
                velocity = v
        if row.get("output") == "dr":
            velocity = {"velocity_m_s": query.get("velocity_m_s"), "dr": row.get("dr")}
        if velocity is None:  # a velocity that failed before its outcome was recorded
            velocity = {"velocity_m_s": float(png.parent.name[1:])}
        out.append(
            {
                "png": str(png),
                "feedstock": dict(query, velocity_m_s=float(velocity["velocity_m_s"])),
                "bonded": velocity.get("bonded"),
                "dr": velocity.get("dr"),
                "resolution": row.get("resolution"),
            }
        )
    return out


def _run_outputs(job: dict, folder: Path, rep: Reporter) -> list[dict]:
    """Run the job's outputs with ``csrom.campaign.points.run_fe`` (one output at a time, each
    at its own card's fidelity); while a campaign runner holds the store, wait and say so."""
    from csrom.campaign.points import run_fe
    from csrom.campaign.store import StoreBusy

    root, outputs = job_layers(job), job["outputs"]
    models_read = Path(job.get("models_read") or job["models_dir"])
    frames = []
    for i, out in enumerate(outputs):
        stage = {"vcr": "critical-velocity search", "dr": "deformation run"}[out]
        rep.update(
            state="running",
            stage=stage,
            step=f"{i + 1}/{len(outputs)}",
            message=f"{stage} ({i + 1}/{len(outputs)})",
            analysis=None,
            fraction=0.0,
        )
        spec = app_spec(root, models_read, out)
        waited = 0.0
        while True:
            try:
                frames.append(
                    run_fe(
                        job["query"],
                        outputs=(out,),
                        campaign=spec,
                        root=root,
                        fe_progress=_progress(rep),
                        out_dir=folder / "fe",
                    )
                )
                break
            except StoreBusy:
                if waited > STORE_WAIT_MAX_S:
                    raise
            rep.update(
                state="queued",
                message="waiting for the training store: a campaign is running into it",
            )
            time.sleep(STORE_WAIT_S)
            waited += STORE_WAIT_S
    return _fe_values(root, frames)


def job_layers(job: dict) -> Layers:
    """The stores of a job: ``data_root`` written, over its read-only ``lower`` stores."""
    return Layers(Path(job["data_root"]), tuple(Path(p) for p in job.get("lower") or ()))


def _fe_values(root: Layers, frames) -> list[dict]:
    """Plain rows (NaN as None) of the runs, with the velocities a Vcr search ran (from the
    run's result file, in whichever store has it: its per-velocity detail)."""
    import json

    import pandas as pd

    from csrom.campaign.results import find_result, read_result

    cols = ["key", "output", "status", "error", "vcr_m_s", "dr", "resolution", "wall_s"]
    rows = []
    for r in pd.concat(frames, ignore_index=True).to_dict("records"):
        row = {c: (None if r.get(c) != r.get(c) else r.get(c)) for c in cols}  # NaN -> None
        detail = {}
        if row["status"] == "done":
            stored = read_result(find_result(root, row["output"], row["key"]))
            detail = json.loads(stored.get("detail_json") or "{}")
        row["velocities"] = detail.get("velocities") or []
        rows.append(row)
    return rows


def _refit(root: Layers, models_dir: Path) -> dict:
    """Refit on every store of ``root`` into ``models_dir``, as ``csrom train`` does (the
    stores, written one first, also give the accuracy-cost study and the held-out runs)."""
    from csrom.campaign.results import load_results
    from csrom.surrogate.train import train
    from fe_core.errors import InputError

    restarts = int(os.environ.get("CSROM_DASHBOARD_REFIT_RESTARTS", "3"))
    stores = [str(p) for p in reversed(root.stores)]
    try:
        sset, _ = train(
            load_results(root), models_dir, n_restarts_optimizer=restarts, data_root=stores
        )
    except InputError as exc:
        return {"retrained": False, "train_error": str(exc)}
    return {"retrained": True, "train_error": None, "n_points": dict(sset.n_points_)}


def run_job(folder: Path) -> int:
    """Run the job of ``folder`` (see the module docstring); returns the exit code."""
    folder = Path(folder)
    job = read_json(folder / "job.json")
    rep = Reporter(folder)
    if job is None:
        rep.update(state="failed", message="no job.json in the job folder")
        return 2
    rep.update(state="queued", message="waiting for the FE queue (one app FE job at a time)")
    root, models_dir = job_layers(job), Path(job["models_dir"])
    lock_path = folder.parent / QUEUE_LOCK
    fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        rep.update(run_started=time.time())  # the queue's estimates count from here
        fe = _run_outputs(job, folder, rep)
        sections = _sections(folder / "fe", job["query"], fe)
        if any(r["status"] == "done" for r in fe):
            rep.update(state="refitting", message="refitting the surrogates on the store")
            t0 = time.perf_counter()
            refit = _refit(root, models_dir)
            refit["refit_s"] = round(time.perf_counter() - t0, 2)
        else:  # nothing new to learn from
            refit = {"retrained": False, "train_error": None}
        result = {"fe": fe, "old_answer": job.get("old_answer"), "sections": sections, **refit}
        write_json(folder / RESULT_FILE, result)
        failed = [r for r in fe if r["status"] != "done"]
        msg = (
            "finished" if not failed else "FE failed: " + "; ".join(str(r["error"]) for r in failed)
        )
        rep.update(state="done", message=msg, finished=time.time())
        return 0
    except Exception as exc:
        traceback.print_exc()
        rep.update(state="failed", message=f"{type(exc).__name__}: {exc}")
        return 1
    finally:
        os.close(fd)


def main(argv: list[str] | None = None) -> int:
    """Entry point: ``python -m csrom.dashboard.fe_job FOLDER``."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m csrom.dashboard.fe_job JOB_FOLDER", file=sys.stderr)
        return 2
    return run_job(Path(argv[0]))


if __name__ == "__main__":
    sys.exit(main())
