"""``csrom bench fe``: cost of the element pass, contact and each optional physics module.

Figures (printed as one JSON object):

- ``ns_per_element_cycle_{1,2}threads``: one full explicit cycle (element pass with Johnson-Cook,
  Mie-Gruneisen and hourglass control with the forces added into the nodes, then the nodal
  update as the engine runs it on a cycle without a history record: the closing half kick fused
  with the next half kick and drift) per element, on a block of at least 100,000 elements
  compressed so that it is mostly plastic;
- ``plastic_fraction``: fraction of elements yielding during the timed cycles;
- ``element_pass_ns_per_element_cycle_2threads``: the element pass alone;
- ``contact_ns_per_node_cycle``: contact passes per slave node and cycle in a sphere-on-block impact,
  and ``contact_fraction_of_element_cost`` in that impact;
- ``extra_ns_per_element_cycle_<module>``: added cost of damage, temperature tables and friction
  heating when switched on.

Every figure is the median over the timed cycles of the time of one cycle (``statistic``): on a
shared machine a few cycles are slowed by other work, and the mean of 30 cycles moved by 30 %
between consecutive runs where the median moves by a few.
"""

from __future__ import annotations

import time

import numba
import numpy as np

from fe_core.materials.library import pure_aluminium
from fe_core.mesh.sphere import sphere_ogrid
from fe_core.mesh.structured import box_mesh
from fe_core.solver.explicit import _Engine
from fe_core.solver.model import Body, ContactPair, FixedFace, Model, SolverOptions, SymmetryPlane
from fe_core.solver.nodal import close_step, half_kick_drift
from fe_core.solver.setup import assemble


def _compression_model(n_side: int, material, damage: bool = False) -> Model:
    """A cube of n_side^3 elements (1 um) on three symmetry planes (an octant of a compressed block)."""
    h = 1e-6
    xs = np.linspace(0.0, n_side * h, n_side + 1)
    mesh = box_mesh(xs, xs, xs)
    body = Body("block", mesh, material, temperature=293.0, damage=damage)
    return Model(
        bodies=(body,),
        options=SolverOptions(end_time=1.0, energy_tolerance=1.0),
        symmetry_planes=(SymmetryPlane(0, 0.0), SymmetryPlane(1, 0.0), SymmetryPlane(2, 0.0)),
    )


def _start(engine: _Engine) -> float:
    """The engine's initial stable step and its first drift (the start of its first cycle)."""
    engine._element_forces(1.0, np.zeros_like(engine.v))
    engine.f[:] = 0.0
    dt = 0.9 * float(engine.dt_elem.min())
    half_kick_drift(engine.x, engine.v, engine.a, engine.asm.vmask, dt)
    return dt


def _cycle(engine: _Engine, dt: float) -> tuple[float, float, float, float]:
    """One cycle as the engine runs most of them: element pass, contact, then the closing half
    kick fused with the next cycle's half kick and drift (``nodal.close_step``). Returns the
    next step and the times (s) of the element pass, the contact and the whole cycle."""
    t0 = time.perf_counter()
    engine._element_forces(dt, engine.v)
    t1 = time.perf_counter()
    engine._contact_forces(dt)
    t2 = time.perf_counter()
    dt_next = 0.9 * float(engine.dt_elem.min())
    close_step(
        engine.x, engine.v, engine.a, engine.f, engine.inv_mass, engine.asm.vmask, dt, dt_next,
        True, engine.kick_code, engine.ties,
    )  # fmt: skip
    engine.f_clean = True
    return dt_next, t1 - t0, t2 - t1, time.perf_counter() - t0


def _time_cycles(engine: _Engine, cycles: int, warmup: int, dt: float | None = None):
    """Advance ``engine`` by ``warmup`` then ``cycles`` cycles (from its start, or from step
    ``dt`` of a cycle already begun); return the median over the timed cycles of (s per cycle
    total, s per cycle in the element pass, s per cycle in contact) and the next step."""
    if dt is None:
        dt = _start(engine)
    t_all, t_el, t_c = [], [], []
    for k in range(warmup + cycles):
        dt, te, tc, tt = _cycle(engine, dt)
        if k >= warmup:
            t_all.append(tt)
            t_el.append(te)
            t_c.append(tc)
    return float(np.median(t_all)), float(np.median(t_el)), float(np.median(t_c)), dt


def _block_cost(n_side: int, material, cycles: int, threads: int, damage=False) -> dict:
    numba.set_num_threads(threads)
    model = _compression_model(n_side, material, damage)
    eng = _Engine(model, assemble(model), None)
    # Uniform compression v_z = -v0 z / H: every element strains at the same rate, so the whole
    # block yields within a few cycles (the timed cycles are plastic, not elastic).
    z = eng.x[:, 2]
    eng.v[:, 2] = -200.0 * z / z.max()
    per_cycle, per_elem_pass, _, _ = _time_cycles(eng, cycles, warmup=20)
    ne = eng.asm.n_elements
    return {
        "ns_total": per_cycle / ne * 1e9,
        "ns_element_pass": per_elem_pass / ne * 1e9,
        "plastic_fraction": float(np.mean(eng.st.epsdot_p > 0.0)),
        "elements": ne,
    }


def _impact_model(resolution: int, friction_heating: bool) -> Model:
    al = pure_aluminium()
    r = 20e-6
    sphere = sphere_ogrid(r, resolution, part="quarter", center=(0.0, 0.0, r + 0.2e-6))
    h = r / resolution
    xs = np.linspace(0.0, 2.5 * r, int(round(2.5 * r / h)) + 1)
    zs = np.linspace(-2.0 * r, 0.0, int(round(2.0 * r / h)) + 1)
    block = box_mesh(xs, xs, zs)
    return Model(
        bodies=(
            Body("particle", sphere, al, velocity=(0.0, 0.0, -600.0), temperature=293.0),
            Body("substrate", block, al, temperature=293.0),
        ),
        options=SolverOptions(end_time=1.0, energy_tolerance=1.0),
        symmetry_planes=(SymmetryPlane(0, 0.0), SymmetryPlane(1, 0.0)),
        fixed=(FixedFace("substrate", 2, "min"),),
        contacts=(ContactPair("particle", "substrate", friction_heating=friction_heating),),
    )


def _contact_cost(resolution: int, cycles: int, friction_heating: bool) -> dict:
    numba.set_num_threads(2)
    model = _impact_model(resolution, friction_heating)
    eng = _Engine(model, assemble(model), None)
    # Advance into contact first so the timed cycles have an active interface.
    *_, dt = _time_cycles(eng, 5, warmup=40)
    _, t_e, t_c, _ = _time_cycles(eng, cycles, warmup=0, dt=dt)
    slaves = sum(cp.slave_nodes.shape[0] for cp in eng.asm.contact_passes)
    return {
        "contact_ns_per_node_cycle": t_c / slaves * 1e9,
        "contact_fraction_of_element_cost": t_c / t_e,
        "impact_elements": eng.asm.n_elements,
        "impact_slave_nodes": slaves,
        "active_contact_force_N": eng.contact_force,
    }


def run_fe_benchmark(
    elements: int = 110_592, cycles: int = 30, impact_resolution: int = 16
) -> dict:
    """Run every configuration and return the figures (see module docstring)."""
    n_side = max(2, int(round(elements ** (1.0 / 3.0))))
    al = pure_aluminium()
    al_const = al.with_(shear_modulus_table=None, specific_heat_table=None, density_table=None)
    threads_avail = numba.config.NUMBA_NUM_THREADS
    t_start = time.perf_counter()
    # Compile every kernel on a small model first so that timings exclude JIT compilation.
    _block_cost(6, al_const, 3, 1)
    _block_cost(6, al, 3, 1, damage=True)
    one = _block_cost(n_side, al_const, cycles, 1)
    two = _block_cost(n_side, al_const, cycles, min(2, threads_avail))
    tables = _block_cost(n_side, al, cycles, min(2, threads_avail))
    dmg = _block_cost(n_side, al, cycles, min(2, threads_avail), damage=True)
    _contact_cost(6, 2, True)
    c_off = _contact_cost(impact_resolution, cycles, friction_heating=False)
    c_on = _contact_cost(impact_resolution, cycles, friction_heating=True)
    numba.set_num_threads(threads_avail)
    return {
        "elements": one["elements"],
        "cycles": cycles,
        "statistic": "median over the timed cycles",
        "threads_available": threads_avail,
        "ns_per_element_cycle_1thread": round(one["ns_total"], 1),
        "ns_per_element_cycle_2threads": round(two["ns_total"], 1),
        "element_pass_ns_per_element_cycle_2threads": round(two["ns_element_pass"], 1),
        "plastic_fraction": round(two["plastic_fraction"], 3),
        "extra_ns_per_element_cycle_temperature_tables": round(
            tables["ns_total"] - two["ns_total"], 1
        ),
        "extra_ns_per_element_cycle_damage": round(dmg["ns_total"] - tables["ns_total"], 1),
        "contact_ns_per_node_cycle": round(c_off["contact_ns_per_node_cycle"], 1),
        "contact_fraction_of_element_cost": round(c_off["contact_fraction_of_element_cost"], 3),
        "extra_contact_ns_per_node_cycle_friction_heating": round(
            c_on["contact_ns_per_node_cycle"] - c_off["contact_ns_per_node_cycle"], 1
        ),
        "impact_elements": c_off["impact_elements"],
        "impact_slave_nodes": c_off["impact_slave_nodes"],
        "wall_s": round(time.perf_counter() - t_start, 1),
    }
