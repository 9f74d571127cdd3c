"""Streamlit pieces shared by the pages (the only dashboard module that imports streamlit).

Caches: the fitted surrogates with ``st.cache_resource`` keyed on the model file's
(path, mtime, size), so a refit after an app FE run or a ``csrom train`` is picked up at the
next script run; the store table with ``st.cache_data`` keyed on the manifest's mtime.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import streamlit as st

from csrom.dashboard import config, query
from csrom.dashboard.data import load_store
from csrom.dashboard.models import load_set

FORM_KEY = "form_"
QUERY_KEY = "csrom_query"


@st.cache_resource(max_entries=4, show_spinner=False)
def _models(stamp: tuple):
    return load_set(Path(stamp[0]).parent)


def models():
    """The fitted ``SurrogateSet`` of ``config.models_dir()`` or None when there is none."""
    stamp = config.models_stamp()
    if stamp[1] is None:
        return None
    return _models(stamp)


@st.cache_data(max_entries=4, show_spinner=False)
def _store(root: str, stamp: tuple) -> tuple[pd.DataFrame, str | None]:
    return load_store(root)


def store() -> tuple[pd.DataFrame, str | None]:
    """All runs of the training store (cached on the manifest and results folder mtimes)."""
    root = config.data_root()
    stamp = []
    for p in (root / "manifest.sqlite", root / "results" / "vcr", root / "results" / "dr"):
        try:
            stamp.append(p.stat().st_mtime_ns)
        except OSError:
            stamp.append(None)
    return _store(str(root), tuple(stamp))


def no_models_message() -> None:
    """The "train first" message."""
    st.info(config.NO_MODELS.format(folder=config.models_dir()))


def _keep_widget_state() -> None:
    # widget values survive a page switch only if re-assigned (Streamlit drops unrendered keys)
    for k in list(st.session_state.keys()):
        if isinstance(k, str) and k.startswith(FORM_KEY):
            st.session_state[k] = st.session_state[k]


def query_form() -> dict:
    """The query inputs in the sidebar (units in the labels); returns field -> value."""
    _keep_widget_state()
    d = query.DEFAULTS
    side = st.sidebar
    side.header("Feedstock query")
    mats = list(query.materials())
    form = {}

    def key(name):
        return FORM_KEY + name

    def num(name, step, fmt="%g"):
        if key(name) not in st.session_state:
            st.session_state[key(name)] = float(d[name])
        form[name] = side.number_input(query.LABELS[name], step=step, format=fmt, key=key(name))

    for name in ("particle_material", "substrate_material"):
        if key(name) not in st.session_state:
            st.session_state[key(name)] = d[name]
        form[name] = side.selectbox(query.LABELS[name], mats, key=key(name))
    num("diameter_um", 5.0)
    if key("morphology") not in st.session_state:
        st.session_state[key("morphology")] = d["morphology"]
    form["morphology"] = side.selectbox(
        query.LABELS["morphology"], list(query.morphologies()), key=key("morphology")
    )
    if form["morphology"] == "ellipsoid":
        num("aspect_ratio", 0.1)
    if form["morphology"] != "sphere":
        num("orientation_deg", 5.0)
    num("oxide_thickness_um", 0.01)
    num("impact_angle_deg", 5.0)
    num("particle_temperature_K", 10.0)
    num("substrate_temperature_K", 10.0)
    num("velocity_m_s", 25.0)
    return form


def current_query() -> tuple[dict | None, str | None]:
    """Render the form, validate it, remember the valid query for the other pages."""
    q, err = query.parse_form(query_form())
    if q is not None:
        st.session_state[QUERY_KEY] = q
    return q, err


def trust_badge(ans: dict) -> None:
    """The trust badge: green "Surrogate answer" or orange "FE run needed" with reasons."""
    b = query.badge(ans)
    if b["kind"] == "surrogate":
        st.success(b["title"], icon=":material/check_circle:")
        return
    lines = "\n".join(f"- {r}" for r in b["reasons"])
    st.warning(f"**{b['title']}**\n\n{lines}", icon=":material/warning:")
    if not b["fe_supported"]:
        st.caption("fe_core cannot simulate this feedstock yet, so no FE run can settle it.")
