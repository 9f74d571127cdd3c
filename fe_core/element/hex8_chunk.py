"""Chunk scratch layout, kinematics and forces of the element pass (vectorised across elements).

The element pass (``hex8_update``) copies a chunk of ``CHUNK`` elements into a scratch array
``w[row, j]``, one column per element and one row per quantity (``R_*`` below), and evaluates
every formula as a loop over the columns: LLVM then vectorises it across elements (AVX2: four
elements per instruction). The functions here are ``inline="always"`` so that the scratch keeps
its compile-time shape (and the rows their constant offsets) inside the kernel.

Kinematics and forces work in the Walsh basis of the element (``hex8_walsh``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fe_core.element.hex8_walsh import (
    dot6,
    face_area_sq4,
    grad_cofactors,
    rotate_hughes_winget,
    walsh_nodal,
    walsh_sums,
)

CHUNK = 32

# Rows of the chunk scratch w[row, j]. Nodal rows are component-major (row + 8 i + a), Walsh rows
# per component i (row + n i + (k - 1)), hourglass rows per mode alpha (row + 3 alpha + i).
R_X = 0  # 24: x at t_{n+1} (gather)
R_F = 0  # 24: nodal forces (reuses R_X once the kinematics are done)
R_V = 24  # 24: v at t_{n+1/2}
R_S = 48  # 6: deviator at t_n (gather), rotated to t_{n+1} (kinematics)
R_TR = 54  # 7: trial deviator and its von Mises stress; then the deviator at t_{n+1}
R_D = 61  # 6: rate of deformation at t_{n+1/2}
R_VM = 67  # mid-step volume
R_VN = 68  # volume at t_{n+1}
R_LE = 69  # characteristic length V / A_max
R_SA = 70  # sqrt(A_max)
R_V23 = 71  # V^{2/3}
R_V23_OK = 72  # 1.0 when the vectorised cube root converged
R_OK = 73  # 1.0 valid element, 0.0 non-positive volume
R_GN = 74  # 18: volume-gradient cofactors at t_{n+1}, R_GN + 6 i + (k - 1)
R_SX = 92  # 12: h_alpha . x_j = Walsh sums k = 4..7 of x, R_SX + 4 j + alpha
R_SV = 104  # 21: Walsh sums of the velocities, R_SV + 7 i + (k - 1)
R_VOL0 = 125  # volume at t_n
R_QV0 = 126  # bulk-viscosity pressure of the previous step
R_HGQ = 127  # 12: stiffness hourglass forces, in/out
R_HGF = 139  # 12: total hourglass forces, in/out
R_T0 = 151  # temperature at t_n
R_EPS0 = 152  # PEEQ at t_n
R_P0 = 153  # pressure at t_n
R_E0 = 154  # specific internal energy at t_n
R_MASS = 155  # element mass
R_G = 156  # shear modulus at T_n
R_CP = 157  # specific heat at T_n
R_DMG0 = 158  # SDEG at t_n
R_THETA = 159  # Johnson-Cook thermal factor
R_DEPS = 160  # plastic strain increment
R_SY = 161  # flow stress after the return (the static one at t_n before it)
R_STAT = 162  # return status (hex8_chunk_material)
R_P = 163  # pressure at t_{n+1}
R_E = 164  # specific internal energy at t_{n+1}
R_TN = 165  # temperature at t_{n+1}
R_RC2 = 166  # rho c^2
R_RHO = 167  # density at t_{n+1}
R_DMG = 168  # SDEG at t_{n+1}
R_CS = 169  # sound speed
R_EHG = 170  # hourglass work increment
R_EV = 171  # bulk-viscous work increment
R_QV = 172  # bulk-viscosity pressure
R_DT = 173  # stable time step
R_SIG = 174  # 9: force stress sigma_ij - hourglass correction, row-major 3x3
R_EPL = 183  # plastic dissipation increment
R_EPSN = 184  # eps_p^n at t_n (Johnson-Cook hardening)
N_ROWS = 185

_INV192 = 1.0 / 192.0


@njit(cache=True, inline="always")
def chunk_kinematics(w, dt):
    """Volumes, rate of deformation, rotated deviator, characteristic length and the Walsh data
    of the forces and hourglass rates of every column.

    Mid-step geometry ``x - dt/2 v`` for the rate of deformation (the Walsh sums are linear in the
    nodal values); ``L_ij = sum_I v_iI b_jI / V = sum_k SV^i_k G^j_k / (64 V)``; Hughes-Winget
    rotation with the spin times dt/2; ``L_e = V / A_max`` with the faces of
    ``hex8_kinematics.HEX_FACES``.
    """
    hdt = 0.5 * dt
    h = 0.25 * dt
    for j in range(CHUNK):
        sx = _sums(w, R_X, j)
        sy = _sums(w, R_X + 8, j)
        sz = _sums(w, R_X + 16, j)
        vx = _sums(w, R_V, j)
        vy = _sums(w, R_V + 8, j)
        vz = _sums(w, R_V + 16, j)
        mx = (sx[0] - hdt * vx[0], sx[1] - hdt * vx[1], sx[2] - hdt * vx[2],
              sx[3] - hdt * vx[3], sx[4] - hdt * vx[4], sx[5] - hdt * vx[5])
        my = (sy[0] - hdt * vy[0], sy[1] - hdt * vy[1], sy[2] - hdt * vy[2],
              sy[3] - hdt * vy[3], sy[4] - hdt * vy[4], sy[5] - hdt * vy[5])
        mz = (sz[0] - hdt * vz[0], sz[1] - hdt * vz[1], sz[2] - hdt * vz[2],
              sz[3] - hdt * vz[3], sz[4] - hdt * vz[4], sz[5] - hdt * vz[5])
        gx = grad_cofactors(my, mz)
        gy = grad_cofactors(mz, mx)
        gz = grad_cofactors(mx, my)
        v_mid = (dot6(mx, gx) + dot6(my, gy) + dot6(mz, gz)) * _INV192
        sc = 1.0 / (64.0 * v_mid)
        lxx = dot6(vx, gx) * sc
        lxy = dot6(vx, gy) * sc
        lxz = dot6(vx, gz) * sc
        lyx = dot6(vy, gx) * sc
        lyy = dot6(vy, gy) * sc
        lyz = dot6(vy, gz) * sc
        lzx = dot6(vz, gx) * sc
        lzy = dot6(vz, gy) * sc
        lzz = dot6(vz, gz) * sc
        w[R_D, j] = lxx
        w[R_D + 1, j] = lyy
        w[R_D + 2, j] = lzz
        w[R_D + 3, j] = 0.5 * (lxy + lyx)
        w[R_D + 4, j] = 0.5 * (lyz + lzy)
        w[R_D + 5, j] = 0.5 * (lzx + lxz)
        r = rotate_hughes_winget(
            w[R_S, j], w[R_S + 1, j], w[R_S + 2, j], w[R_S + 3, j], w[R_S + 4, j],
            w[R_S + 5, j], h * (lxy - lyx), h * (lyz - lzy), h * (lzx - lxz),
        )
        w[R_S, j] = r[0]
        w[R_S + 1, j] = r[1]
        w[R_S + 2, j] = r[2]
        w[R_S + 3, j] = r[3]
        w[R_S + 4, j] = r[4]
        w[R_S + 5, j] = r[5]
        w[R_VM, j] = v_mid

        gx = grad_cofactors(sy, sz)
        gy = grad_cofactors(sz, sx)
        gz = grad_cofactors(sx, sy)
        v_new = (dot6(sx, gx) + dot6(sy, gy) + dot6(sz, gz)) * _INV192
        w[R_VN, j] = v_new
        # (written so that a NaN volume is not flagged: the NaN guard reports it)
        w[R_OK, j] = 0.0 if (v_new <= 0.0 or v_mid <= 0.0) else 1.0
        for k in range(6):
            w[R_GN + k, j] = gx[k]
            w[R_GN + 6 + k, j] = gy[k]
            w[R_GN + 12 + k, j] = gz[k]
        for al in range(4):
            w[R_SX + al, j] = sx[3 + al]
            w[R_SX + 4 + al, j] = sy[3 + al]
            w[R_SX + 8 + al, j] = sz[3 + al]
        for k in range(7):
            w[R_SV + k, j] = vx[k]
            w[R_SV + 7 + k, j] = vy[k]
            w[R_SV + 14 + k, j] = vz[k]

        a4 = _face(w, j, 0, 3, 2, 1)
        a4 = max(a4, _face(w, j, 4, 5, 6, 7))
        a4 = max(a4, _face(w, j, 0, 1, 5, 4))
        a4 = max(a4, _face(w, j, 2, 3, 7, 6))
        a4 = max(a4, _face(w, j, 0, 4, 7, 3))
        a4 = max(a4, _face(w, j, 1, 2, 6, 5))
        a_max = np.sqrt(0.25 * a4)
        w[R_SA, j] = np.sqrt(a_max)
        w[R_LE, j] = v_new / a_max


@njit(cache=True, inline="always")
def _sums(w, r, j):
    return walsh_sums(w[r, j], w[r + 1, j], w[r + 2, j], w[r + 3, j], w[r + 4, j],
                      w[r + 5, j], w[r + 6, j], w[r + 7, j])


@njit(cache=True, inline="always")
def _face(w, j, a, b, c, d):
    return face_area_sq4(
        w[R_X + a, j], w[R_X + 8 + a, j], w[R_X + 16 + a, j],
        w[R_X + b, j], w[R_X + 8 + b, j], w[R_X + 16 + b, j],
        w[R_X + c, j], w[R_X + 8 + c, j], w[R_X + 16 + c, j],
        w[R_X + d, j], w[R_X + 8 + d, j], w[R_X + 16 + d, j],
    )


@njit(cache=True, inline="always")
def chunk_v23(w):
    """``V^{2/3}`` of every column by three Halley steps (libm cbrt is a scalar call).

    ``V = L_e A_max``, so the start ``(2 sqrt(A_max) + L_e) / 3`` lies above ``V^{1/3}``
    (arithmetic-geometric mean) and within 25 % of it up to an aspect ratio of 5; three cubically
    convergent steps then reach round-off. Columns whose last step still moved by more than 1e-6
    are flagged (``R_V23_OK = 0``) for :func:`chunk_v23_fix`.
    """
    for j in range(CHUNK):
        vn = w[R_VN, j]
        y = (2.0 * w[R_SA, j] + w[R_LE, j]) * (1.0 / 3.0)
        y3 = y * y * y
        y = y * (y3 + 2.0 * vn) / (2.0 * y3 + vn)
        y3 = y * y * y
        y = y * (y3 + 2.0 * vn) / (2.0 * y3 + vn)
        y3 = y * y * y
        y_new = y * (y3 + 2.0 * vn) / (2.0 * y3 + vn)
        w[R_V23_OK, j] = 1.0 if abs(y_new - y) <= 1.0e-6 * y_new else 0.0
        w[R_V23, j] = y_new * y_new


@njit(cache=True, inline="always")
def chunk_v23_fix(w, nc):
    """``V^{2/3} = cbrt(V)^2`` for the valid columns :func:`chunk_v23` flagged (distorted)."""
    for j in range(nc):
        if w[R_V23_OK, j] == 0.0 and w[R_OK, j] != 0.0:
            cr = np.cbrt(w[R_VN, j])
            w[R_V23, j] = cr * cr


@njit(cache=True, inline="always")
def chunk_viscosity_dt(w, q1, q2):
    """Bulk viscosity, its work, the stress of the forces and the stable time step."""
    for j in range(CHUNK):
        rho = w[R_RHO, j]
        c_snd = np.sqrt(w[R_RC2, j] / rho)
        l_e = w[R_LE, j]
        trd = w[R_D, j] + w[R_D + 1, j] + w[R_D + 2, j]
        # bulk viscosity (pressure-like, positive in compression)
        qv = -q1 * rho * c_snd * l_e * trd
        qdt = q1 * c_snd
        if trd < 0.0:
            qv += rho * (q2 * l_e * trd) ** 2
            qdt += q2 * q2 * l_e * (-trd)
        w[R_EV, j] = -0.5 * (w[R_QV0, j] + qv) * (w[R_VN, j] - w[R_VOL0, j])
        w[R_QV, j] = qv
        w[R_CS, j] = c_snd
        # stable time step with the bulk-viscosity correction
        w[R_DT, j] = l_e / (qdt + np.sqrt(qdt * qdt + c_snd * c_snd))
        # stress used for the forces: damaged deviator, tensile pressure degraded alike
        keep = 1.0 - w[R_DMG, j]
        p_new = w[R_P, j]
        ptot = p_new if p_new > 0.0 else keep * p_new
        ptot += qv
        fxy = keep * w[R_TR + 3, j]
        fyz = keep * w[R_TR + 4, j]
        fzx = keep * w[R_TR + 5, j]
        w[R_SIG, j] = keep * w[R_TR, j] - ptot
        w[R_SIG + 1, j] = fxy
        w[R_SIG + 2, j] = fzx
        w[R_SIG + 3, j] = fxy
        w[R_SIG + 4, j] = keep * w[R_TR + 1, j] - ptot
        w[R_SIG + 5, j] = fyz
        w[R_SIG + 6, j] = fzx
        w[R_SIG + 7, j] = fyz
        w[R_SIG + 8, j] = keep * w[R_TR + 2, j] - ptot


@njit(cache=True, inline="always")
def chunk_hourglass(w, dt, c_stiff, c_visc, hg_plastic):
    """FB hourglass forces of every column, in the Walsh basis.

    With ``hx_aj = h_a . x_j`` (rows R_SX) and ``Ln = sum_I v_I (x) b_I / V`` at t_{n+1}:
    ``qdot_ai = sum_I v_iI gamma_aI = h_a . v_i - sum_j hx_aj Ln_ij``. The nodal forces
    ``-sum_a F_ai gamma_aI = -sum_a F_ai h_aI + sum_j (sum_a F_ai hx_aj / V) b_jI`` are a Walsh
    term plus a correction of the force stress (row R_SIG), both added by
    :func:`chunk_nodal_forces`. ``b . b = sum G^2 / 512`` (orthogonality of the Walsh functions
    over the nodes). The stiffness of an element that yields this step is scaled by
    ``hg_plastic``.
    """
    for j in range(CHUNK):
        inv_vn = 1.0 / w[R_VN, j]
        gx = (w[R_GN, j], w[R_GN + 1, j], w[R_GN + 2, j], w[R_GN + 3, j], w[R_GN + 4, j],
              w[R_GN + 5, j])
        gy = (w[R_GN + 6, j], w[R_GN + 7, j], w[R_GN + 8, j], w[R_GN + 9, j],
              w[R_GN + 10, j], w[R_GN + 11, j])
        gz = (w[R_GN + 12, j], w[R_GN + 13, j], w[R_GN + 14, j], w[R_GN + 15, j],
              w[R_GN + 16, j], w[R_GN + 17, j])
        vx = (w[R_SV, j], w[R_SV + 1, j], w[R_SV + 2, j], w[R_SV + 3, j], w[R_SV + 4, j],
              w[R_SV + 5, j])
        vy = (w[R_SV + 7, j], w[R_SV + 8, j], w[R_SV + 9, j], w[R_SV + 10, j],
              w[R_SV + 11, j], w[R_SV + 12, j])
        vz = (w[R_SV + 14, j], w[R_SV + 15, j], w[R_SV + 16, j], w[R_SV + 17, j],
              w[R_SV + 18, j], w[R_SV + 19, j])
        sc = inv_vn * (1.0 / 64.0)
        lxx = dot6(vx, gx) * sc
        lxy = dot6(vx, gy) * sc
        lxz = dot6(vx, gz) * sc
        lyx = dot6(vy, gx) * sc
        lyy = dot6(vy, gy) * sc
        lyz = dot6(vy, gz) * sc
        lzx = dot6(vz, gx) * sc
        lzy = dot6(vz, gy) * sc
        lzz = dot6(vz, gz) * sc
        bb = (dot6(gx, gx) + dot6(gy, gy) + dot6(gz, gz)) * (1.0 / 512.0)
        k_s = c_stiff * w[R_RC2, j] * bb * inv_vn / 8.0
        # Elastic-plastic scaling: a yielding element's incremental stiffness is far below its
        # elastic one, and full elastic hourglass stiffness locks plastic flow (Taylor bar:
        # mushroom radius -16 %); elastic elements keep it (Hertz rebound).
        if w[R_DEPS, j] > 0.0:
            k_s *= hg_plastic
        c_v = c_visc * w[R_RHO, j] * w[R_CS, j] * w[R_V23, j] / 4.0
        ehg = 0.0
        g00 = g01 = g02 = g10 = g11 = g12 = g20 = g21 = g22 = 0.0
        for al in range(4):
            hx0 = w[R_SX + al, j]
            hx1 = w[R_SX + 4 + al, j]
            hx2 = w[R_SX + 8 + al, j]
            hd0 = w[R_SV + 3 + al, j] - (hx0 * lxx + hx1 * lxy + hx2 * lxz)
            hd1 = w[R_SV + 10 + al, j] - (hx0 * lyx + hx1 * lyy + hx2 * lyz)
            hd2 = w[R_SV + 17 + al, j] - (hx0 * lzx + hx1 * lzy + hx2 * lzz)
            rq = R_HGQ + 3 * al
            rf = R_HGF + 3 * al
            q0n = w[rq, j] + dt * k_s * hd0
            q1n = w[rq + 1, j] + dt * k_s * hd1
            q2n = w[rq + 2, j] + dt * k_s * hd2
            f0 = q0n + c_v * hd0
            f1 = q1n + c_v * hd1
            f2 = q2n + c_v * hd2
            # work over the step: 0.5 dt qdot^{n+1/2} . (F^n + F^{n+1}) (Belytschko Box 6.1)
            ehg += 0.5 * dt * (
                hd0 * (w[rf, j] + f0) + hd1 * (w[rf + 1, j] + f1) + hd2 * (w[rf + 2, j] + f2)
            )
            w[rq, j] = q0n
            w[rq + 1, j] = q1n
            w[rq + 2, j] = q2n
            w[rf, j] = f0
            w[rf + 1, j] = f1
            w[rf + 2, j] = f2
            g00 += f0 * hx0
            g01 += f0 * hx1
            g02 += f0 * hx2
            g10 += f1 * hx0
            g11 += f1 * hx1
            g12 += f1 * hx2
            g20 += f2 * hx0
            g21 += f2 * hx1
            g22 += f2 * hx2
        w[R_EHG, j] = ehg
        w[R_SIG, j] -= g00 * inv_vn
        w[R_SIG + 1, j] -= g01 * inv_vn
        w[R_SIG + 2, j] -= g02 * inv_vn
        w[R_SIG + 3, j] -= g10 * inv_vn
        w[R_SIG + 4, j] -= g11 * inv_vn
        w[R_SIG + 5, j] -= g12 * inv_vn
        w[R_SIG + 6, j] -= g20 * inv_vn
        w[R_SIG + 7, j] -= g21 * inv_vn
        w[R_SIG + 8, j] -= g22 * inv_vn


@njit(cache=True, inline="always")
def chunk_nodal_forces(w, hg_on):
    """Nodal forces ``f_iI = -sum_j sig_ij b_jI - sum_a F_ai h_aI`` of every column, from their
    Walsh coefficients ``-(1/64) sum_j sig_ij G^j_k`` (k = 1..6) minus ``F_ai`` on k = 4 + a."""
    for j in range(CHUNK):
        for i in range(3):
            s0 = w[R_SIG + 3 * i, j] * (-1.0 / 64.0)
            s1 = w[R_SIG + 3 * i + 1, j] * (-1.0 / 64.0)
            s2 = w[R_SIG + 3 * i + 2, j] * (-1.0 / 64.0)
            c1 = s0 * w[R_GN, j] + s1 * w[R_GN + 6, j] + s2 * w[R_GN + 12, j]
            c2 = s0 * w[R_GN + 1, j] + s1 * w[R_GN + 7, j] + s2 * w[R_GN + 13, j]
            c3 = s0 * w[R_GN + 2, j] + s1 * w[R_GN + 8, j] + s2 * w[R_GN + 14, j]
            c4 = s0 * w[R_GN + 3, j] + s1 * w[R_GN + 9, j] + s2 * w[R_GN + 15, j]
            c5 = s0 * w[R_GN + 4, j] + s1 * w[R_GN + 10, j] + s2 * w[R_GN + 16, j]
            c6 = s0 * w[R_GN + 5, j] + s1 * w[R_GN + 11, j] + s2 * w[R_GN + 17, j]
            c7 = 0.0
            if hg_on:
                c4 -= w[R_HGF + i, j]
                c5 -= w[R_HGF + 3 + i, j]
                c6 -= w[R_HGF + 6 + i, j]
                c7 = -w[R_HGF + 9 + i, j]
            f = walsh_nodal(c1, c2, c3, c4, c5, c6, c7)
            for a in range(8):
                w[R_F + 8 * i + a, j] = f[a]
