"""The csrom Python API (for scripts and optimisation loops).

Surrogates (milliseconds per query, with a trust flag): ``predict(queries)`` (vectorised, a
DataFrame) and ``predict_one(query)`` (a JSON-ready dict) over ``Feedstock`` queries in everyday
units (um, deg, K, m/s); ``run_fe(query)`` runs the FE scene of a query and adds it to the store.

Single-particle FE: ``simulate(scene)`` and ``critical_velocity(scene)``. Units are SI in
``Scene``; outputs are plain dicts ready for JSON.
"""

from __future__ import annotations

from csrom.feedstock import Feedstock
from csrom.impact.bonding import BondingParameters, bonding_note, simulate
from csrom.impact.model_setup import DEFAULT_SUBCYCLE_LEVELS
from csrom.impact.scene import Scene, Sphere
from csrom.impact.vcr import START, STEP, V_MAX, search_vcr
from fe_core.errors import InputError

__all__ = [
    "BondingParameters",
    "Feedstock",
    "Scene",
    "Sphere",
    "critical_velocity",
    "load_models",
    "predict",
    "predict_one",
    "run_fe",
    "simulate",
]

#: the campaign whose fidelity ``run_fe`` uses by default (the shipped one)
DEFAULT_CAMPAIGN = "training_data/campaigns/al_sphere_normal.toml"


def run_fe(
    query,
    outputs: tuple[str, ...] | None = None,
    campaign=DEFAULT_CAMPAIGN,
    root="training_data",
    progress: bool = False,
):
    """Run the FE scene(s) of one feedstock query and add them to the training store.

    Parameters
    ----------
    query : Feedstock | dict
        The feedstock; it must be one fe_core can simulate (``Feedstock.fe_support``).
    outputs : tuple of "vcr", "dr", optional
        What to compute; default Vcr, plus DR when the query has a velocity.
    campaign : path or CampaignSpec
        The campaign whose fidelity (mesh resolution, Vcr search grid) and name the runs take.
    root : path
        Training store.
    progress : bool
        Progress lines on stderr.

    Returns
    -------
    pandas.DataFrame
        The store rows of these runs (``csrom.campaign.load_results`` columns; with the
        ``status`` and ``error`` of a failed run). Retrain with ``csrom train`` to use them.
    """
    from csrom.campaign.results import load_results
    from csrom.campaign.runner import add_points

    fs = query if isinstance(query, Feedstock) else Feedstock.from_dict(query)
    ok, reasons = fs.fe_support()
    if not ok:
        raise InputError("run_fe", "query", fs.describe(), "; ".join(reasons))
    if outputs is None:
        outputs = ("vcr",) if fs.velocity_m_s is None else ("vcr", "dr")
    keys = []
    for out in outputs:
        if out not in ("vcr", "dr"):
            raise InputError("run_fe", "outputs", out, "'vcr' or 'dr'")
        if out == "dr" and fs.velocity_m_s is None:
            raise InputError("run_fe", "velocity_m_s", None, "a velocity (m/s) for a DR run")
        point = fs.with_(velocity_m_s=None) if out == "vcr" else fs
        keys += add_points(campaign, [point], out, root=root, workers=0, progress=progress)["keys"]
    rows = load_results(root, include_failed=True)
    return rows[rows["key"].isin(keys)].reset_index(drop=True)


def predict(queries, models=None, tolerance=None):
    """Surrogate answers for one or many feedstock queries (``csrom.surrogate.predict``).

    Parameters
    ----------
    queries : Feedstock | dict | list of those | pandas.DataFrame
    models : SurrogateSet | path | None
        None: the shipped models (``training_data/models`` or ``$CSROM_MODELS``), cached.
    tolerance : csrom.surrogate.trust.TrustTolerance, optional
        Predictive-std limits of the trust flag (default 15 m/s for Vcr, 0.05 for DR).

    Returns
    -------
    pandas.DataFrame
        One row per query: ``vcr_m_s``, ``vcr_std_m_s``, ``vcr_lo_m_s``, ``vcr_hi_m_s`` (95 %),
        ``dr``, ``dr_std``, ``dr_lo``, ``dr_hi``, ``p_bond`` = P(v > Vcr), ``v_over_vcr``,
        ``needs_fe``, ``reasons``, ``fe_scene``, and the validated query fields.
    """
    from csrom.surrogate.predict import predict as _predict

    return _predict(queries, models=models, tolerance=tolerance)


def predict_one(query, models=None, tolerance=None) -> dict:
    """``predict`` for a single query, as a JSON-ready dict (NaN written as None)."""
    from csrom.surrogate.predict import predict_one as _one

    return _one(query, models=models, tolerance=tolerance)


def load_models(models=None):
    """The fitted ``SurrogateSet`` (cached; reloaded when the model files change)."""
    from csrom.surrogate.predict import load_models as _load

    return _load(models)


_KEEP = (
    "bonded",
    "bonded_area_fraction",
    "bonded_area_m2",
    "rebound_velocity_m_s",
    "bondable_elements",
    "dr",
    "wall_s",
)


def critical_velocity(
    scene: Scene,
    mode: str = "bisect",
    start: float = START,
    step: float = STEP,
    v_max: float = V_MAX,
    hint: float | None = None,
    window_upper: bool = False,
    params: BondingParameters | None = None,
    progress=None,
    subcycle_levels: int = DEFAULT_SUBCYCLE_LEVELS,
) -> dict:
    """Critical velocity of ``scene`` (its own velocity is ignored) by the two-analysis model.

    The bonding model is calibrated at ``csrom.impact.bonding.BONDING_RESOLUTION`` (8) elements
    per radius and its Vcr depends on the mesh (docs/validation.md section 7): build the scene
    with ``resolution=8`` (what ``csrom vcr`` does) for calibrated values in minutes; another
    resolution runs, and the result carries a ``bonding_note`` saying it is outside the
    calibration (the Scene default of 25 makes a search take hours).

    Parameters
    ----------
    scene : Scene
        Everything but the velocity.
    mode : "sweep" | "bisect"
        The published 25 m/s sweep from ``start``, or bracket-and-bisect on the same grid.
    start, step, v_max : float
        Velocity grid (m/s).
    hint : float, optional
        First upper guess of the bisection (m/s).
    window_upper : bool
        Also find the upper limit of the deposition window (first velocity above Vcr that no
        longer bonds, on a 2-step grid).
    params : BondingParameters, optional
    progress : callable, optional
        ``progress(velocity, analysis, t, t_end, cycle)``.
    subcycle_levels : int
        Element subcycling in every analysis (default 3, what the calibration and the shipped
        runs use; 0: single rate; docs/performance.md).

    Returns
    -------
    dict
        ``vcr_m_s``, ``resolution_m_s``, ``mode``, ``runs`` (one per velocity), ``wall_s``, ...
    """
    if not isinstance(scene, Scene):
        raise InputError("critical_velocity", "scene", type(scene).__name__, "a csrom Scene")

    def evaluate(v: float) -> dict:
        prog = None
        if progress is not None:

            def prog(name, t, te, c):
                progress(v, name, t, te, c)

        out = simulate(
            scene.with_(velocity=v),
            bonding=True,
            params=params,
            progress=prog,
            subcycle_levels=subcycle_levels,
        )
        return {k: out[k] for k in _KEEP if k in out}

    res = search_vcr(
        evaluate,
        mode=mode,
        start=start,
        step=step,
        v_max=v_max,
        hint=hint,
        window_upper=window_upper,
    )
    d = res.as_dict()
    d["scene"] = {k: v for k, v in scene.describe().items() if k != "velocity_m_s"}
    note = bonding_note(scene.resolution)
    if note:
        d["bonding_note"] = note
    return d
