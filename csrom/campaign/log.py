"""The campaign log beside the data: which command made it, when, on which host, how long.

``<root>/campaigns/<name>.log.json`` is a JSON list of entries, one per ``campaign run`` (or
``add_points``) session, each written when the session starts (``status = "running"``) and
replaced when it ends (``finished``, ``interrupted`` or ``error``, with wall time and counts).
A session killed by SIGKILL keeps its ``running`` entry: the log says so rather than guessing.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

LOG_DIR = "campaigns"


def log_path(root: str | Path, name: str) -> Path:
    return Path(root) / LOG_DIR / f"{name}.log.json"


def read_campaign_log(root: str | Path, name: str) -> list:
    """Entries of a campaign's log (empty when there is none)."""
    p = log_path(root, name)
    if not p.is_file():
        return []
    return json.loads(p.read_text(encoding="utf-8"))


def record_campaign_log(root: str | Path, name: str, entry: dict) -> Path:
    """Append ``entry`` to the campaign's log, or replace the entry with the same ``id``.

    Parameters
    ----------
    root : path
        Store root.
    name : str
        Campaign name.
    entry : dict
        Plain data with at least ``id``; the runner writes ``command``, ``argv``, ``started``,
        ``finished``, ``wall_s``, ``host``, ``pid``, ``workers``, ``scheduler``,
        ``code_version``, ``status`` and ``counts``.

    Returns
    -------
    Path
        The log file (rewritten atomically: temporary file, fsync, ``os.replace``).
    """
    p = log_path(root, name)
    p.parent.mkdir(parents=True, exist_ok=True)
    old = read_campaign_log(root, name)
    ids = [e.get("id") for e in old]
    if entry.get("id") in ids:
        entries = [entry if e.get("id") == entry.get("id") else e for e in old]
    else:
        entries = old + [entry]
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(entries, fh, indent=2, default=str)
        fh.write("\n")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, p)
    return p
