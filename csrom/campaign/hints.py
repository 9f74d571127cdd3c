"""First guesses of the Vcr bisection from finished Vcr runs of the store.

The hint only speeds the search up (fewer FE runs to bracket Vcr); it does not enter the run
key. It is the Vcr of the nearest done point with the same categorical fields, by a scaled
distance over the continuous ones.
"""

from __future__ import annotations

import math

#: distance scale of each continuous Feedstock field
SCALES = {
    "diameter_um": 50.0,
    "aspect_ratio": 1.0,
    "orientation_deg": 45.0,
    "oxide_thickness_um": 0.5,
    "impact_angle_deg": 45.0,
    "particle_temperature_K": 200.0,
    "substrate_temperature_K": 200.0,
}


def nearest_vcr(params: dict, known: list[tuple[dict, float]]) -> float | None:
    """Vcr (m/s) of the nearest known point, or None.

    Parameters
    ----------
    params : dict
        Feedstock fields of the point to search.
    known : list of (params, vcr_m_s)
        Finished Vcr points.
    """
    from csrom.feedstock import CATEGORICAL

    best, best_d = None, math.inf
    for other, vcr in known:
        if any(other.get(c) != params.get(c) for c in CATEGORICAL):
            continue
        d = sum(
            ((float(params[f]) - float(other[f])) / s) ** 2
            for f, s in SCALES.items()
            if params.get(f) is not None and other.get(f) is not None
        )
        if d < best_d:
            best, best_d = float(vcr), d
    return best
