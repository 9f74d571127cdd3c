"""The Model quality page: model cards, cross-validation metrics, parity plots, domains."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from csrom.surrogate.outputs import OUTPUTS


def cards(models_dir: str | Path) -> dict:
    """``{output: card}`` of the ``card_<output>.json`` files of a model folder."""
    out = {}
    for name in OUTPUTS:
        p = Path(models_dir) / f"card_{name}.json"
        if p.is_file():
            out[name] = json.loads(p.read_text())
    return out


def report(models_dir: str | Path) -> dict | None:
    """``report.json`` of ``csrom train`` (None when absent)."""
    p = Path(models_dir) / "report.json"
    return json.loads(p.read_text()) if p.is_file() else None


def parity_png(models_dir: str | Path, output: str) -> Path | None:
    """``parity_<output>.png`` beside the models (None when absent)."""
    p = Path(models_dir) / f"parity_{output}.png"
    return p if p.is_file() else None


def metrics_table(rep: dict | None, card_set: dict) -> pd.DataFrame:
    """Cross-validated RMSE, Q2, 95 % coverage per output and category (and pooled).

    From ``report.json`` when there is one, else from the ``cv`` block of the cards.
    """
    rows = []
    for out in OUTPUTS:
        src = (rep or {}).get(out) or (card_set.get(out) or {}).get("cv")
        if not src:
            continue
        cats = list((src.get("categories") or {}).items())
        if len(cats) != 1:
            cats.append(("all categories", src))
        for key, m in cats:
            rows.append(
                {
                    "output": out,
                    "category": key,
                    "method": m.get("method"),
                    "n": m.get("n"),
                    "rmse": m.get("rmse"),
                    "unit": OUTPUTS[out].unit,
                    "q2": m.get("q2"),
                    "coverage_95": m.get("coverage_95"),
                    "coverage_95_total": m.get("coverage_95_total"),
                    "mean_std": m.get("mean_std"),
                }
            )
    df = pd.DataFrame(rows)
    if "coverage_95_total" in df and df["coverage_95_total"].isna().all():
        df = df.drop(columns="coverage_95_total")  # an older report: the GP interval only
    return df


def holdout(models_dir: str | Path) -> dict | None:
    """``holdout.json`` beside the models (the FE runs of a held-out store), None when absent
    or unreadable."""
    p = Path(models_dir) / "holdout.json"
    try:
        data = json.loads(p.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def holdout_table(held: dict | None) -> pd.DataFrame:
    """One row per output of ``holdout.json``: ``output``, ``n``, ``rmse``, ``unit``,
    ``coverage_95``, ``coverage_95_total`` (empty without a held-out report)."""
    rows = []
    for out, m in ((held or {}).get("outputs") or {}).items():
        if not isinstance(m, dict):
            continue
        rows.append(
            {
                "output": out,
                "n": m.get("n"),
                "rmse": m.get("rmse"),
                "unit": OUTPUTS[out].unit if out in OUTPUTS else "",
                "coverage_95": m.get("coverage_95"),
                "coverage_95_total": m.get("coverage_95_total"),
            }
        )
    return pd.DataFrame(rows)


def trust_table(held: dict | None) -> pd.DataFrame:
    """The ``trust`` block of ``holdout.json`` (how the trust states fared on held-out runs) as
    ``figure``/``value`` rows; nested values are shown as JSON text."""
    block = (held or {}).get("trust")
    if not isinstance(block, dict):
        return pd.DataFrame(columns=["figure", "value"])
    rows = []
    for k, v in block.items():
        text = v if isinstance(v, (int, float, str)) or v is None else json.dumps(v)
        rows.append({"figure": str(k).replace("_", " "), "value": text})
    return pd.DataFrame(rows)


def coverage_of(table: pd.DataFrame, output: str) -> float | None:
    """The pooled coverage of the interval the app shows (``coverage_95_total``, else the GP
    interval's) of one output in a ``metrics_table``."""
    sub = table[table["output"] == output]
    if sub.empty:
        return None
    for col in ("coverage_95_total", "coverage_95"):
        if col in sub and pd.notna(sub[col].iloc[-1]):
            return float(sub[col].iloc[-1])
    return None


def coverage_verdict(coverage: float | None) -> str:
    """Plain words on a 95 % interval coverage."""
    if coverage is None:
        return "no coverage figure"
    if coverage >= 0.9:
        return f"{100 * coverage:.0f} %: intervals calibrated (about 95 % expected)"
    if coverage >= 0.75:
        return f"{100 * coverage:.0f} %: intervals somewhat over-confident"
    return f"{100 * coverage:.0f} %: intervals over-confident, trust the band less"


def domain_table(card_set: dict) -> pd.DataFrame:
    """The domain of each surrogate: one row per (output, category, input)."""
    rows = []
    for out, card in card_set.items():
        for key, c in (card.get("categories") or {}).items():
            used = set(c.get("inputs_used", []))
            ls = (c.get("kernel") or {}).get("length_scales", {})
            for field, (lo, hi) in c.get("domain", {}).items():
                rows.append(
                    {
                        "output": out,
                        "category": c.get("label", key),
                        "input": field,
                        "low": lo,
                        "high": hi,
                        "varied": field in used,
                        "length_scale": ls.get(field),
                        "n_points": c.get("n_points"),
                        "resolution": card.get("resolution"),
                    }
                )
    return pd.DataFrame(rows)


def card_summary(card_set: dict) -> pd.DataFrame:
    """One row per output: points, resolution, categories, skipped ones, created, data hash."""
    rows = []
    for out, card in card_set.items():
        rows.append(
            {
                "output": out,
                "n_points": card.get("n_points"),
                "resolution": card.get("resolution"),
                "categories": len(card.get("categories") or {}),
                "skipped": "; ".join(
                    f"{k}: {v}" for k, v in (card.get("skipped_categories") or {}).items()
                ),
                "campaigns": ", ".join(card.get("campaigns") or []),
                "created": card.get("created"),
                "data_hash": (card.get("data_hash_sha256") or "")[:12],
                "notes": "; ".join(card.get("notes") or []),
            }
        )
    return pd.DataFrame(rows)
