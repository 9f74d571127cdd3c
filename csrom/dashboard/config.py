"""Where the dashboard reads and writes: models, training store, app FE runs, accuracy-cost.

Every folder can be set by an environment variable (the tests use temporary ones):

* ``CSROM_MODELS``: surrogate models (default ``<data>/models``, as ``csrom train``);
* ``CSROM_DATA``: training store root (default ``training_data``, relative to the working
  directory, else the repository's);
* ``CSROM_APP_RUNS``: FE runs made from the app, one folder each (default ``<data>/app_runs``);
* ``CSROM_ACCURACY_COST``: the ``csrom accuracy-cost --json`` file (default the first of
  ``<data>/accuracy_cost.json`` and ``docs/accuracy_cost.json`` that exists).
"""

from __future__ import annotations

import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
MODEL_FILE = "surrogates.joblib"


def data_root() -> Path:
    """Training store root: ``$CSROM_DATA``, else ``./training_data``, else the repository's."""
    env = os.environ.get("CSROM_DATA")
    if env:
        return Path(env)
    here = Path("training_data")
    return here if here.is_dir() else REPO / "training_data"


def models_dir() -> Path:
    """Surrogate model folder: ``$CSROM_MODELS``, else ``<data_root>/models``."""
    env = os.environ.get("CSROM_MODELS")
    return Path(env) if env else data_root() / "models"


def app_runs_dir() -> Path:
    """Folder of the app's FE jobs: ``$CSROM_APP_RUNS``, else ``<data_root>/app_runs``."""
    env = os.environ.get("CSROM_APP_RUNS")
    return Path(env) if env else data_root() / "app_runs"


def accuracy_cost_path() -> Path:
    """The accuracy-cost JSON: ``$CSROM_ACCURACY_COST``, else the first existing default."""
    env = os.environ.get("CSROM_ACCURACY_COST")
    if env:
        return Path(env)
    for p in (data_root() / "accuracy_cost.json", REPO / "docs" / "accuracy_cost.json"):
        if p.is_file():
            return p
    return data_root() / "accuracy_cost.json"


def models_stamp(folder: Path | None = None) -> tuple:
    """(path, mtime_ns, size) of the model file, or (path, None, None): the cache key."""
    folder = Path(folder) if folder is not None else models_dir()
    path = folder / MODEL_FILE
    try:
        st = path.stat()
    except OSError:
        return (str(path), None, None)
    return (str(path.resolve()), st.st_mtime_ns, st.st_size)


def have_models(folder: Path | None = None) -> bool:
    """Whether a trained model file exists."""
    return models_stamp(folder)[1] is not None


NO_MODELS = (
    "No trained models yet: run `csrom campaign run training_data/campaigns/"
    "al_sphere_normal.toml` then `csrom train` (models go to {folder})."
)
