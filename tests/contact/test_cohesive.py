"""Cohesive bonding pass (kernel level): bilinear law in modes I, II and mixed, irreversibility,
eligibility, momentum, stiffness cap, tie rule and law validation.

Two unit blocks meet at z = 0; the lower block's top face is the master surface, the upper
block's bottom faces are the eligible slave faces. The upper block is moved rigidly at constant
velocity (prescribed kinematics), so the traction is the net cohesive force over the area.
"""

from __future__ import annotations

import numpy as np
import pytest

from fe_core.contact.cohesive import (
    C_BONDED_AREA,
    C_CAPPED,
    C_DISSIPATED,
    C_ELASTIC_ENERGY,
    C_FAILED,
    C_REDUCED,
    C_TIED,
    C_WORK,
    FAILED,
    FREE,
    TIED,
    CohesiveLaw,
    cohesive_pass,
    eligible_faces_of_elements,
    make_cohesive_workspace,
    pack_cohesive_law,
)
from fe_core.contact.surface import exterior_faces
from fe_core.errors import InputError
from tests.contact.meshes import box_mesh

LAW = CohesiveLaw(
    normal_strength=1e6,
    shear_strength=2e6,
    stiffness=1e12,
    fracture_energy_normal=10.0,
    fracture_energy_shear=30.0,
    bk_exponent=1.5,
)
DT = 1.0
STEP = 1e-8  # rigid displacement of the upper block per step (m)


def two_blocks(n_top=3, n_bot=2, gap=0.0, elem_mask=None):
    """Lower block [0,1]^2 x [-1,0] (n_bot^2 elements), upper [0,1]^2 x [gap, 1 + gap]."""
    xb = np.linspace(0.0, 1.0, n_bot + 1)
    xt = np.linspace(0.0, 1.0, n_top + 1)
    nb, eb = box_mesh(xb, xb, [-1.0, 0.0])
    nt, et = box_mesh(xt, xt, [gap, 1.0 + gap])
    x = np.vstack([nb, nt])
    et = et + nb.shape[0]
    fb, _ = exterior_faces(eb)
    ft, fte = exterior_faces(et)
    master = np.ascontiguousarray(fb[np.all(np.abs(x[fb][:, :, 2]) < 1e-12, axis=1)])
    bottom = np.all(np.abs(x[ft][:, :, 2] - gap) < 1e-12, axis=1)
    mask = np.ones(et.shape[0], dtype=bool) if elem_mask is None else elem_mask
    elig = eligible_faces_of_elements(ft[bottom], fte[bottom], mask)
    top = np.arange(nb.shape[0], x.shape[0])
    return x, master, elig, top


def drive(law, velocity, steps, mass=1e15, schedule=None, blocks=None):
    """Move the upper block at ``velocity * STEP`` per step; return the history (dict of arrays).

    ``schedule(i)`` optionally scales the velocity of step ``i`` (unloading/reloading).
    """
    x, master, elig, top = blocks if blocks is not None else two_blocks()
    x = x.copy()
    la = pack_cohesive_law(law)
    work = make_cohesive_workspace(x.shape[0], elig, master)
    m = np.full(x.shape[0], float(mass))
    # Tie at rest first (the interface is closed at the start).
    cohesive_pass(x, np.zeros_like(x), m, master, la, DT, np.zeros_like(x), work)
    u = np.zeros(3)
    out = {"u": [], "force": [], "stats": [], "dmg": [], "node_traction": []}
    for i in range(steps):
        vel = np.asarray(velocity, dtype=float) * STEP / DT
        if schedule is not None:
            vel = vel * schedule(i)
        v = np.zeros_like(x)
        v[top] = vel
        x[top] += DT * vel
        u = u + DT * vel
        f = np.zeros_like(x)
        st = cohesive_pass(x, v, m, master, la, DT, f, work)
        out["u"].append(u.copy())
        out["force"].append(f[top].sum(axis=0))
        with np.errstate(invalid="ignore", divide="ignore"):
            out["node_traction"].append(np.linalg.norm(work.force, axis=1) / work.area)
        out["stats"].append(st.copy())
        out["dmg"].append(work.dmg.copy())
    hist = {k: np.asarray(val) for k, val in out.items()}
    hist["work"] = work
    return hist


def bilinear(delta, k, d0, df):
    """Traction of the bilinear law on its envelope at effective separation ``delta``."""
    return np.where(delta <= d0, k * delta, k * d0 * np.clip(df - delta, 0.0, None) / (df - d0))


def test_mode_one_traction_separation_and_fracture_energy():
    k, n, g = LAW.stiffness, LAW.normal_strength, LAW.fracture_energy_normal
    d0, df = n / k, 2.0 * g / n
    h = drive(LAW, (0.0, 0.0, 1.0), int(1.1 * df / STEP))
    delta = h["u"][:, 2]
    traction = -h["force"][:, 2]  # area 1 m^2
    peak = traction.max()
    assert abs(peak - n) / n < 0.01
    assert np.abs(traction - bilinear(delta, k, d0, df)).max() < 0.01 * n
    st = h["stats"][-1]
    assert st[C_FAILED] == h["work"].n_slaves and st[C_TIED] == 0
    assert abs(st[C_DISSIPATED] - g) / g < 0.02
    assert abs(-h["stats"][:, C_WORK].sum() - g) / g < 0.02
    # Tributary areas of the 4x4 slave nodes (3x3 faces) sum to the interface area.
    assert np.isclose(h["work"].area.sum(), 1.0)
    assert np.abs(h["force"][:, :2]).max() < 1e-9 * n  # round-off of the tie projection


def test_mode_two_shear_strength_and_fracture_energy():
    k, s, g = LAW.stiffness, LAW.shear_strength, LAW.fracture_energy_shear
    d0, df = s / k, 2.0 * g / s
    h = drive(LAW, (1.0, 0.0, 0.0), int(1.1 * df / STEP))
    delta = h["u"][:, 0]
    traction = -h["force"][:, 0]
    assert abs(traction.max() - s) / s < 0.01
    assert np.abs(traction - bilinear(delta, k, d0, df)).max() < 0.01 * s
    assert abs(h["stats"][-1, C_DISSIPATED] - g) / g < 0.02
    assert abs(-h["stats"][:, C_WORK].sum() - g) / g < 0.02
    assert np.abs(h["force"][:, 2]).max() == 0.0  # pure shear: no normal traction


def test_mixed_mode_follows_the_bk_law():
    beta = 1.5  # shear / normal separation, kept constant (proportional path)
    k, n, s = LAW.stiffness, LAW.normal_strength, LAW.shear_strength
    g1, g2, eta = LAW.fracture_energy_normal, LAW.fracture_energy_shear, LAW.bk_exponent
    d0n, d0s = n / k, s / k
    dm0 = d0n * d0s * np.sqrt((1.0 + beta**2) / (d0s**2 + (beta * d0n) ** 2))
    b = beta**2 / (1.0 + beta**2)
    gc = g1 + (g2 - g1) * b**eta
    dmf = 2.0 * gc / (k * dm0)
    direction = np.array([beta, 0.0, 1.0]) / np.sqrt(1.0 + beta**2)
    h = drive(LAW, direction, int(1.1 * dmf / STEP))
    delta = np.linalg.norm(h["u"], axis=1)
    traction = np.linalg.norm(h["force"], axis=1)
    assert abs(traction.max() - k * dm0) / (k * dm0) < 0.01
    assert np.abs(traction - bilinear(delta, k, dm0, dmf)).max() < 0.01 * k * dm0
    # Initiation on the quadratic criterion: (t_n/N)^2 + (t_s/S)^2 = 1 at the peak.
    i = int(np.argmax(traction))
    tn, ts = -h["force"][i, 2], -h["force"][i, 0]
    assert abs((tn / n) ** 2 + (ts / s) ** 2 - 1.0) < 0.02
    assert abs(h["stats"][-1, C_DISSIPATED] - gc) / gc < 0.02
    assert abs(-h["stats"][:, C_WORK].sum() - gc) / gc < 0.02


def test_unload_reload_follows_the_damaged_secant():
    k, n, g = LAW.stiffness, LAW.normal_strength, LAW.fracture_energy_normal
    d0, df = n / k, 2.0 * g / n
    n_load = int(0.5 * df / STEP)  # into the softening branch
    n_unload = int(0.4 * df / STEP)

    def schedule(i):
        if i < n_load:
            return 1.0
        if i < n_load + n_unload:
            return -1.0
        return 1.0

    steps = n_load + 2 * n_unload + int(0.6 * df / STEP)
    h = drive(LAW, (0.0, 0.0, 1.0), steps, schedule=schedule)
    delta = h["u"][:, 2]
    traction = -h["force"][:, 2]
    d_max = h["dmg"][n_load - 1].max()
    assert 0.0 < d_max < 1.0
    seg = slice(n_load, n_load + 2 * n_unload - 1)  # unload and reload back to the old maximum
    assert np.allclose(h["dmg"][seg].max(axis=1), d_max)  # no damage growth
    secant = (1.0 - d_max) * k
    assert np.allclose(traction[seg], secant * delta[seg], rtol=1e-9, atol=1e-9 * n)
    # No dissipation while unloading/reloading, then the rest of G on the way to failure.
    diss = h["stats"][:, C_DISSIPATED]
    assert np.ptp(diss[seg]) < 1e-12 * g
    assert abs(diss[-1] - g) / g < 0.02
    assert h["stats"][-1, C_FAILED] == h["work"].n_slaves
    # Envelope resumes past the old maximum.
    past = delta > delta[n_load - 1] + 2 * STEP
    assert np.abs(traction[past] - bilinear(delta[past], k, d0, df)).max() < 0.01 * n


def test_compression_gives_no_normal_cohesive_traction():
    h = drive(LAW, (0.0, 0.0, -1.0), 50)
    assert np.abs(h["force"]).max() < 1e-9 * LAW.normal_strength  # round-off (tangential)
    assert np.all(h["stats"][:, C_TIED] == h["work"].n_slaves)
    e_onset = 0.5 * LAW.normal_strength**2 / LAW.stiffness  # J/m^2, interface area 1 m^2
    assert np.all(h["stats"][:, C_ELASTIC_ENERGY] < 1e-12 * e_onset)


def test_non_eligible_nodes_never_tie():
    # Upper block of 2 x 1 elements at the interface; only element 0 is bondable.
    nb, eb = box_mesh([0.0, 0.5, 1.0], [0.0, 1.0], [-1.0, 0.0])
    nt, et = box_mesh([0.0, 0.5, 1.0], [0.0, 1.0], [0.0, 1.0])
    x = np.vstack([nb, nt])
    et = et + nb.shape[0]
    fb, _ = exterior_faces(eb)
    ft, fte = exterior_faces(et)
    master = fb[np.all(np.abs(x[fb][:, :, 2]) < 1e-12, axis=1)]
    bottom = np.all(np.abs(x[ft][:, :, 2]) < 1e-12, axis=1)
    elig = eligible_faces_of_elements(ft[bottom], fte[bottom], np.array([True, False]))
    top = np.arange(nb.shape[0], x.shape[0])
    h = drive(LAW, (0.0, 0.0, 1.0), 80, blocks=(x, master, elig, top))
    work = h["work"]
    on_interface = top[np.abs(x[top, 2]) < 1e-12]
    others = np.setdiff1d(on_interface, work.slave_nodes)
    assert others.size == 2  # the two nodes at x = 1 belong to element 1 only
    assert np.all(x[others, 0] == 1.0)
    assert np.all(work.state == TIED)
    assert np.isclose(work.area.sum(), 0.5)
    # The pull is carried only by the eligible half (traction * 0.5 m^2).
    assert np.isclose(-h["force"][-1, 2], 0.5 * LAW.stiffness * h["u"][-1, 2], rtol=1e-9)


def test_tie_needs_touching_within_the_tolerance():
    tol_len = LAW.tie_tolerance * 0.5  # faces of the 2 x 2 master are 0.5 m long
    blocks = two_blocks(gap=0.9 * tol_len)
    h = drive(LAW, (0.0, 0.0, 0.0), 1, blocks=blocks)
    assert np.all(h["work"].state == TIED)
    assert np.allclose(h["work"].g0, 0.9 * tol_len)
    assert np.abs(h["force"]).max() < 1e-9 * LAW.normal_strength  # stress-free at the tie
    blocks = two_blocks(gap=1.1 * tol_len)  # not touching yet
    h = drive(LAW, (0.0, 0.0, 0.0), 1, blocks=blocks)
    assert np.all(h["work"].state == FREE)
    assert h["stats"][-1, C_BONDED_AREA] == 0.0


def test_momentum_is_conserved_to_round_off():
    rng = np.random.default_rng(3)
    x, master, elig, top = two_blocks(n_top=3, n_bot=2)
    x = x.copy()
    la = pack_cohesive_law(LAW)
    work = make_cohesive_workspace(x.shape[0], elig, master)
    m = np.full(x.shape[0], 1e12)
    for _ in range(300):
        v = rng.normal(scale=STEP, size=x.shape)  # random motion of every node
        v[top] += STEP * np.array([0.3, -0.2, 1.0])
        x += DT * v
        f = np.zeros_like(x)
        cohesive_pass(x, v, m, master, la, DT, f, work)
        scale = np.abs(f).sum()
        assert np.all(np.abs(f.sum(axis=0)) <= 1e-13 * max(scale, 1e-300))
    assert work.stats[C_DISSIPATED] > 0.0  # the path did damage the bond


def test_stiffness_cap_keeps_strength_and_fracture_energy():
    k, n, g = LAW.stiffness, LAW.normal_strength, LAW.fracture_energy_normal
    # Light nodes: K A dt^2 / m_r > s_max for every slave, but 0.5 N^2 / K_node < G_Ic.
    # Here K_cap = 0.5 m / (dt^2 (A + A_face)) in [2.8e11, 3.6e11] Pa/m for A in [1/36, 1/9].
    h = drive(LAW, (0.0, 0.0, 1.0), int(1.1 * 2.0 * g / n / STEP), mass=2e11)
    work = h["work"]
    assert h["stats"][-1, C_CAPPED] == work.n_slaves
    assert h["stats"][-1, C_REDUCED] == 0
    assert np.all(work.k_node < 0.4 * k)
    # Each node still peaks at the normal strength (at its own, larger, onset separation).
    peak = np.nanmax(h["node_traction"], axis=0)
    assert np.abs(peak - n).max() / n < 0.01
    assert abs(h["stats"][-1, C_DISSIPATED] - g) / g < 0.02
    assert np.all(work.state == FAILED)


def test_law_validation():
    with pytest.raises(InputError, match="fracture_energy_normal"):
        CohesiveLaw(1e6, 1e6, 1e9, 100.0, 1e4)  # 0.5 N^2 / K = 500 J/m^2 > G
    with pytest.raises(InputError, match="stiffness"):
        CohesiveLaw(1e6, 1e6, -1.0, 100.0, 1e4)
    with pytest.raises(InputError, match="tie_tolerance"):
        CohesiveLaw(1e6, 1e6, 1e12, 100.0, 1e4, tie_tolerance=0.5)
    with pytest.raises(InputError, match="stiffness_scale_limit"):
        CohesiveLaw(1e6, 1e6, 1e12, 100.0, 1e4, stiffness_scale_limit=0.0)
    with pytest.raises(InputError, match="normal_strength"):
        CohesiveLaw(float("nan"), 1e6, 1e12, 100.0, 1e4)
    a = pack_cohesive_law(LAW)
    assert a.dtype == np.float64 and a.shape == (9,)


def test_retie_bonds_again_after_a_shear_failure_while_touching():
    """retie=True: a tie sheared off while the faces stay in contact ties again where it is
    (with a fresh law: the traction climbs to the strength again); without it the tie stays
    failed. Slaves slid past the master surface's edge stay free."""
    from dataclasses import replace

    from fe_core.contact.cohesive import C_BONDED_AREA

    s, g = LAW.shear_strength, LAW.fracture_energy_shear
    df = 2.0 * g / s
    steps = int(1.5 * df / STEP)
    plain = drive(LAW, (1.0, 0.0, 0.0), steps)
    again = drive(replace(LAW, retie=True), (1.0, 0.0, 0.0), steps)
    assert plain["stats"][-1, C_FAILED] == plain["work"].n_slaves
    assert plain["stats"][-1, C_TIED] == 0
    w = again["work"]
    st = again["stats"][-1]
    assert st[C_FAILED] == 0
    off_edge = w.slave_nodes.size - int(st[C_TIED])
    assert 0 <= off_edge <= 4  # the leading row, slid beyond x = 1
    tr = -again["force"][:, 0]
    second = tr[int(1.1 * df / STEP) :]
    # second loading: the re-formed ties reach the strength over their own area
    assert abs(second.max() - s * st[C_BONDED_AREA]) / s < 0.03
    # the first failure released G over the whole interface, as without re-tying
    i1 = int(1.05 * df / STEP)
    assert abs(again["stats"][i1, C_DISSIPATED] - g) / g < 0.03


def test_retie_must_be_a_bool():
    from dataclasses import replace

    with pytest.raises(InputError, match="retie"):
        replace(LAW, retie=1)
