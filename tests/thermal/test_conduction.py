"""Verification of fe_core.thermal: conduction inside bodies and across contact (docs/thermal.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import erf

from fe_core.contact.surface import exterior_faces, nodal_areas, node_to_element, surface_nodes
from fe_core.errors import InputError, SimulationFailed
from fe_core.materials import elastic_aluminium, pack_materials, pure_aluminium
from fe_core.mesh.structured import box_mesh
from fe_core.thermal import (
    ThermalOptions,
    conduction_step,
    conduction_step_unchecked,
    constant_conductivity,
    contact_heat_step,
    face_neighbours,
    level_order,
    make_conduction_workspace,
    make_contact_heat_workspace,
    pack_conductivity,
)

AL = elastic_aluminium()  # constant rho 2710, cp 904, k 237.9
RHO, CP, K = AL.density, AL.specific_heat, AL.thermal_conductivity
ALPHA = K / (RHO * CP)  # 9.71e-5 m^2/s
MATS = pack_materials([AL])
KTAB = pack_conductivity([AL])


class Body:
    """A box mesh with the element arrays of the solver (constant-property Al)."""

    def __init__(self, xs, ys, zs, temp=300.0):
        m = box_mesh(np.asarray(xs), np.asarray(ys), np.asarray(zs))
        self.x = np.array(m.nodes, dtype=np.float64)
        self.conn = np.array(m.elements, dtype=np.int64)
        ne = self.conn.shape[0]
        xe = self.x[self.conn]
        self.cent = xe.mean(axis=1)
        d = xe.max(axis=1) - xe.min(axis=1)
        self.mass = RHO * d[:, 0] * d[:, 1] * d[:, 2]
        self.temp = np.full(ne, float(temp))
        self.e_int = np.zeros(ne)
        self.mat = np.zeros(ne, dtype=np.int64)

    def work(self):
        return make_conduction_workspace(self.conn, self.x.shape[0], KTAB)

    def step(self, dt, work, **kw):
        return conduction_step(
            self.x, self.conn, self.temp, self.e_int, self.mass, self.mat, MATS, dt, work, **kw
        )


def _bar(n: int, length: float = 20e-6) -> Body:
    h = length / n
    return Body(np.linspace(-length / 2, length / 2, n + 1), [0.0, h], [0.0, h])


def _erf_error(n: int, t: float, r: float = 0.4) -> tuple[float, int]:
    """Max |T - T_erf| / (T2 - T1) of a step 300 K | 400 K at x = 0 after time t.

    Steps of ``dt = r h^2 / alpha`` (fixed mesh ratio r, so the time error is O(h^2) too).
    """
    b = _bar(n)
    b.temp[:] = np.where(b.cent[:, 0] < 0.0, 300.0, 400.0)
    w = b.work()
    h = 20e-6 / n
    n_steps = round(t * ALPHA / (r * h * h))
    n_sub = 0
    for _ in range(n_steps):
        n_sub += b.step(t / n_steps, w).n_sub
    exact = 350.0 + 50.0 * erf(b.cent[:, 0] / (2.0 * math.sqrt(ALPHA * t)))
    return float(np.abs(b.temp - exact).max() / 100.0), n_sub


def test_erf_step_profile_and_second_order_convergence():
    t = (2e-6) ** 2 / ALPHA  # diffusion length sqrt(alpha t) = 2 um in a 20 um bar
    errs = [_erf_error(n, t)[0] for n in (20, 40, 80)]  # h = 1, 0.5, 0.25 um
    rates = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    print(f"erf errors {errs}, orders {rates}")
    assert errs[0] < 0.01  # h = sqrt(alpha t) / 2: within 1 % of the step
    assert errs[1] < 0.002
    assert all(1.8 < r < 2.3 for r in rates)


def test_steady_linear_profile_preserved_exactly():
    # graded spacing: the two-point flux is exact for a linear field on any 1D grid
    xs = np.cumsum(np.r_[0.0, np.linspace(0.5e-6, 1.5e-6, 16)])
    b = Body(xs, [0.0, 1e-6], [0.0, 1e-6])
    b.mass[[0, -1]] = 1e30  # fixed-temperature ends
    b.temp[:] = 300.0 + 2e7 * b.cent[:, 0]
    ref = b.temp.copy()
    w = b.work()
    for _ in range(20):
        b.step(5e-9, w)
    assert np.abs(b.temp - ref).max() < 1e-9 * 300.0


def test_energy_conserved_to_round_off():
    rng = np.random.default_rng(1)
    b = Body(np.linspace(0, 6e-6, 7), np.linspace(0, 5e-6, 6), np.linspace(0, 4e-6, 5))
    b.x += rng.uniform(-0.1e-6, 0.1e-6, b.x.shape)  # irregular but valid elements
    b.temp[:] = rng.uniform(300.0, 900.0, b.temp.size)
    b.e_int[:] = CP * b.temp
    w = b.work()
    e0 = float(np.dot(b.mass, b.e_int))
    h0 = float(np.dot(b.mass, CP * b.temp))
    tmin, tmax = b.temp.min(), b.temp.max()
    for _ in range(50):
        st = b.step(2e-9, w)
    e1 = float(np.dot(b.mass, b.e_int))
    h1 = float(np.dot(b.mass, CP * b.temp))
    print(f"relative drift: sum m e {abs(e1 - e0) / e0:.2e}, sum m c T {abs(h1 - h0) / h0:.2e}")
    assert abs(e1 - e0) <= 1e-13 * e0
    assert abs(h1 - h0) <= 1e-13 * h0
    assert tmin <= b.temp.min() and b.temp.max() <= tmax  # maximum principle
    assert b.temp.std() < 0.5 * (tmax - tmin) and st.heat_moved > 0.0


def test_subcycling_stable_and_matches_small_steps():
    big, small = _bar(40), _bar(40)
    for b in (big, small):
        b.temp[:] = np.where(b.cent[:, 0] < 0.0, 300.0, 400.0)
    wb, ws = big.work(), small.work()
    lim = big.step(1e-30, wb).dt_limit
    assert abs(lim - (0.5e-6) ** 2 / (2.0 * ALPHA)) < 1e-12 * lim  # 1D: h^2 / (2 alpha)
    n_big = 4
    for _ in range(n_big):
        st = big.step(10.0 * lim, wb)
        assert st.n_sub == math.ceil(10.0 / 0.9)
    for _ in range(100 * n_big):
        assert small.step(0.1 * lim, ws).n_sub == 1
    assert 300.0 <= big.temp.min() and big.temp.max() <= 400.0
    t = 40.0 * lim
    exact = 350.0 + 50.0 * erf(big.cent[:, 0] / (2.0 * math.sqrt(ALPHA * t)))
    diff = np.abs(big.temp - small.temp).max() / 100.0
    e_big = np.abs(big.temp - exact).max() / 100.0
    e_small = np.abs(small.temp - exact).max() / 100.0
    print(
        f"dt = 10 dt_lim vs 0.1 dt_lim: difference {diff:.2e}, erf errors {e_big:.2e} {e_small:.2e}"
    )
    assert diff < 2e-3 and e_big < 2e-3 and e_small < 2e-3
    with pytest.raises(SimulationFailed):
        big.step(10.0 * lim, wb, max_substeps=5)


def _two_blocks(h=1e-6, ta=500.0, tb=300.0):
    """Block A (2x2x2 elements, z >= 0) on block B (3x3x2 elements, z <= 0), disjoint nodes."""
    a = Body(np.arange(3) * h, np.arange(3) * h, np.arange(3) * h, ta)
    b = Body(np.arange(4) * h - 0.5 * h, np.arange(4) * h - 0.5 * h, -np.arange(3)[::-1] * h, tb)
    na = a.x.shape[0]
    s = Body([0, 1], [0, 1], [0, 1])  # container for the merged scene
    s.x = np.vstack([a.x, b.x])
    s.conn = np.vstack([a.conn, b.conn + na])
    s.mass = np.r_[a.mass, b.mass]
    s.temp = np.r_[a.temp, b.temp]
    s.e_int = np.zeros(s.temp.size)
    s.mat = np.zeros(s.temp.size, dtype=np.int64)
    ne_a = a.conn.shape[0]
    fa, _ = exterior_faces(s.conn[:ne_a])
    fa = fa[np.all(np.abs(s.x[fa][:, :, 2]) < 1e-3 * h, axis=1)]  # A's bottom faces
    slaves = surface_nodes(fa)
    fb, felem = exterior_faces(s.conn[ne_a:])
    top = np.all(np.abs(s.x[fb][:, :, 2]) < 1e-3 * h, axis=1)
    fb, felem = np.ascontiguousarray(fb[top]), np.ascontiguousarray(felem[top] + ne_a)
    # master face under each slave node (its lower-left face, clamped to the face grid)
    fc = s.x[fb].mean(axis=1)
    p = s.x[slaves]
    d = np.abs(p[:, None, :2] - fc[None, :, :2]).max(axis=2)
    s_face = np.argmin(d + 1e-9 * (fc[None, :, 0] + fc[None, :, 1]), axis=1).astype(np.int64)
    area = nodal_areas(s.x, fa, s.x.shape[0])[slaves]
    contact = {
        "slave_nodes": slaves,
        "faces": fb,
        "face_elem": felem,
        "slave_elem": node_to_element(s.conn, slaves),
        "s_face": s_face,
        "s_gap": np.zeros(slaves.size),
        "area": np.ascontiguousarray(area),
    }
    return s, ne_a, contact


def _contact(s, c, h_c, dt, work, **kw):
    return contact_heat_step(
        s.x, s.conn, s.temp, s.e_int, s.mass, s.mat, MATS, KTAB, c["slave_nodes"], c["faces"],
        c["face_elem"], c["slave_elem"], c["s_face"], c["s_gap"], c["area"], h_c, dt, work, **kw,
    )  # fmt: skip


def test_blocks_in_contact_equilibrate_to_mass_weighted_mean():
    s, ne_a, c = _two_blocks()
    mean = float(np.dot(s.mass, s.temp) / s.mass.sum())
    e_tot = []
    wc, wh = s.work(), make_contact_heat_workspace(s.temp.size, c["slave_nodes"].size)
    assert wc.pairs.shape[0] == 12 + 33  # interior faces of the two blocks only
    for _ in range(400):
        s.step(2e-9, wc)
        st = _contact(s, c, math.inf, 2e-9, wh)
        e_tot.append(float(np.dot(s.mass, s.e_int)))
    assert st.n_links == 9 and st.n_capped == 0
    spread = (s.temp.max() - s.temp.min()) / 200.0
    print(f"after 0.8 us: spread {spread:.2e} of dT, mean error {abs(s.temp.mean() - mean):.2e} K")
    assert spread < 1e-6
    assert abs(np.dot(s.mass, s.temp) / s.mass.sum() - mean) < 1e-9 * mean
    assert max(abs(e) for e in e_tot) < 1e-12 * float(np.dot(s.mass, CP * s.temp))
    assert not np.any(wh.gsum) and not np.any(wh.dq)  # workspace left clean


def test_contact_flux_is_hc_area_dt_for_small_conductance():
    s, ne_a, c = _two_blocks()
    wh = make_contact_heat_workspace(s.temp.size, c["slave_nodes"].size)
    dt, h_c, area = 1e-9, 1e4, float(c["area"].sum())
    for half_cells in (False, True):
        s.temp[:ne_a], s.temp[ne_a:] = 500.0, 300.0
        s.e_int[:] = 0.0
        st = _contact(s, c, h_c, dt, wh, half_cells=half_cells)
        q_a = float(np.dot(s.mass[:ne_a], s.e_int[:ne_a]))
        q_expect = -h_c * area * 200.0 * dt
        rel = abs(q_a - q_expect) / abs(q_expect)
        print(
            f"half_cells={half_cells}: Q = {q_a:.6e} J, h_c A dT dt = {q_expect:.6e}, rel {rel:.1e}"
        )
        assert rel < (1e-12 if not half_cells else 1e-4)
        assert abs(float(np.dot(s.mass, s.e_int))) < 1e-12 * abs(q_a)
        assert st.n_links == 9 and abs(st.heat - abs(q_a)) < 1e-9 * abs(q_a)
    # a link far above the stability cap (7) is scaled: no overshoot, energy kept
    s.temp[:ne_a], s.temp[ne_a:] = 500.0, 300.0
    st = _contact(s, c, 1e20, 1e-6, wh, half_cells=False)
    assert st.n_capped == 9 and 300.0 <= s.temp.min() and s.temp.max() <= 500.0
    # no contact: open gap or no face
    c2 = dict(c, s_gap=np.full(9, 1e-7))
    assert _contact(s, c2, 1e4, dt, wh).n_links == 0


def test_perfect_contact_matches_monolithic_bar():
    n, length = 40, 20e-6
    h = length / n
    mono = _bar(n)
    split = _bar(n)
    half = n // 2
    # split the bar at x = 0 into two bodies with disjoint nodes (duplicate the interface nodes)
    iface = np.flatnonzero(np.abs(split.x[:, 0]) < 1e-3 * h)
    new_ids = np.arange(split.x.shape[0], split.x.shape[0] + iface.size)
    split.x = np.vstack([split.x, split.x[iface]])
    right = split.cent[:, 0] > 0.0
    remap = np.arange(split.x.shape[0])
    remap[iface] = new_ids
    split.conn[right] = remap[split.conn[right]]
    assert face_neighbours(split.conn)[0].shape[0] == n - 2
    faces_r, felem_r = exterior_faces(split.conn)
    on = np.all(np.abs(split.x[faces_r][:, :, 0]) < 1e-3 * h, axis=1) & right[felem_r]
    faces_r, felem_r = np.ascontiguousarray(faces_r[on]), np.ascontiguousarray(felem_r[on])
    slaves = np.ascontiguousarray(iface)
    c = {
        "slave_nodes": slaves,
        "faces": faces_r,
        "face_elem": felem_r,
        "slave_elem": np.full(4, half - 1, dtype=np.int64),
        "s_face": np.zeros(4, dtype=np.int64),
        "s_gap": np.zeros(4),
        "area": np.full(4, h * h / 4.0),
    }
    for b in (mono, split):
        b.temp[:] = np.where(b.cent[:, 0] < 0.0, 300.0, 400.0)
    wm, ws = mono.work(), split.work()
    wh = make_contact_heat_workspace(n, 4)
    lim = mono.step(1e-30, wm).dt_limit
    for _ in range(400):  # t = 40 dt_lim; the split error is first order in dt
        mono.step(0.1 * lim, wm)
        split.step(0.1 * lim, ws)
        _contact(split, c, math.inf, 0.1 * lim, wh)
    diff = np.abs(mono.temp - split.temp).max() / 100.0
    print(f"perfect contact vs monolithic bar: max difference {diff:.2e} of the step")
    assert diff < 5e-3


def test_sheared_mesh_keeps_uniform_temperature_and_z_profile():
    b = Body(np.linspace(0, 4e-6, 5), np.linspace(0, 4e-6, 5), np.linspace(0, 6e-6, 7), 450.0)
    b.x[:, 0] += 0.4 * b.x[:, 2]  # shear x by z (faces z = const stay orthogonal to z)
    b.x[:, 1] += 0.2 * b.x[:, 0]
    b.cent = b.x[b.conn].mean(axis=1)
    w = b.work()
    for _ in range(10):
        b.step(5e-9, w)
    assert np.abs(b.temp - 450.0).max() < 1e-12 * 450.0
    # linear in z with fixed-temperature bottom and top layers: preserved to round-off
    b.temp[:] = 300.0 + 1e7 * b.cent[:, 2]
    ref = b.temp.copy()
    ends = (b.cent[:, 2] < 1e-6) | (b.cent[:, 2] > 5e-6)
    b.mass[ends] = 1e30
    for _ in range(10):
        b.step(5e-9, w)
    assert np.abs(b.temp - ref).max() < 1e-9 * 300.0


def test_temperature_dependent_properties_and_packing():
    al = pure_aluminium()
    kt = pack_conductivity([al, AL])
    assert kt.k_n[1] == 1 and kt.k_v[1, 0] == K and kt.k_n[0] == len(al.conductivity_table)
    const = constant_conductivity([10.0, 20.0])
    assert const.k_v.shape == (2, 1)
    mats = pack_materials([al])
    b = _bar(20)
    b.temp[:] = np.where(b.cent[:, 0] < 0.0, 300.0, 600.0)
    w = make_conduction_workspace(b.conn, b.x.shape[0], pack_conductivity([al]))
    e0 = float(np.dot(b.mass, b.e_int))
    for _ in range(10):
        conduction_step(b.x, b.conn, b.temp, b.e_int, b.mass, b.mat, mats, 5e-9, w)
    assert abs(float(np.dot(b.mass, b.e_int)) - e0) < 1e-12 * float(np.dot(b.mass, b.temp)) * CP
    assert 300.0 < b.temp.min() and b.temp.max() < 600.0


def test_bad_inputs_raise_input_error():
    b = _bar(4)
    w = b.work()
    for kw in ({"conduction": 1}, {"contact_conductance": -1.0}, {"safety": 0.0},
               {"max_substeps": 0}, {"gap_tolerance": 2.0}, {"contact_conductance": float("nan")},
               {"interface_half_cells": False, "contact_conductance": math.inf}):  # fmt: skip
        with pytest.raises(InputError):
            ThermalOptions(**kw)
    assert not ThermalOptions().conduction and ThermalOptions(conduction=True).contact_enabled
    for dt in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(InputError):
            b.step(dt, w)
    with pytest.raises(InputError):
        conduction_step(b.x, b.conn, b.temp[:-1], b.e_int, b.mass, b.mat, MATS, 1e-9, w)
    with pytest.raises(InputError):
        conduction_step(b.x, b.conn, b.temp, b.e_int, b.mass, b.mat + 3, MATS, 1e-9, w)
    with pytest.raises(InputError):
        conduction_step(b.x[:-1], b.conn, b.temp, b.e_int, b.mass, b.mat, MATS, 1e-9, w)
    with pytest.raises(InputError):
        face_neighbours(np.zeros((3, 7), dtype=np.int64))
    with pytest.raises(InputError):  # a face used by three elements
        face_neighbours(np.vstack([b.conn[:2], b.conn[1:2]]))
    with pytest.raises(InputError):
        pack_conductivity(["al"])
    with pytest.raises(InputError):
        make_conduction_workspace(b.conn, 3, KTAB)
    b.mass[1] = 0.0
    with pytest.raises(SimulationFailed):
        b.step(1e-9, w)
    s, ne_a, c = _two_blocks()
    wh = make_contact_heat_workspace(s.temp.size, 9)
    with pytest.raises(InputError):
        _contact(s, c, 0.0, 1e-9, wh)
    with pytest.raises(InputError):
        _contact(s, dict(c, s_gap=np.zeros(8)), 1e4, 1e-9, wh)
    with pytest.raises(InputError):
        _contact(s, c, 1e4, 1e-9, wh, share=0.0)


@pytest.mark.parametrize("shift", [0.0, 3.0, 30.0])
def test_face_geometry_is_area_over_floored_normal_distance(shift):
    """``A_ij / d_ij`` with ``d_ij = max(|d . n|, f_d |d|)`` (eq. 3-4): an upright pair (d along
    n), a sheared one above the floor and one sheared so far that the floor sets d."""
    from fe_core.thermal.conduction import _geometry

    h = 1e-6
    b = Body([0.0, h], [0.0, h], [0.0, h, 2 * h])
    top = b.x[:, 2] > 1.5 * h
    b.x[top, 0] += shift * h  # slide the upper element along x: d tilts, the face stays put
    w = b.work()
    o = w.order0
    nf, ne = w.pairs.shape[0], b.conn.shape[0]
    _geometry(
        b.x, b.conn, w.pairs, w.faces, 0.1, w.centroid, w.geo, o.face_order, nf, o.elem_order, ne
    )
    cent = b.x[b.conn].mean(axis=1)
    d = cent[w.pairs[0, 1]] - cent[w.pairs[0, 0]]
    dn = abs(d[2])  # the shared face is z = h, area h^2
    expected = h * h / max(dn, 0.1 * np.linalg.norm(d))
    assert (dn < 0.1 * np.linalg.norm(d)) == (shift == 30.0)  # the floor acts in the last
    assert w.geo[0] == pytest.approx(expected, rel=1e-13)


def test_face_levels_conduct_their_window_at_its_end():
    """Subcycling levels (fe_core.solver.subcycling): faces of level 1 conduct every second
    step with twice the step. Energy is conserved to round-off, faces not due move no heat, and
    the profile follows the single-rate one."""
    ref, lv = _bar(40), _bar(40)
    for b in (ref, lv):
        b.temp[:] = np.where(b.cent[:, 0] < 0.0, 300.0, 400.0)
        b.e_int[:] = CP * b.temp
    wr, wl = ref.work(), lv.work()
    # the right half of the bar (x > 2.5 um) on level 1
    right = lv.cent[wl.pairs, 0].min(axis=1) > 2.5e-6
    face_level = right.astype(np.int64)
    elem_level = np.full(lv.temp.size, 1 << 62, dtype=np.int64)
    np.minimum.at(elem_level, wl.pairs[:, 0], face_level)
    np.minimum.at(elem_level, wl.pairs[:, 1], face_level)
    levels = {
        "face_level": face_level,
        "elem_level": elem_level,
        "level_weight": np.array([1.0, 2.0]),
    }
    lim = ref.step(1e-30, wr).dt_limit
    dt = 0.3 * lim
    e0 = float(np.dot(lv.mass, lv.e_int))
    # a call with only level 0 due leaves the level-1 faces alone: the right end keeps its
    # uniform temperature exactly
    t_right = lv.temp[lv.cent[:, 0] > 3e-6].copy()
    lv.step(dt, wl, due_level=0, **levels)
    assert (lv.temp[lv.cent[:, 0] > 3e-6] == t_right).all()
    lv.step(dt, wl, due_level=1, **levels)
    ref.step(dt, wr)
    ref.step(dt, wr)
    for i in range(200):
        lv.step(dt, wl, due_level=i % 2, **levels)
        ref.step(dt, wr)
    assert abs(float(np.dot(lv.mass, lv.e_int)) - e0) <= 1e-13 * e0
    assert 300.0 <= lv.temp.min() and lv.temp.max() <= 400.0
    diff = np.abs(lv.temp - ref.temp).max() / 100.0
    print(f"two-level vs single-rate: max difference {diff:.2e} of the step")
    assert 0.0 < diff < 1e-2  # measured 4.7e-3; a level weight of 1 or 3 gives 2-4e-2
    # the weight enters the stability limit: a level-1 window at 0.8 of the single-rate limit
    # needs two sub-steps
    ones = {**levels, "face_level": np.ones_like(face_level), "elem_level": elem_level * 0 + 1}
    assert lv.step(0.8 * lim, wl, due_level=1, **ones).n_sub == 2
    # the engine's unchecked step (the same arrays checked once) is the checked one to the bit
    twin = _bar(40)
    twin.temp[:], twin.e_int[:] = lv.temp, lv.e_int
    order = level_order(face_level, elem_level, 2)
    for i in range(4):
        kw = {**levels, "due_level": i % 2, "order": order}
        a = lv.step(dt, wl, **kw)
        b = conduction_step_unchecked(
            twin.x, twin.conn, twin.temp, twin.e_int, twin.mass, twin.mat, MATS, dt, wl, **kw
        )
        assert a == b and np.array_equal(lv.temp, twin.temp)
        assert np.array_equal(lv.e_int, twin.e_int)
    with pytest.raises(InputError, match="due_level"):
        lv.step(dt, wl, due_level=2, **levels)
    with pytest.raises(InputError, match="face_level"):
        lv.step(dt, wl, due_level=0, **{**levels, "face_level": face_level[:-1]})
    with pytest.raises(InputError, match="elem_level"):
        lv.step(dt, wl, due_level=0, **{**levels, "elem_level": None})


def test_level_order_sorts_by_level_and_gives_the_same_step():
    """``level_order``: each level's indices in increasing order, ``ptr[k + 1]`` the count up to
    level k, levels beyond the last (an element without faces) in no list; a step given the
    order is bitwise the one that makes it itself; bad orders and levels are named."""
    rng = np.random.default_rng(3)
    face_level = rng.integers(0, 3, 50)
    elem_level = np.append(rng.integers(0, 3, 19), 1 << 62)
    o = level_order(face_level, elem_level, 3)
    for level, order, ptr in ((face_level, o.face_order, o.face_ptr),
                              (elem_level, o.elem_order, o.elem_ptr)):  # fmt: skip
        assert list(ptr) == [0, *(int(np.sum(level <= k)) for k in range(3))]
        for k in range(3):
            got = order[ptr[k] : ptr[k + 1]]
            assert np.array_equal(got, np.flatnonzero(level == k))
    assert 19 not in o.elem_order[: o.elem_ptr[3]]
    # the same order refilled in place
    again = level_order(face_level[::-1].copy(), elem_level, 3, out=o)
    assert again is o and np.array_equal(o.face_order[: o.face_ptr[1]],
                                          np.flatnonzero(face_level[::-1] == 0))  # fmt: skip

    runs = []
    for given in (False, True):
        b = _bar(12)
        b.temp[:] = np.linspace(300.0, 400.0, b.temp.size)
        b.e_int[:] = CP * b.temp
        w = b.work()
        fl = (b.cent[w.pairs, 0].min(axis=1) > 0.0).astype(np.int64)
        el = np.full(b.temp.size, 1 << 62, dtype=np.int64)
        np.minimum.at(el, w.pairs[:, 0], fl)
        np.minimum.at(el, w.pairs[:, 1], fl)
        kw = {"face_level": fl, "elem_level": el, "level_weight": np.array([1.0, 2.0])}
        if given:
            kw["order"] = level_order(fl, el, 2)
        dt = 0.2 * b.step(1e-30, w).dt_limit
        for i in range(6):
            b.step(dt, w, due_level=i % 2, **kw)
        runs.append(b.temp.copy())
    assert np.array_equal(runs[0], runs[1])

    with pytest.raises(InputError, match="face_level"):
        level_order(face_level - 1, elem_level, 3)
    with pytest.raises(InputError, match="n_levels"):
        level_order(face_level, elem_level, 0)
    with pytest.raises(InputError, match="elem_level"):
        level_order(face_level, elem_level.astype(float), 3)
    with pytest.raises(InputError, match="order.face_ptr"):
        b.step(dt, w, due_level=0, **{**kw, "order": level_order(fl, el, 3)})
    with pytest.raises(InputError, match="order"):
        b.step(dt, w, order=kw["order"])
