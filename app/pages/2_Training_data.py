"""Training data: the FE runs of the store, filtered, counted, downloadable."""

import streamlit as st

from csrom.dashboard import config, labels, ui
from csrom.dashboard.data import counts, filter_frame, range_of, store_busy, to_csv

st.set_page_config(page_title="csrom: training data", page_icon=":material/table:", layout="wide")
st.title("Training data")
st.caption(f"FE runs of the training store {config.data_root()}")

if store_busy(config.data_root()):
    st.info("A campaign is running into this store now: new runs appear as they finish.")
df, msg = ui.store()
if msg:
    st.info(msg)
    st.stop()


def opts(col):
    return sorted(df[col].dropna().unique().tolist()) if col in df else []


def words(v):
    return str(v).replace("_", " ")


c = st.columns(5)
sel = {
    "outputs": c[0].multiselect(
        labels.label("run"), opts("output"), format_func=labels.run_title, key="filter_output"
    ),
    "particles": c[1].multiselect(
        labels.label("particle_material"), opts("particle_material"), format_func=words
    ),
    "substrates": c[2].multiselect(
        labels.label("substrate_material"), opts("substrate_material"), format_func=words
    ),
    "statuses": c[3].multiselect(labels.label("status"), opts("status")),
    "campaigns": c[4].multiselect(labels.label("campaign"), opts("campaign")),
}
ranges = {}
c = st.columns(3)
for col, box in zip(("diameter_um", "particle_temperature_K", "velocity_m_s"), c, strict=True):
    r = range_of(df, col)
    text = labels.label(col) + (" (deformation runs)" if col == "velocity_m_s" else "")
    if r and r[1] > r[0]:
        ranges[col] = box.slider(text, r[0], r[1], r, key=f"range_{col}")
sub = filter_frame(df, ranges=ranges, **sel)

st.subheader("Counts per category")
st.dataframe(labels.table(counts(sub), runs=True), hide_index=True, width="stretch")
st.subheader(f"Runs ({len(sub)} of {len(df)})")
st.dataframe(labels.table(sub, runs=True), hide_index=True, width="stretch")
st.download_button(
    "Download CSV",
    to_csv(sub),
    file_name="csrom_training_data.csv",
    mime="text/csv",
    help="field names as headers (the library's), full precision",
)
