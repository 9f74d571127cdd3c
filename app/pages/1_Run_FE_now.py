"""Run FE now: the query's FE run in the background, into the store, then a refit."""

import pandas as pd
import streamlit as st

from csrom.dashboard import config, jobs, ui
from csrom.dashboard.data import store_busy
from csrom.dashboard.fe_job import training_resolution
from csrom.dashboard.models import answer
from csrom.dashboard.runs import comparison, fe_support, job_rows
from csrom.feedstock import Feedstock

st.set_page_config(
    page_title="csrom: run FE now", page_icon=":material/play_circle:", layout="wide"
)
st.title("Run FE now")
st.caption(
    "Runs the query with fe_core in the background (this page stays usable), adds the "
    "result to the training store and refits the surrogates."
)
JOB = "csrom_job"
runs_dir = config.app_runs_dir()

q, err = ui.current_query()
if err:
    st.error(err)
    st.stop()
sset = ui.models()
ans = answer(q, sset) if sset is not None else None
st.markdown(f"**Query:** {Feedstock.from_dict(q).describe()}")
if ans is not None:
    ui.trust_badge(ans)
else:
    ui.no_models_message()

ok, why = fe_support(q)
if not ok:
    st.error("fe_core cannot simulate this feedstock yet: " + "; ".join(why))
    st.stop()

flagged = (ans or {}).get("fe_scene") or {}
default = flagged.get("outputs") or ["dr"]
c1, c2 = st.columns(2)
want_vcr = c1.checkbox(
    "Critical-velocity search (several bonding runs: slow)", value="vcr" in default
)
want_dr = c2.checkbox(
    f"Deformation run at {q['velocity_m_s']:g} m/s (one impact)", value="dr" in default
)
outputs = [o for o, w in (("vcr", want_vcr), ("dr", want_dr)) if w]
res = {o: training_resolution(config.models_dir(), o)[0] for o in outputs}
st.caption(
    "Fidelity: the training resolution of each model card ("
    + ", ".join(f"{o}: {r if r else 'campaign default'}" for o, r in res.items())
    + " elements per particle radius)."
)
if store_busy(config.data_root()):
    st.info("A campaign is running into the training store: a new FE job waits until it ends.")
busy = jobs.active_jobs(runs_dir)
if busy:
    st.info(f"{len(busy)} FE job(s) queued or running on this machine: a new job waits its turn.")
if st.button("Run FE now", type="primary", disabled=not outputs):
    folder = jobs.submit(q, outputs, ans, runs_dir, config.data_root(), config.models_dir())
    st.session_state[JOB] = str(folder)
    st.rerun()

folder = st.session_state.get(JOB)
if folder:
    active = jobs.status(folder)["state"] in jobs.ACTIVE

    @st.fragment(run_every=2.0 if active else None)
    def job_panel():
        stj = jobs.status(folder)
        frac, text = jobs.progress_text(stj)
        st.subheader(f"Job {stj['id']}")
        if stj["state"] in jobs.ACTIVE:
            st.progress(frac or 0.0, text=text)
            if st.button("Cancel this job"):
                jobs.cancel(folder)
                st.rerun(scope="app")
            return
        if active:  # finished since the page was drawn: redraw everything (new models)
            st.rerun(scope="app")
        if stj["state"] == "done":
            (st.success if "FE failed" not in text else st.error)(text)
            new = ui.models()
            after = answer(stj["job"]["query"], new) if new is not None else None
            st.dataframe(comparison(stj, after), hide_index=True)
            r = stj.get("result") or {}
            if r.get("train_error"):
                st.warning(f"Refit failed: {r['train_error']}")
        else:
            st.error(text)

    job_panel()

st.subheader("FE jobs of this app")
rows = job_rows(jobs.list_jobs(runs_dir))
if rows:
    st.dataframe(pd.DataFrame(rows), hide_index=True)
else:
    st.caption(f"No FE jobs yet (job folders go to {runs_dir}).")
