"""Gaussian-process surrogates of the FE outputs (Vcr, DR) with a trust flag.

Public API: ``predict``, ``predict_one`` (``predict``), ``SurrogateSet`` (``model_set``),
``GPRegressor`` (``gp``), ``TrustTolerance`` (``trust``), ``cross_validate`` and
``format_report`` (``validation``), ``train`` and ``load_training_data`` (``train``),
``select_refinement_points`` (``refine``). See docs/surrogates.md.
"""

from csrom.surrogate.gp import GPRegressor
from csrom.surrogate.model_set import SurrogateSet
from csrom.surrogate.predict import COLUMNS, load_models, predict, predict_one
from csrom.surrogate.trust import TrustTolerance

__all__ = [
    "COLUMNS",
    "GPRegressor",
    "SurrogateSet",
    "TrustTolerance",
    "load_models",
    "predict",
    "predict_one",
]
