"""Analytic stand-in results for tests and the benchmark. Never training data.

``analytic_results`` builds a DataFrame with the columns of
``csrom.campaign.store.load_results`` whose targets are smooth closed-form functions (with
optional seeded Gaussian scatter), on the design of the shipped campaign (spherical Al on Al,
normal impact; Vcr over diameter 10-80 um x particle temperature 293-600 K; DR over diameter x
velocity 300-1000 m/s at 473 K). It verifies the GP code against known truths and lets
``csrom bench surrogate`` time predictions before FE models exist; its ``campaign`` column says
``"analytic-test"``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from scipy.stats import qmc

from csrom.feedstock import Feedstock

CAMPAIGN = "analytic-test"


def vcr_truth(d_um: np.ndarray, t_k: np.ndarray) -> np.ndarray:
    """Stand-in Vcr (m/s): falls with diameter and temperature, smooth."""
    return 900.0 - 110.0 * np.log(d_um / 10.0) - 0.45 * (t_k - 293.0) + 8.0 * np.sin(d_um / 9.0)


def dr_truth(d_um: np.ndarray, v_m_s: np.ndarray) -> np.ndarray:
    """Stand-in DR (-): grows with velocity, mildly with diameter, > 1."""
    return 1.05 + 1.1 * (v_m_s / 1000.0) ** 2 * (1.0 + 0.04 * np.log(d_um / 40.0))


def deformation_truths(dr: np.ndarray, v_m_s: np.ndarray) -> dict:
    """Stand-ins of the other deformation-run quantities, smooth in DR and velocity."""
    x = v_m_s / 1000.0
    return {
        "flattening": 1.0 - 0.95 / dr**0.8,
        "height_over_d": 0.95 / dr**0.8,
        "splat_width_over_d": 0.92 * dr**0.9,
        "crater_depth_over_d": 0.05 + 0.4 * x**1.5,
        "max_peeq": 1.5 * x,
        "max_temperature_K": 473.0 + 180.0 * x**2,
        "rebound_velocity_m_s": 30.0 - 40.0 * x,
    }


def _sobol(n: int, seed: int) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # n need not be a power of two here
        return qmc.Sobol(2, scramble=True, seed=seed).random(n)


def analytic_results(
    n_vcr: int = 20, n_dr: int = 40, noise_vcr: float = 0.0, noise_dr: float = 0.0, seed: int = 0
) -> pd.DataFrame:
    """Results-shaped DataFrame of the analytic stand-ins (Sobol designs, seeded).

    Returns
    -------
    DataFrame
        ``n_vcr + n_dr`` rows, Feedstock fields, ``output``, ``resolution`` (12), ``key``,
        ``code_version``, ``wall_s``, ``campaign``, ``vcr_m_s``, ``vcr_resolution_m_s`` (25),
        ``dr`` and the other deformation quantities (``deformation_truths``).
    """
    rng = np.random.default_rng(seed)
    base = Feedstock().to_dict()
    rows = []
    u = _sobol(n_vcr, seed)
    d, t = 10.0 + 70.0 * u[:, 0], 293.0 + 307.0 * u[:, 1]
    vcr = vcr_truth(d, t) + noise_vcr * rng.standard_normal(n_vcr)
    for i in range(n_vcr):
        r = dict(base, diameter_um=d[i], particle_temperature_K=t[i], velocity_m_s=np.nan)
        rows.append(dict(r, output="vcr", vcr_m_s=vcr[i], vcr_resolution_m_s=25.0, dr=np.nan))
    u = _sobol(n_dr, seed + 1)
    d, v = 10.0 + 70.0 * u[:, 0], 300.0 + 700.0 * u[:, 1]
    dr = dr_truth(d, v) * np.exp(noise_dr * rng.standard_normal(n_dr))
    other = deformation_truths(dr, v)
    for i in range(n_dr):
        r = dict(base, diameter_um=d[i], particle_temperature_K=473.0, velocity_m_s=v[i])
        more = {k: float(a[i]) for k, a in other.items()}
        rows.append(
            dict(r, output="dr", vcr_m_s=np.nan, vcr_resolution_m_s=np.nan, dr=dr[i], **more)
        )
    df = pd.DataFrame(rows)
    df["resolution"] = 12
    df["key"] = [f"analytic-{i:04d}" for i in range(len(df))]
    df["code_version"] = "analytic"
    df["wall_s"] = 0.0
    df["campaign"] = CAMPAIGN
    return df
