"""The pressure-relaxation equilibrium of a mixed cell, the solver of the
``pressure_relaxation`` closure rule and the start of ``pressure_temperature``:

    e_a - e0_a = -p (v_a - v0_a),     p_a(1/v_a, e_a) = p,     sum_a Y_a v_a = v,

by Newton's method on all unknowns and, where it fails, the bracketed solve (see
:func:`relaxation_kernels` and ``docs/numerics.md``). Public to plugins through
:mod:`shockmix.plugin`.
"""

import math

import numpy as np
from numba import njit

from .mixture import CONVERGED, UNCONVERGED, bisection_point
from .options import INLINE, INLINE_KERNEL, KERNEL

EPS = 2.220446049250313e-16
#: tolerance and iteration limit of the per-phase volume solve
INNER_TOL = 8.0 * EPS
INNER_MAX = 100


@njit(nogil=True, error_model="numpy")
def _next(p, p_newton, lo, hi, scale):
    """The next trial pressure: Newton's iterate inside the bracket, else its bisection point;
    while an end is still open (infinite), a step of twice the distance so far outward."""
    if lo < p_newton < hi:
        return p_newton
    if hi == math.inf:
        return p + max(abs(p), scale)
    if lo == -math.inf:
        return p - max(abs(p), scale)
    return bisection_point(lo, hi)


@njit(**INLINE)
def _volume_closed(F, v, p, kmax, tol):
    """True where the volume constraint's residual ``F = sum Y_a v_a - v`` is small enough that
    closing it exactly (every v_a scaled by 1 - F/v) moves the stiffest phase's pressure, by
    about ``kmax |F| / v``, less than ``tol |p|`` (or F is at round-off)."""
    return abs(F) <= v * max(tol * min(1.0, abs(p) / kmax), 4.0 * EPS)


#: iterations of the direct Newton solve before the bracketed solve takes over
NEWTON_MAX = 12
#: step halvings of the direct Newton solve when an iterate leaves the admissible states
NEWTON_HALVINGS = 4
#: bound of the phase-pressure curvature along the step, |d^2 p_a / dv_a^2| v_a / (2 |dp_a / dv_a|)
#: = (1 + K') / 2 on an isentrope whose bulk modulus K grows as K' p: 4 covers K' <= 7 (metals
#: 4-6, carbon 3.8-3.9, gases gamma + 1 <= 2.7); a step this bounds to a quarter of the
#: tolerance ends the Newton solve without a further evaluation
CURVATURE = 4.0


def state_dispatcher(P, C2, G, S=None):
    """``S(m, rho, e, prms) -> (p, c^2, Gamma)``: the engine's fused dispatcher where a factory
    receives one (``S``), else the three dispatchers in turn (for callers that bind only those)."""
    if S is not None:
        return S

    @njit(**KERNEL)
    def state(m, r, e, prms):
        return P(m, r, e, prms), C2(m, r, e, prms), G(m, r, e, prms)

    return state


def phase_volume_kernel(S):
    """``phase_volume(prms, m, v0, e0, p) -> (v, iterations, ok)`` bound to the fused material
    dispatcher ``S`` (p, c^2, Gamma): the volume of a phase of material ``m`` relaxed from
    ``(v0, e0)`` to the pressure ``p`` with the work ``-p dv`` (``ok`` False where the
    phase has no admissible state at ``p``, e.g. a gas at ``p <= 0``)."""

    @njit(**KERNEL)
    def _h(prms, m, v, v0, e0, p):
        """(h, dh/dv, admissible) of the per-phase equation at volume v."""
        r = 1.0 / v
        ea = e0 - p * (v - v0)
        pa, c2, _ = S(m, r, ea, prms)
        if not (v > 0.0 and math.isfinite(pa) and c2 > 0.0 and math.isfinite(c2)):
            return -math.inf, 0.0, False
        return pa - p, -r * r * c2, True


    @njit(**KERNEL)
    def phase_volume(prms, m, v0, e0, p):
        """Volume of a phase relaxed from (v0, e0) to pressure p with work -p dv; returns
        (v, iterations, ok)."""
        h, dh, ok = _h(prms, m, v0, v0, e0, p)
        if h == 0.0:
            return v0, 0, True
        its = 0
        if ok and h > 0.0:  # the phase expands: bracket [v0, b] by doubling
            a, b = v0, 2.0 * v0
            found = False
            for _ in range(200):
                its += 1
                hb, dhb, okb = _h(prms, m, b, v0, e0, p)
                if hb <= 0.0:
                    found = True
                    break
                a = b
                b *= 2.0
            if not found:
                return b, its, False
        else:  # compresses: root in (0, v0)
            a, b = 0.0, v0
        v = v0 if ok else 0.5 * (a + b)
        if not ok:
            h, dh, ok = _h(prms, m, v, v0, e0, p)
        for _ in range(INNER_MAX):
            its += 1
            if ok and h > 0.0:
                a = v
            else:
                b = v
            v_new = v - h / dh if ok and dh < 0.0 else math.nan
            if not a < v_new < b:
                v_new = 0.5 * (a + b)
            if abs(v_new - v) <= INNER_TOL * v_new or b - a <= INNER_TOL * b:
                hn, dhn, okn = _h(prms, m, v_new, v0, e0, p)
                return v_new, its, okn
            v = v_new
            h, dh, ok = _h(prms, m, v, v0, e0, p)
            if ok and h == 0.0:
                return v, its, True
        return v, its, False

    return phase_volume


def relaxation_kernels(P, C2, G, S=None):
    """The pressure-relaxation solver bound to the material dispatchers (pressure, c^2,
    Grueneisen, and the fused ``S`` where the caller has it: :func:`state_dispatcher`):
    ``relax(prms, n, mat, Y, v0, e0, v, e, tol, max_iter, v_out, e_out) -> (p, iterations,
    status)`` (see the module docstring), with its parts."""
    S = state_dispatcher(P, C2, G, S)
    phase_volume = phase_volume_kernel(S)

    @njit(**INLINE_KERNEL)
    def relax_newton(prms, n, mat, Y, v0, e0, v, tol, max_iter, v_out, e_out):
        """Newton's method on all ``n + 1`` unknowns ``(v_a, p)`` at once: per phase
        ``f_a = p_a(1/v_a, e0_a - p (v_a - v0_a)) - p`` with ``df_a/dv_a = A_a = -rho_a^2 c_a^2 +
        rho_a Gamma_a (p_a - p)`` and ``df_a/dp = B_a = -rho_a Gamma_a (v_a - v0_a) - 1``; the volume
        constraint is linear, so eliminating the ``dv_a`` leaves one equation for ``dp``:

            dp = (sum Y_a v_a - v - sum Y_a f_a / A_a) / sum Y_a B_a / A_a,   dv_a = -(f_a + B_a dp) / A_a.

        One evaluation of p, c^2 and Gamma per phase and iteration (quadratic convergence from the
        predictor; a cell already in equilibrium costs one). Converged when the phase pressures
        agree to ``tol/4`` of ``max(|p|, 1e-6 max rho_a c_a^2)`` or to their round-off
        ``16 eps max rho_a c_a^2``, and the volume constraint holds as in :func:`relax_bracketed`;
        or, after a full step, when the step's second-order remainder bounds the phase pressures'
        spread by a quarter of that (:data:`CURVATURE`): the iterate is then not evaluated again
        (the caller evaluates the phases' final states). Steps are halved while they leave the
        admissible volumes; at most ``min(NEWTON_MAX, max_iter)`` iterations (evaluations).
        Returns (p, iterations, converged); on False the bracketed solve takes over."""
        # f_a / A_a, B_a / A_a; the predictor's p_a, c_a^2, Gamma_a (the first iteration's), where
        # each iteration then keeps A_a and rho_a Gamma_a
        work = np.empty(5 * n)
        p = 0.0
        for a in range(n):
            v_out[a] = v0[a]
            e_out[a] = e0[a]
            pa, c2, g = S(mat[a], 1.0 / v0[a], e0[a], prms)
            work[2 * n + a] = pa
            work[3 * n + a] = c2
            work[4 * n + a] = g
            p += Y[a] * v0[a] / v * pa
        if not math.isfinite(p):
            return p, 0, False
        for it in range(1, min(NEWTON_MAX, max_iter) + 1):
            F = -v
            num = 0.0
            den = 0.0
            pmax = -math.inf
            pmin = math.inf
            kmax = 0.0
            for a in range(n):
                r = 1.0 / v_out[a]
                if it == 1:
                    pa, c2, g = work[2 * n + a], work[3 * n + a], work[4 * n + a]
                else:
                    pa, c2, g = S(mat[a], r, e_out[a], prms)
                A = -r * r * c2 + r * g * (pa - p)
                if not (math.isfinite(pa) and c2 > 0.0 and math.isfinite(g) and A < 0.0):
                    return p, it, False
                work[a] = (pa - p) / A
                work[n + a] = (-r * g * (v_out[a] - v0[a]) - 1.0) / A
                work[2 * n + a] = A
                work[3 * n + a] = r * g
                F += Y[a] * v_out[a]
                num += Y[a] * work[a]
                den += Y[a] * work[n + a]
                pmax = max(pmax, pa)
                pmin = min(pmin, pa)
                kmax = max(kmax, r * c2)
            # the phase pressures agree to the tolerance or to their round-off (~eps rho_a c_a^2)
            agree = max(0.25 * tol * max(abs(p), 1e-6 * kmax), 16.0 * EPS * kmax)
            if pmax - pmin <= agree and _volume_closed(F, v, p, kmax, tol):
                return p, it, True
            if not den > 0.0:
                return p, it, False
            dp = (F - num) / den
            lam = 1.0
            for _ in range(NEWTON_HALVINGS + 1):
                ok = True
                for a in range(n):
                    if not v_out[a] - lam * (work[a] + work[n + a] * dp) > 0.0:
                        ok = False
                if ok:
                    break
                lam *= 0.5
            if not ok:
                return p, it, False
            p += lam * dp
            F = -v
            remainder = 0.0
            for a in range(n):
                dv = lam * (work[a] + work[n + a] * dp)
                v_out[a] -= dv
                e_out[a] = e0[a] - p * (v_out[a] - v0[a])
                F += Y[a] * v_out[a]
                # |f_a| after the step: 1/2 f_vv dv^2 + f_vp dv dp
                remainder = max(remainder, CURVATURE * abs(work[2 * n + a] * dv) * abs(dv) / v_out[a] + abs(work[3 * n + a] * dp * dv))
            if lam == 1.0 and 2.0 * remainder <= 0.25 * agree and _volume_closed(F, v, p, kmax, tol):
                return p, it, True
        return p, min(NEWTON_MAX, max_iter), False


    @njit(**INLINE_KERNEL)
    def relax(prms, n, mat, Y, v0, e0, v, e, tol, max_iter, v_out, e_out):
        """The pressure-relaxation equilibrium: :func:`relax_newton`, and where it does not
        converge :func:`relax_bracketed`; (p, iterations of both, status)."""
        p, its, ok = relax_newton(prms, n, mat, Y, v0, e0, v, tol, max_iter, v_out, e_out)
        if ok:
            return p, its, CONVERGED
        p, its2, status = relax_bracketed(prms, n, mat, Y, v0, e0, v, e, tol, max_iter, v_out, e_out)
        return p, its + its2, status


    @njit(**KERNEL)
    def relax_bracketed(prms, n, mat, Y, v0, e0, v, e, tol, max_iter, v_out, e_out):
        """The pressure-relaxation equilibrium (see the module docstring): (p, iterations, status).

        The outer bracket is ``[min p_a0, max p_a0]`` when every predictor phase is admissible;
        otherwise it starts open and is found by outward steps. A trial pressure at which some
        phase has no admissible volume counts as too low. Newton's step is taken on the mixture
        density ``1 / sum Y_a v_a(p)`` (nearly linear in p when a gas phase dominates, where
        ``F ~ 1/p`` would make Newton on F creep by doublings): ``dp = -(F / F') (v + F) / v``."""
        lo = math.inf
        hi = -math.inf
        p = 0.0
        admissible = True
        for a in range(n):
            v_out[a] = v0[a]
            e_out[a] = e0[a]
            pa, c2, _ = S(mat[a], 1.0 / v0[a], e0[a], prms)
            if math.isfinite(pa) and c2 > 0.0:
                lo = min(lo, pa)
                hi = max(hi, pa)
                p += Y[a] * v0[a] / v * pa
            else:
                admissible = False
        if not lo <= hi:
            lo, hi, p = 0.0, 0.0, 0.0
        elif admissible and hi - lo <= 4.0 * EPS * max(abs(lo), abs(hi)):
            return 0.5 * (lo + hi), 0, CONVERGED
        scale = max(abs(lo), abs(hi), abs(e) / v * 1e-3, 1.0)
        if not admissible:
            lo, hi = -math.inf, math.inf
        elif not lo < p < hi:
            p = bisection_point(lo, hi)
        its = 0
        for it in range(1, max_iter + 1):
            F = -v
            dF = 0.0
            ok = True
            kmax = 0.0
            for a in range(n):
                va, k, oka = phase_volume(prms, mat[a], v0[a], e0[a], p)
                its += k
                v_out[a] = va
                ea = e0[a] - p * (va - v0[a])
                e_out[a] = ea
                r = 1.0 / va
                _, c2, g = S(mat[a], r, ea, prms)
                ok = ok and oka
                F += Y[a] * va
                dF -= Y[a] * (1.0 + g * (va - v0[a]) * r) * va * va / c2
                kmax = max(kmax, r * c2)
            if ok and _volume_closed(F, v, p, kmax, tol):
                return p, it, CONVERGED
            if not ok or F > 0.0:
                lo = p
            else:
                hi = p
            if hi - lo <= 4.0 * EPS * max(abs(lo), abs(hi)):
                return p, it, CONVERGED if ok else UNCONVERGED
            p_newton = p - F / dF * (v + F) / v if (ok and dF < 0.0) else math.nan
            p = _next(p, p_newton, lo, hi, scale)
        return p, max_iter, UNCONVERGED

    return relax
