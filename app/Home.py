"""csrom dashboard, Query page: instant surrogate answers with their trust state (docs/app.md)."""

import time
from functools import partial

import pandas as pd
import streamlit as st

from csrom.dashboard import answers, config, labels, panels, plots, png, ui
from csrom.dashboard.gallery import gallery_sections
from csrom.dashboard.jobs import nearest_section
from csrom.dashboard.models import answer
from csrom.surrogate.outputs import OUTPUTS

st.set_page_config(
    page_title="csrom: feedstock query", page_icon=":material/target:", layout="wide"
)
st.title("Feedstock query")
st.caption("Will this powder bond at this velocity, and how flat will the splats be?")

q, err = ui.current_query()
sset = ui.models()
if err:
    st.error(err)
    st.stop()
if sset is None:
    ui.no_models_message()
    st.stop()

t0 = time.perf_counter()
ans = answer(q, sset)
ms = 1e3 * (time.perf_counter() - t0)
txt = answers.answer_text(ans)
cov = ui.coverage()

ui.trust_badge(ans)
c1, c2, c3, c4 = st.columns(4)
c1.metric("Critical velocity Vcr", txt["vcr"], help="GP mean of the FE grid value")
c1.caption(answers.vcr_caption(ans, cov.get("vcr")))
c2.metric("P(bond) at this velocity", txt["p_bond"], help="P(v > threshold), honest interval")
c3.metric("v / Vcr", txt["v_over_vcr"])
c4.metric("Deformation ratio DR", txt["dr"], help=OUTPUTS["dr"].title)
if txt["dr_interval"]:
    c4.caption(f"{txt['dr_interval']}; {answers.coverage_text(cov.get('dr'))}")
st.caption(f"answered in {ms:.0f} ms from the surrogates in {config.models_dir()}")

results, _ = ui.store()
state = answers.trust_state(ans)
nearest = panels.nearest_run(results, q, "dr")
st.subheader("Splat shape, temperature and rebound")
rows = answers.output_rows(ans, cov, nearest)
st.table(labels.table(pd.DataFrame(rows)), hide_index=True)
near_text = answers.nearest_text(rows, nearest)
if near_text:
    st.caption(near_text)

b1, b2 = st.columns(2)
with b1:
    ui.pin_button(q, ans)
    if ui.pins():
        st.page_link(
            "pages/5_Compare.py", label="Compare the pinned queries", icon=":material/compare:"
        )
with b2:
    ui.answer_downloads([("query", q, ans)], "csrom_answer", key="answer")


def no_curve(name: str) -> str:
    """Why a chart of ``name`` is not drawn (the panel's sentence instead of empty axes)."""
    if state == "unsupported":
        return f"No {OUTPUTS[name].label} curve: {answers.badge(ans)['text']}."
    why = answers.output_reasons(ans, name)
    return f"No {OUTPUTS[name].label} curve for this query" + (f": {why[0]}" if why else ".")


left, right = st.columns(2)
with left:
    st.subheader("Vcr against diameter")
    curve = plots.vcr_vs_diameter(q, sset)
    if plots.has_values(curve):
        pts = plots.training_points(results, q, "vcr")
        args = (curve, pts, "diameter_um", "vcr", q["diameter_um"])
        by = {"color_by": "particle_temperature_K"}
        st.altair_chart(plots.band_chart(*args, **by), width="stretch")
        st.caption(
            "line: surrogate (GP mean of the FE grid value), band: 95 % interval of the "
            "threshold, dots: FE runs of this material pair and morphology coloured by "
            "particle temperature (K; the curve is at the query's), red: this query"
        )
        ui.png_button(partial(png.band_png, *args, **by), "vcr_vs_diameter.png", "png_vcr")
    else:
        st.info(no_curve("vcr"))
with right:
    deform = [n for n, s in OUTPUTS.items() if s.run == "dr"]
    name = st.selectbox(
        "Deformation output against velocity",
        deform,
        format_func=labels.output_title,
        key="deform_output",
    )
    curve = plots.output_vs_velocity(q, sset, name)
    if plots.has_values(curve):
        pts = plots.training_points(results, q, name)
        args = (curve, pts, "velocity_m_s", name, q["velocity_m_s"])
        by = {"color": "#ff7f0e", "color_by": "diameter_um"}
        st.altair_chart(plots.band_chart(*args, **by), width="stretch")
        st.caption(
            "line: surrogate, band: 95 % interval, dots: FE deformation runs of this material "
            "pair and morphology coloured by diameter (um), red: this query"
        )
        note = plots.peak_note(curve, name)
        if note:
            st.caption(note)
        ui.png_button(partial(png.band_png, *args, **by), f"{name}_vs_velocity.png", "png_dr")
    else:
        st.info(no_curve(name))

left, right = st.columns(2)
with left:
    st.subheader("Deposition window")
    win = plots.deposition_window(q, sset, ans)
    limit = panels.upper_limit(results, q)
    if win.empty or not win["p_bond"].notna().any():
        st.info(f"No deposition window: no Vcr prediction for this query; {limit['text']}.")
    else:
        st.altair_chart(plots.window_chart(win, q["velocity_m_s"]), width="stretch")
        st.caption(panels.window_text(win, limit))
        draw = partial(png.window_png, win, q["velocity_m_s"])
        ui.png_button(draw, "deposition_window.png", "png_win")
with right:
    st.subheader("Mid cross-section (PEEQ) of the nearest FE run")
    gallery = [e for root in config.layers().stores for e in gallery_sections(root)]
    sec = nearest_section(q, config.app_runs_dir(), gallery)
    pair = f"{q['particle_material']} on {q['substrate_material']}, {q['morphology']}"
    if sec is None:
        st.info(
            f"No cross-section of an FE run of {pair.replace('_', ' ')}: pictures are kept for "
            "FE runs made from this app (Run FE now) and for the training runs of the gallery "
            "(`csrom gallery`), and only a run of the same material pair and morphology is "
            "shown."
        )
    else:
        text = panels.describe_run(sec["feedstock"], q)
        st.image(sec["png"], caption=f"{sec['source']}: {text}")
