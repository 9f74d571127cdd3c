"""Training: results store -> fitted SurrogateSet + validation report + model cards on disk."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from csrom.surrogate.model_set import SurrogateSet
from csrom.surrogate.validation import cross_validate, summary, write_report
from fe_core.errors import InputError

DEFAULT_DATA = "training_data"


def load_training_data(root=None, output: str | None = None) -> pd.DataFrame:
    """Finished FE runs of the training data (``csrom.campaign.results.load_results``).

    Parameters
    ----------
    root : path, ``csrom.paths.Layers`` or None
        A store; the user store (and None: ``$CSROM_DATA``, else the user store) is read
        layered over the shipped store (``csrom.paths.store_layers``).
    output : None | "vcr" | "dr"

    Raises
    ------
    InputError
        No store folder exists (names ``--data`` and the folders looked at).
    """
    from csrom.campaign.results import load_results
    from csrom.paths import as_layers

    layers = as_layers(root)
    if not any(Path(p).exists() for p in layers.stores):
        raise InputError(
            "csrom train", "--data", layers.describe(), "an existing training-data folder"
        )
    return load_results(root=layers, output=output)


def train(
    results: pd.DataFrame,
    models_dir: str | Path,
    seed: int = 0,
    n_restarts_optimizer: int = 3,
    k: int = 5,
) -> tuple[SurrogateSet, dict]:
    """Fit, cross-validate and save the surrogates of ``results``.

    Writes ``surrogates.joblib``, ``card_<output>.json``, ``report.json`` and
    ``parity_<output>.png`` into ``models_dir``.

    Returns
    -------
    sset : SurrogateSet
    report : dict
        ``cross_validate`` output (with the per-point arrays).
    """
    if not isinstance(results, pd.DataFrame) or results.empty:
        raise InputError(
            "csrom train", "results", "no FE results", "finished FE runs (csrom campaign run)"
        )
    sset = SurrogateSet(random_state=seed, n_restarts_optimizer=n_restarts_optimizer)
    sset.fit(results)
    if not any(sset.models_.values()):
        raise InputError(
            "csrom train",
            "results",
            f"{len(results)} rows",
            "enough finished FE runs for at least one model (see the campaign status)",
        )
    report = cross_validate(sset, k=k, seed=seed)
    sset.save(models_dir, cv=summary(report))
    write_report(report, models_dir)
    return sset, report
