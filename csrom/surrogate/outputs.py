"""The surrogate outputs: which results column, which inputs, which transform, which units."""

from __future__ import annotations

from dataclasses import dataclass

from csrom.feedstock import CONTINUOUS
from fe_core.errors import InputError


@dataclass(frozen=True)
class OutputSpec:
    """One modelled output.

    Attributes
    ----------
    name : str
        ``"vcr"`` or ``"dr"`` (the results frame's ``output`` value).
    column : str
        Results column of the target.
    inputs : tuple of str
        Continuous Feedstock fields the GP may use (those that vary become its dimensions).
    transform : str
        Default target transform (``transforms``).
    unit, label : str
        For messages and plots.
    """

    name: str
    column: str
    inputs: tuple[str, ...]
    transform: str
    unit: str
    label: str


#: Vcr does not depend on the impact velocity; DR does.
OUTPUTS = {
    "vcr": OutputSpec(
        "vcr",
        "vcr_m_s",
        tuple(f for f in CONTINUOUS if f != "velocity_m_s"),
        "identity",
        "m/s",
        "Vcr",
    ),
    "dr": OutputSpec("dr", "dr", CONTINUOUS, "log", "", "DR"),
}

#: units of the continuous inputs, for messages
UNITS = {
    "diameter_um": "um",
    "aspect_ratio": "",
    "orientation_deg": "deg",
    "oxide_thickness_um": "um",
    "impact_angle_deg": "deg",
    "particle_temperature_K": "K",
    "substrate_temperature_K": "K",
    "velocity_m_s": "m/s",
}


def get_output(name: str, where: str = "surrogate") -> OutputSpec:
    """The ``OutputSpec`` of ``name`` or a clear ``InputError``."""
    if name not in OUTPUTS:
        raise InputError(where, "output", name, "one of " + ", ".join(OUTPUTS))
    return OUTPUTS[name]


def category_label(cat: tuple[str, str, str]) -> str:
    """``"pure_aluminium on pure_aluminium, sphere"``."""
    return f"{cat[0]} on {cat[1]}, {cat[2]}"


def category_key(cat: tuple[str, str, str]) -> str:
    """JSON key of a category: ``"pure_aluminium/pure_aluminium/sphere"``."""
    return "/".join(cat)
