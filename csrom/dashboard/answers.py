"""A ``predict_one`` answer as the pages show it: trust state, badge, numbers, coverage.

The three trust states (``csrom.surrogate.trust.STATES``) are shown the same everywhere:

* ``answer``: the surrogate answer stands;
* ``fe_advised``: outside the trained domain or the decision in doubt: an FE run should settle
  it (the badge links to "Run FE now");
* ``unsupported``: fe_core cannot simulate the scene: no Run-FE link, the sentence why.

Every number carries its unit, every interval its measured coverage (``coverage``: the
cross-validation figures of ``report.json`` and, when present, the held-out figures of
``holdout.json`` beside the models).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from csrom.dashboard.labels import state_title
from csrom.dashboard.query import plain_reason
from csrom.surrogate.outputs import OUTPUTS, OutputSpec
from csrom.surrogate.trust import STATE_TEXT, STATES

#: the step of the FE Vcr searches when the store does not say (m/s)
VCR_GRID_M_S = 25.0
#: the mark of a value taken from the nearest FE run instead of a surrogate
NEAREST = "(nearest FE run)"


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def trust_state(ans: dict) -> str:
    """Overall trust state of an answer.

    ``ans["trust"]`` when the answer has one; an answer of an older ``predict_one`` (only
    ``needs_fe`` and ``fe_scene``) is mapped onto the same states.
    """
    state = ans.get("trust")
    if state in STATES:
        return state
    if not ans.get("needs_fe"):
        return "answer"
    scene = ans.get("fe_scene") or {}
    return "fe_advised" if scene.get("fe_supported", True) else "unsupported"


def output_state(ans: dict, name: str) -> str | None:
    """Trust state of one output (None: not asked, e.g. a deformation output without a
    velocity)."""
    key = f"trust_{name}"
    if key in ans:
        return ans[key]
    spec = OUTPUTS[name]
    if spec.run == "dr" and (ans.get("query") or {}).get("velocity_m_s") is None:
        return None
    return trust_state(ans)


def output_reasons(ans: dict, name: str) -> list[str]:
    """The reasons and notes of ``ans`` that concern one output (they start with its label),
    in plain words (``reasons``: the decision outputs; ``notes``: the others)."""
    head = f"{OUTPUTS[name].label}:"
    texts = [*(ans.get("reasons") or []), *(ans.get("notes") or [])]
    return [plain_reason(r) for r in texts if r.startswith(head)]


def badge(ans: dict) -> dict:
    """The trust badge of an answer.

    Returns
    -------
    dict
        ``state`` (a ``STATES`` entry), ``title`` (``"FE advised"``), ``text`` (what it means),
        ``reasons`` (plain words), ``commands`` (FE command lines that would settle it),
        ``fe_link`` (offer "Run FE now": only when FE is advised).
    """
    state = trust_state(ans)
    scene = ans.get("fe_scene") or {}
    return {
        "state": state,
        "title": state_title(state),
        "text": STATE_TEXT[state],
        "reasons": [plain_reason(r) for r in ans.get("reasons") or []],
        "commands": list(scene.get("commands") or []) if state == "fe_advised" else [],
        "fe_link": state == "fe_advised",
    }


def fmt(v, spec: OutputSpec | None = None, decimals: int = 2, unit: str = "") -> str:
    """A number with its unit (``spec``'s decimals and unit when given); ``"no prediction"``
    for None or NaN."""
    if not _finite(v):
        return "no prediction"
    if spec is not None:
        decimals, unit = spec.decimals, spec.unit
    return f"{v:.{decimals}f} {unit}".rstrip()


def interval_text(ans: dict, spec: OutputSpec) -> str:
    """``"95 %: 470 to 545 m/s"``, ``"95 %: 1.62 to 1.75 (-)"`` ("" without an interval)."""
    lo, hi = ans.get(spec.columns[2]), ans.get(spec.columns[3])
    if not (_finite(lo) and _finite(hi)):
        return ""
    unit = spec.unit or "(-)"
    return f"95 %: {lo:.{spec.decimals}f} to {hi:.{spec.decimals}f} {unit}"


def answer_text(ans: dict) -> dict:
    """The headline numbers of an answer as display strings (units included).

    Returns
    -------
    dict
        ``vcr``, ``vcr_interval``, ``p_bond``, ``v_over_vcr``, ``dr``, ``dr_interval``
        (``"no prediction"`` where the surrogate gives none, ``""`` for a missing interval).
    """
    vcr, dr = OUTPUTS["vcr"], OUTPUTS["dr"]
    return {
        "vcr": fmt(ans.get("vcr_m_s"), vcr),
        "vcr_interval": interval_text(ans, vcr),
        "p_bond": fmt(ans.get("p_bond")),
        "v_over_vcr": fmt(ans.get("v_over_vcr")),
        "dr": fmt(ans.get("dr"), dr),
        "dr_interval": interval_text(ans, dr),
    }


# ----------------------------------------------------------------------------------------------
def _read(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def coverage(models_dir: str | Path) -> dict:
    """Measured 95 % coverage of each output's interval.

    Returns
    -------
    dict
        ``{output: {"cv", "cv_n", "cv_interval", "holdout", "holdout_n"}}``: ``cv`` from
        ``report.json`` (``coverage_95_total``, the interval shown, else ``coverage_95``, the GP
        interval alone: ``cv_interval`` says which, "shown" or "GP only"), ``holdout`` from
        ``holdout.json`` when it exists. Absent files or figures give None.
    """
    folder = Path(models_dir)
    rep = _read(folder / "report.json")
    held = (_read(folder / "holdout.json").get("outputs")) or {}
    out = {}
    for name in OUTPUTS:
        r, h = rep.get(name) or {}, held.get(name) or {}
        cv = r.get("coverage_95_total")
        kind = "shown"
        if not _finite(cv):
            cv, kind = r.get("coverage_95"), "GP only"
        ho = h.get("coverage_95_total", h.get("coverage_95"))
        out[name] = {
            "cv": cv if _finite(cv) else None,
            "cv_n": r.get("n"),
            "cv_interval": kind if _finite(cv) else None,
            "holdout": ho if _finite(ho) else None,
            "holdout_n": h.get("n"),
        }
    return out


def coverage_text(cov: dict | None) -> str:
    """``"measured coverage 91 % (cross-validation, 23 runs), 88 % (12 held-out runs)"``."""
    cov = cov or {}
    parts = []
    if cov.get("cv") is not None:
        n = f", {cov['cv_n']} runs" if cov.get("cv_n") else ""
        gp = "; GP interval only" if cov.get("cv_interval") == "GP only" else ""
        parts.append(f"{100 * cov['cv']:.0f} % (cross-validation{n}{gp})")
    if cov.get("holdout") is not None:
        n = f"{cov['holdout_n']} " if cov.get("holdout_n") else ""
        parts.append(f"{100 * cov['holdout']:.0f} % ({n}held-out runs)")
    if not parts:
        return "no measured coverage (no report.json beside the models)"
    return "measured coverage " + ", ".join(parts)


def vcr_caption(ans: dict, cov: dict | None, grid_m_s: float = VCR_GRID_M_S) -> str:
    """The caption under Vcr: its interval, why it lies mostly below the value, its coverage."""
    iv = interval_text(ans, OUTPUTS["vcr"])
    if not iv:
        return "no interval: no Vcr prediction"
    return (
        f"{iv} for the bonding threshold, mostly below the value shown: the FE reports the "
        f"first bonding velocity on its {grid_m_s:g} m/s search grid; {coverage_text(cov)}"
    )


def output_rows(ans: dict, cov: dict, nearest: dict | None = None) -> list[dict]:
    """One row per output for the answers table (field names; ``labels.table`` names them).

    Parameters
    ----------
    ans : dict
        ``predict_one`` answer.
    cov : dict
        ``coverage`` of the model folder.
    nearest : dict, optional
        ``panels.nearest_run`` of the deformation runs: its values stand in (labelled so) for
        a deformation output the surrogates do not predict (the value says so, the source
        names the run and how it differs from the query).

    Returns
    -------
    list of dict
        ``quantity`` (title with unit), ``value``, ``interval``, ``trust`` (state), ``coverage``
        (text), ``source``. A value from the nearest FE run ends with ``NEAREST``; the page
        names that run once (``nearest_text``).
    """
    rows = []
    v_given = (ans.get("query") or {}).get("velocity_m_s") is not None
    for name, spec in OUTPUTS.items():
        value = ans.get(spec.columns[0])
        state = output_state(ans, name)
        row = {
            "quantity": spec.title,
            "value": fmt(value, spec),
            "interval": interval_text(ans, spec),
            "trust": state,
            "coverage": coverage_text(cov.get(name)) if _finite(value) else "",
            "source": "surrogate",
        }
        if spec.run == "dr" and not v_given:
            row.update(value="needs an impact velocity", source="", trust=None)
        elif not _finite(value):
            # the quantity column names the output: its reason without the label
            own = output_reasons(ans, name)
            # the outputs of one FE run share their inputs: a domain reason is given once
            shared = [r for o, sp in OUTPUTS.items() if sp.run == spec.run and o != name
                      for r in output_reasons(ans, o)]  # fmt: skip
            headline = {plain_reason(r) for r in ans.get("reasons") or ()}
            if any(r in headline for r in own or shared):  # already listed under the badge
                why = ["no prediction (the reason is listed under the trust state above)"]
            else:
                why = [r.split(": ", 1)[-1] for r in own or shared]
            if state == "unsupported":
                why = ["no prediction: fe_core cannot simulate this scene"]
            row["source"] = why[0] if why else "no prediction for this query"
            fe = (nearest or {}).get("values", {}).get(spec.column) if spec.run == "dr" else None
            if _finite(fe):
                row["value"] = f"{fmt(fe, spec)} {NEAREST}"
                row["source"] += "; value of the nearest FE run (named below)"
        rows.append(row)
    return rows


def nearest_text(rows: list[dict], nearest: dict | None) -> str | None:
    """The sentence naming the nearest FE run when ``output_rows`` used its values (None
    otherwise)."""
    if nearest is None or not any(str(r["value"]).endswith(NEAREST) for r in rows):
        return None
    return (
        f"Values marked {NEAREST} are those of the nearest FE run of the store: {nearest['text']}."
    )
