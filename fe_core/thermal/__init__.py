"""Heat conduction inside bodies and across contact interfaces (explicit, switchable).

Method and figures: docs/thermal.md. Typical use from the time loop, after the element pass and
the contact pass of the cycle (the mechanical step ``dt`` just taken)::

    opts = ThermalOptions(conduction=True)                       # default: off, costs nothing
    ktab = pack_conductivity(metals)                            # same order as pack_materials
    cw = make_conduction_workspace(conn, n_nodes, ktab)          # once
    hw = make_contact_heat_workspace(n_elems, len(slaves_p))     # once, for one contact pass
    # every cycle (x = x^{n+1}):
    if opts.conduction:
        conduction_step(x, conn, temp, e_int, elem_mass, elem_mat, mats, dt, cw,
                        **opts.conduction_kwargs())
        contact_heat_step(x, conn, temp, e_int, elem_mass, elem_mat, mats, ktab,
                          slaves_p, faces_s, felem_s, selem_p, work_ps.s_face, work_ps.s_gap,
                          area_p, opts.contact_conductance, dt, hw, **opts.contact_kwargs())
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from fe_core.errors import InputError
from fe_core.thermal.conduction import (
    ConductionStats,
    ConductionWorkspace,
    LevelOrder,
    conduction_step,
    conduction_step_unchecked,
    level_order,
    make_conduction_workspace,
)
from fe_core.thermal.conductivity import (
    ConductivityTable,
    constant_conductivity,
    pack_conductivity,
)
from fe_core.thermal.contact_conductance import (
    ContactHeatStats,
    ContactHeatWorkspace,
    contact_heat_step,
    make_contact_heat_workspace,
)
from fe_core.thermal.topology import element_face_csr, face_neighbours

_WHERE = "ThermalOptions"


def _number(name: str, v: Any, ok, allowed: str) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v) or not ok(v):
        raise InputError(_WHERE, name, v, allowed)


@dataclass(frozen=True)
class ThermalOptions:
    """Switches and parameters of the thermal solver.

    Parameters
    ----------
    conduction : bool
        Conduct heat inside the bodies and across contact (False: adiabatic, nothing is called).
    contact_conductance : float
        Gap conductance h_c (W/(m^2 K)), >= 0; ``inf`` = perfect contact (only the half-cell
        resistances, eq. 6 of docs/thermal.md); 0 = no heat across the interface.
    interface_half_cells : bool
        Add the two half-cell resistances to 1 / h_c (eq. 6) or use G = h_c A alone (eq. 6').
    gap_tolerance : float
        Slave linked when its gap <= gap_tolerance * sqrt(nodal area), in [0, 1].
    safety : float
        Fraction of the conduction stability limit per sub-step, in (0, 1].
    max_substeps : int
        Conduction sub-steps allowed per mechanical step (guard), >= 1.
    contact_cap_fraction : float
        Stability cap of the interface links, ``dt sum G <= f m c`` per element, in (0, 0.5].
    distance_floor : float
        Floor of the centroid distances as a fraction of their length, in (0, 1].
    interval_fraction : float
        Multi-rate coupling, in [0, 0.5]: conduct inside the bodies once the mechanical steps
        since the last conduction add up to this fraction of the conduction stability limit
        (the limit of the previous conduction; the accumulated time is then conducted in one
        go, sub-stepped if needed, so stability never depends on it). 0 (default): every
        mechanical step. Heat diffuses over an element in ~1 / (6 safety) stability limits, so
        fractions of 0.1-0.25 move the heat a few mechanical steps late but change little
        (docs/performance.md); the interface exchange always runs every step.
    """

    conduction: bool = False
    contact_conductance: float = math.inf
    interface_half_cells: bool = True
    gap_tolerance: float = 0.01
    safety: float = 0.9
    max_substeps: int = 1000
    contact_cap_fraction: float = 0.5
    distance_floor: float = 0.1
    interval_fraction: float = 0.0

    def __post_init__(self) -> None:
        for name in ("conduction", "interface_half_cells"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(_WHERE, name, getattr(self, name), "True or False")
        _number("contact_conductance", self.contact_conductance, lambda v: v >= 0.0,
                ">= 0 W/(m^2 K) (inf = perfect contact, 0 = none)")  # fmt: skip
        if not self.interface_half_cells and math.isinf(self.contact_conductance):
            raise InputError(
                _WHERE, "contact_conductance", self.contact_conductance,
                "finite when interface_half_cells=False",
            )  # fmt: skip
        _number("gap_tolerance", self.gap_tolerance, lambda v: 0.0 <= v <= 1.0, "in [0, 1]")
        _number("safety", self.safety, lambda v: 0.0 < v <= 1.0, "in (0, 1]")
        if isinstance(self.max_substeps, bool) or not isinstance(self.max_substeps, int):
            raise InputError(_WHERE, "max_substeps", self.max_substeps, "an int >= 1")
        if self.max_substeps < 1:
            raise InputError(_WHERE, "max_substeps", self.max_substeps, "an int >= 1")
        _number("contact_cap_fraction", self.contact_cap_fraction, lambda v: 0.0 < v <= 0.5,
                "in (0, 0.5]")  # fmt: skip
        _number("distance_floor", self.distance_floor, lambda v: 0.0 < v <= 1.0, "in (0, 1]")
        _number("interval_fraction", self.interval_fraction, lambda v: 0.0 <= v <= 0.5,
                "in [0, 0.5] (0 = conduct every step)")  # fmt: skip

    @property
    def contact_enabled(self) -> bool:
        """True when heat crosses the contact interface (conduction on and h_c > 0)."""
        return self.conduction and self.contact_conductance > 0.0

    def conduction_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`conduction_step`."""
        return {
            "safety": self.safety,
            "max_substeps": self.max_substeps,
            "distance_floor": self.distance_floor,
        }

    def contact_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`contact_heat_step` (besides ``h_c``)."""
        return {
            "half_cells": self.interface_half_cells,
            "gap_tolerance": self.gap_tolerance,
            "cap_fraction": self.contact_cap_fraction,
            "distance_floor": self.distance_floor,
        }


__all__ = [
    "ConductionStats",
    "ConductionWorkspace",
    "ConductivityTable",
    "ContactHeatStats",
    "ContactHeatWorkspace",
    "LevelOrder",
    "ThermalOptions",
    "conduction_step",
    "conduction_step_unchecked",
    "constant_conductivity",
    "contact_heat_step",
    "element_face_csr",
    "face_neighbours",
    "level_order",
    "make_conduction_workspace",
    "make_contact_heat_workspace",
    "pack_conductivity",
]
