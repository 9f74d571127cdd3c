"""A training store on disk: the runner lock, crash recovery, runs finished in lower stores.

Layout of a store root (the user store by default, the shipped ``training_data/`` when named;
``csrom.paths``)::

    manifest.sqlite              one row per run (csrom.campaign.manifest)
    results/<output>/<key>.parquet   one file per done run (csrom.campaign.results)
    campaigns/<name>.toml        campaign files; <name>.log.json beside them (csrom.campaign.log)
    .runner.lock                 held (flock) by the one process that runs FE into the store

Only the process holding the runner lock writes runs, so every ``running`` row found by the
next holder is a leftover of a killed runner: ``recover`` marks it ``done`` when its result file
is in place (the run finished, the manifest update was lost) and ``pending`` otherwise (the run
was interrupted). The kernel releases the lock of a killed process, so SIGKILL needs no clean-up.
"""

from __future__ import annotations

import json
import os
from contextlib import contextmanager
from pathlib import Path

from csrom.campaign import manifest, results
from csrom.campaign.results import load_results

__all__ = ["finished_below", "load_results", "recover", "runner_active", "runner_lock"]
from fe_core.errors import InputError

LOCK_NAME = ".runner.lock"


class StoreBusy(InputError):
    """Another process holds the store's runner lock (a campaign is running into it).

    An ``InputError`` (the message names the store and who holds it) of its own type, so a
    caller that can wait (the dashboard's FE job) tells it from every other error by type.
    """


@contextmanager
def runner_lock(root: str | Path):
    """Hold the store's runner lock (exclusive, not waiting); yields the root ``Path``.

    Raises
    ------
    StoreBusy
        When another process is running a campaign into the same store.
    """
    import fcntl

    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    path = root / LOCK_NAME
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            other = os.pread(fd, 200, 0).decode(errors="replace").strip()
            raise StoreBusy(
                "campaign store",
                "root",
                str(root),
                f"a store no other campaign runner is using (held by {other or 'another process'})",
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps({"pid": os.getpid(), "host": os.uname().nodename}).encode(), 0)
        yield root
    finally:
        os.close(fd)  # releases the lock


def runner_active(root: str | Path) -> bool:
    """Whether a process holds the store's runner lock now (a campaign is running into it)."""
    import fcntl

    path = Path(root) / LOCK_NAME
    if not path.is_file():
        return False
    fd = os.open(path, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        fcntl.flock(fd, fcntl.LOCK_UN)
        return False
    finally:
        os.close(fd)


def finished_below(layers, keys) -> dict:
    """``{key: "done" | "failed"}`` of the given keys finished in the read-only stores below
    ``layers.top`` (``csrom.paths.Layers``; done in any of them wins over failed).

    The runner counts these as finished: a campaign into the user store does not repeat a run
    of the shipped store (a failed one only with ``retry_failed``).
    """
    out: dict = {}
    keys = list(keys)
    for store in layers.lower:
        if not manifest.manifest_path(store).is_file():
            continue
        conn = manifest.connect(store, create=False)
        try:
            found = manifest.statuses(conn, keys)
        finally:
            conn.close()
        for key, status in found.items():
            if status == "done" or (status == "failed" and key not in out):
                out[key] = status
    return out


def recover(root: str | Path, conn) -> dict:
    """Repair the manifest after a killed runner (call while holding ``runner_lock``).

    * a non-done row whose result file exists becomes ``done`` (times from the file);
    * a ``running`` row without its file goes back to ``pending``;
    * a ``done`` row whose file has gone goes back to ``pending``;
    * temporary files of an interrupted write are deleted.

    Returns
    -------
    dict
        Counts ``marked_done``, ``reset_pending``, ``lost_files``, ``tmp_removed``.
    """
    out = {"marked_done": 0, "reset_pending": 0, "lost_files": 0}
    out["tmp_removed"] = results.remove_stale_tmp(root)
    reset = []
    for r in manifest.rows(conn):
        path = results.result_path(root, r["output"], r["key"])
        exists = path.is_file()
        if r["status"] != "done" and exists:
            rec = results.read_result(path)
            manifest.mark_finished(
                conn,
                r["key"],
                "done",
                rec.get("wall_s"),
                rec.get("host"),
                None,
                finished=rec.get("finished"),
            )
            out["marked_done"] += 1
        elif r["status"] == "running":
            reset.append(r["key"])
            out["reset_pending"] += 1
        elif r["status"] == "done" and not exists:
            reset.append(r["key"])
            out["lost_files"] += 1
    if reset:
        manifest.reset_pending(conn, reset)
    return out
