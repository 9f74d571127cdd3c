"""Model quality: cross-validation parity plots, interval coverage, held-out runs, domains."""

import streamlit as st

from csrom.dashboard import config, labels, quality, ui

st.set_page_config(
    page_title="csrom: model quality", page_icon=":material/monitoring:", layout="wide"
)
st.title("Model quality")
folder = config.models_dir()
cards = quality.cards(folder)
if not cards:
    ui.no_models_message()
    st.stop()


def show(df):
    st.dataframe(labels.table(df), hide_index=True, width="stretch")


st.subheader("Models")
show(quality.card_summary(cards))

rep = quality.report(folder)
table = quality.metrics_table(rep, cards)
st.subheader("Cross-validation (held-out FE runs of the training store)")
if table.empty:
    st.info("No cross-validation figures: run `csrom train` to write report.json.")
else:
    show(table)
    st.caption(
        "95 % coverage: the share of held-out FE values inside their 95 % interval, for the GP "
        "interval alone and for the interval the app shows (GP, FE search bracket and mesh "
        "error where measured)."
    )
    for out in table["output"].unique():
        cov = quality.coverage_of(table, out)
        title = labels.output_title(out)
        st.markdown(f"**{title}**: 95 % interval coverage {quality.coverage_verdict(cov)}")

held = quality.holdout(folder)
st.subheader("Held-out store (FE runs never trained on)")
if held is None:
    st.caption(f"No holdout.json beside the models in {folder}: no held-out figures.")
else:
    show(quality.holdout_table(held))
    trust = quality.trust_table(held)
    if not trust.empty:
        st.markdown("**Trust states on the held-out runs**")
        show(trust)

cols = st.columns(max(1, min(len(cards), 4)))
for i, out in enumerate(cards):
    png = quality.parity_png(folder, out)
    with cols[i % len(cols)]:
        if png is not None:
            st.image(str(png), caption=f"parity plot of {labels.output_title(out)} (csrom train)")
        else:
            st.caption(f"no parity_{out}.png beside the models (rerun `csrom train`)")

st.subheader("Domain of each surrogate")
st.caption("Queries outside these ranges, or off an input that was never varied, get FE advised.")
show(quality.domain_table(cards))
