"""Design points of a campaign output: scrambled Sobol or Latin hypercube x full factorial.

The continuous design (``n`` points over the ``ranges``, from ``scipy.stats.qmc`` with the
file's seed) is repeated for every combination of categorical ``levels`` and completed with the
``fixed`` values. Points are rounded to ``ROUNDING`` (diameter 0.1 um, temperatures 1 K,
velocity 1 m/s, ...) so their run keys are stable and readable; points that coincide after
rounding are kept once.
"""

from __future__ import annotations

import itertools
import warnings

import numpy as np

from fe_core.errors import InputError

#: rounding step of each continuous Feedstock field in design points
ROUNDING = {
    "diameter_um": 0.1,
    "aspect_ratio": 0.01,
    "orientation_deg": 0.1,
    "oxide_thickness_um": 0.01,
    "impact_angle_deg": 0.1,
    "particle_temperature_K": 1.0,
    "substrate_temperature_K": 1.0,
    "velocity_m_s": 1.0,
}


def round_to(value: float, step: float) -> float:
    """``value`` rounded to a multiple of ``step``, without float noise (``20.000000001``)."""
    digits = max(0, -int(np.floor(np.log10(step))) + 1)
    return float(round(round(value / step) * step, digits))


def unit_samples(method: str, n: int, d: int, seed: int) -> np.ndarray:
    """``(n, d)`` samples in [0, 1)^d: scrambled Sobol or Latin hypercube, seeded."""
    from scipy.stats import qmc

    cls = {"sobol": qmc.Sobol, "lhs": qmc.LatinHypercube}[method]
    kwargs = {"scramble": True}
    try:
        sampler = cls(d, rng=seed, **kwargs)
    except TypeError:  # pragma: no cover - scipy < 1.15 names it seed
        sampler = cls(d, seed=seed, **kwargs)
    with warnings.catch_warnings():
        # Sobol balance is best at powers of two; a campaign asks for the n it can afford
        warnings.filterwarnings("ignore", message=".*balance properties.*")
        return sampler.random(n)


def continuous_points(design) -> list[dict]:
    """The rounded continuous design of an ``OutputDesign`` (one dict per point)."""
    names = [r[0] for r in design.ranges]
    lo = np.array([r[1] for r in design.ranges])
    hi = np.array([r[2] for r in design.ranges])
    u = unit_samples(design.method, design.n, len(names), design.seed)
    x = lo + u * (hi - lo)
    pts = []
    for row in x:
        pts.append(
            {
                name: round_to(float(v), ROUNDING[name]) if name in ROUNDING else float(v)
                for name, v in zip(names, row, strict=True)
            }
        )
    return pts


def design_feedstocks(design, source: str = "<dict>") -> list:
    """All ``Feedstock`` points of an ``OutputDesign`` (levels x continuous, deduplicated).

    Raises
    ------
    InputError
        A point is outside the Feedstock bounds or not simulated by fe_core (the error names
        the campaign file and the output's key).
    """
    from csrom.feedstock import Feedstock

    pre = f"outputs.{design.output}"
    fixed = dict(design.fixed)
    names = [lv[0] for lv in design.levels]
    combos = list(itertools.product(*[lv[1] for lv in design.levels])) or [()]
    cont = continuous_points(design)
    out, seen = [], set()
    for combo in combos:
        for pt in cont:
            data = {**fixed, **dict(zip(names, combo, strict=True)), **pt}
            try:
                fs = Feedstock.from_dict(data)
            except InputError as exc:
                where = "ranges" if exc.field in pt else "levels" if exc.field in names else "fixed"
                raise InputError(
                    source, f"{pre}.{where}.{exc.field}", exc.value, exc.allowed
                ) from None
            ok, reasons = fs.fe_support()
            if not ok:
                raise InputError(
                    source,
                    pre,
                    fs.describe(),
                    "points fe_core can simulate (" + "; ".join(reasons) + ")",
                )
            sig = tuple(sorted(fs.to_dict().items(), key=lambda kv: kv[0]))
            if sig not in seen:
                seen.add(sig)
                out.append(fs)
    return out
