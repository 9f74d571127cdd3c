"""Streamlit pieces of the Run FE now page: the visitor, the FE rule, estimates, queue, jobs.

The rules themselves live in ``csrom.dashboard.access`` (who may start or cancel FE, the queue
bounds) and the numbers in ``csrom.dashboard.runs`` (estimates, queue); this module draws them
and re-checks the rule at every click: a disabled button is a convenience, the check at the
click is the rule.
"""

from __future__ import annotations

from pathlib import Path

import streamlit as st

from csrom.dashboard import access, config, jobs, runs

TOKEN_KEY = "csrom_fe_token"
REFUSED = (
    "Refused: this app is served beyond localhost and starting or cancelling FE needs the FE "
    "token; the token given is missing or wrong."
)


def visitor() -> str:
    """``access.user_key`` of this session's client (``st.context.ip_address``)."""
    try:
        ip = st.context.ip_address
    except Exception:  # pragma: no cover - no client context (bare script run)
        ip = None
    return access.user_key(ip if isinstance(ip, str) else None)  # (a mock under AppTest)


def fe_rule() -> access.FeAccess:
    """The FE rule of this app: its bind address and configured token."""
    try:
        option = st.get_option("server.address")
    except Exception:  # pragma: no cover - option unknown to this Streamlit
        option = None
    return access.fe_access(access.served_address(option), access.configured_token())


def allowed(rule: access.FeAccess) -> bool:
    """Whether this session may start or cancel FE now (the token it typed, if needed)."""
    return rule.allows(st.session_state.get(TOKEN_KEY), access.configured_token())


def access_notice(rule: access.FeAccess) -> None:
    """Nothing on localhost; the reason FE is disabled, or the token input, when remote."""
    if not rule.remote:
        return
    if not rule.enabled:
        st.info(rule.reason, icon=":material/lock:")
        return
    st.text_input("FE token", type="password", key=TOKEN_KEY, help=rule.reason)


def where_runs_go() -> None:
    """A caption: the store written (over the shipped one) and the models refitted."""
    st.caption(
        f"Runs go to the store {config.layers().describe()}; the refit writes "
        f"{config.refit_models_dir()}; job folders: {config.app_runs_dir()}."
    )


def estimates(costs: list[dict], refit_s: float | None) -> None:
    """The estimated duration of each chosen output (``runs.cost_text``) and of the refit."""
    for cost in costs:
        st.caption(runs.cost_text(cost))
    if costs:
        st.caption(
            f"Then the refit: about {runs.duration_text(refit_s)} (median of earlier app jobs)."
            if refit_s is not None
            else "Then the refit of the surrogates: not measured yet (no earlier app job)."
        )


def start_job(
    rule: access.FeAccess, query: dict, outputs: list[str], answer: dict | None, user: str
) -> Path | None:
    """Submit the job (``jobs.submit_app_job``) if the rule and the queue allow it; else show
    why and return None."""
    if not allowed(rule):
        st.error(REFUSED if rule.enabled else rule.reason)
        return None
    try:
        return jobs.submit_app_job(query, outputs, answer, user=user)
    except jobs.QueueFull as exc:
        st.error(f"Refused: {exc.allowed}.")
        return None


def cancel_job(rule: access.FeAccess, folder: str | Path) -> None:
    """Cancel a job if the rule allows it (else say why), then redraw the page."""
    if not allowed(rule):
        st.error(REFUSED if rule.enabled else rule.reason)
        return
    jobs.cancel(folder)
    st.rerun(scope="app")


def queue_panel(rule: access.FeAccess, runs_dir: Path, results, user: str, new_s) -> None:
    """The queue (``runs.queue_text``) and every active job with its own Cancel button,
    refreshed every 2 s while jobs are active."""
    active = bool(jobs.active_jobs(runs_dir))

    @st.fragment(run_every=2.0 if active else None)
    def panel():
        statuses = jobs.list_jobs(runs_dir)
        now_active = [s for s in statuses if s["state"] in jobs.ACTIVE]
        rows = runs.queue_rows(now_active, results, runs.refit_cost(statuses), user)
        st.markdown("**Queue.** " + runs.queue_text(rows, new_s))
        may_cancel = allowed(rule)
        for r in rows:
            left, right = st.columns([6, 1])
            left.markdown(
                f"`{r['job']}` {r['state']}: {r['outputs']} ({r['by']}), "
                f"about {r['remaining']} left"
            )
            if right.button("Cancel", key=f"cancel_{r['job']}", disabled=not may_cancel):
                cancel_job(rule, runs_dir / r["job"])
        if active and not now_active:  # the last one finished: redraw everything (new models)
            st.rerun(scope="app")

    panel()
