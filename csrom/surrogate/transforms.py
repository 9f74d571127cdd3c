"""Output transforms: the GP models ``z = T(y)``; predictions map back through ``T^-1``.

Choices (docs/surrogates.md): Vcr is modelled as is (``identity``: a few hundred m/s far from
zero, and a Gaussian Vcr keeps ``P(v > Vcr)`` exact in m/s); DR as ``log`` (positive, its
growth with velocity is close to a power law, and FE scatter is roughly proportional to DR).
``log_minus_one`` (``log(y - 1)``, which guarantees DR > 1) is available but blows FE scatter
up near DR = 1, where low-velocity runs sit.

Back in y, the point prediction is ``T^-1(mu_z)`` (the median of the predictive), the 95 %
interval is ``T^-1(mu_z -/+ 1.96 s_z)`` (exact quantiles) and the std is the delta-method
``|dT^-1/dz| s_z`` at ``mu_z`` (exact for ``identity``).
"""

from __future__ import annotations

import numpy as np

from fe_core.errors import InputError

#: name -> (forward, inverse, derivative of the inverse, requirement on y)
_T = {
    "identity": (lambda y: y, lambda z: z, lambda z: np.ones_like(z), None),
    "log": (np.log, np.exp, np.exp, 0.0),
    "log_minus_one": (
        lambda y: np.log(y - 1.0),
        lambda z: 1.0 + np.exp(z),
        np.exp,
        1.0,
    ),
}

TRANSFORMS = tuple(_T)


def check_transform(name: str, where: str = "transform") -> str:
    """Return ``name`` if it is a known transform, else raise ``InputError``."""
    if name not in _T:
        raise InputError(where, "target_transform", name, "one of " + ", ".join(TRANSFORMS))
    return name


def forward(name: str, y: np.ndarray) -> np.ndarray:
    """``z = T(y)``; raises ``InputError`` when ``y`` is outside the transform's domain."""
    check_transform(name)
    y = np.asarray(y, dtype=float)
    low = _T[name][3]
    if low is not None and np.any(y <= low):
        bad = float(y[y <= low][0])
        raise InputError("transform", name, bad, f"targets > {low:g} for a {name} transform")
    return _T[name][0](y)


def forward_unchecked(name: str, y: np.ndarray) -> np.ndarray:
    """``T(y)`` without the domain check (NaN/-inf where undefined), for thresholds."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return _T[name][0](np.asarray(y, dtype=float))


def inverse(name: str, z: np.ndarray) -> np.ndarray:
    """``y = T^-1(z)``."""
    return _T[name][1](np.asarray(z, dtype=float))


def inverse_std(name: str, mu_z: np.ndarray, std_z: np.ndarray) -> np.ndarray:
    """Delta-method std in y: ``|dT^-1/dz|(mu_z) * std_z``."""
    return np.abs(_T[name][2](np.asarray(mu_z, dtype=float))) * np.asarray(std_z, dtype=float)
