"""Text and tables of the Run FE now page: support check, job list, FE beside the surrogate."""

from __future__ import annotations

import pandas as pd

from csrom.feedstock import Feedstock


def fe_support(query: dict) -> tuple[bool, list[str]]:
    """Whether fe_core can run this query (``Feedstock.fe_support``)."""
    return Feedstock.from_dict(query).fe_support()


def job_rows(statuses: list[dict]) -> list[dict]:
    """One row per job for the history table (newest first)."""
    rows = []
    for st in statuses:
        job = st.get("job") or {}
        q = job.get("query")
        rows.append(
            {
                "job": st["id"],
                "state": st.get("state"),
                "outputs": ", ".join(job.get("outputs", [])),
                "query": Feedstock.from_dict(q).describe() if q else "",
                "message": st.get("message", ""),
            }
        )
    return rows


def _fmt(v, unit: str = "") -> str:
    if v is None:
        return "-"
    return f"{v:.0f} {unit}".strip() if unit else f"{v:.3f}"


def comparison(status: dict, after: dict | None) -> pd.DataFrame:
    """FE value beside the surrogate before the run and after the refit.

    Parameters
    ----------
    status : dict
        ``jobs.status`` of a done job (``result`` with ``fe`` and ``old_answer``).
    after : dict, optional
        ``predict_one`` answer of the refitted surrogates for the job's query.
    """
    res = status.get("result") or {}
    old = res.get("old_answer") or {}
    rows = []
    for r in res.get("fe", []):
        if r["output"] == "vcr":
            name, col, unit = "Vcr", "vcr_m_s", "m/s"
        else:
            name, col, unit = "DR", "dr", ""
        rows.append(
            {
                "quantity": name,
                "FE": _fmt(r.get(col), unit) if r.get("status") == "done" else "failed",
                "surrogate before": _fmt(old.get(col), unit),
                "surrogate after refit": _fmt((after or {}).get(col), unit),
                "resolution": r.get("resolution"),
                "FE wall time (s)": None if r.get("wall_s") is None else round(r["wall_s"], 1),
            }
        )
    return pd.DataFrame(rows)
