"""Element properties: patch test, objectivity under rigid rotation, isochoric motion."""

import numpy as np
import pytest

from fe_core.materials.library import elastic_aluminium, pure_aluminium
from tests.fe.helpers import ElementDriver, grid


def _distorted_patch(seed=3):
    nodes, conn = grid(2, 2, 2, 1e-6, 1e-6, 1e-6)
    rng = np.random.default_rng(seed)
    centre = np.all(np.isclose(nodes, 0.5e-6), axis=1)
    interior_only = nodes.copy()
    interior_only[centre] += rng.uniform(-0.15e-6, 0.15e-6, 3)
    # Also distort boundary nodes within their faces' planes would change the patch; keep them.
    return interior_only, conn, np.flatnonzero(centre)[0]


def test_constant_strain_patch_test_exact():
    """A linear velocity field on a distorted patch gives the same stress in every element and
    zero net force on the interior node, to round-off."""
    nodes, conn, centre = _distorted_patch()
    drv = ElementDriver(nodes, conn, elastic_aluminium(), hg=(0.05, 0.05), q=(0.0, 0.0))
    grad = np.array([[2.0e-4, 1.0e-4, -0.5e-4], [0.3e-4, -1.0e-4, 0.7e-4], [0.2e-4, 0.4e-4, 1.5e-4]])
    dt = 1e-10
    x = nodes.copy()
    for _ in range(5):
        x_new = x + dt * (x @ grad.T) * 1e9  # v = L x, L = grad * 1e9 1/s
        f = drv.step(x_new, dt)
        x = x_new
    s = drv.st.s
    scale = np.abs(s).max()
    assert scale > 1e6  # the patch is genuinely stressed (MPa range)
    assert np.abs(s - s[0]).max() <= 1e-10 * scale
    assert np.abs(drv.st.p - drv.st.p[0]).max() <= 1e-10 * np.abs(drv.st.p).max()
    fmax = np.abs(f).max()  # the boundary nodes carry the traction
    assert np.abs(f[centre]).max() <= 1e-10 * fmax
    # No hourglass work in a linear field.
    assert np.abs(drv.st.e_hg).max() <= 1e-12 * np.abs(drv.mass * drv.st.e_int).max()


def _rot(axis, ang):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(ang) * k + (1 - np.cos(ang)) * k @ k


def _tensor(s):
    return np.array([[s[0], s[3], s[5]], [s[3], s[1], s[4]], [s[5], s[4], s[2]]])


def test_rigid_rotation_keeps_stress_invariants():
    """Rotating a pre-stressed element rigidly rotates its stress: invariants unchanged and
    components equal to R s R^T (Hughes-Winget with mid-step kinematics is exact here)."""
    nodes, conn = grid(1, 1, 1, 1e-6, 2e-6, 1.5e-6)
    drv = ElementDriver(nodes, conn, elastic_aluminium(), q=(0.0, 0.0))
    s0 = np.array([50e6, -20e6, -30e6, 10e6, -5e6, 8e6])
    drv.st.s[0] = s0
    c = nodes.mean(axis=0)
    n_steps, total = 200, np.pi / 2
    r_inc = _rot([1.0, 2.0, 0.5], total / n_steps)
    x = nodes.copy()
    for _ in range(n_steps):
        x = (x - c) @ r_inc.T + c
        drv.step(x, 1e-10)
    r_tot = np.linalg.matrix_power(r_inc, n_steps)
    expected = r_tot @ _tensor(s0) @ r_tot.T
    got = _tensor(drv.st.s[0])
    assert np.allclose(got, expected, rtol=0, atol=1e-9 * 50e6)
    for inv in (np.trace, lambda t: np.trace(t @ t), np.linalg.det):
        assert inv(got) == pytest.approx(inv(_tensor(s0)), rel=1e-9, abs=1e-6)
    assert abs(drv.st.p[0]) < 1e-9 * 50e6  # no volume change: pressure at round-off level
    assert drv.st.vol[0] == pytest.approx(drv.vol0[0], rel=1e-12)


def test_isochoric_motion_conserves_volume():
    """Simple shear (tr L = 0) on a distorted mesh keeps every element's volume, and with it the
    pressure of the Mie-Gruneisen material stays at the level of the deviatoric heating."""
    nodes, conn, _ = _distorted_patch(seed=7)
    drv = ElementDriver(nodes, conn, pure_aluminium(), q=(0.0, 0.0))
    x = nodes.copy()
    dt = 1e-10
    for _ in range(100):
        x_new = x.copy()
        x_new[:, 0] += dt * 1e6 * x[:, 1]  # v_x = gamma_dot * y, gamma_dot = 1e6 1/s
        drv.step(x_new, dt)
        x = x_new
    assert np.allclose(drv.st.vol, drv.vol0, rtol=1e-12, atol=0)
    assert drv.st.eps_p.max() > 0.0  # 1 % shear strain: the element went plastic
