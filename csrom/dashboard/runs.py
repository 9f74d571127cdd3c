"""Text and tables of the Run FE now page: support check, estimates, queue, job list, FE
beside the surrogate.

Estimates come from measured costs: the ``wall_s`` of the finished runs of the same output and
resolution in the stores the app reads (``fe_cost``: median, range and count; none when the
store has no run at that fidelity), plus the median refit time of earlier app jobs
(``refit_cost``). The queue (``queue_rows``): one app FE job runs at a time, so the jobs ahead of
a new one are all active jobs, and each one's remaining time is its estimate less the time it
has run (``run_started`` in its status).
"""

from __future__ import annotations

import statistics
import time

import pandas as pd

from csrom.feedstock import Feedstock

NAMES = {"vcr": "Critical-velocity search", "dr": "Deformation run"}


def fe_support(query: dict) -> tuple[bool, list[str]]:
    """Whether fe_core can run this query (``Feedstock.fe_support``)."""
    return Feedstock.from_dict(query).fe_support()


def job_rows(statuses: list[dict], user: str | None = None) -> list[dict]:
    """One row per job for the history table (newest first); with ``user`` (an
    ``access.user_key``) a column ``by``: "you" or "another user"."""
    rows = []
    for st in statuses:
        job = st.get("job") or {}
        q = job.get("query")
        row = {
            "job": st["id"],
            "state": st.get("state"),
            "outputs": ", ".join(job.get("outputs", [])),
            "query": Feedstock.from_dict(q).describe() if q else "",
            "message": st.get("message", ""),
        }
        if user is not None:
            row["by"] = "you" if job.get("user") == user else "another user"
        rows.append(row)
    return rows


def duration_text(seconds: float | None) -> str:
    """``1.4 s``, ``46 s``, ``3 min 05 s``, ``1 h 05 min`` (``unknown`` for None)."""
    if seconds is None:
        return "unknown"
    s = max(0.0, float(seconds))
    if s < 10:
        return f"{s:.1f} s"
    if s < 120:
        return f"{s:.0f} s"
    m = int(round(s)) // 60
    if m < 60:
        return f"{m} min {int(round(s)) % 60:02d} s"
    return f"{m // 60} h {m % 60:02d} min"


def fe_cost(results: pd.DataFrame, output: str, resolution: int | None) -> dict:
    """Measured cost of one ``output`` run at ``resolution`` elements per radius.

    Parameters
    ----------
    results : DataFrame
        The stores' runs (``load_results``; failed rows, if any, are left out).
    output : "vcr" | "dr"
    resolution : int or None
        The fidelity the job will run at (None: unknown, no estimate).

    Returns
    -------
    dict
        ``output``, ``resolution``, ``n`` (finished runs at that fidelity), ``median_s``,
        ``min_s``, ``max_s`` (None when ``n == 0``).
    """
    out = {"output": output, "resolution": resolution, "n": 0}
    out.update(median_s=None, min_s=None, max_s=None)
    if resolution is None or results is None or results.empty:
        return out
    m = (results["output"] == output) & (results["resolution"] == int(resolution))
    if "status" in results:
        m &= results["status"] == "done"
    wall = pd.to_numeric(results.loc[m, "wall_s"], errors="coerce").dropna()
    if len(wall):
        out.update(
            n=int(len(wall)),
            median_s=float(wall.median()),
            min_s=float(wall.min()),
            max_s=float(wall.max()),
        )
    return out


def cost_text(cost: dict) -> str:
    """One line for the page: the estimate of one output, or why there is none."""
    name, res = NAMES.get(cost["output"], cost["output"]), cost["resolution"]
    at = f"at R/{res}" if res is not None else "at an unknown resolution"
    if not cost["n"]:
        return f"{name} {at}: no finished run at this fidelity in the store, so no estimate."
    runs = "run" if cost["n"] == 1 else "runs"
    return (
        f"{name} {at}: about {duration_text(cost['median_s'])} (median; "
        f"{duration_text(cost['min_s'])} to {duration_text(cost['max_s'])} over "
        f"{cost['n']} finished {runs})."
    )


def refit_cost(statuses: list[dict]) -> float | None:
    """Median refit wall time of the finished app jobs (``result.json`` ``refit_s``)."""
    times = [
        float(st["result"]["refit_s"])
        for st in statuses
        if st.get("state") == "done" and (st.get("result") or {}).get("refit_s") is not None
    ]
    return statistics.median(times) if times else None


def job_estimate_s(
    outputs: list[str], resolutions: dict, results: pd.DataFrame, refit_s: float | None
) -> float | None:
    """Estimated wall time of a job (medians of its outputs plus the refit); None when any
    output has no measured cost."""
    total = 0.0
    for out in outputs:
        med = fe_cost(results, out, resolutions.get(out))["median_s"]
        if med is None:
            return None
        total += med
    return total + (refit_s or 0.0)


def queue_rows(
    active: list[dict],
    results: pd.DataFrame,
    refit_s: float | None = None,
    user: str | None = None,
    now: float | None = None,
) -> list[dict]:
    """The active jobs, oldest first, with their estimated remaining time.

    Returns
    -------
    list of dict
        ``job``, ``state``, ``outputs``, ``by`` (with ``user``), ``estimate_s`` (whole job),
        ``remaining_s`` (the estimate less the time since it started running, at least 0;
        None when unknown), ``remaining`` (text).
    """
    now = time.time() if now is None else now
    rows = []
    for st in sorted(active, key=lambda s: s["id"]):
        job = st.get("job") or {}
        est = job_estimate_s(job.get("outputs", []), job.get("resolutions") or {}, results, refit_s)
        started = st.get("run_started") if st.get("state") != "queued" else None
        remaining = None if est is None else max(0.0, est - (now - started if started else 0.0))
        row = {
            "job": st["id"],
            "state": st.get("state"),
            "outputs": ", ".join(job.get("outputs", [])),
            "estimate_s": est,
            "remaining_s": remaining,
            "remaining": duration_text(remaining),
        }
        if user is not None:
            row["by"] = "you" if job.get("user") == user else "another user"
        rows.append(row)
    return rows


def queue_text(rows: list[dict], new_estimate_s: float | None) -> str:
    """The queue in one paragraph: jobs ahead, running, remaining times, the new job's wait."""
    if not rows:
        wait = "" if new_estimate_s is None else f", about {duration_text(new_estimate_s)}"
        return f"The FE queue is empty: a new job starts at once{wait}."
    running = [r for r in rows if r["state"] != "queued"]
    queued = len(rows) - len(running)
    parts = [f"{len(rows)} job(s) ahead of a new one ({len(running)} running, {queued} queued)"]
    for r in running:
        parts.append(f"job {r['job']} ({r['outputs']}) has about {r['remaining']} left")
    known = [r["remaining_s"] for r in rows]
    if all(k is not None for k in known):
        wait = sum(known)
        total = (
            ""
            if new_estimate_s is None
            else (f", done in about {duration_text(wait + new_estimate_s)}")
        )
        parts.append(f"a new job would start in about {duration_text(wait)}{total}")
    else:
        parts.append("a new job's wait is unknown (a job ahead has no measured cost)")
    return "; ".join(parts) + "."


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
