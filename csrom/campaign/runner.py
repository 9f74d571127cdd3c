"""Run a campaign into a training store: ``run_campaign`` and ``run_tasks`` (``points``: extra
points).

The runner (this process) is the store's single writer: it holds the runner lock, claims a
task (``running``) when a worker is about to start it, and when the worker's record comes back
writes the result file atomically and only then marks the run ``done`` (or ``failed`` with its
reason) in one manifest transaction. Finished runs are skipped on a re-run; a killed campaign
resumes where it stopped (``csrom.campaign.store.recover``). Workers only compute.

The store written is ``root`` (default: ``$CSROM_DATA``, else the user store); a user store is
written layered over the read-only shipped store (``csrom.paths.store_layers``): a task finished
there counts as finished and is not run again (a failed one only with ``retry_failed``), and the
Vcr hints come from both.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import shlex
import socket
import sys
import time
import uuid
from contextlib import ExitStack
from pathlib import Path

from csrom.campaign import execute, manifest, results
from csrom.campaign.backends import make_backend
from csrom.campaign.hints import nearest_vcr
from csrom.campaign.log import record_campaign_log
from csrom.campaign.progress import Progress
from csrom.campaign.spec import CampaignSpec, load_spec, spec_from_dict
from csrom.campaign.store import finished_below, recover, runner_lock
from csrom.campaign.tasks import campaign_tasks
from csrom.materials import save_to_store
from csrom.paths import Layers, as_layers
from csrom.version import code_version
from fe_core.errors import InputError

#: the default store: None, resolved by ``csrom.paths.store_layers`` ($CSROM_DATA, else the
#: user store over the shipped store)
DEFAULT_ROOT = None


class CampaignAborted(RuntimeError):
    """The execution backend broke (a worker process died); finished runs are kept."""


def as_spec(spec_or_path) -> CampaignSpec:
    """A ``CampaignSpec`` from a spec, a TOML path or a parsed mapping."""
    if isinstance(spec_or_path, CampaignSpec):
        return spec_or_path
    if isinstance(spec_or_path, (str, Path)):
        return load_spec(spec_or_path)
    if isinstance(spec_or_path, dict):
        return spec_from_dict(spec_or_path)
    raise InputError(
        "run_campaign", "spec_or_path", spec_or_path, "a CampaignSpec, a TOML path or a mapping"
    )


def _unique(tasks) -> list:
    seen, out = set(), []
    for t in tasks:
        if t.key not in seen:
            seen.add(t.key)
            out.append(t)
    return out


def _known_vcr(layers: Layers) -> list:
    df = results.load_results(layers, output="vcr")
    fs = results.feedstock_fields()
    return [({f: r[f] for f in fs}, r["vcr_m_s"]) for r in df.to_dict("records")]


def _record(root: Path, conn, task, rec: dict) -> str:
    """Store a worker record: result file first, then the manifest (one transaction)."""
    rec["finished"] = manifest.now_iso()
    if rec["status"] == "done":
        results.write_result(root, task, rec)
    error = rec.get("error") if rec["status"] == "failed" else None
    manifest.mark_finished(
        conn,
        task.key,
        rec["status"],
        rec.get("wall_s"),
        rec.get("host"),
        rec.get("pid"),
        error=error,
        finished=rec["finished"],
    )
    return rec["status"]


def _execute(
    layers: Layers, conn, todo: list, backend, prog: Progress, fe_progress=None, out_dir=None
) -> None:
    """Keep ``backend.window`` tasks in flight until ``todo`` is exhausted (results into
    ``layers.top``)."""
    extra = {} if fe_progress is None else {"progress": fe_progress}
    host, pid = socket.gethostname(), os.getpid()
    root = layers.top
    known = _known_vcr(layers) if any(t.output == "vcr" for t in todo) else []
    queue = list(todo)
    in_flight: dict = {}
    try:
        while queue or in_flight:
            while queue and len(in_flight) < backend.window:
                task = queue.pop(0)
                hint = nearest_vcr(task.params, known) if task.output == "vcr" else None
                manifest.mark_running(conn, task.key, host, pid)
                payload = task.payload(hint, backend.numba_threads)
                if out_dir is not None:
                    payload["out_dir"] = str(Path(out_dir) / task_folder(task))
                fut = backend.executor.submit(execute.run_task, payload, **extra)
                in_flight[fut] = task
            done, _ = cf.wait(list(in_flight), return_when=cf.FIRST_COMPLETED)
            for fut in done:
                task = in_flight.pop(fut)
                try:
                    rec = fut.result()
                except Exception as exc:
                    manifest.reset_pending(conn, [task.key])
                    raise CampaignAborted(
                        f"the {backend.description} backend failed on run {task.key[:12]} "
                        f"({type(exc).__name__}: {exc}); finished runs are kept, run the "
                        "campaign again to resume"
                    ) from exc
                status = _record(root, conn, task, rec)
                if status == "done" and task.output == "vcr":
                    known.append((task.params, rec["outputs"]["vcr_m_s"]))
                prog.finished(status)
                note = f"{task.output} {task.feedstock.describe()}: {status}"
                if status == "failed":
                    note += f" ({rec.get('error')})"
                prog.show(len(in_flight), note)
    finally:
        if in_flight:
            for fut in in_flight:
                fut.cancel()
            manifest.reset_pending(conn, [t.key for t in in_flight.values()])


def task_folder(task) -> str:
    """Folder of a task's FE output files under a run's ``out_dir``: ``<output>_<key[:12]>``."""
    return f"{task.output}_{task.key[:12]}"


def _counts(conn, keys, below: dict) -> dict:
    """Statuses of ``keys``: done below wins, else this store's, else failed below, else
    pending."""
    st = manifest.statuses(conn, keys)
    out = {s: 0 for s in manifest.STATUSES}
    for k in keys:
        status = "done" if below.get(k) == "done" else st.get(k) or below.get(k) or "pending"
        out[status] += 1
    return out


def _command(command: str | None) -> str:
    return command or " ".join(shlex.quote(a) for a in sys.argv)


def run_tasks(
    spec: CampaignSpec,
    tasks: list,
    root=DEFAULT_ROOT,
    workers: int | None = None,
    scheduler=None,
    progress: bool = True,
    retry_failed: bool = False,
    command: str | None = None,
    fe_progress=None,
    out_dir=None,
) -> dict:
    """Run ``tasks`` of ``spec`` into the store at ``root`` (see ``run_campaign``).

    ``fe_progress(velocity, analysis, t, t_end, cycle)`` receives the progress of every FE
    analysis (``execute.run_task``); it needs ``workers=0`` (the tasks run in this process).
    ``out_dir``: every task writes its FE output files into ``out_dir / task_folder(task)``.
    ``root``: a path, ``csrom.paths.Layers`` or None (see ``run_campaign``).
    """
    layers = as_layers(root)
    root = Path(layers.top)
    if fe_progress is not None and (workers != 0 or scheduler is not None):
        raise InputError(
            "run_tasks", "fe_progress", fe_progress, "None unless workers=0 and no scheduler"
        )
    tasks = _unique(tasks)
    keys = [t.key for t in tasks]
    t0 = time.perf_counter()
    entry = {
        "id": uuid.uuid4().hex,
        "command": _command(command),
        "argv": list(sys.argv),
        "campaign_file": spec.source,
        "started": manifest.now_iso(),
        "finished": None,
        "wall_s": None,
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "code_version": code_version(),
        "status": "running",
    }
    with runner_lock(root), ExitStack() as stack:
        conn = manifest.connect(root)
        stack.callback(conn.close)
        recovered = recover(root, conn)
        save_to_store(root, [n for t in tasks for n in t.material_names])
        below = finished_below(layers, keys)
        skip = {k for k, s in below.items() if s == "done" or not retry_failed}
        manifest.register(conn, [t for t in tasks if t.key not in skip])
        if retry_failed:
            st = manifest.statuses(conn, keys)
            manifest.reset_pending(conn, [k for k in keys if st.get(k) == "failed"])
        st = manifest.statuses(conn, keys)
        todo = [t for t in tasks if t.key not in skip and st.get(t.key) == "pending"]
        before = _counts(conn, keys, below)
        backend = make_backend(stack, workers, scheduler, len(todo)) if todo else None
        entry.update(
            workers=None if backend is None else backend.window,
            scheduler=None if scheduler is None else str(scheduler),
            backend=None if backend is None else backend.description,
            tasks=len(tasks),
            to_run=len(todo),
        )
        record_campaign_log(root, spec.name, entry)
        prog = Progress(spec.name, len(tasks), before["done"], before["failed"], progress)
        prog.show(0, f"{len(todo)} to run" + (f" on {backend.description}" if backend else ""))
        status = "interrupted"
        try:
            if todo:
                _execute(layers, conn, todo, backend, prog, fe_progress, out_dir)
            status = "finished"
        except CampaignAborted:
            status = "error"
            raise
        finally:
            after = _counts(conn, keys, below)
            entry.update(
                finished=manifest.now_iso(),
                wall_s=round(time.perf_counter() - t0, 2),
                status=status,
                counts={s: after[s] for s in ("done", "failed", "pending")},
                ran=prog.finished_here,
            )
            record_campaign_log(root, spec.name, entry)
    return {
        "campaign": spec.name,
        "root": str(root),
        "store": layers.describe(),
        "tasks": len(tasks),
        "done": after["done"],
        "failed": after["failed"],
        "pending": after["pending"] + after["running"],
        "skipped_done": before["done"],
        "ran": prog.finished_here,
        "recovered": recovered,
        "backend": entry["backend"],
        "code_version": entry["code_version"],
        "wall_s": entry["wall_s"],
    }


def run_campaign(
    spec_or_path,
    root=DEFAULT_ROOT,
    workers: int | None = None,
    scheduler=None,
    progress: bool = True,
    retry_failed: bool = False,
    command: str | None = None,
    outputs: tuple[str, ...] | None = None,
) -> dict:
    """Run every task of a campaign that is not finished yet.

    Parameters
    ----------
    spec_or_path : CampaignSpec, path or mapping
        The campaign (a TOML file is read and validated with ``load_spec``).
    root : path, ``csrom.paths.Layers`` or None
        The store written. Default ``$CSROM_DATA``, else the user store, which is written
        layered over the read-only shipped store (runs finished there are not run again);
        ``"training_data"`` writes the shipped store itself (maintainers).
    workers : int, optional
        Local worker processes (default ``min(tasks, cores)``; 0 runs in this process). With
        ``scheduler``: at most this many tasks in flight.
    scheduler : str or distributed.Client, optional
        Dask scheduler address (``tcp://host:8786``): run on that cluster instead.
    progress : bool
        Print a progress line per finished run on stderr.
    retry_failed : bool
        Run failed runs again (default: they are kept as failed and skipped).
    command : str, optional
        Command line to record in the campaign log (default ``sys.argv``).
    outputs : tuple of str, optional
        Run only the tasks of these outputs (e.g. ``("dr",)``); default all of the campaign's.

    Returns
    -------
    dict
        ``campaign``, ``root`` (the store written), ``store`` (its description, with the
        store below it), ``tasks``, ``done``, ``failed``, ``pending``,
        ``skipped_done`` (done before this call), ``ran``, ``recovered``, ``backend``,
        ``code_version``, ``wall_s``.

    Raises
    ------
    InputError
        Invalid campaign, busy store, bad workers or scheduler.
    CampaignAborted
        A worker process died; finished runs are kept and a re-run resumes.
    """
    spec = as_spec(spec_or_path)
    tasks = campaign_tasks(spec)
    if outputs is not None:
        known = sorted({t.output for t in tasks})
        for o in outputs:
            if o not in known:
                raise InputError("campaign run", "outputs", o, "one of " + ", ".join(known))
        tasks = [t for t in tasks if t.output in outputs]
    return run_tasks(spec, tasks, root, workers, scheduler, progress, retry_failed, command)
