"""Closure rule ``pressure_relaxation`` (default): the phase volumes relax to one pressure
``p`` with ``p dV`` work exchanged between the constituents,

    e_a - e0_a = -p (v_a - v0_a),     p_a(1/v_a, e_a) = p,     sum_a Y_a v_a = v.

Energy: ``sum Y_a (e_a - e0_a) = -p (sum Y_a v_a - sum Y_a v0_a) = -p (v - v) = 0`` (in volume
fractions ``alpha_a = Y_a v_a / v``: the work sums to ``-p v (sum alpha - sum alpha0)``, which
vanishes exactly when the volume fractions sum to 1 before and after). The reported
residual is therefore ``|p| |sum Y v_a - v|`` relative to ``max|e|``, i.e. the solver's
tolerance.

Solution: for a trial ``p`` each phase's volume ``v_a(p)`` is the root of
``h(v) = p_a(1/v, e0_a - p (v - v0_a)) - p`` (``dh/dv = -rho^2 c^2 < 0``: the local isentrope),
by Newton's method safeguarded by bisection on a bracket (``(0, v0]`` when the phase must be
compressed; ``[v0, 2^k v0]`` by doubling when it expands; an inadmissible state counts as
``h < 0``). The outer equation ``F(p) = sum Y_a v_a(p) - v = 0`` (to ``|F|/v <= tol |p| / max(rho_a c_a^2)``,
so that closing the volume exactly moves no phase pressure by more than ``tol |p|``) is
solved the same way on
the bracket ``[min p_a0, max p_a0]`` of the predictor pressures (``F >= 0`` at the lower end,
where every phase expands, ``<= 0`` at the upper; found by outward steps when a predictor
phase is not admissible), with Newton's step taken on the mixture density (``F ~ 1/p`` near
vacuum would make Newton on F creep) and
``dv_a/dp = -(1 + Gamma_a (v_a - v0_a)/v_a) v_a^2 / c_a^2`` (bisection where that is >= 0).

Memory: the transported phase volumes (``phi_m = alpha_m / rho``) and energies
(``q_m = Y_m e_m``): the predictor state ``(v0_a, e0_a)``, with the cell's energy change since
the last equilibrium given to the phases in proportion to their volumes.
"""

from __future__ import annotations

from numba import njit

from shockmix.plugin import INLINE_KERNEL, closure_rule, hookimpl, relaxation_kernels

SHOCKMIX_API = "1"


def make_solve(P, C2, EN, G, T, S):
    """The closure rule's cell solver (the contract of :mod:`shockmix.mixture`)."""
    relax = relaxation_kernels(P, C2, G, S)

    @njit(**INLINE_KERNEL)
    def solve(prms, n, mat, Y, v0, e0, v, e, settings, v_out, e_out):
        return relax(prms, n, mat, Y, v0, e0, v, e, settings[0], int(settings[1]), v_out, e_out)

    return solve


@hookimpl
def shockmix_closures():
    yield closure_rule(
        "pressure_relaxation", make_solve, "volumes relax to one pressure with p dV work exchange",
        "Phase volumes relax to one pressure; each phase's energy changes by -p dV.",
    )
