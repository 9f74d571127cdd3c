"""Training data: the FE runs of the store, filtered, counted, downloadable."""

import streamlit as st

from csrom.dashboard import config, ui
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


c = st.columns(5)
sel = {
    "outputs": c[0].multiselect("Output", opts("output")),
    "particles": c[1].multiselect("Particle material", opts("particle_material")),
    "substrates": c[2].multiselect("Substrate material", opts("substrate_material")),
    "statuses": c[3].multiselect("Status", opts("status")),
    "campaigns": c[4].multiselect("Campaign", opts("campaign")),
}
ranges = {}
c = st.columns(3)
for col, label, box in (
    ("diameter_um", "Diameter (um)", c[0]),
    ("particle_temperature_K", "Particle temperature (K)", c[1]),
    ("velocity_m_s", "Impact velocity (m/s, DR runs)", c[2]),
):
    r = range_of(df, col)
    if r and r[1] > r[0]:
        ranges[col] = box.slider(label, r[0], r[1], r, key=f"range_{col}")
sub = filter_frame(df, ranges=ranges, **sel)

st.subheader("Counts per category")
st.dataframe(counts(sub), hide_index=True)
st.subheader(f"Runs ({len(sub)} of {len(df)})")
st.dataframe(sub, hide_index=True)
st.download_button(
    "Download CSV", to_csv(sub), file_name="csrom_training_data.csv", mime="text/csv"
)
