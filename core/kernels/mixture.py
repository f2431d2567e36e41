"""Kernels of multi-material cells: per-cell EOS dispatch over the scene's materials, the
EOS update of pure cells, the averaging stage (pressure equilibrium of mixed cells by a
closure rule), and the mixture temperature.

Mixture fields per cell (padded 3D, Fortran order, one array ``X[i, j, k, c]`` with
``c`` over ``3 M`` components for ``M`` materials):

* ``X[..., m]``         ``Y_m``         mass fraction [-]
* ``X[..., M + m]``     ``phi_m``       volume of constituent m per unit mixture mass,
                                        ``alpha_m / rho`` [m^3/kg]
* ``X[..., 2 M + m]``   ``q_m``         internal energy of constituent m per unit mixture
                                        mass, ``Y_m e_m`` [J/kg]

All three are transported per unit mass by the donor-cell mass fluxes
(:mod:`.transport_fractions`), so ``alpha_m = rho phi_m`` and the phase density
``rho_m = Y_m rho / alpha_m = Y_m / phi_m``, i.e. the phase specific volume is
``v_m = phi_m / Y_m``, and the phase energy ``e_m = q_m / Y_m``.

Per-cell EOS calls go through *material dispatchers* ``P(m, rho, e, prms)`` (pressure of
material slot ``m``), ``C2``, ``EN``, ``G``, ``T``, with ``prms = (kind, table)`` the slots'
EOS classes and parameter arrays (:func:`shockmix.specialise.material_params`). The kernels
below take ``prms = (kind, table, cols, hist)``: ``cols[m]`` the column of slot m's
parameters holding its history value (-1: none; :func:`shockmix.specialise.history_columns`)
and ``hist[i, j, k, m]`` that value in each cell (padded; the mass-weighted mean of the
cell's particles', :mod:`shockmix.eos`, "history"); they pass the dispatchers and the closure
solver ``(kind, table)`` with each cell's history written into a scratch copy of the table
(:func:`cell_params`; no copy in a scene without a history). The kernels that call them are built by the factory
:func:`mixture_kernels` from the dispatchers and the closure rule's cell solver (numba then
calls them statically); :mod:`shockmix.specialise` calls it in a module generated for the
scene's plugins and caches the result on disk. Their cell loops run over chunks of
:data:`CHUNK` cells in parallel; every cell's result depends on that cell alone, so results
do not depend on the thread count.

Constituents whose mass fraction is at most ``Y_TRACE`` (relative to the cell's sum) are
*traces*: they keep their transported phi and q (mass-weighted averages of the phase states
of the cells they came from, so admissible wherever the admissible set is convex in
(v, e), as for stiffened gases) and take no part in the equilibrium; the active constituents
share the rest of the cell's volume and energy. A cell whose largest fraction is at least
``1 - Y_TRACE`` is *pure* and is updated by that material's EOS alone, at the cell's
(rho, e). An active constituent below ``Y_SMALL`` whose transported state is inadmissible
starts the equilibrium solve from the cell's mean state; a mixed cell whose solve finds no
admissible equilibrium is solved once more with the constituents below ``Y_FALLBACK`` as
traces.

Scenes whose materials give a spall strength carry a *void* slot (no mass, no energy; its
``phi`` is the void's volume per unit mass): the kernels take the scene's spall table
``spall`` of ``1 + 2 M`` entries (``spall[0]`` the void's slot, -1 without one;
``spall[1 + m]`` the spall strength of slot m [Pa], inf where it has none;
``spall[1 + M + m]`` 1 where the EOS of slot m holds tension, 0 for a gas). A cell holding
void volume is mixed, whatever its mass fractions, and so is a pure cell whose pressure is
below its material's ``-spall``; the averaging stage opens, keeps and closes the void and
keeps gas traces out of a tension equilibrium (:mod:`.tension`).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from .options import INLINE, INLINE_KERNEL, KERNEL, NJIT, borrowed, chunked, keep_alive


#: mass fraction (relative to the cell's sum) at or below which a constituent is a trace
Y_TRACE = 1e-10
#: a mixed cell without an admissible equilibrium is solved again with the constituents below
#: this mass fraction as traces (they keep their transported volume and energy)
Y_FALLBACK = 1e-4
#: below this mass fraction an active constituent whose transported state is inadmissible
#: (numerical diffusion carries a few 1e-10 of expanded detonation products into copper at
#: near-vacuum density, where the JWL c^2 < 0) starts the equilibrium from the cell's mean state
Y_SMALL = 1e-6

#: statistics columns of the averaging kernel, per chunk of cells (folded by :func:`fold_stats`):
#: mixed cells, closure outcomes, worst residuals, iterations; the repairs (cells solved again
#: with the constituents below ``Y_FALLBACK`` as traces, constituents restarted from the cell's
#: mean state, cells whose traces held more than the cell's volume); the flat padded index of
#: the chunk's first interior cell whose closure did not converge or failed (-1: none)
(
    STAT_MIXED, STAT_UNCONVERGED, STAT_FAILED, STAT_MISMATCH, STAT_ENERGY_RES, STAT_VOLUME_RES, STAT_ITERATIONS,
    STAT_FALLBACK, STAT_RESTARTED, STAT_VOLUME_REPAIRED, STAT_FIRST_FAILURE,
) = range(11)
#: tension (:mod:`.tension`): cells where a void opened, closed; cells holding one; the largest void
#: fraction; cells in tension whose gas traces (below Y_FALLBACK) were kept out of the equilibrium
STAT_VOID_OPENED, STAT_VOID_CLOSED, STAT_VOID_CELLS, STAT_VOID_FRACTION, STAT_GAS_HELD = range(11, 16)
#: mixed cells whose state (rho, e, X) is bit for bit the previous step's equilibrium: not solved
#: again, they keep its p, c, cf (counted among the mixed cells, with no iterations)
STAT_UNCHANGED = 16
#: mixed cells solved once more with the constituents the equilibrium left inadmissible held out
STAT_HELD_OUT = 17
N_STATS = 18

#: status codes returned by a closure rule's cell solver
CONVERGED, UNCONVERGED, FAILED = 0, 1, 2
#: what the tension step did in a cell (:func:`.tension.tension_kernels`); VOID_RETRY: solve the
#: cell again with the constituents below Y_FALLBACK as traces (a gas trace in tension)
VOID_NONE, VOID_OPENED, VOID_KEPT, VOID_CLOSED, VOID_RETRY = 0, 1, 2, 3, 4

#: the material dispatchers of a scene (:mod:`shockmix.specialise`), for calls from Python
MaterialKernels = namedtuple("MaterialKernels", "pressure sound_speed2 energy gruneisen temperature")
#: cells per chunk of the parallel loops (fixed, so results and statistics do not depend on
#: the thread count)
CHUNK = 64


def n_chunks(shape) -> int:
    """Number of :data:`CHUNK`-cell chunks of padded arrays of ``shape`` (rows of the statistics)."""
    return -(-int(np.prod(shape[:3])) // CHUNK)


@njit(**INLINE)
def cell_of(q, n0, n1):
    """(i, j, k) of the flat (Fortran-order) cell index ``q``."""
    return q % n0, (q // n0) % n1, q // (n0 * n1)


# --------------------------------------------------------------------------- helpers
@njit(**INLINE)
def history_table(prms):
    """The scratch table of :func:`cell_params`: a copy of ``prms[1]`` where a slot has a
    history, else ``prms[1]`` itself (never written then). The kernels take a
    :func:`~.options.borrowed` view of it and :func:`~.options.keep_alive` the copy."""
    cols = prms[2]
    for m in range(cols.size):
        if cols[m] >= 0:
            return prms[1].copy()
    return prms[1]


@njit(**INLINE)
def cell_params(prms, table, i, j, k):
    """``(kind, table)`` of the dispatchers in cell (i, j, k): every history slot's value of
    the cell written into ``table`` (from :func:`history_table`)."""
    cols, hist = prms[2], prms[3]
    for m in range(cols.size):
        if cols[m] >= 0:
            table[m, cols[m]] = hist[i, j, k, m]
    return (prms[0], table)


@njit(**INLINE)
def classify(X, i, j, k, nm):
    """(sum of the positive mass fractions, index of the largest, its value) of cell (i, j, k)."""
    ysum = 0.0
    best = 0
    ymax = -1.0
    for m in range(nm):
        y = X[i, j, k, m]
        if y > 0.0:
            ysum += y
        if y > ymax:
            ymax = y
            best = m
    return ysum, best, ymax


@njit(**INLINE)
def is_pure(ysum, ymax):
    return ymax >= (1.0 - Y_TRACE) * ysum


@njit(**INLINE)
def all_active(mat, n):
    """The bit mask of the ``n`` active material slots ``mat[:n]``."""
    bits = 0
    for a in range(n):
        bits |= 1 << mat[a]
    return bits


@njit(**INLINE)
def voided(X, i, j, k, nm, spall):
    """True where cell (i, j, k) holds void volume (``spall``: see the module docstring)."""
    void = int(spall[0])
    return void >= 0 and X[i, j, k, nm + void] > 0.0


@njit(**INLINE)
def _set_pure(X, i, j, k, nm, m, v, e):
    """phi and q of the dominant material ``m`` of a pure cell: the cell's volume and energy
    less those the traces keep (so that sum alpha = 1 and sum q = e hold exactly)."""
    phi_tr = 0.0
    q_tr = 0.0
    for t in range(nm):
        if t != m:
            phi_tr += X[i, j, k, nm + t]
            q_tr += X[i, j, k, 2 * nm + t]
    y = X[i, j, k, m]
    if abs(phi_tr) < 1e-3 * v:
        X[i, j, k, nm + m] = v - phi_tr
        X[i, j, k, 2 * nm + m] = e - q_tr
    else:
        X[i, j, k, nm + m] = y * v
        X[i, j, k, 2 * nm + m] = y * e


@njit(**INLINE)
def _unchanged(rho, e, X, rho0, e0, X0, i, j, k):
    """True where cell (i, j, k) has the same rho, e and mixture fields in both states, bit for bit."""
    if not (rho[i, j, k] == rho0[i, j, k] and e[i, j, k] == e0[i, j, k]):
        return False
    for m in range(X.shape[3]):
        if X[i, j, k, m] != X0[i, j, k, m]:
            return False
    return True


# --------------------------------------------------------------------------- solver helpers
@njit(**NJIT)
def bisection_point(lo, hi):
    """The bisection point of the bracket (lo, hi) in the variable asinh(p / p_ref),
    p_ref = 1e-15 max(|lo|, |hi|): geometric where the ends differ by orders of magnitude
    (a gas phase near vacuum puts the root at 1e-10 Pa in a bracket of 1e6 Pa), arithmetic
    near zero and across it."""
    ref = 1e-15 * max(abs(lo), abs(hi))
    if not ref > 0.0:
        return 0.5 * (lo + hi)
    mid = ref * math.sinh(0.5 * (math.asinh(lo / ref) + math.asinh(hi / ref)))
    if not lo < mid < hi:
        mid = 0.5 * (lo + hi)
    return mid


@njit(**NJIT)
def safeguarded(p_newton, lo, hi):
    """Newton's iterate when it lies inside the bracket (lo, hi), else :func:`bisection_point`."""
    if lo < p_newton < hi:
        return p_newton
    return bisection_point(lo, hi)


#: a phase may lose at most this fraction of its constant-volume admissibility margin in the predictor
MARGIN_SHARE = 0.5


def mixture_kernels(P, C2, EN, G, T, S, solve, void_step) -> dict:
    """The kernels of multi-material cells bound to the material dispatchers ``P``, ``C2``,
    ``EN``, ``G``, ``T``, ``S`` (p, c^2, Gamma at once), the closure rule's cell solver ``solve`` and the tension step
    ``void_step`` built on it (:func:`.tension.tension_kernels`; see the module docstring and
    :mod:`shockmix.specialise`, which calls this in the module it generates and caches)."""

    @njit(**INLINE_KERNEL)
    def _share_energy(prms, n, mat, Y, v0, e0, v, de, work):
        """The predictor energies: the cell's energy change since the last equilibrium, ``de`` (the
        Euler stage's work, transport), goes to the constituents in proportion to their volumes,
        ``Y_a de_a = alpha_a de`` (the isostrain p dV work: consistent with the isostrain
        volumes, so that relaxation reproduces Wood's sound speed). A loss is capped at
        ``MARGIN_SHARE`` of each phase's admissibility margin at constant volume,
        ``c^2 / (Gamma (Gamma + 1))`` (the energy above c^2 = 0 for stiffened and ideal gases):
        where the volume shares would exceed a cap, the shares are blended towards shares
        proportional to the caps by the least amount that respects every cap. ``work`` is
        scratch (one entry per constituent)."""
        if de >= 0.0:
            for a in range(n):
                e0[a] += de * v0[a] / v
            return
        total = 0.0
        for a in range(n):
            _, c2, g = S(mat[a], 1.0 / v0[a], e0[a], prms)
            cap = MARGIN_SHARE * Y[a] * c2 / (g * (g + 1.0)) if (c2 > 0.0 and g > 0.0) else 0.0
            if not math.isfinite(cap):
                cap = 0.0
            work[a] = cap
            total += cap
        loss = -de
        lam = 1.0
        if total > 0.0:
            for a in range(n):
                alpha = Y[a] * v0[a] / v
                fair = work[a] / total
                if loss * alpha > work[a] and alpha > fair:
                    # lam loss alpha + (1 - lam) loss fair <= cap, possible while loss <= total
                    lam = min(lam, max(0.0, (work[a] - loss * fair) / (loss * (alpha - fair))))
        for a in range(n):
            alpha = Y[a] * v0[a] / v
            share = lam * alpha + ((1.0 - lam) * work[a] / total if total > 0.0 else 0.0)
            e0[a] -= loss * share / Y[a]


    @njit(**INLINE_KERNEL)
    def _admissible(prms, m, v, e):
        """Finite pressure and c^2 > 0 of material ``m`` at (1/v, e)."""
        pa, c2, _ = S(m, 1.0 / v, e, prms)
        return math.isfinite(pa) and c2 > 0.0


    # --------------------------------------------------------------------------- pure cells
    @chunked
    @njit(**KERNEL)
    def pure_cells_state(prms, rho, e, X, nm, spall, p, c, cf, q):
        """EOS update of the pure cells of chunk ``q`` (:data:`CHUNK` cells of the padded arrays):
        p, c (and the frozen speed ``cf`` = c) from the dominant material's EOS, phi and q reset to
        the mixture's state (traces keep theirs). Mixed and voided cells are left to
        :func:`average_mixed_cells`. Returns the number of inadmissible pure cells (rho <= 0,
        non-finite p, c^2 < 0)."""
        prms, rho, e, X, spall, p, c, cf = borrowed((prms, rho, e, X, spall, p, c, cf))
        n0, n1, n2 = rho.shape
        nb = 0
        owned = history_table(prms)
        table = borrowed(owned)
        for cell in range(q * CHUNK, min(n0 * n1 * n2, (q + 1) * CHUNK)):
            i, j, k = cell_of(cell, n0, n1)
            ysum, m, ymax = classify(X, i, j, k, nm)
            if not is_pure(ysum, ymax) or voided(X, i, j, k, nm, spall):
                continue
            cp = cell_params(prms, table, i, j, k)
            rr, ee = rho[i, j, k], e[i, j, k]
            if not rr > 0.0:
                p[i, j, k] = math.nan
                c[i, j, k] = math.nan
                cf[i, j, k] = math.nan
                nb += 1
                continue
            pp = P(m, rr, ee, cp)
            c2 = C2(m, rr, ee, cp)
            p[i, j, k] = pp
            if c2 >= 0.0 and math.isfinite(pp) and math.isfinite(c2):
                cc = math.sqrt(c2)
            else:
                cc = math.nan
                nb += 1
            c[i, j, k] = cc
            cf[i, j, k] = cc
            _set_pure(X, i, j, k, nm, m, 1.0 / rr, ee)
        keep_alive(owned)
        return nb


    # --------------------------------------------------------------------------- mixed cells
    @njit(**KERNEL)
    def _hold_states(prms, X, prev_X, nm, i, j, k, bits):
        """Hold the constituents of ``bits`` in cell (i, j, k) at their transported states or,
        where that is inadmissible (a mass-weighted mean of inflowing states outside a
        non-convex admissible set), at their phase states of the accepted step ``prev_X``;
        returns the bits of those held: only at an admissible state of positive pressure (a
        constituent that cannot follow the cell into tension is the spall model's case, or a
        failure)."""
        held = 0
        for m in range(nm):
            if not (bits >> m) & 1:
                continue
            for source in range(2):
                Z = X if source == 0 else prev_X
                y = Z[i, j, k, m]
                v = Z[i, j, k, nm + m] / y if y > 0.0 else 0.0
                if not v > 0.0:
                    continue
                en = Z[i, j, k, 2 * nm + m] / y
                pa, c2, _ = S(m, 1.0 / v, en, prms)
                if math.isfinite(pa) and c2 > 0.0 and pa > 0.0:
                    held |= 1 << m
                    X[i, j, k, nm + m] = X[i, j, k, m] * v
                    X[i, j, k, 2 * nm + m] = X[i, j, k, m] * en
                    break
        return held


    @njit(**INLINE_KERNEL)
    def _average_cell(prms, rho, e, X, prev_X, nm, i, j, k, ysum, interior, settings, spall, p, c, cf, s, mat, Y, v0, e0, v_out, e_out):
        """The averaging stage in mixed cell (i, j, k) (see :func:`average_mixed_cells`; ``prev_X``
        the accepted state's mixture fields); statistics into the row ``s`` when ``interior``;
        returns 1 if the cell is inadmissible."""
        rr, ee = rho[i, j, k], e[i, j, k]
        if not (rr > 0.0 and math.isfinite(ee)):
            p[i, j, k] = math.nan
            c[i, j, k] = math.nan
            cf[i, j, k] = math.nan
            return 1
        nb = 0
        held = 0.0  # 1 when the tension step asked for the second attempt (gas traces held out)
        # bit m set: constituent m, left inadmissible by an earlier attempt, is held out (a trace)
        hold = 0
        # the solve runs once more, with the constituents below Y_FALLBACK as traces, when it
        # finds no admissible equilibrium, and then (up to twice) with the constituents it
        # left inadmissible held out at their transported states
        for attempt in range(3):
            limit = Y_TRACE if attempt == 0 else Y_FALLBACK
            ee = e[i, j, k]
            # active constituents, normalised fractions, predictor volumes and energies; the
            # traces keep their volume and energy, the active ones share the rest
            n = 0
            small = 0
            restarted = 0
            yact = 0.0
            phi_tr = 0.0
            q_tr = 0.0
            for m in range(nm):
                y = X[i, j, k, m]
                if y > limit * ysum and not (hold >> m) & 1:
                    if y < Y_FALLBACK * ysum:
                        small += 1
                    mat[n] = m
                    Y[n] = y
                    yact += y
                    phi = X[i, j, k, nm + m]
                    v0[n] = phi / y if phi > 0.0 else 1.0 / rr
                    e0[n] = X[i, j, k, 2 * nm + m] / y
                    if y < Y_SMALL * ysum and not _admissible(prms, m, v0[n], e0[n]):
                        v0[n] = 1.0 / rr
                        e0[n] = ee
                        restarted += 1
                    n += 1
                else:
                    phi_tr += X[i, j, k, nm + m]
                    q_tr += X[i, j, k, 2 * nm + m]
            v = (1.0 / rr - phi_tr) / yact
            ee = (ee - q_tr) / yact
            vsum = 0.0
            for a in range(n):
                Y[a] /= yact
                vsum += Y[a] * v0[a]
            void = int(spall[0])
            phi_void = X[i, j, k, nm + void] if void >= 0 else 0.0
            if not v > 0.0 and phi_void > 0.0 and v + phi_void / yact > 0.0:
                # the transported void overfills the room the traces leave: it is strained
                # with the constituents (isostrain), not counted twice
                strain = (v + phi_void / yact) / (vsum + phi_void / yact)
                phi_void *= strain
                v = strain * vsum
            repaired = not v > 0.0
            if repaired:
                v = 1.0 / rr
            scale = v / vsum
            esum = 0.0
            for a in range(n):
                v0[a] *= scale
                esum += Y[a] * e0[a]
            _share_energy(prms, n, mat, Y, v0, e0, v, ee - esum, v_out)
            # ---- tension: the void opens, is kept or closes around the solve (.tension)
            event = VOID_NONE
            if void >= 0:
                p_eq, iters, status, v, phi_void, event = void_step(prms, n, mat, Y, v0, e0, v, ee, yact, phi_void, vsum, spall, attempt == 0, settings, v_out, e_out)
                if event == VOID_RETRY:
                    held = 1.0
                    continue
            else:
                p_eq, iters, status = solve(prms, n, mat, Y, v0, e0, v, ee, settings, v_out, e_out)
            # ----
            # raw residuals of the rule, then exact closure of volume and energy
            vs = 0.0
            es = 0.0
            eabs = abs(ee)
            for a in range(n):
                vs += Y[a] * v_out[a]
                es += Y[a] * e_out[a]
                eabs = max(eabs, abs(e_out[a]))
            res_v = abs(vs - v) / v
            res_e = abs(es - ee) / eabs if eabs > 0.0 else 0.0
            if not (math.isfinite(vs) and math.isfinite(es) and vs > 0.0):
                status = FAILED
            if status == FAILED:
                for a in range(n):
                    v_out[a] = v0[a]
                    e_out[a] = e0[a]
                vs = v
                es = 0.0
                for a in range(n):
                    es += Y[a] * e_out[a]
            sv = v / vs
            shift = ee - es
            pmax = -math.inf
            pmin = math.inf
            psum = 0.0
            inv_k = 0.0
            yc2 = 0.0  # sum of Y_m c_m^2 (the frozen speed squared)
            kmax = 0.0
            ok = True
            bad = 0
            for a in range(n):
                v_out[a] *= sv
                e_out[a] += shift
                ra = 1.0 / v_out[a]
                pa, c2, _ = S(mat[a], ra, e_out[a], prms)
                alpha = Y[a] * v_out[a] / v
                psum += alpha * pa
                pmax = max(pmax, pa)
                pmin = min(pmin, pa)
                if c2 > 0.0 and math.isfinite(c2) and math.isfinite(pa):
                    inv_k += alpha * v_out[a] / c2  # alpha_m / (rho_m c_m^2)
                    yc2 += Y[a] * c2
                    kmax = max(kmax, ra * c2)
                else:
                    ok = False
                    bad |= 1 << mat[a]
            if not ok and attempt == 0 and small > 0:
                continue
            if not ok and attempt < 2:
                if bad == all_active(mat, n):
                    # every one left inadmissible: hold those that arrived so
                    bad = 0
                    for a in range(n):
                        m = mat[a]
                        y = X[i, j, k, m]
                        vt = X[i, j, k, nm + m] / y
                        if not (vt > 0.0 and _admissible(prms, m, vt, X[i, j, k, 2 * nm + m] / y)):
                            bad |= 1 << m
                if bad != 0 and bad != all_active(mat, n):
                    bad = _hold_states(prms, X, prev_X, nm, i, j, k, bad)
                    if bad:
                        hold |= bad
                        continue
            v_wood = v
            if hold:
                # the held constituents push with their own pressure and stiffness: the sums
                # over the active volume become sums over the cell's (the traces left out)
                f_active = v * yact * rr
                psum *= f_active
                inv_k *= f_active
                yc2 *= yact
                ysolved = yact
                for m in range(nm):
                    if (hold >> m) & 1:
                        y = X[i, j, k, m]
                        vh = X[i, j, k, nm + m] / y
                        if not vh > 0.0:
                            ok = False
                            continue
                        pa, c2, _ = S(m, 1.0 / vh, X[i, j, k, 2 * nm + m] / y, prms)
                        alpha = rr * X[i, j, k, nm + m]
                        psum += alpha * pa
                        if c2 > 0.0 and math.isfinite(c2) and math.isfinite(pa):
                            inv_k += alpha * vh / c2
                            yc2 += y * c2
                            ysolved += y
                        else:
                            ok = False
                yc2 /= ysolved
                v_wood = 1.0 / rr
            p[i, j, k] = psum
            if ok:
                c[i, j, k] = math.sqrt(v_wood / inv_k)  # Wood: 1/(rho c^2) = sum alpha_m/(rho_m c_m^2) (active phases)
                # frozen: c_f^2 = sum Y_m c_m^2 (Saurel, Petitpas & Berry, J. Comput. Phys. 228, 1678, 2009)
                cf[i, j, k] = max(math.sqrt(yc2), c[i, j, k])
            else:
                c[i, j, k] = math.nan
                cf[i, j, k] = math.nan
                nb = 1
            # new phase states (the traces keep theirs)
            for a in range(n):
                m = mat[a]
                y = X[i, j, k, m]
                X[i, j, k, nm + m] = y * v_out[a]
                X[i, j, k, 2 * nm + m] = y * e_out[a]
            if void >= 0:
                X[i, j, k, nm + void] = phi_void
            if interior:
                # relative to |p|, with the floor 1e-6 max(rho_a c_a^2): the round-off of a phase
                # pressure is ~eps rho_a c_a^2, so the floor sits 1e2 below the 1e-8 target
                scale_p = max(abs(psum), 1e-6 * kmax)
                mismatch = (pmax - pmin) / scale_p if scale_p > 0.0 else 0.0
                if not math.isfinite(mismatch):
                    mismatch = math.inf
                s[STAT_MIXED] += 1.0
                if status == UNCONVERGED:
                    s[STAT_UNCONVERGED] += 1.0
                elif status == FAILED:
                    s[STAT_FAILED] += 1.0
                s[STAT_MISMATCH] = max(s[STAT_MISMATCH], mismatch)
                s[STAT_ENERGY_RES] = max(s[STAT_ENERGY_RES], res_e)
                s[STAT_VOLUME_RES] = max(s[STAT_VOLUME_RES], res_v)
                s[STAT_ITERATIONS] += iters
                s[STAT_FALLBACK] += 1.0 if attempt > 0 and not hold else 0.0
                s[STAT_HELD_OUT] += 1.0 if hold else 0.0
                s[STAT_RESTARTED] += restarted
                if repaired:
                    s[STAT_VOLUME_REPAIRED] += 1.0
                if void >= 0:
                    if event == VOID_OPENED:
                        s[STAT_VOID_OPENED] += 1.0
                    elif event == VOID_CLOSED:
                        s[STAT_VOID_CLOSED] += 1.0
                    if phi_void > 0.0:
                        s[STAT_VOID_CELLS] += 1.0
                        s[STAT_VOID_FRACTION] = max(s[STAT_VOID_FRACTION], rr * phi_void)
                    s[STAT_GAS_HELD] += held
            break
        return nb


    @chunked
    @njit(**KERNEL)
    def average_mixed_cells(prms, rho, e, X, nm, ghosts, settings, spall, mask, skip, prev_rho, prev_e, prev_X, prev_p, prev_c, prev_cf, p, c, cf, stats, q):
        """The averaging stage on chunk ``q`` (:data:`CHUNK` cells): pressure equilibrium of every
        mixed cell by the closure rule's cell solver ``solve`` (with the tension step where the
        scene has a void slot: then also of the voided cells and of the pure cells whose pressure,
        set by :func:`pure_cells_state`, is below their material's ``-spall``); writes p
        (volume-weighted phase pressure), c (Wood's mixture speed), cf (the frozen speed
        ``sqrt(sum Y_m c_m^2)`` of the solved constituents, at least Wood's: for the CFL), and the new phi, q, in the cells where ``mask`` (padded, int8) is nonzero.
        With ``skip``, a mixed cell whose rho, e and X equal ``prev_rho``, ``prev_e``, ``prev_X``
        (the previous step's equilibrium) bit for bit takes that equilibrium's ``prev_p``,
        ``prev_c``, ``prev_cf`` unsolved (``STAT_UNCHANGED``). ``stats[q, :]`` receives the chunk's counts and worst residuals over its interior cells
        (``STAT_*``). Returns the number of inadmissible mixed cells (all cells)."""
        prms, rho, e, X, ghosts, settings, spall, mask = borrowed((prms, rho, e, X, ghosts, settings, spall, mask))
        prev_rho, prev_e, prev_X, prev_p, prev_c, prev_cf, p, c, cf = borrowed((prev_rho, prev_e, prev_X, prev_p, prev_c, prev_cf, p, c, cf))
        n0, n1, n2 = rho.shape
        s = borrowed(stats[q])
        s[:] = 0.0
        s[STAT_FIRST_FAILURE] = -1.0
        # the active constituents' slots; fractions, predictor and relaxed states; the table
        owned = (np.empty(nm, dtype=np.int64), np.empty((5, nm)), history_table(prms))
        mat, scratch, table = borrowed(owned)
        Y, v0, e0, v_out, e_out = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
        nb = 0
        for cell in range(q * CHUNK, min(n0 * n1 * n2, (q + 1) * CHUNK)):
            i, j, k = cell_of(cell, n0, n1)
            if not mask[i, j, k]:
                continue
            ysum, best, ymax = classify(X, i, j, k, nm)
            if is_pure(ysum, ymax) and not (voided(X, i, j, k, nm, spall) or (spall[0] >= 0.0 and p[i, j, k] < -spall[1 + best])):
                continue
            interior = ghosts[0] <= i < n0 - ghosts[0] and ghosts[1] <= j < n1 - ghosts[1] and ghosts[2] <= k < n2 - ghosts[2]
            if skip and _unchanged(rho, e, X, prev_rho, prev_e, prev_X, i, j, k):
                p[i, j, k] = prev_p[i, j, k]
                c[i, j, k] = prev_c[i, j, k]
                cf[i, j, k] = prev_cf[i, j, k]
                if interior:
                    s[STAT_MIXED] += 1.0
                    s[STAT_UNCHANGED] += 1.0
                continue
            before = s[STAT_UNCONVERGED] + s[STAT_FAILED]
            nb += _average_cell(cell_params(prms, table, i, j, k), rho, e, X, prev_X, nm, i, j, k, ysum, interior, settings, spall, p, c, cf, s, mat, Y, v0, e0, v_out, e_out)
            if s[STAT_FIRST_FAILURE] < 0.0 and s[STAT_UNCONVERGED] + s[STAT_FAILED] > before:
                s[STAT_FIRST_FAILURE] = cell
        keep_alive(owned)
        return nb


    @njit(**KERNEL)
    def cell_temperature(prms, rho, e, X, i, j, k, nm, spall):
        """Temperature of cell (i, j, k) (``prms`` its :func:`cell_params`): the dominant material's in a pure cell, the mass-weighted
        mean of the phase temperatures ``sum Y_m T_m(rho_m, e_m)`` in a mixed or voided cell, over
        the phases whose temperature is defined (a material without cv gives nan; nan when none is)."""
        ysum, best, ymax = classify(X, i, j, k, nm)
        if is_pure(ysum, ymax) and not voided(X, i, j, k, nm, spall):
            return T(best, rho[i, j, k], e[i, j, k], prms)
        acc = 0.0
        yact = 0.0
        for m in range(nm):
            y = X[i, j, k, m]
            if y > Y_TRACE * ysum:
                Tm = T(m, y / X[i, j, k, nm + m], X[i, j, k, 2 * nm + m] / y, prms)
                if math.isfinite(Tm):
                    acc += y * Tm
                    yact += y
        return acc / yact if yact > 0.0 else math.nan


    @chunked
    @njit(**KERNEL)
    def mixture_temperature(prms, rho, e, X, nm, spall, out, q):
        """:func:`cell_temperature` of the cells of chunk ``q``; returns 0."""
        prms, rho, e, X, spall, out = borrowed((prms, rho, e, X, spall, out))
        n0, n1, n2 = rho.shape
        owned = history_table(prms)
        table = borrowed(owned)
        for cell in range(q * CHUNK, min(n0 * n1 * n2, (q + 1) * CHUNK)):
            i, j, k = cell_of(cell, n0, n1)
            out[i, j, k] = cell_temperature(cell_params(prms, table, i, j, k), rho, e, X, i, j, k, nm, spall)
        keep_alive(owned)
        return 0


    @njit(**KERNEL)
    def cells_temperature(prms, rho, e, X, cells, nm, spall, out):
        """:func:`cell_temperature` of the cells ``cells[c] = (i, j, k)`` into ``out[c]``."""
        prms, rho, e, X, cells, spall, out = borrowed((prms, rho, e, X, cells, spall, out))
        owned = history_table(prms)
        table = borrowed(owned)
        for c in range(cells.shape[0]):
            i, j, k = cells[c, 0], cells[c, 1], cells[c, 2]
            out[c] = cell_temperature(cell_params(prms, table, i, j, k), rho, e, X, i, j, k, nm, spall)
        keep_alive(owned)


    @njit(**KERNEL)
    def phase_pressures(prms, rho, e, X, nm, spall, out):
        """Per cell and material, the phase pressure p_m(rho_m, e_m) (nan where the material is a
        trace or absent; the cell's p in pure cells for the dominant material): ``out[..., m]``."""
        prms, rho, e, X, spall, out = borrowed((prms, rho, e, X, spall, out))
        n0, n1, n2 = rho.shape
        owned = history_table(prms)
        table = borrowed(owned)
        for k in range(n2):
            for j in range(n1):
                for i in range(n0):
                    cp = cell_params(prms, table, i, j, k)
                    ysum, best, ymax = classify(X, i, j, k, nm)
                    for m in range(nm):
                        out[i, j, k, m] = math.nan
                    if is_pure(ysum, ymax) and not voided(X, i, j, k, nm, spall):
                        out[i, j, k, best] = P(best, rho[i, j, k], e[i, j, k], cp)
                        continue
                    for m in range(nm):
                        y = X[i, j, k, m]
                        if y > Y_TRACE * ysum:
                            out[i, j, k, m] = P(m, y / X[i, j, k, nm + m], X[i, j, k, 2 * nm + m] / y, cp)
        keep_alive(owned)

    return {
        "pure_cells_state": pure_cells_state,
        "average_mixed_cells": average_mixed_cells,
        "mixture_temperature": mixture_temperature,
        "cells_temperature": cells_temperature,
        "phase_pressures": phase_pressures,
    }


#: how :func:`fold_stats` folds each statistics column: within one averaging over the chunks,
#: then across the averagings of a step attempt: FOLD_SUM sum, sum; FOLD_PEAK_COUNT sum, largest
#: (cells: the passes equilibrate the same cells); FOLD_PEAK largest, largest; FOLD_FIRST the
#: least index >= 0 of the first averaging that has one
FOLD_SUM, FOLD_PEAK_COUNT, FOLD_PEAK, FOLD_FIRST = range(4)
FOLD = np.full(N_STATS, FOLD_SUM, dtype=np.int64)
FOLD[[STAT_MIXED, STAT_VOID_CELLS]] = FOLD_PEAK_COUNT
FOLD[[STAT_MISMATCH, STAT_ENERGY_RES, STAT_VOLUME_RES, STAT_VOID_FRACTION]] = FOLD_PEAK
FOLD[STAT_FIRST_FAILURE] = FOLD_FIRST


@njit(**NJIT)
def fold_stats(stats, fold, acc):
    """Fold one averaging's per-chunk statistics ``stats`` (chunks x :data:`N_STATS`, from
    :func:`average_mixed_cells`) into a step attempt's ``acc`` (:data:`N_STATS`; start from
    :func:`empty_stats`), column by column as ``fold`` (:data:`FOLD`) says."""
    for col in range(stats.shape[1]):
        how = fold[col]
        if how == FOLD_FIRST:
            if acc[col] < 0.0:
                for q in range(stats.shape[0]):
                    x = stats[q, col]
                    if x >= 0.0 and (acc[col] < 0.0 or x < acc[col]):
                        acc[col] = x
            continue
        total = 0.0
        peak = 0.0
        for q in range(stats.shape[0]):
            total += stats[q, col]
            peak = max(peak, stats[q, col])
        if how == FOLD_SUM:
            acc[col] += total
        elif how == FOLD_PEAK_COUNT:
            acc[col] = max(acc[col], total)
        else:
            acc[col] = max(acc[col], peak)


def empty_stats() -> np.ndarray:
    """The statistics of a step attempt before its first averaging (see :func:`fold_stats`)."""
    acc = np.zeros(N_STATS)
    acc[STAT_FIRST_FAILURE] = -1.0
    return acc
