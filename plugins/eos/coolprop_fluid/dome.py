"""The two-phase dome: the homogeneous equilibrium mixture below the saturation curve
(numba kernels on the saturation table; see the package docstring)."""

from __future__ import annotations

import math

from numba import njit

from shockmix.plugin import NJIT, newton_step

from .interpolation import cell, hermite, hermite1
from .layout import CLAMPED, DOME, H_NSAT, H_OFF_SAT, H_OUT_MODE, H_TC, H_TMIN, H_VC, NAN7, OUT, OUT_CLAMP, SAT, SAT_P, SAT_UL, SAT_UV, SAT_VL, SAT_VV

@njit(**NJIT)
def saturation(params, s):
    """Saturation curve at s in [0, 1]: p, v_l, v_v, u_l, u_v, each followed by its
    s-derivative (10 values)."""
    n = int(params[H_NSAT])
    h = 1.0 / (n - 1)
    k, t = cell(s / h, n)
    hb = hermite(t)
    k0 = int(params[H_OFF_SAT]) + SAT * k
    k1 = k0 + SAT
    p, p_s = hermite1(params, k0 + SAT_P, k1 + SAT_P, h, hb)
    vl, vl_s = hermite1(params, k0 + SAT_VL, k1 + SAT_VL, h, hb)
    vv, vv_s = hermite1(params, k0 + SAT_VV, k1 + SAT_VV, h, hb)
    ul, ul_s = hermite1(params, k0 + SAT_UL, k1 + SAT_UL, h, hb)
    uv, uv_s = hermite1(params, k0 + SAT_UV, k1 + SAT_UV, h, hb)
    return p, p_s, vl, vl_s, vv, vv_s, ul, ul_s, uv, uv_s


@njit(**NJIT)
def t_of_s(params, s):
    """Saturation temperature T(s) = T_c - (T_c - T_min) (1 - s)^2 and dT/ds."""
    span = params[H_TC] - params[H_TMIN]
    return params[H_TC] - span * (1.0 - s) * (1.0 - s), 2.0 * span * (1.0 - s)


@njit(**NJIT)
def mixture(params, v, s):
    """Equilibrium mixture at specific volume v on the isotherm T(s): e, de/ds|_v, p, dp/ds,
    Delta u / Delta v (= de/dv at fixed s)."""
    p, p_s, vl, vl_s, vv, vv_s, ul, ul_s, uv, uv_s = saturation(params, s)
    dv = vv - vl
    du = uv - ul
    x = (v - vl) / dv
    x_s = -(vl_s + x * (vv_s - vl_s)) / dv
    return ul + x * du, ul_s + x_s * du + x * (uv_s - ul_s), p, p_s, du / dv


@njit(**NJIT)
def mixture_in_cell(params, k0, k1, h, t, v):
    """e_mix and de_mix/dt (per unit local coordinate) in the saturation cell (k0, k1)."""
    hb = hermite(t)
    vl, vl_s = hermite1(params, k0 + SAT_VL, k1 + SAT_VL, h, hb)
    vv, vv_s = hermite1(params, k0 + SAT_VV, k1 + SAT_VV, h, hb)
    ul, ul_s = hermite1(params, k0 + SAT_UL, k1 + SAT_UL, h, hb)
    uv, uv_s = hermite1(params, k0 + SAT_UV, k1 + SAT_UV, h, hb)
    dv = vv - vl
    du = uv - ul
    x = (v - vl) / dv
    x_s = -(vl_s + x * (vv_s - vl_s)) / dv
    return ul + x * du, (ul_s + x_s * du + x * (uv_s - ul_s)) * h


@njit(**NJIT)
def dome_s(params, v, e):
    """Saturation coordinate s of the mixture (v, e); status OUT where e lies below the
    mixture at T_min. g(s) = e_mix(v, s) - e increases with s (c_v > 0) up to the exit
    s* of the isochore from the dome: one bisection over the saturation nodes (a node is
    "above" if g > 0 there or it lies beyond s*), then safeguarded Newton in the cell,
    bounded by s* where the cell holds it."""
    liquid = v < params[H_VC]
    n = int(params[H_NSAT])
    h = 1.0 / (n - 1)
    off = int(params[H_OFF_SAT])
    vl, vv, ul, uv = params[off + SAT_VL], params[off + SAT_VV], params[off + SAT_UL], params[off + SAT_UV]
    g_lo = ul + (v - vl) / (vv - vl) * (uv - ul) - e
    if g_lo > 0.0 or (vl > v if liquid else vv < v):
        return 0.0, OUT
    lo, hi = 0, n - 1  # node n - 1 is the critical point: beyond every exit
    g_hi = math.nan
    while hi - lo > 1:
        mid = (lo + hi) // 2
        k = off + SAT * mid
        vl, vv = params[k + SAT_VL], params[k + SAT_VV]
        if vl > v if liquid else vv < v:  # beyond the exit
            hi, g_hi = mid, math.nan
            continue
        ul, uv = params[k + SAT_UL], params[k + SAT_UV]
        g = ul + (v - vl) / (vv - vl) * (uv - ul) - e
        if g > 0.0:
            hi, g_hi = mid, g
        else:
            lo, g_lo = mid, g
    k0 = off + SAT * lo
    t_hi = 1.0
    if math.isnan(g_hi):  # the exit lies in this cell: Newton on v_sat(t) = v
        q = SAT_VL if liquid else SAT_VV
        sign = 1.0 if liquid else -1.0
        f0, f1 = sign * (params[k0 + q] - v), sign * (params[k0 + SAT + q] - v)
        t = -f0 / (f1 - f0) if f1 != f0 else 0.5
        for _ in range(8):
            val, der = hermite1(params, k0 + q, k0 + SAT + q, h, hermite(t))
            df = sign * der * h
            if not df > 0.0:
                break
            step = sign * (val - v) / df
            t = min(max(t - step, 0.0), 1.0)
            if abs(step) <= 1e-10:
                break
        t_hi = min(t, (1.0 - 1e-12 - lo * h) / h)
        g_top = mixture_in_cell(params, k0, k0 + SAT, h, t_hi, v)[0] - e
        if g_top <= 0.0:  # on the boundary, up to its interpolation
            return (lo + t_hi) * h, DOME
        g_hi = g_top
        t_guess = t_hi * (-g_lo) / (g_top - g_lo)
    else:
        t_guess = -g_lo / (g_hi - g_lo)
    a, b = 0.0, t_hi
    t = t_guess
    for _ in range(60):
        g, dg = mixture_in_cell(params, k0, k0 + SAT, h, t, v)
        t_new, a, b = newton_step(t, g - e, dg, a, b)
        if abs(t_new - t) <= 1e-10:  # Newton converges quadratically: t_new is at round-off
            t = t_new
            break
        t = t_new
    return (lo + t) * h, DOME


@njit(**NJIT)
def eval_dome(params, r, e, clamped):
    """The evaluation tuple (see :func:`~.kernels.evaluate`) of the mixture at (r, e); a state
    below the mixture at T_min is OUT (error mode) or clamped onto it (``clamped`` tells
    whether the density already was)."""
    v = 1.0 / r
    s, st = dome_s(params, v, e)
    if st == OUT:
        if params[H_OUT_MODE] != OUT_CLAMP:
            return NAN7
        clamped = True
    m_e, m_es, p, p_s, dudv = mixture(params, v, s)
    T, T_s = t_of_s(params, s)
    # d/de|_v = (d/ds) / e_s ;  d/drho|_e = v^2 (d/ds) (de/dv|_s) / e_s
    return p, p_s * v * v * dudv / m_es, p_s / m_es, T, T_s * v * v * dudv / m_es, T_s / m_es, DOME + (CLAMPED if clamped else 0)
