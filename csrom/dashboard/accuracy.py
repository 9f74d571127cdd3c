"""The Accuracy vs cost page: the ``csrom accuracy-cost --json`` table and error against time."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from csrom.impact.accuracy_cost import TABLE_COLUMNS as COLUMNS


def load(path: str | Path) -> tuple[dict | None, str | None]:
    """The accuracy-cost result (``csrom.impact.accuracy_cost.accuracy_cost`` dict) or why not.

    Returns
    -------
    data : dict or None
    message : str or None
        For the page when there is no usable file.
    """
    p = Path(path)
    if not p.is_file():
        return None, (
            f"No accuracy-cost table yet ({p}): run `csrom accuracy-cost --levels 8,12,16 "
            f"--json > {p}`."
        )
    try:
        data = json.loads(p.read_text())
    except ValueError as exc:
        return None, f"{p} is not valid JSON ({exc})."
    if not isinstance(data, dict) or not isinstance(data.get("levels"), list):
        return None, f"{p} has no 'levels' list (expected `csrom accuracy-cost --json` output)."
    return data, None


def table(data: dict) -> pd.DataFrame:
    """One row per resolution level, the ``COLUMNS`` present in the file first."""
    df = pd.DataFrame(data["levels"])
    front = [c for c in COLUMNS if c in df]
    return df[front + [c for c in df.columns if c not in front]]


def error_vs_time(data: dict) -> pd.DataFrame:
    """Long table for the plot: ``quantity``, ``resolution``, ``wall_s``, ``abs_error``.

    The error of a level is its difference from the finest level (so the finest has 0).
    """
    rows = []
    for r in data["levels"]:
        for q, err, wall in (
            ("DR (-)", "dr_diff_from_finest", "wall_s_dr_run"),
            ("Vcr (m/s)", "vcr_diff_from_finest_m_s", "wall_s_vcr"),
        ):
            e, w = r.get(err), r.get(wall)
            if e is None or w is None or not np.isfinite([e, w]).all():
                continue
            rows.append(
                {
                    "quantity": q,
                    "resolution": r.get("resolution"),
                    "wall_s": float(w),
                    "abs_error": abs(float(e)),
                }
            )
    return pd.DataFrame(rows, columns=["quantity", "resolution", "wall_s", "abs_error"])


def chart(long: pd.DataFrame):
    """Altair: |error from the finest level| against wall time, one panel per quantity."""
    import altair as alt

    base = alt.Chart(long).encode(
        x=alt.X("wall_s:Q", title="wall time (s)", scale=alt.Scale(type="log")),
        y=alt.Y("abs_error:Q", title="|difference from the finest level|"),
        tooltip=["resolution", "wall_s", "abs_error"],
    )
    layer = base.mark_line(point=True) + base.mark_text(dy=-10).encode(text="resolution:N")
    return (
        layer.properties(height=220, width=300)
        .facet(column=alt.Column("quantity:N", title=None))
        .resolve_scale(y="independent", x="independent")
    )
