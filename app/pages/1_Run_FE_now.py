"""Run FE now: the query's FE run in the background, into the user store, then a refit."""

import pandas as pd
import streamlit as st

from csrom.dashboard import config, jobs, labels, ui, ui_fe
from csrom.dashboard.data import store_busy
from csrom.dashboard.fe_job import job_resolutions
from csrom.dashboard.models import answer
from csrom.dashboard.runs import (
    comparison,
    fe_cost,
    fe_support,
    job_estimate_s,
    job_rows,
    refit_cost,
)
from csrom.feedstock import Feedstock

st.set_page_config(
    page_title="csrom: run FE now", page_icon=":material/play_circle:", layout="wide"
)
st.title("Run FE now")
st.caption(
    "Runs the query with fe_core in the background (this page stays usable), adds the "
    "result to your store and refits your surrogates."
)
JOB = "csrom_job"
runs_dir = config.app_runs_dir()
rule = ui_fe.fe_rule()
user = ui_fe.visitor()

q, err = ui.current_query()
if err:
    st.error(err)
    st.stop()
sset = ui.models()
ans = answer(q, sset) if sset is not None else None
st.markdown(f"**Query:** {Feedstock.from_dict(q).describe()}")
if ans is not None:
    ui.trust_badge(ans, link=False)  # no link to this page itself
else:
    ui.no_models_message()

ok, why = fe_support(q)
if not ok:
    st.error("fe_core cannot simulate this feedstock yet: " + "; ".join(why))
    st.stop()

ui_fe.access_notice(rule)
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
res = job_resolutions(config.layers(), config.models_dir(), outputs)
results, _ = ui.store()
statuses = jobs.list_jobs(runs_dir)
refit_s = refit_cost(statuses)
if outputs:
    st.caption(
        "Fidelity: the training resolution of each model card ("
        + ", ".join(f"{o}: R/{r}" for o, r in res.items())
        + "). Estimated duration, from the wall time of the finished runs at that fidelity:"
    )
ui_fe.estimates([fe_cost(results, o, res[o]) for o in outputs], refit_s)
if store_busy(config.data_root()):
    st.info("A campaign is running into the store: a new FE job waits until it ends.")
new_s = job_estimate_s(outputs, res, results, refit_s) if outputs else None
ui_fe.queue_panel(rule, runs_dir, results, user, new_s)
if st.button("Run FE now", type="primary", disabled=not outputs or not rule.enabled):
    folder = ui_fe.start_job(rule, q, outputs, ans, user)
    if folder is not None:
        st.session_state[JOB] = str(folder)
        st.rerun()
ui_fe.where_runs_go()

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
            if st.button("Cancel this job", disabled=not ui_fe.allowed(rule)):
                ui_fe.cancel_job(rule, folder)
            return
        if active:  # finished since the page was drawn: redraw everything (new models)
            st.rerun(scope="app")
        if stj["state"] == "done":
            (st.success if "FE failed" not in text else st.error)(text)
            new = ui.models()
            after = answer(stj["job"]["query"], new) if new is not None else None
            st.dataframe(labels.table(comparison(stj, after)), hide_index=True, width="stretch")
            r = stj.get("result") or {}
            if r.get("train_error"):
                st.warning(f"Refit failed: {r['train_error']}")
        else:
            st.error(text)

    job_panel()

st.subheader("FE jobs of this app")
rows = job_rows(statuses, user)
if rows:
    st.dataframe(labels.table(pd.DataFrame(rows)), hide_index=True, width="stretch")
else:
    st.caption(f"No FE jobs yet (job folders go to {runs_dir}).")
