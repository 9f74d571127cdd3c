"""The trust rule and the honest intervals measured on held-out FE runs (never trained on).

``holdout_report(sset, results)`` puts every held-out FE result to the surrogates as the query
a user would ask and scores the answer against the FE:

* **Vcr-only queries** (one per held-out critical-velocity search): bad when the surrogate Vcr
  misses the FE Vcr by more than the tolerance (``OutputSpec.tolerance``). A search that found
  no bond up to its highest velocity ``V`` (a failed run of the store) is scored too: its FE
  Vcr is above ``V``, so a surrogate Vcr more than the tolerance below ``V`` is bad;
* **velocity queries** (one per velocity a held-out search ran, with the FE's bonded / rebound
  outcome at it): bad when the surrogate's decision (P(bond) >= 0.5) is not the FE outcome; the
  state judged is that of the bond decision (``trust_vcr``). A bisection runs most of its
  velocities next to Vcr, the hardest queries there are; ``bond_decision_grid`` therefore also
  scores the queries of a user sweeping 300-1000 m/s in 25 m/s steps, with the FE outcome read
  from the search bracket (bonds at and above the FE Vcr, rebounds at and below the grid
  velocity under it; the one-transition assumption of ``csrom.impact.vcr``; velocities inside
  the bracket are skipped);
* **deformation quantities** (one per held-out deformation run and output): bad when the value
  misses the FE by more than the tolerance.

Per kind: ``n``, ``bad`` (bad answers), ``flagged`` (state *FE advised*), ``bad_flagged``
(share of the bad answers that were flagged: the rule's recall), ``needless`` (share of the flags
on good answers), the RMSE and the coverage of the honest interval (and of the GP's alone).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd

from csrom.surrogate.model_set import SurrogateSet, training_rows
from csrom.surrogate.outputs import OUTPUTS
from csrom.surrogate.predict import evaluate
from csrom.surrogate.queries import FIELDS, _from_frame, category_groups, matrix
from csrom.surrogate.trust import TrustTolerance


def _point(kind: str, frame: pd.DataFrame, i: int, velocity, fe, surrogate, state, bad, res=None,
           lo_hi=None) -> dict:  # fmt: skip
    """One scored held-out query for the report's ``points``."""
    pt = {
        "kind": kind,
        "diameter_um": float(frame["diameter_um"].iloc[i]),
        "particle_temperature_K": float(frame["particle_temperature_K"].iloc[i]),
        "velocity_m_s": velocity,
        "fe": fe,
        "surrogate": float(surrogate),
    }
    if lo_hi is not None:
        pt.update(lo=float(res[lo_hi[0]][i]), hi=float(res[lo_hi[1]][i]))
    pt.update(state=str(state), bad=bool(bad))
    return pt


def _score(bad: np.ndarray, flagged: np.ndarray) -> dict:
    n_bad, n_flag = int(bad.sum()), int(flagged.sum())
    return {
        "n": int(bad.size),
        "bad": n_bad,
        "flagged": n_flag,
        "bad_flagged": None if n_bad == 0 else float((bad & flagged).sum() / n_bad),
        "needless": None if n_flag == 0 else float((flagged & ~bad).sum() / n_flag),
    }


def _gp_coverage(sset: SurrogateSet, out: str, cols: dict, y: np.ndarray) -> float | None:
    """Coverage of the GP's own 95 % interval (no FE resolution term) on the rows."""
    spec = OUTPUTS[out]
    hit = np.zeros(y.size, dtype=bool)
    seen = np.zeros(y.size, dtype=bool)
    for cat, idx in category_groups(cols):
        gp = sset.models_.get(out, {}).get(cat)
        if gp is None:
            continue
        X = matrix(cols, spec.inputs)[idx]
        X = np.where(gp.active_, X, gp.lo_)
        lo, hi = gp.predict_interval(X)
        hit[idx] = (y[idx] >= lo) & (y[idx] <= hi)
        seen[idx] = True
    return float(hit[seen].mean()) if seen.any() else None


def _rows(results: pd.DataFrame, sset: SurrogateSet, out: str) -> pd.DataFrame:
    rows, _, _ = training_rows(results, out, sset.resolution_.get(out))
    return rows.reset_index(drop=True)


def load_holdout(root: str | Path) -> pd.DataFrame:
    """A held-out store's runs, failed ones included, with each done run's ``detail_json``
    (the velocities a Vcr search ran and their outcomes)."""
    from csrom.campaign.results import load_results, read_result, result_path

    df = load_results(root=root, include_failed=True)
    details = []
    for out, key, status in zip(df["output"], df["key"], df["status"], strict=True):
        path = result_path(root, out, key)
        ok = status == "done" and path.is_file()
        details.append(read_result(path).get("detail_json") if ok else None)
    return df.assign(detail_json=details)


_NO_BOND = re.compile(r"no bonding up to ([0-9.]+) m/s")


def _no_bond(results: pd.DataFrame) -> list[tuple[dict, float]]:
    """(Feedstock fields, ``V``) of every failed held-out search that found no bond up to ``V``."""
    if "status" not in results or "error" not in results:
        return []
    failed = results[(results["output"] == "vcr") & (results["status"] == "failed")]
    out = []
    for _, r in failed.iterrows():
        m = _NO_BOND.search(str(r["error"] or ""))
        if m:
            out.append(({f: r[f] for f in FIELDS}, float(m.group(1))))
    return out


def _no_bond_searches(sset, results: pd.DataFrame, tol, points: list) -> dict | None:
    """Held-out searches that found no bond up to ``V``: the surrogate's Vcr against ``V``."""
    found = _no_bond(results)
    recs, bounds = [fs for fs, _ in found], [v for _, v in found]
    if not recs:
        return None
    q = pd.DataFrame(recs).assign(velocity_m_s=np.nan)
    res = evaluate(sset, _from_frame(q[list(FIELDS)]), tol)
    pred, bound = res["vcr_m_s"], np.asarray(bounds)
    ok = np.isfinite(pred)
    bad = pred < bound - tol.limit("vcr")
    flagged = res["trust_vcr"] == "fe_advised"
    for i in np.flatnonzero(ok):
        fe = f"no bond up to {bound[i]:g} m/s"
        points.append(
            _point(
                "vcr_no_bond",
                q,
                i,
                None,
                fe,
                pred[i],
                res["trust_vcr"][i],
                bad[i],
                res,
                ("vcr_lo_m_s", "vcr_hi_m_s"),
            )  # fmt: skip
        )
    return {"bad": bad[ok], "flagged": flagged[ok]}


def holdout_report(sset: SurrogateSet, results: pd.DataFrame, tol: TrustTolerance | None = None):
    """Score the trust rule on held-out FE ``results`` (``load_results`` frame).

    Returns
    -------
    dict
        ``{"vcr_value": score, "bond_decision": score, "outputs": {name: score + rmse and
        coverages}, "points": [...], "tolerances": {...}, "p_doubt": [...], "n_runs": {...},
        "vcr_no_bond": n}``. ``vcr_value`` also counts the searches without a bond.
    """
    tol = tol if tol is not None else TrustTolerance()
    report: dict = {
        "tolerances": {name: tol.limit(name) for name in OUTPUTS},
        "p_doubt": list(tol.p_doubt),
        "outputs": {},
        "points": [],
        "n_runs": {},
    }
    if "status" in results:
        done = results[results["status"] == "done"]
    else:
        done = results
    for out, spec in OUTPUTS.items():
        if out not in sset.models_ or spec.column not in results.columns:
            continue
        rows = _rows(done, sset, out)
        report["n_runs"][out] = len(rows)
        if rows.empty:
            continue
        q = rows[list(FIELDS)].copy()
        if spec.run == "vcr":
            q["velocity_m_s"] = np.nan
        cols = _from_frame(q)
        res = evaluate(sset, cols, tol)
        y = rows[spec.column].to_numpy(float)
        c_mean, _, c_lo, c_hi = spec.columns
        pred = res[c_mean]
        ok = np.isfinite(pred)
        err = pred - y
        bad = np.abs(err) > tol.limit(out)
        flagged = res[f"trust_{out}"] == "fe_advised"
        truth = y.copy()
        if spec.run == "vcr":  # the threshold interval against the bracket midpoint
            w = rows["vcr_resolution_m_s"].to_numpy(float)
            truth = y - 0.5 * np.where(np.isfinite(w), w, 0.0)
        cover = (truth >= res[c_lo]) & (truth <= res[c_hi])
        score = _score(bad[ok], flagged[ok])
        score.update(
            rmse=float(np.sqrt(np.mean(err[ok] ** 2))) if ok.any() else None,
            max_abs_error=float(np.max(np.abs(err[ok]))) if ok.any() else None,
            coverage_95_total=float(cover[ok].mean()) if ok.any() else None,
            coverage_95=_gp_coverage(sset, out, cols, y),
        )
        report["outputs"][out] = score
        kind = "vcr_value" if out == "vcr" else out
        for i in np.flatnonzero(ok):
            v = None if spec.run == "vcr" else float(q["velocity_m_s"].iloc[i])
            st = res[f"trust_{out}"][i]
            report["points"].append(
                _point(kind, rows, i, v, float(y[i]), pred[i], st, bad[i], res, (c_lo, c_hi))
            )
        if out == "vcr":
            extra = _no_bond_searches(sset, results, tol, report["points"])
            report["vcr_no_bond"] = 0 if extra is None else int(extra["bad"].size)
            if extra is not None:  # the value score over every search, bonded or not
                score.update(
                    _score(np.r_[bad[ok], extra["bad"]], np.r_[flagged[ok], extra["flagged"]])
                )
            report["vcr_value"] = score
            report["bond_decision"] = _bond_decisions(sset, rows, tol, report["points"])
            report["bond_decision_grid"] = _grid_decisions(sset, rows, results, tol)
    return report


def _decisions(sset, recs: list[dict], truth: list[bool], tol):
    """Velocity queries ``recs`` (Feedstock fields) against the FE outcomes ``truth``.

    Returns (score, frame, result, bad, ok); frame and result are None without queries.
    """
    if not recs:
        empty = np.zeros(0, dtype=bool)
        return _score(empty, empty), None, None, empty, empty
    frame = pd.DataFrame(recs)
    res = evaluate(sset, _from_frame(frame[list(FIELDS)]), tol)
    ok = np.isfinite(res["p_bond"])
    bad = (res["p_bond"] >= 0.5) != np.asarray(truth, dtype=bool)
    flagged = res["trust_vcr"] == "fe_advised"
    return _score(bad[ok], flagged[ok]), frame, res, bad, ok


def _bond_decisions(sset, rows: pd.DataFrame, tol, points: list) -> dict:
    """Velocity queries at every velocity the held-out searches ran, against their outcomes."""
    recs, truth = [], []
    for _, r in rows.iterrows():
        detail = json.loads(r.get("detail_json") or "{}") if "detail_json" in rows else {}
        for v in detail.get("velocities") or []:
            if v.get("failed") or v.get("bonded") is None:
                continue
            recs.append({**{f: r[f] for f in FIELDS}, "velocity_m_s": float(v["velocity_m_s"])})
            truth.append(bool(v["bonded"]))
    score, frame, res, bad, ok = _decisions(sset, recs, truth, tol)
    for i in np.flatnonzero(ok):
        v = float(frame["velocity_m_s"].iloc[i])
        st, p = res["trust_vcr"][i], res["p_bond"][i]
        points.append(_point("bond_decision", frame, i, v, truth[i], p, st, bad[i]))
    return score


GRID = np.arange(300.0, 1000.0 + 1e-9, 25.0)


def _grid_decisions(sset, rows: pd.DataFrame, results: pd.DataFrame, tol) -> dict:
    """Velocity queries on ``GRID`` with the outcome read from each held-out search bracket
    (and rebound up to ``V`` for a search without a bond up to ``V``)."""
    recs, truth = [], []
    for _, r in rows.iterrows():
        vcr, w = float(r["vcr_m_s"]), float(r.get("vcr_resolution_m_s") or 0.0)
        for v in GRID:
            if v >= vcr or v <= vcr - w:
                recs.append({**{f: r[f] for f in FIELDS}, "velocity_m_s": float(v)})
                truth.append(bool(v >= vcr))
    for fs, bound in _no_bond(results):
        for v in GRID[GRID <= bound]:
            recs.append({**fs, "velocity_m_s": float(v)})
            truth.append(False)
    return _decisions(sset, recs, truth, tol)[0]


def format_holdout(report: dict) -> str:
    """Plain-text table of a ``holdout_report`` (what ``csrom train`` prints)."""
    lines = [f"{'held out':22s} {'n':>4s} {'bad':>4s} {'flagged':>8s} {'bad flagged':>12s} "
             f"{'needless':>9s}"]  # fmt: skip

    def pct(x):
        return "-" if x is None else f"{x:.0%}"

    kinds = [
        ("Vcr value", report.get("vcr_value")),
        ("bond decision (FE runs)", report.get("bond_decision")),
        ("bond decision (grid)", report.get("bond_decision_grid")),
    ]
    kinds += [(OUTPUTS[o].label, s) for o, s in report["outputs"].items() if o != "vcr"]
    for name, s in kinds:
        if s is None:
            continue
        lines.append(
            f"{name:22s} {s['n']:4d} {s['bad']:4d} {s['flagged']:8d} {pct(s['bad_flagged']):>12s} "
            f"{pct(s['needless']):>9s}"
        )
    return "\n".join(lines)
