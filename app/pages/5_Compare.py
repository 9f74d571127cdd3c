"""Compare: the pinned queries side by side, their curves overlaid, answers for download."""

from functools import partial

import streamlit as st

from csrom.dashboard import compare, labels, png, ui

st.set_page_config(page_title="csrom: compare", page_icon=":material/compare:", layout="wide")
st.title("Compare pinned queries")
st.caption(
    f"Pin up to {compare.MAX_PINS} queries on the Query page; each keeps its answer from when "
    "it was pinned, the curves are drawn with the current surrogates."
)
pins = ui.pins()
if not pins:
    st.info("No pinned queries yet: pin one with **Pin this query** on the Query page.")
    st.stop()

st.dataframe(labels.table(compare.pins_table(pins)), hide_index=True, width="stretch")
cols = st.columns(len(pins) + 1)
for col, p in zip(cols, pins, strict=False):
    if col.button(f"Unpin {p['id']}", key=f"unpin_{p['id']}", icon=":material/close:"):
        st.session_state[ui.PINS_KEY] = compare.remove_pin(pins, p["id"])
        st.rerun()
if cols[-1].button("Unpin all", key="unpin_all"):
    st.session_state[ui.PINS_KEY] = []
    st.rerun()
ui.answer_downloads([(p["id"], p["query"], p["answer"]) for p in pins], "csrom_pinned", "pins")

sset = ui.models()
if sset is None:
    ui.no_models_message()
    st.stop()
frames = compare.overlay(pins, sset)
colors = compare.pin_colors(pins)
titles = {
    "vcr": "Vcr against diameter",
    "window": "Deposition window: P(bond) against velocity",
    "dr": "DR against velocity",
}
for key, title in titles.items():
    st.subheader(title)
    df = frames[key]
    if df.empty:
        st.info(f"No pinned query has a prediction for this chart ({title}).")
        continue
    missing = [n for n in colors if n not in set(df["pin"])]
    st.altair_chart(compare.overlay_chart(df, key, colors), width="stretch")
    if missing:
        st.caption("no prediction for " + "; ".join(missing))
    x_field, y_title = compare.CHARTS[key]
    draw = partial(png.overlay_png, df, x_field, y_title, colors)
    ui.png_button(draw, f"compare_{key}.png", f"png_compare_{key}")
