"""Where csrom reads and writes by default: the shipped store, the user store, the models.

Two training stores (``docs/campaigns.md`` section 4 has the layout of one):

* the **shipped store**: ``./training_data`` when the working directory has one (a checkout),
  else the repository's ``training_data/`` beside the package. It is read only for everything
  but an explicit command naming it (``csrom campaign run ... --root training_data``,
  ``csrom train --data training_data``);
* the **user store**: ``$CSROM_USER_DATA``, else the platform data folder
  (``platform_data_dir``: ``$XDG_DATA_HOME/csrom`` or ``~/.local/share/csrom`` on Linux,
  ``~/Library/Application Support/csrom`` on macOS, ``%LOCALAPPDATA%\\csrom`` on Windows).
  Runs made from the app and by ``csrom campaign`` go there, and ``csrom train`` and the app's
  refits write ``<user store>/models``.

Reading the user store reads it **layered** over the shipped store (``Layers``): the results of
both, a run key finished in either counts as finished (a campaign into the user store does not
repeat a shipped run), and a user run never replaces a shipped one (``load_results``).

Precedence, first that applies:

* store written (``store_layers().top``): an explicit root (``--root``, ``--data``, a
  ``root=`` argument); ``$CSROM_DATA``; the user store;
* stores read: the store written, plus the shipped store below it when the store written is the
  user store (an explicit other store is read alone, as before);
* models read (``default_models_dir``): ``$CSROM_MODELS``; ``<store written>/models`` when it
  has a model file; the shipped models when layered and present; ``<store written>/models``;
* models written (``train_models_dir``): an explicit ``--models``; ``$CSROM_MODELS``;
  ``<store written>/models``.

Only ``os``, ``sys``, ``pathlib`` and ``dataclasses`` are imported: ``csrom.campaign`` workers
import this before numpy or numba load.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MODEL_FILE = "surrogates.joblib"
SHIPPED_NAME = "training_data"
APP_NAME = "csrom"
#: environment variables, in the order of the module docstring
USER_DATA_ENV, DATA_ENV, MODELS_ENV = "CSROM_USER_DATA", "CSROM_DATA", "CSROM_MODELS"


def _env_path(name: str) -> Path | None:
    value = os.environ.get(name)
    return Path(value).expanduser() if value else None


def platform_data_dir(
    platform: str | None = None, environ: dict | None = None, home: Path | None = None
) -> Path:
    """The per-user data folder of csrom on this platform (no folder is created).

    Parameters
    ----------
    platform : str, optional
        ``sys.platform`` value (default this one's).
    environ : mapping, optional
        Environment (default ``os.environ``): ``XDG_DATA_HOME`` on Linux (ignored unless
        absolute, as the XDG specification says), ``LOCALAPPDATA`` on Windows.
    home : Path, optional
        Home folder (default ``Path.home()``).
    """
    platform = sys.platform if platform is None else platform
    environ = os.environ if environ is None else environ
    home = Path.home() if home is None else Path(home)
    if platform.startswith("win"):
        local = environ.get("LOCALAPPDATA")
        base = Path(local) if local else home / "AppData" / "Local"
    elif platform == "darwin":
        base = home / "Library" / "Application Support"
    else:
        xdg = environ.get("XDG_DATA_HOME")
        base = Path(xdg) if xdg and Path(xdg).is_absolute() else home / ".local" / "share"
    return base / APP_NAME


def shipped_store() -> Path:
    """The shipped store: ``./training_data`` when it exists, else the repository's."""
    here = Path(SHIPPED_NAME)
    return here if here.is_dir() else REPO / SHIPPED_NAME


def user_store() -> Path:
    """The user store: ``$CSROM_USER_DATA``, else ``platform_data_dir()``."""
    return _env_path(USER_DATA_ENV) or platform_data_dir()


def same_folder(a: str | Path, b: str | Path) -> bool:
    """Whether two paths name the same folder (compared resolved; they need not exist)."""
    return Path(a).resolve() == Path(b).resolve()


@dataclass(frozen=True)
class Layers:
    """Stores read together: ``top`` (the one written) over ``lower`` (read only).

    Attributes
    ----------
    top : Path
        The store runs are written into (its runner lock, manifest, results, log).
    lower : tuple of Path
        Stores below it, read only: the shipped store when ``top`` is the user store.
    """

    top: Path
    lower: tuple[Path, ...] = ()

    @property
    def stores(self) -> tuple[Path, ...]:
        """Every store in read order: the lower ones first, ``top`` last."""
        return (*self.lower, self.top)

    def describe(self) -> str:
        """``<top>``, or ``<top> over the shipped store <lower>`` (for messages)."""
        if not self.lower:
            return str(self.top)
        return f"{self.top} over the shipped store " + ", ".join(str(p) for p in self.lower)


def store_layers(root: str | Path | None = None) -> Layers:
    """The stores behind ``root`` (module docstring, precedence).

    Parameters
    ----------
    root : path, optional
        An explicit store; None: ``$CSROM_DATA``, else the user store.

    Returns
    -------
    Layers
        ``root`` over the shipped store when ``root`` is the user store (and the shipped store
        exists and is another folder); ``root`` alone otherwise.
    """
    if root is None:
        root = _env_path(DATA_ENV) or user_store()
    top = Path(root)
    shipped = shipped_store()
    if same_folder(top, user_store()) and shipped.is_dir() and not same_folder(top, shipped):
        return Layers(top, (shipped,))
    return Layers(top)


def as_layers(root: Layers | str | Path | None) -> Layers:
    """``root`` if it is ``Layers`` already, else ``store_layers(root)``."""
    return root if isinstance(root, Layers) else store_layers(root)


def has_models(folder: str | Path) -> bool:
    """Whether ``folder`` holds a trained model file."""
    return (Path(folder) / MODEL_FILE).is_file()


def train_models_dir() -> Path:
    """Where models are written when not told: ``$CSROM_MODELS``, else
    ``<store written>/models`` (the user's models by default)."""
    return _env_path(MODELS_ENV) or store_layers().top / "models"


def default_models_dir() -> Path:
    """The models predict, the app and the CLI read when not told (module docstring):
    ``$CSROM_MODELS``; the written store's models when trained; the shipped models when
    layered and present; else the written store's ``models`` folder (where ``csrom train``
    puts them)."""
    env = _env_path(MODELS_ENV)
    if env is not None:
        return env
    layers = store_layers()
    own = layers.top / "models"
    if has_models(own):
        return own
    for store in reversed(layers.lower):
        if has_models(store / "models"):
            return store / "models"
    return own
