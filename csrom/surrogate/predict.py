"""Prediction API: ``predict(queries)`` -> DataFrame, ``predict_one(query)`` -> dict.

Per query: mean, std and 95 % interval of Vcr and DR, ``p_bond`` = P(v > Vcr) from the
Gaussian predictive of Vcr (in the GP's transformed space, exact), ``v_over_vcr``,
``needs_fe`` with plain-language ``reasons`` (``trust``) and, when FE is needed, the FE scene
that would settle it. Vectorised: one GP evaluation per (output, category) group.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.special import ndtr

from csrom.surrogate import transforms
from csrom.surrogate.gp import Z95
from csrom.surrogate.model_set import MODEL_FILE, SurrogateSet
from csrom.surrogate.outputs import OUTPUTS
from csrom.surrogate.queries import FIELDS, category_groups, matrix, query_columns, row_dict
from csrom.surrogate.trust import (
    TrustTolerance,
    check_domain,
    check_std,
    no_model_reason,
    unsupported_mask,
    unsupported_reasons,
)
from fe_core.errors import InputError

#: result columns, in order (the query's Feedstock fields follow)
COLUMNS = (
    "vcr_m_s",
    "vcr_std_m_s",
    "vcr_lo_m_s",
    "vcr_hi_m_s",
    "dr",
    "dr_std",
    "dr_lo",
    "dr_hi",
    "p_bond",
    "v_over_vcr",
    "needs_fe",
    "reasons",
    "fe_scene",
)
_NAMES = {
    "vcr": ("vcr_m_s", "vcr_std_m_s", "vcr_lo_m_s", "vcr_hi_m_s"),
    "dr": ("dr", "dr_std", "dr_lo", "dr_hi"),
}
_CACHE: dict[str, tuple[tuple, SurrogateSet]] = {}


def default_models_dir() -> Path:
    """``$CSROM_MODELS``, else ``training_data/models`` here, else the repository's."""
    env = os.environ.get("CSROM_MODELS")
    if env:
        return Path(env)
    here = Path("training_data") / "models"
    if (here / MODEL_FILE).is_file():
        return here
    repo = Path(__file__).resolve().parents[2] / "training_data" / "models"
    return repo if (repo / MODEL_FILE).is_file() else here


def load_models(models=None) -> SurrogateSet:
    """A fitted ``SurrogateSet`` from an instance, a folder, or the default folder (cached by
    path and the model file's mtime and size)."""
    if isinstance(models, SurrogateSet):
        if not hasattr(models, "models_"):
            raise InputError("predict", "models", "an unfitted SurrogateSet", "a fitted one")
        return models
    if models is not None and not isinstance(models, (str, os.PathLike)):
        raise InputError("predict", "models", type(models).__name__, "a SurrogateSet or a folder")
    folder = Path(models) if models is not None else default_models_dir()
    path = folder / MODEL_FILE
    try:
        st = path.stat()
    except OSError:
        return SurrogateSet.load(folder)  # raises the clear "train first" error
    stamp = (st.st_mtime_ns, st.st_size)
    key = str(path.resolve())
    hit = _CACHE.get(key)
    if hit is None or hit[0] != stamp:
        hit = (stamp, SurrogateSet.load(folder))
        _CACHE[key] = hit
    return hit[1]


def _commands(q: dict, outputs: list[str], resolution: int | None) -> list[str]:
    res = "" if resolution is None else f" --resolution {resolution}"
    common = (
        f"--diameter {q['diameter_um']:g} --angle {q['impact_angle_deg']:g} "
        f"--particle-temperature {q['particle_temperature_K']:g} "
        f"--substrate-temperature {q['substrate_temperature_K']:g} "
        f"--particle {q['particle_material']} --substrate {q['substrate_material']}{res}"
    )
    cmds = []
    if "vcr" in outputs:
        cmds.append(f"csrom vcr {common}")
    if "dr" in outputs and q["velocity_m_s"] is not None:
        cmds.append(f"csrom simulate {common} --velocity {q['velocity_m_s']:g}")
    return cmds


class FEScene(Mapping):
    """The FE scene that would settle a flagged prediction: a read-only mapping with keys
    ``feedstock`` (the query's Feedstock fields), ``outputs`` (the FE outputs to run),
    ``resolution`` (the models' fidelity), ``fe_supported`` and ``commands`` (the ``csrom``
    command lines).

    Built on first access from the batch's query columns: a large batch flags most of its rows,
    and building 100,000 dicts and command lines nobody reads would be most of its cost.
    ``dict(scene)`` gives a plain dict.
    """

    __slots__ = ("_cols", "_i", "_outputs", "_resolution", "_supported", "_dict")
    _KEYS = ("feedstock", "outputs", "resolution", "fe_supported", "commands")

    def __init__(self, cols: dict, i: int, outputs: tuple, resolution, supported: bool):
        self._cols, self._i = cols, i
        self._outputs, self._resolution, self._supported = outputs, resolution, supported
        self._dict = None

    def _get(self) -> dict:
        if self._dict is None:
            q = row_dict(self._cols, self._i)
            outs = list(self._outputs)
            self._dict = {
                "feedstock": q,
                "outputs": outs,
                "resolution": self._resolution,
                "fe_supported": self._supported,
                "commands": _commands(q, outs, self._resolution) if self._supported else [],
            }
        return self._dict

    def __getitem__(self, key):
        return self._get()[key]

    def __iter__(self):
        return iter(self._get())

    def __len__(self) -> int:
        return len(self._KEYS)

    def __repr__(self) -> str:
        return f"FEScene({self._get()!r})"

    def to_dict(self) -> dict:
        """A plain (JSON-ready) dict copy."""
        d = self._get()
        return {**d, "feedstock": dict(d["feedstock"]), "outputs": list(d["outputs"])}


def evaluate(sset: SurrogateSet, cols: dict, tol: TrustTolerance) -> dict:
    """Predictions and trust for validated query columns (``query_columns``).

    Returns
    -------
    dict
        ``COLUMNS`` -> ndarray (m,) for numbers and flags, list (m,) for ``reasons`` and
        ``fe_scene``.
    """
    m = cols["diameter_um"].shape[0]
    reasons: list[list[str]] = [[] for _ in range(m)]
    unsupported = unsupported_mask(cols)
    for i in np.flatnonzero(unsupported):
        reasons[i].extend(unsupported_reasons(cols, int(i)))
    groups = category_groups(cols)
    res: dict = {}
    flags = {}
    latent = {}
    for out, spec in OUTPUTS.items():
        mu_z, sd_z = np.full(m, np.nan), np.full(m, np.nan)
        flag = np.zeros(m, dtype=bool)
        wanted = np.isfinite(cols["velocity_m_s"]) if out == "dr" else np.ones(m, dtype=bool)
        X_all = matrix(cols, spec.inputs)
        tname = sset.transform_of(out)
        for cat, idx in groups:
            idx = idx[wanted[idx]]
            if idx.size == 0:
                continue
            gp = sset.models_.get(out, {}).get(cat)
            if gp is None:
                why = sset.skipped_.get(out, {}).get(cat)
                if out not in sset.models_:
                    why = f"no {spec.label} model was trained"
                text = no_model_reason(spec, cat, why)
                for i in idx:
                    reasons[i].append(text)
                flag[idx] = True
                continue
            X = X_all[idx]
            fl, blind = check_domain(
                gp, sset.hulls_[out][cat], X, spec, cat, tol.hull, reasons, idx
            )
            flag[idx] = fl
            ok = idx[~blind]
            if ok.size == 0:
                continue
            mu, sd = gp.predict_latent(X[~blind])
            mu_z[ok], sd_z[ok] = mu, sd
            std_y = transforms.inverse_std(tname, mu, sd)
            flag[ok] |= check_std(std_y, tol.limit(out), spec, reasons, ok)
        names = _NAMES[out]
        res[names[0]] = transforms.inverse(tname, mu_z)
        res[names[1]] = transforms.inverse_std(tname, mu_z, sd_z)
        res[names[2]] = transforms.inverse(tname, mu_z - Z95 * sd_z)
        res[names[3]] = transforms.inverse(tname, mu_z + Z95 * sd_z)
        flags[out], latent[out] = flag, (mu_z, sd_z, tname)
    v = cols["velocity_m_s"]
    mu_z, sd_z, tname = latent["vcr"]
    tv = transforms.forward_unchecked(tname, v)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = ndtr((tv - mu_z) / sd_z)
        p = np.where(sd_z > 0, p, np.where(tv > mu_z, 1.0, 0.0))
        res["p_bond"] = np.where(np.isfinite(v) & np.isfinite(mu_z), p, np.nan)
        res["v_over_vcr"] = v / res["vcr_m_s"]
    needs = unsupported | flags["vcr"] | flags["dr"]
    res["needs_fe"] = needs
    res["reasons"] = reasons
    scenes: list = [None] * m
    flagged = np.flatnonzero(needs)
    if flagged.size:
        names = tuple(OUTPUTS)
        no_v = ~np.isfinite(cols["velocity_m_s"][flagged])
        per_out = zip(*(flags[o][flagged].tolist() for o in names), strict=True)
        table: dict = {}
        rows = zip(
            flagged.tolist(), per_out, no_v.tolist(), unsupported[flagged].tolist(), strict=True
        )
        for i, fl, nv, no_fe in rows:
            key = (fl, nv)
            outs_res = table.get(key)
            if outs_res is None:
                outs = tuple(o for o, f in zip(names, fl, strict=True) if f) or tuple(
                    o for o in names if o != "dr" or not nv
                )
                outs_res = table[key] = (outs, sset.resolution_.get(outs[0]))
            scenes[i] = FEScene(cols, i, outs_res[0], outs_res[1], not no_fe)
    res["fe_scene"] = scenes
    return res


def predict(queries, models=None, tolerance: TrustTolerance | None = None) -> pd.DataFrame:
    """Surrogate predictions with trust flags, one row per query.

    Parameters
    ----------
    queries : Feedstock, dict, list of either, or DataFrame
        Feedstock fields (missing ones take the schema defaults; ``velocity_m_s`` NaN/None
        asks for Vcr alone).
    models : SurrogateSet, folder path or None
        None loads the default folder (``default_models_dir``; cached).
    tolerance : TrustTolerance, optional

    Returns
    -------
    DataFrame, shape (m, 13 + 11)
        ``COLUMNS`` (Vcr in m/s, DR dimensionless, lo/hi the 95 % interval; NaN where no model
        or no velocity), then the validated Feedstock fields.
    """
    tol = tolerance if tolerance is not None else TrustTolerance()
    if not isinstance(tol, TrustTolerance):
        raise InputError("predict", "tolerance", type(tol).__name__, "a TrustTolerance")
    sset = load_models(models)
    cols = query_columns(queries)
    res = evaluate(sset, cols, tol)
    data = {c: res[c] for c in COLUMNS}
    data.update(cols)
    return pd.DataFrame(data)


def _plain(v):
    if isinstance(v, (np.floating, float)):
        v = float(v)
        return None if math.isnan(v) else v
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, FEScene):
        return v.to_dict()
    return v


def predict_one(query, models=None, tolerance: TrustTolerance | None = None) -> dict:
    """One query (Feedstock or dict) -> JSON-ready dict (``COLUMNS`` plus ``query``; NaN as
    None)."""
    from csrom.feedstock import Feedstock

    if not isinstance(query, (Feedstock, dict)):
        raise InputError("predict_one", "query", type(query).__name__, "a Feedstock or a dict")
    tol = tolerance if tolerance is not None else TrustTolerance()
    if not isinstance(tol, TrustTolerance):
        raise InputError("predict", "tolerance", type(tol).__name__, "a TrustTolerance")
    sset = load_models(models)
    cols = query_columns(query)
    res = evaluate(sset, cols, tol)
    out = {c: _plain(res[c][0]) for c in COLUMNS}
    out["query"] = row_dict(cols, 0)
    return out


__all__ = [
    "COLUMNS",
    "FIELDS",
    "FEScene",
    "TrustTolerance",
    "load_models",
    "predict",
    "predict_one",
]
