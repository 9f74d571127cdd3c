"""Heat in the time loop: the bulk conduction and the contact heat exchange of each step.

The kernels live in ``fe_core.thermal``; this is the engine's side of them: when the bulk
conduction is due (every step, or with ``ThermalOptions.interval_fraction`` once the steps since
the last one add up to that fraction of its stability limit) and what the contact exchange is
given. Both move heat between elements, updating temperature and internal energy together, so
the energy audit of ``fe_core.solver.explicit`` is unchanged.
"""

from __future__ import annotations

import numpy as np

from fe_core.contact.surface import local_faces, subset_nodal_areas
from fe_core.solver.state import Assembly, ElementState
from fe_core.thermal import conduction_step, conduction_step_unchecked, contact_heat_step


class HeatCoupling:
    """Thermal state of a run between steps.

    Parameters
    ----------
    asm : Assembly
        The run's assembly, with ``asm.thermal`` set.

    Attributes
    ----------
    pending : float
        Mechanical time not yet conducted (s).
    limit : float
        Stability limit of the last bulk conduction (s); 0 before the first, so the first step
        conducts and measures it.
    """

    def __init__(self, asm: Assembly):
        self.asm = asm
        self.pending = 0.0
        self.limit = 0.0
        self.checked = False
        # per contact link: its slave faces in slave-node numbering and the slaves' areas
        self.link_faces = []
        for ip, slave_faces, _hw in asm.thermal.links:
            slaves = asm.contact_passes[ip].slave_nodes
            self.link_faces.append(
                (local_faces(slave_faces, slaves, asm.n_nodes), np.zeros(slaves.shape[0]))
            )

    def step(
        self, x: np.ndarray, st: ElementState, dt: float, final: bool, level_kwargs: dict
    ) -> None:
        """Heat conduction over the step ``dt`` just taken (coordinates ``x`` at its end, this
        cycle's contact state); ``final``: conduct what is pending now (the run ends with this
        step; ``dt = 0`` conducts only that). ``level_kwargs`` are the subcycling face levels
        (``LevelSchedule.conduction_kwargs``). Raises ``fe_core.errors.SimulationFailed``."""
        th = self.asm.thermal
        o = th.options
        self.pending += dt
        due = (
            final or o.interval_fraction == 0.0 or self.pending >= o.interval_fraction * self.limit
        )
        if due and self.pending > 0.0:
            # the run's arrays are checked at the first conduction; later steps skip the checks
            step = conduction_step_unchecked if self.checked else conduction_step
            self.checked = True
            stats = step(
                *self._state(x, st),
                self.pending,
                th.workspace,
                **o.conduction_kwargs(),
                **level_kwargs,
            )
            self.limit = stats.dt_limit
            self.pending = 0.0
        if dt == 0.0:
            return
        self._contact_exchange(x, st, dt)

    def flush(self, x: np.ndarray, st: ElementState, dt: float, level_kwargs: dict) -> None:
        """Bulk conduction of the heat windows still open at the end of a run
        (``LevelSchedule.open_heat``: their weights relative to ``dt``), no contact exchange
        (it ran with the step)."""
        th = self.asm.thermal
        conduction_step(
            *self._state(x, st), dt, th.workspace, **th.options.conduction_kwargs(), **level_kwargs
        )

    def _state(self, x: np.ndarray, st: ElementState) -> tuple:
        """The heat state the conduction and the contact exchange read and update."""
        asm = self.asm
        return (x, asm.conn, st.temp, st.e_int, asm.elem_mass, asm.elem_mat, asm.materials)

    def _contact_exchange(self, x: np.ndarray, st: ElementState, dt: float) -> None:
        """The contact heat exchange of the step ``dt``."""
        asm = self.asm
        th = asm.thermal
        o = th.options
        state = self._state(x, st)
        for (ip, slave_faces, hw), (local, area) in zip(th.links, self.link_faces, strict=True):
            cp = asm.contact_passes[ip]
            subset_nodal_areas(x, slave_faces, local, area)
            contact_heat_step(
                *state,
                th.conductivity,
                cp.slave_nodes,
                cp.faces,
                cp.face_elem,
                cp.slave_elem,
                cp.workspace.s_face,
                cp.workspace.s_gap,
                area,
                o.contact_conductance,
                dt,
                hw,
                **o.contact_kwargs(),
            )
