"""Closure rule ``energy_redistribution`` (the seed paper's averaging: "volumes fixed,
energies redistributed until the pressures agree").

The phase volumes are those of the transport (``v_a = v0_a``, normalised so that
``sum Y_a v_a = v``); the phase energies are ``e_a = e(rho_a, p)`` (the EOS inverse
``energy_point``) at the one pressure ``p`` that closes the cell's energy,

    F(p) = sum_a Y_a e(rho_a, p) - e = 0,   F'(p) = sum_a Y_a / (rho_a Gamma_a) > 0,

a scalar root found by Newton's method safeguarded by bisection (:func:`shockmix.kernels.mixture.bisection_point`) on the bracket
``[min_a p_a(rho_a, e), max_a p_a(rho_a, e)]`` (``F <= 0`` at the lower end, ``>= 0`` at the
upper one, because ``e(rho, p)`` increases with ``p`` when Gamma > 0), to
``|F| <= tol |p| / max(rho_a Gamma_a)`` (closing the energy exactly then moves no phase
pressure by more than ``tol |p|``). A trial pressure at
which some phase is not admissible (c^2 <= 0 or a non-finite value) is treated as too low
(it raises the lower end of the bracket). Energy is conserved by construction: the cell's
``e`` is the constraint; the residual ``|sum Y e_a - e| / max|e|`` is reported.

Memory: the rule needs only the transported phase volumes (``phi_m = alpha_m / rho``).
Because the volumes never relax, a mixture of very different compressibilities (water and
air) responds with the isostrain (Voigt-like) stiffness
``rho c^2 = sum(alpha_a rho_a c_a^2 / Gamma_a) / sum(alpha_a / Gamma_a)``, not Wood's.
"""

from __future__ import annotations

import math
from numba import njit

from shockmix.plugin import CONVERGED, FAILED, KERNEL, UNCONVERGED, bisection_point, closure_rule, hookimpl, safeguarded

SHOCKMIX_API = "1"


EPS = 2.220446049250313e-16


def make_solve(P, C2, EN, G, T):
    """The cell solver (the closure contract of :mod:`shockmix.mixture`) bound to the material
    dispatchers."""

    @njit(**KERNEL)
    def solve(prms, n, mat, Y, v0, e0, v, e, settings, v_out, e_out):
        tol = settings[0]
        max_iter = int(settings[1])
        lo = math.inf
        hi = -math.inf
        p = 0.0
        for a in range(n):
            v_out[a] = v0[a]
            r = 1.0 / v0[a]
            pe = P(mat[a], r, e, prms)
            if math.isfinite(pe):
                lo = min(lo, pe)
                hi = max(hi, pe)
            p += Y[a] * v0[a] / v * P(mat[a], r, e0[a], prms)  # volume-weighted predictor pressure
        if not lo <= hi:
            for a in range(n):
                e_out[a] = e0[a]
            return math.nan, 0, FAILED
        if not lo < p < hi:
            p = bisection_point(lo, hi)
        for it in range(1, max_iter + 1):
            F = -e
            dF = 0.0
            scale = abs(e)
            stiff = 0.0
            ok = True
            for a in range(n):
                r = 1.0 / v0[a]
                ea = EN(mat[a], r, p, prms)
                g = G(mat[a], r, ea, prms)
                c2 = C2(mat[a], r, ea, prms)
                e_out[a] = ea
                if not (math.isfinite(ea) and c2 > 0.0 and g > 0.0):
                    ok = False
                F += Y[a] * ea
                dF += Y[a] * v0[a] / g
                scale = max(scale, abs(ea))
                stiff = max(stiff, g / v0[a])
            # closing the energy exactly shifts every e_a by -F: phase pressures then move by
            # rho_a Gamma_a |F|, which must stay below tol |p|
            if ok and abs(F) <= max(tol * min(scale, abs(p) / stiff), 4.0 * EPS * scale):
                return p, it, CONVERGED
            if not ok or F < 0.0:
                lo = p
            else:
                hi = p
            if hi - lo <= 4.0 * EPS * max(abs(lo), abs(hi)):
                return p, it, CONVERGED if ok else FAILED
            p = safeguarded(p - F / dF if ok else math.nan, lo, hi)
        for a in range(n):
            e_out[a] = EN(mat[a], 1.0 / v0[a], p, prms)
        return p, max_iter, UNCONVERGED

    return solve


@hookimpl
def shockmix_closures():
    yield closure_rule(
        "energy_redistribution", make_solve, "volumes fixed, energies redistributed until the pressures agree (the seed paper's rule)",
        "Volumes fixed by the transport; energies redistributed until the phase pressures agree.",
    )
