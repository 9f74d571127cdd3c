"""Chart data (DataFrames, testable) and Altair charts of the Query page.

* Vcr against diameter: the surrogate's median and 95 % band, the query, the FE training points
  of the same material pair and morphology;
* DR against velocity: the same for DR;
* deposition window: P(bond) = P(v > Vcr) against velocity, with v/Vcr on the tooltip.

Every sweep keeps the other query fields and is one vectorised ``predict`` call.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from csrom.dashboard.models import category, sweep, sweep_range
from csrom.surrogate.model_set import SurrogateSet

N = 60
DIAMETER_HARD = (0.5, 500.0)
VELOCITY_HARD = (1.0, 3000.0)


def _curve(df: pd.DataFrame, x: str, names: tuple[str, str, str]) -> pd.DataFrame:
    out = pd.DataFrame(
        {
            "x": df[x].to_numpy(float),
            "y": df[names[0]].to_numpy(float),
            "lo": df[names[1]].to_numpy(float),
            "hi": df[names[2]].to_numpy(float),
            "needs_fe": df["needs_fe"].to_numpy(bool),
        }
    )
    out["trust"] = np.where(out["needs_fe"], "FE run needed", "surrogate answer")
    return out


def vcr_vs_diameter(query: dict, sset: SurrogateSet, n: int = N) -> pd.DataFrame:
    """Vcr curve over diameter: columns ``x`` (um), ``y``, ``lo``, ``hi`` (m/s), ``needs_fe``,
    ``trust``."""
    lo, hi = sweep_range(
        sset, "vcr", category(query), "diameter_um", query["diameter_um"], (10, 80), DIAMETER_HARD
    )
    # the schema wants the oxide shell thinner than a tenth of the diameter: the curve starts
    # where the query's oxide is allowed (the query itself satisfies it, so lo stays below hi)
    lo = max(lo, 10.0 * float(query.get("oxide_thickness_um") or 0.0) * (1.0 + 1e-6))
    q = dict(query, velocity_m_s=None)
    df = sweep(q, sset, "diameter_um", np.linspace(lo, hi, n))
    return _curve(df, "diameter_um", ("vcr_m_s", "vcr_lo_m_s", "vcr_hi_m_s"))


def dr_vs_velocity(query: dict, sset: SurrogateSet, n: int = N) -> pd.DataFrame:
    """DR curve over velocity (m/s): columns as ``vcr_vs_diameter``."""
    v = query.get("velocity_m_s")
    lo, hi = sweep_range(sset, "dr", category(query), "velocity_m_s", v, (300, 1000), VELOCITY_HARD)
    df = sweep(query, sset, "velocity_m_s", np.linspace(lo, hi, n))
    return _curve(df, "velocity_m_s", ("dr", "dr_lo", "dr_hi"))


def deposition_window(query: dict, sset: SurrogateSet, vcr: dict, n: int = N) -> pd.DataFrame:
    """P(bond) over velocity around the predicted Vcr.

    Parameters
    ----------
    vcr : dict
        The query's answer (``vcr_lo_m_s``, ``vcr_hi_m_s``): the range is 0.6 x its lower to
        1.4 x its upper bound, widened to the query velocity.

    Returns
    -------
    DataFrame
        ``velocity_m_s``, ``p_bond``, ``v_over_vcr`` (empty when there is no Vcr).
    """
    lo_v, hi_v = vcr.get("vcr_lo_m_s"), vcr.get("vcr_hi_m_s")
    if lo_v is None or hi_v is None:
        return pd.DataFrame(columns=["velocity_m_s", "p_bond", "v_over_vcr"])
    lo, hi = 0.6 * lo_v, 1.4 * hi_v
    v = query.get("velocity_m_s")
    if v is not None:
        lo, hi = min(lo, 0.9 * v), max(hi, 1.1 * v)
    lo, hi = max(VELOCITY_HARD[0], lo), min(VELOCITY_HARD[1], hi)
    df = sweep(query, sset, "velocity_m_s", np.linspace(lo, hi, n))
    return df[["velocity_m_s", "p_bond", "v_over_vcr"]].reset_index(drop=True)


def training_points(results: pd.DataFrame | None, query: dict, output: str) -> pd.DataFrame:
    """FE training rows of ``output`` in the query's category (finite target only)."""
    cols = {"vcr": ("diameter_um", "vcr_m_s"), "dr": ("velocity_m_s", "dr")}[output]
    keep = ["diameter_um", "velocity_m_s", "particle_temperature_K", cols[1], "resolution"]
    if results is None or results.empty or cols[1] not in results:
        return pd.DataFrame(columns=["x", "y", *keep])
    cat = category(query)
    m = (
        (results["output"] == output)
        & (results["particle_material"] == cat[0])
        & (results["substrate_material"] == cat[1])
        & (results["morphology"] == cat[2])
        & np.isfinite(pd.to_numeric(results[cols[1]], errors="coerce"))
    )
    sub = results.loc[m, [c for c in keep if c in results]].copy()
    sub["x"], sub["y"] = sub[cols[0]], sub[cols[1]]
    return sub.reset_index(drop=True)


# ----------------------------------------------------------------------------------------------
def band_chart(
    curve: pd.DataFrame,
    points: pd.DataFrame,
    x_title: str,
    y_title: str,
    x_now: float | None,
    color: str = "#1f77b4",
    color_by: str | None = None,
):
    """Altair chart: 95 % band, median line, FE points and a rule at the query's ``x``.

    ``color_by``: a column of ``points`` that colours them (the input the curve holds fixed).
    """
    import altair as alt

    x = alt.X("x:Q", title=x_title, scale=alt.Scale(zero=False))
    y = alt.Y("y:Q", title=y_title, scale=alt.Scale(zero=False))
    band = (
        alt.Chart(curve)
        .mark_area(opacity=0.25, color=color)
        .encode(x=x, y=alt.Y("lo:Q", title=y_title), y2="hi:Q")
    )
    line = alt.Chart(curve).mark_line(color=color).encode(x=x, y=y, tooltip=["x", "y", "trust"])
    layers = [band, line]
    if not points.empty:
        tips = [c for c in ("diameter_um", "velocity_m_s", "particle_temperature_K") if c in points]
        enc = {"x": "x:Q", "y": "y:Q", "tooltip": [*tips, "y"]}
        if color_by in points:
            enc["color"] = alt.Color(
                f"{color_by}:Q", scale=alt.Scale(scheme="viridis"), title=color_by
            )
        layers.append(alt.Chart(points).mark_circle(size=50, opacity=0.9).encode(**enc))
    if x_now is not None:
        layers.append(
            alt.Chart(pd.DataFrame({"x": [x_now]}))
            .mark_rule(color="red", strokeDash=[4, 3])
            .encode(x="x:Q")
        )
    return alt.layer(*layers).properties(height=280)


def window_chart(window: pd.DataFrame, v_now: float | None):
    """Altair chart of P(bond) against velocity with the query velocity marked."""
    import altair as alt

    base = alt.Chart(window).encode(
        x=alt.X("velocity_m_s:Q", title="impact velocity (m/s)", scale=alt.Scale(zero=False))
    )
    area = base.mark_area(opacity=0.3, color="#2ca02c").encode(
        y=alt.Y("p_bond:Q", title="P(bond)", scale=alt.Scale(domain=[0, 1])),
        tooltip=["velocity_m_s", "p_bond", "v_over_vcr"],
    )
    layers = [area, base.mark_line(color="#2ca02c").encode(y="p_bond:Q")]
    if v_now is not None:
        layers.append(
            alt.Chart(pd.DataFrame({"velocity_m_s": [v_now]}))
            .mark_rule(color="red", strokeDash=[4, 3])
            .encode(x="velocity_m_s:Q")
        )
    return alt.layer(*layers).properties(height=240)
