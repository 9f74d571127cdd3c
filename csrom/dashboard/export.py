"""Answers for download: CSV and JSON carrying the model hash, code and physics versions.

``provenance`` names what made the numbers: ``model_hash`` (SHA-256 over the model file's
bytes and the cards' training-data hashes, so two folders with the same fitted models and data
give the same hash), ``code_version`` (``csrom.version.code_version``), ``physics_version``
and the time of the export. CSV and JSON keep the field names of the library (they load back
into ``csrom.predict``); the pages show the same columns with human labels.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
from pathlib import Path

import pandas as pd

from csrom.dashboard.answers import output_state, trust_state
from csrom.dashboard.config import MODEL_FILE
from csrom.surrogate.outputs import OUTPUTS
from csrom.version import PHYSICS_VERSION, code_version


def model_hash(models_dir: str | Path) -> str | None:
    """SHA-256 of the model file and the ``data_hash_sha256`` of each card (None without a
    model file)."""
    folder = Path(models_dir)
    h = hashlib.sha256()
    try:
        with open(folder / MODEL_FILE, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    for name in OUTPUTS:
        try:
            card = json.loads((folder / f"card_{name}.json").read_text())
        except (OSError, ValueError):
            continue
        h.update(f"{name}:{card.get('data_hash_sha256', '')}".encode())
    return h.hexdigest()


def provenance(models_dir: str | Path, digest: str | None = None) -> dict:
    """What made the answers: ``model_hash``, ``code_version``, ``physics_version``,
    ``exported`` (ISO time). ``digest``: a hash already computed (the page caches it)."""
    return {
        "model_hash": digest if digest is not None else model_hash(models_dir),
        "code_version": code_version(),
        "physics_version": PHYSICS_VERSION,
        "exported": _dt.datetime.now().isoformat(timespec="seconds"),
    }


def record(pin: str, query: dict, answer: dict) -> dict:
    """One flat row: ``pin``, the query fields, every output's mean, std and interval with its
    trust state, ``p_bond``, ``v_over_vcr``, ``trust``, ``reasons`` (joined by ``"; "``)."""
    row = {"pin": pin, **query}
    for name, spec in OUTPUTS.items():
        for c in spec.columns:
            row[c] = answer.get(c)
        row[f"trust_{name}"] = output_state(answer, name)
    row["p_bond"], row["v_over_vcr"] = answer.get("p_bond"), answer.get("v_over_vcr")
    row["trust"] = trust_state(answer)
    row["reasons"] = "; ".join(answer.get("reasons") or [])
    return row


def to_csv(items: list[tuple[str, dict, dict]], prov: dict) -> bytes:
    """CSV bytes: one ``record`` per ``(pin, query, answer)`` with the provenance columns."""
    rows = [{**record(*it), **prov} for it in items]
    return pd.DataFrame(rows).to_csv(index=False, float_format="%.10g").encode()


def to_json(items: list[tuple[str, dict, dict]], prov: dict) -> bytes:
    """JSON bytes: ``{"provenance": prov, "answers": [{"pin", "query", "answer"}]}`` (the
    whole ``predict_one`` answer of each)."""
    answers = [{"pin": pin, "query": q, "answer": a} for pin, q, a in items]
    return json.dumps({"provenance": prov, "answers": answers}, indent=1, default=str).encode()
