"""The trust rule: one rule for the app, ``csrom predict`` and the API.

Every answered output of a query gets one of three states (``STATES``), each with
plain-language reasons:

* **unsupported**: fe_core cannot simulate the scene (``csrom.impact.capabilities``:
  non-spherical morphology, oxide shell). No FE run can settle it, so no FE scene is offered;
  the reason says what is missing.
* **FE advised**, when any of:

  1. no model for the category (material pair, morphology): no data, or too few runs;
  2. outside the training box of the category (names the field, the value and the box). A
     field the data never varied gives no prediction at all (the model cannot see it);
  3. outside the convex hull of the training points in the model's active unit-box
     coordinates (``domain.Hull``), checked for rows inside the box;
  4. the decision in doubt. For a velocity query the decision is bond or not:
     ``p_doubt[0] < P(bond) < p_doubt[1]`` (0.05, 0.95). For a Vcr-only query and for every
     other output, the answer itself: its honest 95 % interval (GP + the FE's own resolution,
     ``fe_error``) wider than +/- the output's tolerance (``OutputSpec.tolerance``).
* **answer** otherwise.

The query's overall state is the worst over its *decision* outputs (Vcr, and DR when a velocity
is given); the other outputs carry their own state beside their value. The tolerances and the
doubt band are documented, with their held-out figures, in docs/surrogates.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from csrom.feedstock import Feedstock
from csrom.impact import capabilities
from csrom.surrogate.domain import EPS, Hull
from csrom.surrogate.gp import GPRegressor
from csrom.surrogate.outputs import OUTPUTS, UNITS, OutputSpec, category_label
from fe_core.errors import InputError

#: the three trust states, from best to worst
STATES = ("answer", "fe_advised", "unsupported")
#: their headline words (app, ``csrom predict``)
STATE_TITLES = {"answer": "Answer", "fe_advised": "FE advised", "unsupported": "Unsupported"}
#: one sentence on what each state means for the user
STATE_TEXT = {
    "answer": "inside the trained domain and the decision is clear: use the answer",
    "fe_advised": "outside the trained domain or the decision is in doubt: an FE run should "
    "settle it",
    "unsupported": "fe_core cannot simulate this scene yet: no FE run can settle it",
}


def worst_state(states) -> str:
    """The worst of ``states`` (an iterable of ``STATES`` entries; None entries are skipped)."""
    rank = [STATES.index(s) for s in states if s is not None]
    return STATES[max(rank)] if rank else STATES[0]


@dataclass(frozen=True)
class TrustTolerance:
    """Settings of the trust rule.

    Attributes
    ----------
    half_widths : mapping or None
        ``{output: accepted 95 % half-width}`` (output units) overriding
        ``OutputSpec.tolerance``: an answer whose honest interval is wider is *FE advised*.
    p_doubt : (float, float)
        A velocity query's bond decision is in doubt while ``p_doubt[0] < P(bond) < p_doubt[1]``.
    hull : bool
        Apply the convex-hull test (rule 3).
    """

    half_widths: Mapping[str, float] | None = None
    p_doubt: tuple[float, float] = (0.05, 0.95)
    hull: bool = True

    def __post_init__(self) -> None:
        for name, v in (self.half_widths or {}).items():
            if name not in OUTPUTS:
                raise InputError("TrustTolerance", "half_widths", name, "output names of OUTPUTS")
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            if not (ok and v > 0):
                raise InputError("TrustTolerance", f"half_widths[{name}]", v, "a finite number > 0")
        p = self.p_doubt
        ok = (
            isinstance(p, tuple)
            and len(p) == 2
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in p)
            and 0.0 < p[0] < p[1] < 1.0
        )
        if not ok:
            raise InputError(
                "TrustTolerance", "p_doubt", p, "a tuple (lo, hi) with 0 < lo < hi < 1"
            )

    def limit(self, output: str) -> float:
        """Accepted 95 % half-width of ``output`` (its units)."""
        return float((self.half_widths or {}).get(output, OUTPUTS[output].tolerance))


def _fmt(v: float, unit: str) -> str:
    return f"{v:.4g} {unit}".rstrip()


def unsupported_reasons(cols: dict, i: int) -> list[str]:
    """fe_core support reasons of row ``i`` (from ``Feedstock.fe_support``)."""
    from csrom.surrogate.queries import row_dict

    return Feedstock.from_dict(row_dict(cols, i)).fe_support()[1]


def unsupported_mask(cols: dict) -> np.ndarray:
    """Rows fe_core cannot simulate today (vectorised ``fe_support``), shape (m,)."""
    return capabilities.unsupported_mask(cols["morphology"], cols["oxide_thickness_um"])


def no_model_reason(spec: OutputSpec, cat: tuple, why: str | None) -> str:
    """Reason for a category without a model."""
    why = why or "no FE data for this category"
    return f"{spec.label}: no surrogate for {category_label(cat)} ({why})"


def check_domain(
    gp: GPRegressor,
    hull: Hull,
    X: np.ndarray,
    spec: OutputSpec,
    cat: tuple,
    use_hull: bool,
    reasons: list[list[str]] | None,
    idx: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Box and hull tests of the rows ``X`` (k, d) of one category model.

    Appends reasons to ``reasons[idx[j]]`` (None: flags only, for an output whose run's
    first output already gave the same reasons).

    Returns
    -------
    flag : ndarray of bool, shape (k,)
        Rows outside the domain.
    blind : ndarray of bool, shape (k,)
        Rows off a constant input of the training data (no prediction).
    """
    k = X.shape[0]
    flag = np.zeros(k, dtype=bool)
    blind = np.zeros(k, dtype=bool)
    width = gp.hi_ - gp.lo_
    tol = EPS * np.maximum(width, np.maximum(np.abs(gp.lo_), 1.0))
    label = category_label(cat)
    for j, field in enumerate(spec.inputs):
        out = (X[:, j] < gp.lo_[j] - tol[j]) | (X[:, j] > gp.hi_[j] + tol[j])
        if not out.any():
            continue
        flag |= out
        u = UNITS[field]
        lo, hi = gp.lo_[j], gp.hi_[j]
        if gp.active_[j]:
            box = f"{lo:.4g}-{_fmt(hi, u)}"
            tail = f"is outside the training range {box} for {label}"
        else:
            blind |= out
            tail = (
                f"differs from the only trained value {_fmt(lo, u)} for {label} "
                "(the model has never seen it vary: no prediction)"
            )
        if reasons is None:
            continue
        rows = np.flatnonzero(out)
        unit = f" {u}" if u else ""
        for i, x in zip(idx[rows].tolist(), X[rows, j].tolist(), strict=True):
            reasons[i].append(f"{spec.label}: {field} = {x:.4g}{unit} {tail}")
    if use_hull and not hull.method.startswith("none"):
        inside = np.flatnonzero(~flag)
        if inside.size:
            outh = hull.outside(gp.unit(X[inside]))
            names = ", ".join(f for f, a in zip(spec.inputs, gp.active_, strict=True) if a)
            for r in inside[outh] if reasons is not None else ():
                reasons[idx[r]].append(
                    f"{spec.label}: inside the training box but outside the convex hull of the "
                    f"{gp.X_fit_.shape[0]} training points in ({names}) for {label}"
                )
            flag[inside[outh]] = True
    return flag, blind


def check_width(
    half: np.ndarray,
    limit: float,
    spec: OutputSpec,
    reasons: list[list[str]],
    idx: np.ndarray,
    fe_half: np.ndarray | None = None,
) -> np.ndarray:
    """Rows whose 95 % half-width (output units, shape (k,)) exceeds ``limit``; adds reasons.

    ``fe_half`` (k,): the part of the half-width the FE's own resolution makes (bracket, mesh
    error); where it alone exceeds ``limit`` the reason says that an FE run at the training
    fidelity cannot settle the answer, a finer one can.
    """
    high = half > limit
    rows = np.flatnonzero(high)
    if rows.size:
        # plain floats and one f-string per row: this loop runs for most rows of a large batch
        head = f"{spec.label}: the 95 % interval +/- "
        unit = f" {spec.unit}" if spec.unit else ""
        tail = f"{unit} is wider than the tolerance +/- {_fmt(limit, spec.unit)}"
        fe = fe_half[rows].tolist() if fe_half is not None else [0.0] * rows.size
        for i, x, f in zip(idx[rows].tolist(), half[rows].tolist(), fe, strict=True):
            more = (
                f" (the training fidelity's own resolution alone is +/- {f:.3g}{unit}: an FE "
                "run on a finer mesh would settle it)"
                if f > limit
                else ""
            )
            reasons[i].append(f"{head}{x:.3g}{tail}{more}")
    return high


def check_doubt(
    p_bond: np.ndarray,
    v: np.ndarray,
    p_doubt: tuple[float, float],
    reasons: list[list[str]],
    idx: np.ndarray,
) -> np.ndarray:
    """Velocity-query rows whose bond decision is in doubt (``p_doubt[0] < P < p_doubt[1]``).

    ``p_bond`` and ``v`` (m/s) have shape (k,) for the rows ``idx``; adds reasons.
    """
    doubt = (p_bond > p_doubt[0]) & (p_bond < p_doubt[1])
    rows = np.flatnonzero(doubt)
    lo, hi = p_doubt
    for i, p, vv in zip(idx[rows].tolist(), p_bond[rows].tolist(), v[rows].tolist(), strict=True):
        reasons[i].append(
            f"Vcr: P(bond) = {p:.2f} at {vv:.4g} m/s is between {lo:g} and {hi:g}: "
            "the bond decision is in doubt"
        )
    return doubt
