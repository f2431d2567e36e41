"""Tension in mixed cells: spall of materials with a spall strength and the *void*
constituent it opens (``docs/numerics.md``, "Tension, spall and the void").

A scene whose materials give a ``spall_strength`` sigma_m [Pa] carries one more constituent
slot, the void: no mass (``Y = 0``), no energy (``q = 0``), a volume per unit mixture mass
``phi_void = alpha_void / rho`` transported with the carrier like every ``phi``. In the
averaging stage of a cell whose active constituents are ``a`` (normalised mass fractions
``Y_a``, predictor states ``(v0_a, e0_a)``, specific volume ``v`` of the active part):

* **Opening (spall).** With no void, the closure rule solves the equilibrium as before; if
  its pressure is below ``-sigma`` (``sigma = min_a sigma_a`` over the active constituents
  that have one) or it finds no admissible equilibrium, and the constituents relaxed to
  ``p = 0`` fill less than the cell (``V0 = sum_a Y_a v_a(0) < v``: the cell is in
  tension), the void opens: every constituent takes its zero-pressure state
  ``p_a(1/v_a, e0_a) = 0`` (relaxed with the work ``-p dv = 0``, so ``e_a = e0_a``) and the
  void the rest, ``phi_void = (v - V0) Y_active``.
* **An open void** carries no tension (the material there has failed): the transport's strain
  is shared by the void and the constituents alike (isostrain), then the constituents take
  their zero-pressure states whenever they fit, ``V0 < v + phi_void / Y_active``, and the
  void the rest (it grows or shrinks with the cell); otherwise it **closes**: the
  constituents take its volume back and the closure rule solves their equilibrium in the
  whole cell. The solve starts from their predictor volumes strained alike where they are
  too large at p = 0. Where one has no zero-pressure state (a gas, or a phase hot enough to
  behave as one), it starts from the others' zero-pressure volumes, with that one expanded
  into the rest (strained alike instead, the solids took the gas's share too: a copper cell
  at -88 GPa with no equilibrium near it). A closed cell must reach
  ``-sigma`` again to reopen. The void is transported by the donor-cell mass fluxes like
  every ``phi``: where it reaches a neighbour in tension, that neighbour fails too (damage
  spreads at the rate of the scheme's numerical diffusion).

* **Gas traces.** A gas (an EOS with ``holds_tension = False``: ideal gas, JWL products)
  cannot follow into tension: in equilibrium with it the cell's pressure stays positive and
  the gas expands without bound. Where it is a trace of numerical diffusion (below
  ``Y_FALLBACK`` of the cell's mass) in a cell with a spall strength whose other
  constituents are in tension (one predictor pressure below 0, or an open void), the cell is
  solved with the constituents below ``Y_FALLBACK`` as traces (the averaging stage's second
  attempt): they keep their transported volume and energy, and the solid keeps its tensile
  strength instead of cavitating into the trace. A gas above ``Y_FALLBACK`` takes part as
  before: it keeps the cell out of tension (the void does not open while it is active) and
  fills an open void, which then closes.

Energy: ``sum_a Y_a (e_a - e0_a) = 0`` at ``p = 0``; the void holds none; mass is untouched.
"""

import math

from numba import njit

from .mixture import CONVERGED, FAILED, VOID_CLOSED, VOID_KEPT, VOID_NONE, VOID_OPENED, VOID_RETRY, Y_FALLBACK
from .options import INLINE_KERNEL, KERNEL
from .relaxation import phase_volume_kernel


def tension_kernels(P, S, solve):
    """``void_step`` bound to the material dispatchers and the closure rule's cell solver
    ``solve`` (the contract of :mod:`shockmix.mixture`)::

        void_step(prms, n, mat, Y, v0, e0, v, e, yact, phi_void, vsum, spall, may_retry, settings, v_out, e_out)
            -> (p, iterations, status, v_active, phi_void, event)

    for one cell (the arguments of ``solve`` plus ``yact``, the active constituents' share
    of the cell's mass, ``phi_void`` its transported void volume per unit mixture mass
    [m^3/kg], ``vsum`` the active part's transported specific volume (the predictor ``v0``
    is that strained to ``v``) and ``spall``, the scene's spall table: ``spall[1 + m]`` the
    spall strength of slot m [Pa], inf where it has none, ``spall[1 + M + m]`` 0 for a gas).
    In a voided cell the transport's strain is shared by the void and the constituents alike
    (isostrain), not given to the constituents alone. ``VOID_RETRY`` (nothing solved; only
    when ``may_retry``) asks for the averaging stage's second attempt, with the gas traces as
    traces. Returns the solve's result, the specific volume of the active
    part after the step (``v`` less the void, or ``v`` plus the closed void) and the new
    ``phi_void``; ``event`` is one of the ``VOID_*`` codes of :mod:`.mixture`."""
    phase_volume = phase_volume_kernel(S)

    @njit(**KERNEL)
    def strength(n, mat, spall):
        """The cell's spall strength [Pa]: the least of its active constituents' (inf: none)."""
        sigma = math.inf
        for a in range(n):
            sigma = min(sigma, spall[1 + mat[a]])
        return sigma

    @njit(**KERNEL)
    def zero_pressure(prms, n, mat, Y, v0, e0, store, v_out, e_out):
        """(sum_a Y_a v_a(0), iterations, ok): the volume of the active constituents each
        relaxed to p = 0 (energy unchanged; not ok where one has no such state, a gas); their
        states into v_out, e_out when ``store``."""
        total = 0.0
        its = 0
        for a in range(n):
            va, k, ok = phase_volume(prms, mat[a], v0[a], e0[a], 0.0)
            its += k
            if not ok:
                return math.inf, its, False
            total += Y[a] * va
            if store:
                v_out[a] = va
                e_out[a] = e0[a]
        return total, its, True

    @njit(**KERNEL)
    def closing_predictor(prms, n, mat, Y, v0, e0, v_all, all_zero):
        """The constituents' predictor volumes ``v0`` where the void closes into ``v_all``.
        ``all_zero``: every constituent has a zero-pressure state (so they are too large for
        ``v_all`` at p = 0), and all are strained alike to fill it. Otherwise the solids take
        their zero-pressure volumes and the constituents without one (a gas, or a phase hot
        enough to behave as one) expand into the rest at their energy (free expansion); where
        the solids leave no room, all are strained alike. Returns the iterations."""
        its = 0
        if not all_zero:
            solid, gas, gases = 0.0, 0.0, 0
            for a in range(n):
                va, k, ok = phase_volume(prms, mat[a], v0[a], e0[a], 0.0)
                its += k
                if ok:
                    v0[a] = va
                    solid += Y[a] * va
                else:
                    gas += Y[a] * v0[a]
                    gases |= 1 << a
            if gas > 0.0 and solid < v_all:
                for a in range(n):
                    if (gases >> a) & 1:
                        v0[a] *= (v_all - solid) / gas
                return its
        total = 0.0
        for a in range(n):
            total += Y[a] * v0[a]
        for a in range(n):
            v0[a] *= v_all / total
        return its

    @njit(**INLINE_KERNEL)
    def in_tension_with_gas_trace(prms, n, mat, Y, v0, e0, phi_void, spall):
        """True where a gas below Y_FALLBACK is active beside a spall strength and the others
        are in tension (an open void or a predictor pressure below 0)."""
        nm = (spall.size - 1) // 2
        trace = False
        for a in range(n):
            trace = trace or (spall[1 + nm + mat[a]] == 0.0 and Y[a] < Y_FALLBACK)
        if not (trace and strength(n, mat, spall) < math.inf):
            return False
        if phi_void > 0.0:
            return True
        for a in range(n):
            if spall[1 + nm + mat[a]] != 0.0 and P(mat[a], 1.0 / v0[a], e0[a], prms) < 0.0:
                return True
        return False

    @njit(**INLINE_KERNEL)
    def void_step(prms, n, mat, Y, v0, e0, v, e, yact, phi_void, vsum, spall, may_retry, settings, v_out, e_out):
        if may_retry and in_tension_with_gas_trace(prms, n, mat, Y, v0, e0, phi_void, spall):
            return math.nan, 0, FAILED, v, phi_void, VOID_RETRY
        if phi_void > 0.0:
            v_all = v + phi_void / yact
            strain = v_all / (vsum + phi_void / yact)
            for a in range(n):
                v0[a] *= strain * vsum / v
            V0, its, ok = zero_pressure(prms, n, mat, Y, v0, e0, True, v_out, e_out)
            if ok and V0 < v_all:
                return 0.0, its, CONVERGED, V0, (v_all - V0) * yact, VOID_KEPT
            its += closing_predictor(prms, n, mat, Y, v0, e0, v_all, ok)
            p, its2, status = solve(prms, n, mat, Y, v0, e0, v_all, e, settings, v_out, e_out)
            return p, its + its2, status, v_all, 0.0, VOID_CLOSED
        p, its, status = solve(prms, n, mat, Y, v0, e0, v, e, settings, v_out, e_out)
        sigma = strength(n, mat, spall)
        if sigma < math.inf and (status != CONVERGED or not p >= -sigma):
            V0, its0, ok = zero_pressure(prms, n, mat, Y, v0, e0, False, v_out, e_out)
            its += its0
            if ok and V0 < v:
                # the solve's states are overwritten only now that the void opens
                zero_pressure(prms, n, mat, Y, v0, e0, True, v_out, e_out)
                return 0.0, its + its0, CONVERGED, V0, (v - V0) * yact, VOID_OPENED
        return p, its, status, v, 0.0, VOID_NONE

    return void_step
