"""Evaluation of the CoolProp table: (rho, e) -> p, T and their derivatives, and the kernels
the EOS binds. ``params`` is read-only; the kernels that count (clamped or out-of-table
states) write a separate ``counters`` array (:data:`~.layout.COUNTERS`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shockmix.plugin import NJIT, newton_step, store_state

from .dome import eval_dome, mixture
from .interpolation import cell, hermite, hermite1, patch
from .layout import (
    CB_DOME, CB_H, CB_N, CB_OFF_COLUMNS, CB_OFF_NODES, CB_X0, CLAMPED, COL_FIELDS, COLUMN, COLUMN_HI, COLUMN_LO, COUNTERS,
    H_COLS, H_NB1, H_NB2, H_NETA, H_NR, H_NRF, H_NS, H_OFF_B1, H_OFF_B2, H_OFF_LNODES, H_OFF_ROWS, H_OUT_MODE, H_RC,
    H_STRETCH, H_XC, H_XL0, H_XMAX, H_XMIN, H_XV0, N_CLAMPED, N_OUT, NAN7, NODE_P, NODE_T, NOT_A_STATE7, OK, OUT, OUT_CLAMP,
    OUT_E, OUT_RHO, ROW,
)


@njit(**NJIT)
def e_bot(params, x):
    """Reference curve e_bot(x) of the liquid block and its slope (x >= x_c): the T_min
    isotherm above x_l0, its quadratic continuation below."""
    xl0 = params[H_XL0]
    if x < xl0:
        x0, n, off, x1 = params[H_XC], int(params[H_NB1]), int(params[H_OFF_B1]), xl0
    else:
        x0, n, off, x1 = xl0, int(params[H_NB2]), int(params[H_OFF_B2]), params[H_XMAX]
    h = (x1 - x0) / (n - 1)
    k, t = cell((x - x0) / h, n)
    return hermite1(params, off + 2 * k, off + 2 * k + 2, h, hermite(t))  # (e, de/dx) pairs


@njit(**NJIT)
def x_sat(params, rr):
    """Saturated-liquid ln-density x_s(r) of the liquid block's row coordinate r and dx_s/dr."""
    n = int(params[H_NRF])
    h = params[H_RC] / (n - 1)
    k, t = cell(rr / h, n)
    ok = int(params[H_OFF_ROWS]) + ROW * k
    return hermite1(params, ok, ok + ROW, h, hermite(t))


@njit(**NJIT)
def column_bounds(params, b, x):
    """Column block ``b`` at ln density x: its cell (i, t), spacing h and the lower and upper
    energy boundaries with their x-derivatives (lo, dlo, hi, dhi)."""
    base = H_COLS + COL_FIELDS * b
    h = params[base + CB_H]
    i, t = cell((x - params[base + CB_X0]) / h, int(params[base + CB_N]))
    oc = int(params[base + CB_OFF_COLUMNS])
    hb = hermite(t)
    lo, dlo = hermite1(params, oc + COLUMN * i + COLUMN_LO, oc + COLUMN * (i + 1) + COLUMN_LO, h, hb)
    hi, dhi = hermite1(params, oc + COLUMN * i + COLUMN_HI, oc + COLUMN * (i + 1) + COLUMN_HI, h, hb)
    return i, t, h, lo, dlo, hi, dhi


@njit(**NJIT)
def eval_column(params, b, x, r, e, clamped):
    """Column block ``b`` (0, 1: vapour side, 2: dense supercritical) at (x, e)."""
    clamp = params[H_OUT_MODE] == OUT_CLAMP
    base = H_COLS + COL_FIELDS * b
    i, t, h, lo, dlo, hi, dhi = column_bounds(params, b, x)
    tol = 1e-6 * (hi - lo)  # states on the bounds (up to their interpolation) are inside
    if e > hi + tol:
        if not clamp:
            return NAN7
        clamped, e = True, hi
    elif e < lo:
        if params[base + CB_DOME] > 0.0:
            return eval_dome(params, r, e, clamped)
        if e < lo - tol:
            if not clamp:
                return NAN7
            clamped, e = True, lo
    ns = int(params[H_NS])
    a = params[H_STRETCH]
    width = hi - lo
    xi = min(max((e - lo) / width, 0.0), 1.0)
    sg = 2.0 * xi / (a + math.sqrt(a * a + 4.0 * (1.0 - a) * xi))  # xi = sigma (a + (1 - a) sigma)
    dxi = a + 2.0 * (1.0 - a) * sg
    hs = 1.0 / (ns - 1)
    j, u = cell(sg / hs, ns)
    on = int(params[base + CB_OFF_NODES])
    p, px, ps = patch(params, on, ns, i, j, t, u, h, hs, NODE_P)
    T, Tx, Ts = patch(params, on, ns, i, j, t, u, h, hs, NODE_T)
    dsde = 1.0 / (dxi * width)
    dsdx = -(dlo + xi * (dhi - dlo)) * dsde
    return p, (px + ps * dsdx) / r, ps * dsde, T, (Tx + Ts * dsdx) / r, Ts * dsde, OK + (CLAMPED if clamped else 0)


@njit(**NJIT)
def eval_liquid(params, x, r, e, rr, eb, ebp, clamped):
    """Liquid block: rows r = e - e_bot(x) in [0, r_c], eta = (x - x_s(r)) / (x_max - x_s(r))."""
    nr, neta = int(params[H_NR]), int(params[H_NETA])
    hr = params[H_RC] / (nr - 1)
    k, t = cell(rr / hr, nr)
    xs, xsp = x_sat(params, rr)
    W = params[H_XMAX] - xs
    eta = min(max((x - xs) / W, 0.0), 1.0)
    he = 1.0 / (neta - 1)
    j, u = cell(eta / he, neta)
    on = int(params[H_OFF_LNODES])
    p, pr, pe = patch(params, on, neta, k, j, t, u, hr, he, NODE_P)
    T, Tr, Te = patch(params, on, neta, k, j, t, u, hr, he, NODE_T)
    deta_dr = -xsp * (1.0 - eta) / W
    cx = 1.0 / W - deta_dr * ebp
    return (p, (pe * cx - ebp * pr) / r, pr + pe * deta_dr,
            T, (Te * cx - ebp * Tr) / r, Tr + Te * deta_dr, OK + (CLAMPED if clamped else 0))


@njit(**NJIT)
def evaluate(rho, e, params):
    """(p, dp/drho|_e, dp/de|_rho, T, dT/drho|_e, dT/de|_rho, status) at (rho, e); status
    (:mod:`.layout`) OK (single phase) or DOME (equilibrium mixture), plus CLAMPED for a
    state outside the table evaluated at the nearest table state (clamp mode), or OUT
    (outside the table, error mode: nan) or NOT_A_STATE (nan). Writes nothing."""
    if not (rho > 0.0) or not math.isfinite(e) or not math.isfinite(rho):
        return NOT_A_STATE7  # nan, as from every EOS (counted inadmissible by the state kernel)
    clamp = params[H_OUT_MODE] == OUT_CLAMP
    x = math.log(rho)
    clamped = False
    if x < params[H_XMIN]:
        clamped = x < params[H_XMIN] - 1e-12
        x = params[H_XMIN]
    elif x > params[H_XMAX]:
        clamped = x > params[H_XMAX] + 1e-12
        x = params[H_XMAX]
    if clamped and not clamp:
        return NAN7
    r = math.exp(x)
    if x <= params[H_XC]:
        return eval_column(params, 0 if x <= params[H_XV0] else 1, x, r, e, clamped)
    eb, ebp = e_bot(params, x)
    rr = e - eb
    if rr > params[H_RC]:
        return eval_column(params, 2, x, r, e, clamped)
    if rr >= 0.0:
        if x >= x_sat(params, rr)[0]:
            return eval_liquid(params, x, r, e, rr, eb, ebp, clamped)
        return eval_dome(params, r, e, clamped)
    if x < params[H_XL0]:
        return eval_dome(params, r, e, clamped)
    if not clamp:  # colder than T_min
        return NAN7
    return eval_liquid(params, x, r, eb, 0.0, eb, ebp, True)


@njit(**NJIT)
def count(status, rho, e, counters):
    """Count one evaluation in ``counters`` (:data:`~.layout.COUNTERS`): a clamped state, or a
    state outside the table (the first one recorded)."""
    if status >= CLAMPED:
        counters[N_CLAMPED] += 1.0
    elif status == OUT:
        counters[N_OUT] += 1.0
        if counters[N_OUT] == 1.0:
            counters[OUT_RHO] = rho
            counters[OUT_E] = e


@njit(**NJIT)
def quantity(q, rho, which):
    """Quantity ``which`` (:data:`QUANTITIES` order) of the evaluation tuple q at rho."""
    if which == 0:
        return q[0]
    if which == 1:
        return q[1] + q[0] / (rho * rho) * q[2]
    if which == 2:
        return q[3]
    return q[2] / rho


#: what :func:`counted_map` computes: p [Pa], c^2 [m^2/s^2], T [K], Gamma [-]
QUANTITIES = ("pressure", "sound_speed2", "temperature", "gruneisen")


@njit(**NJIT)
def pressure_point(rho, e, params):
    return evaluate(rho, e, params)[0]


@njit(**NJIT)
def temperature_point(rho, e, params):
    return evaluate(rho, e, params)[3]


@njit(**NJIT)
def sound_speed2_point(rho, e, params):
    return quantity(evaluate(rho, e, params), rho, 1)


@njit(**NJIT)
def gruneisen_point(rho, e, params):
    return evaluate(rho, e, params)[2] / rho


@njit(**NJIT)
def counted_map(which, rho, e, params, counters, out):
    """out[k] = quantity ``which`` at (rho[k], e[k]), each evaluation counted."""
    for k in range(rho.size):
        q = evaluate(rho[k], e[k], params)
        count(q[6], rho[k], e[k], counters)
        out[k] = quantity(q, rho[k], which)


@njit(**NJIT)
def map_status(rho, e, params, out):
    """out[k] = 0 single phase, 1 two-phase, 2 outside the table (or not a state)."""
    for k in range(rho.size):
        out[k] = min(evaluate(rho[k], e[k], params)[6] % CLAMPED, OUT)


@njit(**NJIT)
def energy_range(rho, params):
    """Lowest and highest specific internal energy of the table at density rho (nan outside)."""
    x = math.log(rho)
    if not (params[H_XMIN] <= x <= params[H_XMAX]):
        return math.nan, math.nan
    if x <= params[H_XC]:
        b = 0 if x <= params[H_XV0] else 1
    else:
        b = 2
    _, _, _, lo, _, hi, _ = column_bounds(params, b, x)
    if b == 0:
        return lo, hi
    if x < params[H_XL0]:
        return mixture(params, 1.0 / rho, 0.0)[0], hi
    return e_bot(params, x)[0], hi


@njit(**NJIT)
def energy_point(rho, p, params):
    """e(rho, p): p increases with e at fixed density; safeguarded Newton (nan outside the table)."""
    if not (rho > 0.0) or not math.isfinite(p):
        return math.nan
    lo, hi = energy_range(rho, params)
    if not math.isfinite(lo):
        return math.nan
    f_lo = evaluate(rho, lo, params)[0] - p
    f_hi = evaluate(rho, hi, params)[0] - p
    e = math.nan
    if f_lo <= 0.0 <= f_hi:
        e = lo + (hi - lo) * (-f_lo) / (f_hi - f_lo) if f_hi > f_lo else lo
        for _ in range(200):
            q = evaluate(rho, e, params)
            e_new, lo, hi = newton_step(e, q[0] - p, q[2], lo, hi)
            tol = 1e-15 * max(abs(e), 1.0)
            if abs(e_new - e) <= tol or hi - lo <= tol:
                e = e_new
                break
            e = e_new
    return e


@njit(**NJIT)
def counted_state_kernel(rho, e, params, counters, p_out, c_out):
    """The EOS update of flat arrays (p, c, the number of inadmissible states), each evaluation counted."""
    n_bad = 0
    for k in range(rho.size):
        q = evaluate(rho[k], e[k], params)
        count(q[6], rho[k], e[k], counters)
        n_bad += store_state(k, rho[k], q[0], quantity(q, rho[k], 1), p_out, c_out)
    return n_bad


@njit(**NJIT)
def state_kernel(rho, e, params, p_out, c_out):
    """The EOS contract's whole-array kernel (nothing counted)."""
    return counted_state_kernel(rho, e, params, np.zeros(len(COUNTERS)), p_out, c_out)


@njit(**NJIT)
def state_from_pT_kernel(p, T, rho0, e0, params, rho_out, e_out):
    """(rho, e) of the table at (p, T): Newton on (ln rho, e) from the guesses (rho0, e0);
    converged when the step is at round-off level (then two more steps), else nan."""
    for k in range(p.size):
        x, e = math.log(rho0[k]), e0[k]
        extra = -1
        for _ in range(80):
            r = math.exp(x)
            q = evaluate(r, e, params)
            if q[6] % CLAMPED >= OUT:
                extra = -1
                break
            fp, fT = q[0] - p[k], q[3] - T[k]
            a11, a12, a21, a22 = q[1] * r, q[2], q[4] * r, q[5]
            det = a11 * a22 - a12 * a21
            if det == 0.0 or not math.isfinite(det):
                extra = -1
                break
            dx = (fp * a22 - a12 * fT) / det
            de = (a11 * fT - a21 * fp) / det
            x -= dx
            e -= de
            if extra >= 0:
                extra += 1
                if extra == 2:
                    break
            elif abs(dx) <= 1e-13 and abs(de) <= 1e-13 * max(abs(e), 1.0):
                extra = 0
        rho_out[k] = math.exp(x) if extra == 2 else math.nan
        e_out[k] = e if extra == 2 else math.nan
