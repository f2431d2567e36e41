"""Closure rule ``pressure_temperature``: mechanical and thermal equilibrium, one pressure
``p`` and one temperature ``T`` for all constituents of a cell:

    p_a(1/v_a, e_a) = p,   T_a(1/v_a, e_a) = T,   sum Y_a v_a = v,   sum Y_a e_a = e.

Newton's method on all ``2 n + 2`` unknowns with its arrow structure: per phase the 2x2
Jacobian ``J_a = d(p_a, T_a)/d(v_a, e_a)`` (``dp/dv|_e = -rho^2 c^2 + rho p Gamma``,
``dp/de|_v = rho Gamma`` from the EOS kernels; the temperature derivatives by central
differences, since the EOS contract has no temperature derivative) is eliminated, leaving a
2x2 system for ``(dp, dT)``::

    (sum Y_a J_a^-1) (dp, dT) = sum Y_a J_a^-1 r_a - (r_v, r_e),
    (dv_a, de_a) = J_a^-1 ((dp, dT) - r_a).

The two linear constraints (volume, energy) hold after every (damped) step, so the cell's
energy is conserved to round-off. The start is the ``pressure_relaxation`` equilibrium;
steps are halved (up to 40 times) until every phase is admissible (v > 0, c^2 > 0,
finite T > 0) and the largest scaled residual decreases. Converged when that residual is
below ``tolerance`` or its round-off floor (``16 eps max(rho_a c_a^2)`` relative to the
pressure scale: a stiff phase's pressure is not computable more precisely). When Newton
stalls or does not converge within ``max_iterations`` the cell counts as unconverged and
keeps the Newton state if its residual is below 1e-10, else the pressure-relaxation
state (pressure equilibrium holds; the temperatures differ).

Needs every material's temperature (``cv`` for ideal and stiffened gas).
"""

from __future__ import annotations

import math
import numpy as np
from numba import njit

from shockmix.plugin import CONVERGED, FAILED, KERNEL, UNCONVERGED, closure_rule, hookimpl, relaxation_kernels

SHOCKMIX_API = "1"


#: relative step of the central differences of the temperature
FD_STEP = 1e-6


EPS = 2.220446049250313e-16
#: the Newton state is kept (as unconverged) instead of the fallback when its merit is below this
KEEP = 1e-10


def make_solve(P, C2, EN, G, T, S):
    """The cell solver (the closure contract of :mod:`shockmix.mixture`) bound to the material
    dispatchers; it starts from the pressure-relaxation solver bound to the same ones."""
    relax = relaxation_kernels(P, C2, G, S)

    @njit(**KERNEL)
    def _merit(prms, n, mat, Y, vv, ee, v, e, p, Tm, out_p, out_t, out_c2):
        """(largest scaled residual, its round-off floor) at (vv, ee, p, Tm) (inf where a phase is
        not admissible); fills the phase pressures, temperatures and c^2. The floor is the
        round-off of the stiffest phase pressure, ~16 eps rho_a c_a^2, relative to the scale."""
        pscale = abs(p)
        kmax = 0.0
        for a in range(n):
            r = 1.0 / vv[a]
            out_p[a] = P(mat[a], r, ee[a], prms)
            out_t[a] = T(mat[a], r, ee[a], prms)
            out_c2[a] = C2(mat[a], r, ee[a], prms)
            if not (vv[a] > 0.0 and out_c2[a] > 0.0 and math.isfinite(out_p[a]) and out_t[a] > 0.0 and math.isfinite(out_t[a])):
                return math.inf, 0.0
            pscale = max(pscale, 1e-6 * r * out_c2[a])
            kmax = max(kmax, r * out_c2[a])
        rv = -v
        re = -e
        escale = abs(e)
        worst = 0.0
        for a in range(n):
            rv += Y[a] * vv[a]
            re += Y[a] * ee[a]
            escale = max(escale, abs(ee[a]))
            worst = max(worst, abs(out_p[a] - p) / pscale, abs(out_t[a] - Tm) / Tm)
        return max(worst, abs(rv) / v, abs(re) / escale), 16.0 * EPS * kmax / pscale


    @njit(**KERNEL)
    def solve(prms, n, mat, Y, v0, e0, v, e, settings, v_out, e_out):
        tol = settings[0]
        max_iter = int(settings[1])
        p, its, status = relax(prms, n, mat, Y, v0, e0, v, e, tol, max_iter, v_out, e_out)
        if status == FAILED:
            return p, its, status
        p_relaxed = p
        vv = np.empty(n)
        ee = np.empty(n)
        vt = np.empty(n)
        et = np.empty(n)
        pa = np.empty(n)
        ta = np.empty(n)
        c2 = np.empty(n)
        ji = np.empty((n, 4))
        Tm = 0.0
        for a in range(n):
            vv[a] = v_out[a]
            ee[a] = e_out[a]
            Tm += Y[a] * T(mat[a], 1.0 / vv[a], ee[a], prms)
        merit, floor = _merit(prms, n, mat, Y, vv, ee, v, e, p, Tm, pa, ta, c2)
        for it in range(1, max_iter + 1):
            if merit <= max(tol, floor):
                for a in range(n):
                    v_out[a] = vv[a]
                    e_out[a] = ee[a]
                return p, its + it, CONVERGED
            if not math.isfinite(merit):
                break
            a11 = a12 = a21 = a22 = 0.0
            b1 = b2 = 0.0
            rv = -v
            re = -e
            singular = False
            for a in range(n):
                r = 1.0 / vv[a]
                g = G(mat[a], r, ee[a], prms)
                pv = -r * r * c2[a] + r * pa[a] * g
                pe = r * g
                hv = FD_STEP * vv[a]
                he = FD_STEP * (abs(ee[a]) + c2[a])
                tv = (T(mat[a], 1.0 / (vv[a] + hv), ee[a], prms) - T(mat[a], 1.0 / (vv[a] - hv), ee[a], prms)) / (2.0 * hv)
                te = (T(mat[a], r, ee[a] + he, prms) - T(mat[a], r, ee[a] - he, prms)) / (2.0 * he)
                det = pv * te - pe * tv
                if not (det != 0.0 and math.isfinite(det)):
                    singular = True
                    break
                # J^-1 = [[te, -pe], [-tv, pv]] / det
                i11, i12, i21, i22 = te / det, -pe / det, -tv / det, pv / det
                ji[a, 0], ji[a, 1], ji[a, 2], ji[a, 3] = i11, i12, i21, i22
                r1, r2 = pa[a] - p, ta[a] - Tm
                a11 += Y[a] * i11
                a12 += Y[a] * i12
                a21 += Y[a] * i21
                a22 += Y[a] * i22
                b1 += Y[a] * (i11 * r1 + i12 * r2)
                b2 += Y[a] * (i21 * r1 + i22 * r2)
                rv += Y[a] * vv[a]
                re += Y[a] * ee[a]
            if singular:
                break
            b1 -= rv
            b2 -= re
            det = a11 * a22 - a12 * a21
            if not (det != 0.0 and math.isfinite(det)):
                break
            dp = (a22 * b1 - a12 * b2) / det
            dT = (a11 * b2 - a21 * b1) / det
            lam = 1.0
            accepted = False
            for _ in range(40):
                for a in range(n):
                    r1, r2 = dp - (pa[a] - p), dT - (ta[a] - Tm)
                    vt[a] = vv[a] + lam * (ji[a, 0] * r1 + ji[a, 1] * r2)
                    et[a] = ee[a] + lam * (ji[a, 2] * r1 + ji[a, 3] * r2)
                p_t = p + lam * dp
                T_t = Tm + lam * dT
                if T_t > 0.0:
                    m_t, f_t = _merit(prms, n, mat, Y, vt, et, v, e, p_t, T_t, pa, ta, c2)
                    if m_t < merit:
                        accepted = True
                        break
                lam *= 0.5
            if not accepted:
                break
            for a in range(n):
                vv[a] = vt[a]
                ee[a] = et[a]
            p, Tm, merit, floor = p_t, T_t, m_t, f_t
        if merit <= KEEP:  # stalled short of the tolerance, but well inside the pressure bound
            for a in range(n):
                v_out[a] = vv[a]
                e_out[a] = ee[a]
            return p, its + max_iter, UNCONVERGED
        # fallback: the pressure-relaxation state, still in v_out, e_out
        return p_relaxed, its + max_iter, UNCONVERGED

    return solve


@hookimpl
def shockmix_closures():
    yield closure_rule(
        "pressure_temperature", make_solve, "pressure and temperature equilibrium",
        "One pressure and one temperature for all constituents (needs cv of every material).", needs_temperature=True,
    )
