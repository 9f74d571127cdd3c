"""Pinned queries: up to four answers side by side, their curves overlaid, coloured by pin.

A pin is a plain dict ``{"id": "P1", "label", "query", "answer"}`` (the ``predict_one``
answer when it was pinned); the list lives in the Streamlit session (``ui.pins``). Ids are the
lowest free ``P1`` .. ``P4``, and each id keeps its colour, so unpinning one does not recolour
the others. Overlays are recomputed from the current surrogates: one frame per chart with a
``pin`` column (``overlay``).
"""

from __future__ import annotations

import pandas as pd

from csrom.dashboard import plots
from csrom.dashboard.answers import trust_state
from csrom.dashboard.labels import label
from csrom.surrogate.model_set import SurrogateSet
from csrom.surrogate.outputs import OUTPUTS

MAX_PINS = 4
#: colour of each pin id (the first four of Tableau 10)
COLORS = {"P1": "#1f77b4", "P2": "#ff7f0e", "P3": "#2ca02c", "P4": "#d62728"}
#: the overlays: key -> (x field, y title)
CHARTS = {
    "vcr": ("diameter_um", OUTPUTS["vcr"].title),
    "window": ("velocity_m_s", label("p_bond")),
    "dr": ("velocity_m_s", OUTPUTS["dr"].title),
}


def pin_label(query: dict) -> str:
    """Short words of a query: ``"40 um pure aluminium on pure aluminium, 650 m/s, 473 K"``
    (angle, oxide and shape only when they are not the reference ones)."""
    q = query
    text = f"{q['diameter_um']:g} um {q['particle_material']} on {q['substrate_material']}"
    if q.get("morphology", "sphere") != "sphere":
        text += f", {q['morphology']}"
    if q.get("velocity_m_s") is not None:
        text += f", {q['velocity_m_s']:g} m/s"
    text += f", {q['particle_temperature_K']:g} K"
    if q.get("impact_angle_deg", 90.0) != 90.0:
        text += f", {q['impact_angle_deg']:g} deg"
    if q.get("oxide_thickness_um"):
        text += f", oxide {q['oxide_thickness_um']:g} um"
    return text.replace("_", " ")


def add_pin(pins: list[dict], query: dict, answer: dict) -> tuple[list[dict], str, str]:
    """``pins`` with ``query`` added, the outcome and a message for the page.

    Returns
    -------
    pins : list of dict
    outcome : "pinned" | "already" | "full"
        The same query is not pinned twice; at ``MAX_PINS`` nothing is added ("full") and the
        message says to unpin one first.
    message : str
    """
    for p in pins:
        if p["query"] == query:
            return pins, "already", f"Already pinned as {p['id']}."
    if len(pins) >= MAX_PINS:
        return (
            pins,
            "full",
            (
                f"{MAX_PINS} queries are pinned, the most that can be compared: unpin one on the "
                "Compare page first."
            ),
        )
    used = {p["id"] for p in pins}
    pid = next(k for k in COLORS if k not in used)
    pin = {"id": pid, "label": pin_label(query), "query": dict(query), "answer": dict(answer)}
    new = sorted([*pins, pin], key=lambda p: p["id"])
    return new, "pinned", f"Pinned as {pid} ({pin['label']})."


def remove_pin(pins: list[dict], pid: str) -> list[dict]:
    """``pins`` without the pin ``pid``."""
    return [p for p in pins if p["id"] != pid]


def pins_table(pins: list[dict]) -> pd.DataFrame:
    """One row per pin: the query, every output with its interval (rounded to the output's
    decimals), the trust state (field names and state keys; ``labels.table`` names them)."""
    rows = []
    for p in pins:
        a = p["answer"]
        row = {"pin": f"{p['id']}: {p['label']}", "trust": trust_state(a)}
        for spec in OUTPUTS.values():
            for c in (spec.columns[0], spec.columns[2], spec.columns[3]):
                v = a.get(c)
                row[c] = None if v is None else round(float(v), spec.decimals)
        for c in ("p_bond", "v_over_vcr"):
            row[c] = None if a.get(c) is None else round(float(a[c]), 3)
        rows.append(row)
    df = pd.DataFrame(rows)
    # outputs no pin has a value for are left out
    return df.dropna(axis=1, how="all") if not df.empty else df


def overlay(pins: list[dict], sset: SurrogateSet) -> dict[str, pd.DataFrame]:
    """The overlay frames of the pinned queries.

    Returns
    -------
    dict
        ``vcr`` (Vcr against diameter), ``window`` (P(bond) against velocity), ``dr`` (DR against
        velocity): each with ``pin`` (``"P1: ..."``), ``x``, ``y``, ``query``
        (True on the pinned query's own point, False on the curve) and, for the surrogate
        curves, ``lo``/``hi``; a pin without a prediction has no rows.
    """
    out = {k: [] for k in CHARTS}
    for p in pins:
        q, name, a = p["query"], f"{p['id']}: {p['label']}", p["answer"]
        v = q.get("velocity_m_s")
        c = plots.vcr_vs_diameter(q, sset)
        out["vcr"].append(c.assign(pin=name, query=False))
        out["vcr"] += _mark(name, q["diameter_um"], a.get("vcr_m_s"))
        if v is not None:
            out["dr"].append(plots.dr_vs_velocity(q, sset).assign(pin=name, query=False))
            out["dr"] += _mark(name, v, a.get("dr"))
        w = plots.deposition_window(q, sset, a)
        if not w.empty:
            out["window"].append(
                pd.DataFrame({"pin": name, "x": w["velocity_m_s"], "y": w["p_bond"]}).assign(
                    query=False
                )
            )
            out["window"] += _mark(name, v, a.get("p_bond"))
    frames = {}
    for k, parts in out.items():
        df = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()
        if not df.empty:
            df = df[pd.to_numeric(df["y"], errors="coerce").notna()].reset_index(drop=True)
        frames[k] = df if not df.empty else pd.DataFrame(columns=["pin", "x", "y", "query"])
    return frames


def _mark(pin: str, x, y) -> list[pd.DataFrame]:
    """The pinned query's own point on a chart (none without a value)."""
    if x is None or y is None:
        return []
    return [pd.DataFrame({"pin": [pin], "x": [float(x)], "y": [float(y)], "query": [True]})]


def pin_colors(pins: list[dict]) -> dict[str, str]:
    """``{"P1: ...": colour}`` of the pins (the legend's names)."""
    return {f"{p['id']}: {p['label']}": COLORS[p["id"]] for p in pins}


def overlay_chart(frame: pd.DataFrame, key: str, colors: dict[str, str]):
    """Altair overlay of one ``CHARTS`` entry, one colour per pin (legend: the pins)."""
    import altair as alt

    x_field, y_title = CHARTS[key]
    x_title = label(x_field)
    names = list(colors)
    color = alt.Color(
        "pin:N",
        title=label("pin"),
        scale=alt.Scale(domain=names, range=[colors[n] for n in names]),
        legend=alt.Legend(orient="bottom", direction="vertical", labelLimit=600),
    )
    x = alt.X("x:Q", title=x_title, scale=alt.Scale(zero=False))
    y = alt.Y("y:Q", title=y_title, scale=alt.Scale(zero=False))
    tips = [
        alt.Tooltip("pin:N", title=label("pin")),
        alt.Tooltip("x:Q", title=x_title, format=".4g"),
        alt.Tooltip("y:Q", title=y_title, format=".4g"),
    ]
    is_query = frame["query"].astype(bool) if "query" in frame else False
    curve, marks = alt.Chart(frame[~is_query]), alt.Chart(frame[is_query])
    layers = []
    if "lo" in frame and frame["lo"].notna().any():
        band = curve.mark_area(opacity=0.15)
        layers.append(band.encode(x=x, y=alt.Y("lo:Q", title=y_title), y2="hi:Q", color=color))
    layers.append(curve.mark_line().encode(x=x, y=y, color=color, tooltip=tips))
    point = marks.mark_point(filled=True, size=90, shape="diamond")
    layers.append(point.encode(x=x, y=y, color=color, tooltip=tips))
    return alt.layer(*layers).properties(height=300)
