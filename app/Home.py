"""csrom dashboard, Query page: instant surrogate answers with a trust badge (docs/app.md)."""

import time

import streamlit as st

from csrom.dashboard import config, plots, ui
from csrom.dashboard.gallery import gallery_sections
from csrom.dashboard.jobs import nearest_section
from csrom.dashboard.models import answer
from csrom.dashboard.query import answer_text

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
txt = answer_text(ans)

c1, c2, c3, c4 = st.columns(4)
c1.metric("Critical velocity Vcr", txt["vcr"], help="median of the surrogate")
c1.caption(txt["vcr_interval"])
c2.metric("P(bond) at this velocity", txt["p_bond"], help="P(v > Vcr) from the Vcr predictive")
c3.metric("v / Vcr", txt["v_over_vcr"])
c4.metric("Deformation ratio DR", txt["dr"])
c4.caption(txt["dr_interval"])
ui.trust_badge(ans)
st.caption(f"answered in {ms:.0f} ms from the surrogates in {config.models_dir()}")
st.page_link(
    "pages/1_Run_FE_now.py", label="Run FE now for this query", icon=":material/play_circle:"
)

results, _ = ui.store()
left, right = st.columns(2)
with left:
    st.subheader("Vcr against diameter")
    curve = plots.vcr_vs_diameter(q, sset)
    pts = plots.training_points(results, q, "vcr")
    st.altair_chart(
        plots.band_chart(
            curve,
            pts,
            "diameter (um)",
            "Vcr (m/s)",
            q["diameter_um"],
            color_by="particle_temperature_K",
        ),
        width="stretch",
    )
    st.caption(
        "line: surrogate median, band: 95 % interval, dots: FE runs of this material "
        "pair coloured by particle temperature (the curve is at the query's), red: this query"
    )
with right:
    st.subheader("DR against velocity")
    curve = plots.dr_vs_velocity(q, sset)
    pts = plots.training_points(results, q, "dr")
    st.altair_chart(
        plots.band_chart(
            curve,
            pts,
            "impact velocity (m/s)",
            "DR (-)",
            q["velocity_m_s"],
            color="#ff7f0e",
            color_by="diameter_um",
        ),
        width="stretch",
    )
    st.caption("dots: FE deformation runs of this material pair, coloured by diameter")
left, right = st.columns(2)
with left:
    st.subheader("Deposition window")
    win = plots.deposition_window(q, sset, ans)
    if win.empty:
        st.info("No Vcr prediction for this query, so no deposition window.")
    else:
        st.altair_chart(plots.window_chart(win, q["velocity_m_s"]), width="stretch")
        st.caption("P(bond) = P(v > Vcr): the particle bonds to the right of the rise")
with right:
    st.subheader("Mid cross-section (PEEQ) of the nearest FE run")
    sec = nearest_section(q, config.app_runs_dir(), gallery_sections(config.data_root()))
    if sec is None:
        st.info(
            "Cross-sections are kept for FE runs made from this app (Run FE now) and for the "
            "training runs of the gallery (`csrom gallery`); none for this material pair yet."
        )
    else:
        fs = sec["feedstock"]
        st.image(
            sec["png"],
            caption=f"{sec['source']}: {fs['diameter_um']:g} um at "
            f"{fs['velocity_m_s']:g} m/s, {fs['particle_temperature_K']:g} K",
        )
