"""Model quality: cross-validation parity plots, interval coverage, domains (model cards)."""

import streamlit as st

from csrom.dashboard import config, quality, ui

st.set_page_config(
    page_title="csrom: model quality", page_icon=":material/monitoring:", layout="wide"
)
st.title("Model quality")
folder = config.models_dir()
cards = quality.cards(folder)
if not cards:
    ui.no_models_message()
    st.stop()

st.subheader("Models")
st.dataframe(quality.card_summary(cards), hide_index=True)

rep = quality.report(folder)
table = quality.metrics_table(rep, cards)
st.subheader("Cross-validation (held-out FE runs)")
if table.empty:
    st.info("No cross-validation figures: run `csrom train` to write report.json.")
else:
    st.dataframe(table, hide_index=True)
    for out in table["output"].unique():
        cov = table[table["output"] == out]["coverage_95"].iloc[-1]
        st.markdown(f"**{out}** 95 % interval coverage: {quality.coverage_verdict(cov)}")

cols = st.columns(max(1, len(cards)))
for col, out in zip(cols, cards, strict=False):
    png = quality.parity_png(folder, out)
    with col:
        if png is not None:
            st.image(str(png), caption=f"parity plot of {out} (csrom train)")
        else:
            st.caption(f"no parity_{out}.png beside the models (rerun `csrom train`)")

st.subheader("Domain of each surrogate")
st.caption("Queries outside these ranges, or off an input that was never varied, need FE.")
st.dataframe(quality.domain_table(cards), hide_index=True)
