"""Constitutive update of a chunk of elements: the stages of ``stress_update.update_point``
evaluated over the chunk's columns (``hex8_chunk`` scratch layout).

- :func:`chunk_trial`: elastic trial deviator (vectorised);
- :func:`chunk_return`: Johnson-Cook return, vectorised: the fast path of
  ``johnson_cook.jc_return_core`` (:func:`~fe_core.materials.johnson_cook.jc_small_start`, up to
  two :func:`~fe_core.materials.johnson_cook.jc_small_step`) with the branch-free elementary
  functions of ``vmath``, every branch a select. The columns it does not settle (first yield,
  large increment, no convergence) are flagged and returned by ``jc_return_core`` itself
  (:func:`chunk_return_general`); both solve the same equation to ``FAST_RTOL`` (1e-12 of the
  flow stress);
- :func:`chunk_finish`: deviatoric work, equation of state, energy, heating (vectorised);
- optional physics, called once per chunk only when on (so they cost nothing otherwise and
  their arrays are reference-counted once per chunk, not per element):
  :func:`chunk_tables` (G(T), cp(T)) and :func:`chunk_damage` (shear damage).

A stage runs over a range ``[j0, j1)`` of columns sharing one material, whose parameters are
then loop-invariant scalars (the tuple ``mat`` of ``stress_update.update_point``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fe_core.element.hex8_chunk import (
    R_CP,
    R_D,
    R_DEPS,
    R_DMG,
    R_DMG0,
    R_E,
    R_E0,
    R_EPL,
    R_EPS0,
    R_EPSN,
    R_G,
    R_LE,
    R_MASS,
    R_OK,
    R_P,
    R_P0,
    R_RC2,
    R_RHO,
    R_S,
    R_STAT,
    R_SY,
    R_T0,
    R_THETA,
    R_TN,
    R_TR,
    R_VM,
    R_VN,
    R_VOL0,
)
from fe_core.element.stress_update import elastic_trial, finish_point
from fe_core.element.vmath import vlog, vpow
from fe_core.materials.damage import shear_damage_update
from fe_core.materials.johnson_cook import (
    binomial_continue,
    jc_return_core,
    jc_small_start,
    jc_small_step,
    log_continue,
    thermal_factor_with,
)
from fe_core.materials.packing import (
    P_DMG_LENGTH,
    P_EPSDOT0,
    P_HAS_CP_TABLE,
    P_HAS_DAMAGE,
    P_HAS_G_TABLE,
    P_JC_A,
    P_JC_B,
    P_JC_C,
    P_JC_M,
    P_JC_N,
    P_PLASTIC,
    P_T_MELT,
    P_T_TRANS,
    TAB_CP,
    TAB_G,
)
from fe_core.materials.tables import interp_table

# Return status of a column (row R_STAT).
ST_DONE = 0.0
ST_GENERAL = 1.0  # left to the general iteration of jc_return_core

# Inlined copy of the table interpolation (same code, tables.interp_table): called per element it
# would reference-count the four table arrays at every call.
_interp_table_inline = njit(inline="always")(interp_table.py_func)


@njit(cache=True, inline="always")
def chunk_constitutive(w, j0, j1, jv, dt, mat):
    """Constitutive update of the columns ``[j0, j1)`` (material ``mat``), ``jv`` the end of the
    columns holding real elements (scalar fallbacks only run there)."""
    chunk_trial(w, j0, j1, dt)
    if mat[P_PLASTIC] > 0.0:
        chunk_return(w, j0, j1, dt, mat)
        chunk_return_general(w, j0, jv, dt, mat)
    else:
        for j in range(j0, j1):
            w[R_DEPS, j] = 0.0
            w[R_SY, j] = np.inf
    chunk_finish(w, j0, j1, dt, mat)


@njit(cache=True, inline="always")
def chunk_trial(w, j0, j1, dt):
    """Elastic trial deviator and its von Mises stress (rows R_TR .. R_TR + 6)."""
    for j in range(j0, j1):
        t7 = elastic_trial(w[R_G, j], _s6(w, R_S, j), _s6(w, R_D, j), dt)
        for k in range(7):
            w[R_TR + k, j] = t7[k]


@njit(cache=True, inline="always")
def chunk_return(w, j0, j1, dt, mat):
    """Vectorised Johnson-Cook return (rows R_THETA, R_DEPS, R_SY, R_STAT), the cases in the order
    of ``jc_return_core``: below yield, molten, else its fast path (start and two Newton steps at
    most: the first with one pow, the second continues pow and log by series), else
    ``ST_GENERAL``.

    A first pass evaluates the static flow stress of every column; when no column of the range
    is above it (the elastic bulk of an impact: most of the substrate at any time) the return
    stops there, since the fast path is branch-free and would cost every column its 6 logs,
    3 exps and 25 divisions. The values are those the full path gives an elastic column.
    """
    a = mat[P_JC_A]
    b = mat[P_JC_B]
    n = mat[P_JC_N]
    c = mat[P_JC_C]
    e0 = mat[P_EPSDOT0]
    t_trans = mat[P_T_TRANS]
    t_melt = mat[P_T_MELT]
    m_exp = mat[P_JC_M]
    zero_n = 0.0**n
    x0r = e0 * dt
    rate_on = dt > 0.0 and c > 0.0
    n_yield = 0
    for j in range(j0, j1):
        theta = thermal_factor_with(t_trans, t_melt, m_exp, w[R_T0, j], vpow)
        eps = max(w[R_EPS0, j], 0.0)
        eps_n = vpow(eps, n) if eps > 0.0 else zero_n
        sy0 = (a + b * eps_n) * theta
        w[R_THETA, j] = theta
        w[R_EPSN, j] = eps_n
        w[R_SY, j] = sy0  # the answer of a column below yield
        n_yield += 1 if w[R_TR + 6, j] > sy0 else 0
    if n_yield == 0:
        for j in range(j0, j1):
            w[R_DEPS, j] = 0.0
            w[R_STAT, j] = ST_DONE
        return
    for j in range(j0, j1):
        q = w[R_TR + 6, j]
        three_g = 3.0 * w[R_G, j]
        theta = w[R_THETA, j]
        eps = max(w[R_EPS0, j], 0.0)
        eps_n = w[R_EPSN, j]
        sy0 = w[R_SY, j]
        x, log_r, ok = jc_small_start(a, b, n, c, e0, theta, q, three_g, eps, eps_n, sy0, dt,
                                      vlog)
        x_hi = (q - sy0) / three_g
        pn = vpow(eps + x, n)
        x1, done1, t_e, t_x = jc_small_step(a, b, n, c, theta, q, three_g, eps, x_hi, x0r,
                                            rate_on, x, log_r, pn)
        pn, ok_p = binomial_continue(pn, t_e, n)
        log_r, ok_l = log_continue(log_r, t_x)
        x2, done2, _t_e, _t_x = jc_small_step(a, b, n, c, theta, q, three_g, eps, x_hi, x0r,
                                              rate_on, x1, log_r, pn)
        done2 = done2 and ok_p and (ok_l or not rate_on)
        deps = x1 if done1 else x2
        stat = ST_DONE if ok and eps > 0.0 and (done1 or done2) else ST_GENERAL
        if theta == 0.0:
            # molten: no deviatoric strength, the whole trial deviator flows
            deps = q / three_g
            stat = ST_DONE
        sy = q - three_g * deps
        if q <= sy0:
            deps = 0.0
            sy = sy0
            stat = ST_DONE
        w[R_DEPS, j] = deps
        w[R_SY, j] = sy
        w[R_STAT, j] = stat


@njit(cache=True, inline="always")
def chunk_return_general(w, j0, j1, dt, mat):
    """``jc_return_core`` for the valid columns :func:`chunk_return` left (scalar loop)."""
    for j in range(j0, j1):
        if w[R_STAT, j] == ST_GENERAL and w[R_OK, j] != 0.0:
            deps, sy, _it = jc_return_core(
                mat[P_JC_A], mat[P_JC_B], mat[P_JC_N], mat[P_JC_C], mat[P_EPSDOT0],
                w[R_THETA, j], w[R_TR + 6, j], w[R_G, j], w[R_EPS0, j], dt,
            )
            w[R_DEPS, j] = deps
            w[R_SY, j] = sy


@njit(cache=True, inline="always")
def chunk_finish(w, j0, j1, dt, mat):
    """``stress_update.finish_point`` of every column: new deviator (rows R_TR), pressure, energy,
    temperature, ``rho c^2``, density, plastic dissipation."""
    for j in range(j0, j1):
        v_new = w[R_VN, j]
        v_mid = w[R_VM, j]
        mass = w[R_MASS, j]
        rho = mass / v_new
        deps = w[R_DEPS, j]
        sy = w[R_SY, j]
        r = finish_point(
            mat, w[R_G, j], w[R_CP, j], _s6(w, R_S, j), _s6(w, R_D, j),
            (w[R_TR, j], w[R_TR + 1, j], w[R_TR + 2, j], w[R_TR + 3, j], w[R_TR + 4, j],
             w[R_TR + 5, j], w[R_TR + 6, j]),
            deps, sy, dt, v_mid, v_new - w[R_VOL0, j], mass, rho, w[R_P0, j], w[R_E0, j],
            w[R_EPS0, j], w[R_T0, j],
        )
        for k in range(6):
            w[R_TR + k, j] = r[k]
        w[R_P, j] = r[6]
        w[R_E, j] = r[7]
        w[R_TN, j] = r[10]
        w[R_RC2, j] = r[12]
        w[R_RHO, j] = rho
        w[R_EPL, j] = sy * deps * v_mid if deps > 0.0 else 0.0
        w[R_DMG, j] = w[R_DMG0, j]


@njit(cache=True, inline="always")
def _s6(w, r, j):
    return w[r, j], w[r + 1, j], w[r + 2, j], w[r + 3, j], w[r + 4, j], w[r + 5, j]


@njit(cache=True)
def chunk_tables(w, e0, nc, elem_mat, params, tab_t, tab_v, tab_n, tab_cache):
    """G(T_n) and cp(T_n) of the columns whose material has temperature tables (rows R_G, R_CP).

    ``tab_cache`` (ne, 3) holds each element's last (T, G, cp): most elements of an impact
    (the elastic far field) keep their temperature for many updates, and a repeated T gives
    the same values as the lookup, to the bit. A NaN temperature never matches and is looked
    up (the point functions then flag it).
    """
    for j in range(nc):
        e = e0 + j
        t = w[R_T0, j]
        if tab_cache[e, 0] == t:
            w[R_G, j] = tab_cache[e, 1]
            w[R_CP, j] = tab_cache[e, 2]
            continue
        m = elem_mat[e]
        if params[m, P_HAS_G_TABLE] != 0.0:
            w[R_G, j] = _interp_table_inline(tab_t, tab_v, tab_n, m, TAB_G, t)
        if params[m, P_HAS_CP_TABLE] != 0.0:
            w[R_CP, j] = _interp_table_inline(tab_t, tab_v, tab_n, m, TAB_CP, t)
        tab_cache[e, 0] = t
        tab_cache[e, 1] = w[R_G, j]
        tab_cache[e, 2] = w[R_CP, j]


@njit(cache=True)
def chunk_damage(w, e0, nc, dt, elem_mat, params, dmg_theta, dmg_eps_lo, dmg_eps_hi, dmg_n,
                 omega, dmg):
    """Shear damage of the valid plastic columns whose material has the model: writes omega and
    SDEG at t_{n+1} (row R_DMG and the state arrays).

    The forces use the damaged stress while the point function integrated the undamaged stress
    power: for a damaged element (SDEG > 0 at t_n or t_{n+1}) the difference, trapezoidal like
    the rest of the audit, is taken out of the internal energy (row R_E), so that it stays the
    work the forces did.
    """
    for j in range(nc):
        if w[R_OK, j] == 0.0:
            continue
        e = e0 + j
        d_old = dmg[e]
        d_new = d_old
        deps = w[R_DEPS, j]
        m = elem_mat[e]
        if deps > 0.0 and params[m, P_HAS_DAMAGE] != 0.0:
            om_new, d_new = shear_damage_update(
                params, dmg_theta, dmg_eps_lo, dmg_eps_hi, dmg_n, m,
                w[R_TR, j], w[R_TR + 1, j], w[R_TR + 2, j], w[R_TR + 3, j], w[R_TR + 4, j],
                w[R_TR + 5, j], w[R_P, j], deps, deps / dt,
                params[m, P_DMG_LENGTH] if params[m, P_DMG_LENGTH] > 0.0 else w[R_LE, j],
                omega[e], d_old,
            )
            omega[e] = om_new
            dmg[e] = d_new
            w[R_DMG, j] = d_new
        if d_new > 0.0 or d_old > 0.0:
            dxx = w[R_D, j]
            dyy = w[R_D + 1, j]
            dzz = w[R_D + 2, j]
            dxy = w[R_D + 3, j]
            dyz = w[R_D + 4, j]
            dzx = w[R_D + 5, j]
            trd = dxx + dyy + dzz
            sd0 = (w[R_S, j] * dxx + w[R_S + 1, j] * dyy + w[R_S + 2, j] * dzz
                   + 2.0 * (w[R_S + 3, j] * dxy + w[R_S + 4, j] * dyz + w[R_S + 5, j] * dzx)
                   - min(w[R_P0, j], 0.0) * trd)
            sd1 = (w[R_TR, j] * dxx + w[R_TR + 1, j] * dyy + w[R_TR + 2, j] * dzz
                   + 2.0 * (w[R_TR + 3, j] * dxy + w[R_TR + 4, j] * dyz + w[R_TR + 5, j] * dzx)
                   - min(w[R_P, j], 0.0) * trd)
            w[R_E, j] -= 0.5 * dt * w[R_VM, j] * (d_old * sd0 + d_new * sd1) / w[R_MASS, j]
