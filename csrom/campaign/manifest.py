"""The SQLite manifest of a training store: one row per FE run, keyed by its run key.

Table ``runs``: ``key`` (primary key), ``campaign``, ``output``, ``params`` (Feedstock JSON),
``fidelity`` (JSON), ``code_version``, ``status`` (pending / running / done / failed),
``error``, ``host`` and ``pid`` (of the process that claimed or ran it), ``started``,
``finished`` (ISO 8601 UTC), ``wall_s``, ``attempts``. Every change is one short transaction
(``BEGIN IMMEDIATE``); the rollback journal with ``synchronous = FULL`` makes each commit
durable, so a SIGKILL leaves the manifest as of its last commit.
"""

from __future__ import annotations

import json
import sqlite3
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path

FILENAME = "manifest.sqlite"
STATUSES = ("pending", "running", "done", "failed")
SCHEMA_VERSION = 1

_SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    campaign TEXT NOT NULL,
    output TEXT NOT NULL,
    params TEXT NOT NULL,
    fidelity TEXT NOT NULL,
    code_version TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('pending', 'running', 'done', 'failed')),
    error TEXT,
    host TEXT,
    pid INTEGER,
    started TEXT,
    finished TEXT,
    wall_s REAL,
    attempts INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX IF NOT EXISTS runs_campaign ON runs (campaign);
CREATE INDEX IF NOT EXISTS runs_status ON runs (status, output);
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
"""


def now_iso() -> str:
    """Current UTC time, ISO 8601 to the second."""
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def manifest_path(root: str | Path) -> Path:
    return Path(root) / FILENAME


def connect(root: str | Path, create: bool = True) -> sqlite3.Connection:
    """Open (and create, with its schema) the manifest of the store at ``root``."""
    path = manifest_path(root)
    if create:
        path.parent.mkdir(parents=True, exist_ok=True)
        conn = sqlite3.connect(path, timeout=60.0, isolation_level=None)
    else:
        conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=60.0, isolation_level=None)
    conn.row_factory = sqlite3.Row
    conn.execute("PRAGMA synchronous = FULL")
    if create:
        conn.executescript(_SCHEMA)  # idempotent (IF NOT EXISTS)
        with transaction(conn):
            conn.execute(
                "INSERT OR IGNORE INTO meta (name, value) VALUES ('schema_version', ?)",
                (str(SCHEMA_VERSION),),
            )
    return conn


@contextmanager
def transaction(conn: sqlite3.Connection):
    """``BEGIN IMMEDIATE`` ... ``COMMIT`` (``ROLLBACK`` on error)."""
    conn.execute("BEGIN IMMEDIATE")
    try:
        yield conn
    except BaseException:
        conn.execute("ROLLBACK")
        raise
    conn.execute("COMMIT")


def register(conn: sqlite3.Connection, tasks) -> int:
    """Insert a pending row for every task not in the manifest yet; return how many."""
    before = conn.total_changes
    with transaction(conn):
        conn.executemany(
            "INSERT OR IGNORE INTO runs (key, campaign, output, params, fidelity, code_version, "
            "status) VALUES (?, ?, ?, ?, ?, ?, 'pending')",
            [
                (
                    t.key,
                    t.campaign,
                    t.output,
                    json.dumps(t.params, sort_keys=True),
                    json.dumps(t.fidelity, sort_keys=True),
                    t.code_version,
                )
                for t in tasks
            ],
        )
    return conn.total_changes - before


def statuses(conn: sqlite3.Connection, keys) -> dict:
    """``{key: status}`` of the given keys present in the manifest."""
    keys = list(keys)
    out = {}
    for i in range(0, len(keys), 500):
        chunk = keys[i : i + 500]
        marks = ",".join("?" * len(chunk))
        q = f"SELECT key, status FROM runs WHERE key IN ({marks})"
        out.update({r["key"]: r["status"] for r in conn.execute(q, chunk)})
    return out


def rows(conn: sqlite3.Connection, where: str = "", args: tuple = ()) -> list[dict]:
    """Rows of ``runs`` as dicts (``where`` is an SQL condition with ``?`` placeholders)."""
    q = "SELECT * FROM runs" + (f" WHERE {where}" if where else "") + " ORDER BY rowid"
    return [dict(r) for r in conn.execute(q, args)]


def mark_running(conn: sqlite3.Connection, key: str, host: str, pid: int) -> None:
    with transaction(conn):
        conn.execute(
            "UPDATE runs SET status = 'running', host = ?, pid = ?, started = ?, finished = NULL, "
            "error = NULL, wall_s = NULL, attempts = attempts + 1 WHERE key = ?",
            (host, pid, now_iso(), key),
        )


def mark_finished(
    conn: sqlite3.Connection,
    key: str,
    status: str,
    wall_s: float | None,
    host: str | None,
    pid: int | None,
    error: str | None = None,
    finished: str | None = None,
) -> None:
    """Set a run ``done`` or ``failed`` (call only after its result file is in place)."""
    if status not in ("done", "failed"):
        raise ValueError(f"finished status must be done or failed, not {status!r}")
    with transaction(conn):
        conn.execute(
            "UPDATE runs SET status = ?, error = ?, wall_s = ?, finished = ?, "
            "host = COALESCE(?, host), pid = COALESCE(?, pid) WHERE key = ?",
            (status, error, wall_s, finished or now_iso(), host, pid, key),
        )


def reset_pending(conn: sqlite3.Connection, keys) -> None:
    """Put runs back to ``pending`` (clearing their claim)."""
    with transaction(conn):
        conn.executemany(
            "UPDATE runs SET status = 'pending', error = NULL, finished = NULL, wall_s = NULL "
            "WHERE key = ?",
            [(k,) for k in keys],
        )
