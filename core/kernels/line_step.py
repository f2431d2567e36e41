"""The whole split step of a 1D single-material grid in one compiled call.

:func:`line_step` is a kernel factory (:mod:`shockmix.specialise`) bound to the EOS plugin's
``state_kernel`` and temperature dispatcher. Its kernels run what the stages of one step run: the Euler, Lagrange and
final stages of :mod:`.split_step` (order 1) or :mod:`.muscl` (order 2: both Heun passes, the
average and the refresh of the new state), the artificial heat flux, the ghost fill, the
internal energy, the EOS and the boundary outflow of :mod:`.boundary_flux`, and return the
admissibility checks' verdict. Every value comes from the same helpers in the same order of
operations as in those kernels, so the state, the outflow and every rejection equal the stage
path's bit for bit (``tests/test_line_step.py``). What they save is the work around it:

* one call from Python per step instead of some 20 kernel calls and 15 ghost fills;
* one sweep per pass: each face's values are computed once (the stage kernels compute them
  once per cell that shares the face), and a cell's Euler, Lagrange and final stages follow
  each other while its neighbours are in cache (order 1 needs the ghost cells of the Euler
  stage's ``Wb``, ``Eb`` before its Lagrange stage: two sweeps);
* 1D indexing: no loop over inactive axes, no branch per face on them.

Arrays are the simulation's padded fields, shaped ``(n, 1, 1)`` (``W`` ``(n, 1, 1, 1)``) and
indexed ``[i, 0, 0]``; ``g`` is the number of ghost cells, ``kinds`` the boundary kinds
(:mod:`.boundary`), ``av`` the artificial viscosity's coefficients, ``h`` the heat flux's,
``limit`` the largest fraction of its mass a cell may lose in one pass, ``out`` the step's
boundary outflow (added to). The kernels run on one thread (a 1D grid gains nothing from
two: docs/benchmarks/throughput.md) on :func:`~.options.borrowed` views, so the inlined
helpers count no references.

Both steps return ``(code, pass_index, frac, n_bad)``, ``code`` one of :data:`ACCEPTED`,
:data:`OUTFLOW` (a cell would lose the fraction ``frac`` of its mass in pass ``pass_index``),
:data:`INADMISSIBLE` (the EOS rejects ``n_bad`` states after that pass) and
:data:`INADMISSIBLE_AVERAGE` (``n_bad`` states after the Heun average).
"""

import numpy as np
from numba import njit

from .boundary import PERIODIC, REFLECTIVE, _source_index
from .muscl import _impedance, _riemann, star_density
from .options import INLINE, INLINE_KERNEL, KERNEL, borrowed
from .reconstruction import half_slope_density, half_slope_product
from .split_step import heat_flux, hoop_viscosity, pressure_force, transported, viscosity, viscous_pressure

ACCEPTED, OUTFLOW, INADMISSIBLE, INADMISSIBLE_AVERAGE = 0, 1, 2, 3


@njit(**INLINE)
def fill_line(a, g, kinds, sign):
    """Ghost cells of the padded 1D field ``a`` (``a[i, 0, 0]``), as :func:`.boundary.fill_ghosts`
    along axis 0; ``sign`` -1 mirrors the value at reflective sides (the velocity), 1 copies it."""
    n = a.shape[0] - 2 * g
    for side in range(2):
        kind = kinds[0, side]
        s = sign if kind == REFLECTIVE else 1.0
        for m in range(g):
            dst = g - 1 - m if side == 0 else g + n + m
            a[dst, 0, 0] = s * a[_source_index(kind, side, m, g, n), 0, 0]


@njit(**INLINE)
def add_outflow(out, s, m, w0, pf, wf, ed, area, dt):
    """Add one boundary face's outflow to ``out`` (outward sign ``s``; mass flux ``m``, donor
    velocity ``w0`` and energy ``ed``, face pressure ``pf`` and velocity ``wf``), in the order of
    :func:`.boundary_flux.boundary_outflow`."""
    out[0] += s * m
    out[1] += s * (w0 * m)
    out[1] += s * (dt * pf * area)
    out[2] += s * (dt * pf * wf * area + ed * m)


@njit(**INLINE)
def heat_line(rho, W, e, c, f, h):
    """The artificial heat flux through face ``f`` (the lower face of cell ``f``; :func:`.split_step.heat_flux`)."""
    return heat_flux(W[f, 0, 0, 0] - W[f - 1, 0, 0, 0], rho[f - 1, 0, 0], rho[f, 0, 0], c[f - 1, 0, 0], c[f, 0, 0], e[f - 1, 0, 0], e[f, 0, 0], h)


@njit(**INLINE)
def heated(eb, rho, W, e, c, volume, area0, i, dt, h):
    """``eb`` (cell ``i``'s Ebar) less the heat the artificial heat flux takes out of it in ``dt``
    (:func:`.split_step.add_heat_flux`); ``eb`` itself where ``h`` is 0."""
    if not h > 0.0:
        return eb
    dE = 0.0
    dE += heat_line(rho, W, e, c, i + 1, h) * area0[i + 1] - heat_line(rho, W, e, c, i, h) * area0[i]
    return eb - dt / (rho[i, 0, 0] * volume[i]) * dE


@njit(**INLINE)
def euler_cell(rho, W, E, p, volume, area0, i, dt, p_lo, w_lo, q_lo, p_hi, w_hi, q_hi):
    """(Wbar, Ebar) of cell ``i`` from its faces' pressures (viscous pressure included), velocities
    and viscous pressures (the Euler stages of both orders)."""
    scale = dt / (rho[i, 0, 0] * volume[i])
    a_lo, a_hi = area0[i], area0[i + 1]
    wb = W[i, 0, 0, 0]
    wb -= scale * pressure_force(p_lo, p_hi, p[i, 0, 0] + hoop_viscosity(q_lo, q_hi, a_lo), a_lo, a_hi)
    dE = 0.0
    dE += p_hi * w_hi * a_hi - p_lo * w_lo * a_lo
    return wb, E[i, 0, 0] - scale * dE


@njit(**INLINE)
def final_cell(rho, volume, i, wb, eb, m_lo, m_hi, e_lo, e_hi, u_lo, u_hi, rho_n, W_n, E_n):
    """The final stage of cell ``i``: new rho, W, E from its faces' mass fluxes ``m`` and donor
    energies ``e`` and velocities ``u``; returns the fraction of its mass that leaves it."""
    mass = rho[i, 0, 0] * volume[i]
    net = 0.0
    net += m_hi - m_lo
    out = 0.0
    out += max(m_hi, 0.0) - min(m_lo, 0.0)
    fe = 0.0
    fe += e_hi * m_hi - e_lo * m_lo
    f0 = 0.0
    f0 += u_hi * m_hi - u_lo * m_lo
    new_mass = mass - net
    rho_n[i, 0, 0] = rho[i, 0, 0] - net / volume[i]
    E_n[i, 0, 0] = transported(eb, net, fe, new_mass)
    W_n[i, 0, 0, 0] = transported(wb, net, f0, new_mass)
    return out / mass


@njit(**INLINE)
def internal(W, E, e, i):
    """e = E - |W|^2 / 2 of cell ``i`` (:func:`.fields.internal_energy`)."""
    ke = 0.0
    ke += W[i, 0, 0, 0] * W[i, 0, 0, 0]
    e[i, 0, 0] = E[i, 0, 0] - 0.5 * ke


@njit(**INLINE)
def add_totals(totals, rho, W, E, volume, i):
    """``totals`` (mass, momentum, energy: a tuple, kept in registers) with cell ``i``'s added, in
    the order of :func:`.fields.totals`."""
    m = rho[i, 0, 0] * volume[i]
    return totals[0] + m, totals[1] + m * W[i, 0, 0, 0], totals[2] + m * E[i, 0, 0]


@njit(**INLINE)
def store_totals(totals, out):
    out[0], out[1], out[2] = totals


@njit(**INLINE)
def face1(rho, W, p, c, f, visc):
    """Order 1, face ``f``: (pressure + viscous pressure, velocity, viscous pressure) of the Euler stage."""
    w_l, w_r = W[f - 1, 0, 0, 0], W[f, 0, 0, 0]
    q = viscous_pressure(w_r - w_l, rho[f - 1, 0, 0], rho[f, 0, 0], c[f - 1, 0, 0], c[f, 0, 0], visc)
    return 0.5 * (p[f - 1, 0, 0] + p[f, 0, 0]) + q, 0.5 * (w_l + w_r), q


@njit(**INLINE)
def mass_flux1(rho, Wb, area0, f, dt):
    """Order 1, face ``f``: the Lagrange stage's donor-cell mass flux and its donor cell."""
    wf = 0.5 * (Wb[f - 1, 0, 0, 0] + Wb[f, 0, 0, 0])
    donor = rho[f - 1, 0, 0] if wf >= 0.0 else rho[f, 0, 0]
    m = donor * wf * area0[f] * dt
    return m, (f - 1 if m >= 0.0 else f)


@njit(**INLINE)
def face2(rho, W, e, p, c, area0, f, dt, limiter, visc):
    """Order 2, face ``f``: (pressure + viscous pressure, velocity, viscous pressure, mass flux,
    donor total energy) of the sampled acoustic Riemann problem (:mod:`.muscl`)."""
    z = _impedance(rho, c, f - 1, 0, 0, f, 0, 0)
    pf, uf, x, pK = _riemann(p, c, c, W, 0, f - 1, 0, 0, f, 0, 0, 1, 0, 0, z, limiter)
    q = viscous_pressure(W[f, 0, 0, 0] - W[f - 1, 0, 0, 0], rho[f - 1, 0, 0], rho[f, 0, 0], c[f - 1, 0, 0], c[f, 0, 0], visc)
    a, s = (f - 1, 1.0) if uf >= 0.0 else (f, -1.0)
    rK = rho[a, 0, 0] + s * half_slope_density(rho, p, c, a, 0, 0, 1, 0, 0, limiter)
    eK = (rho[a, 0, 0] * e[a, 0, 0] + s * half_slope_product(rho, e, a, 0, 0, 1, 0, 0, limiter)) / rK
    rd = star_density(rK, x)
    ed = eK + pK / (rK * rK) * (rd - rK)
    return pf + q, uf, q, rd * uf * area0[f] * dt, ed + 0.5 * (uf * uf)


@njit(**KERNEL)
def heun_average(start, second, out, volume, g, totals):
    """The Heun average of the states ``start`` and ``second`` in conserved variables into the
    interior cells of ``out`` (rho, W, E, e; :func:`.muscl.heun_average`), whose totals go to
    ``totals``."""
    rho, W, E, _, _, _ = borrowed(start)
    r2, W2, E2, _, _, _ = borrowed(second)
    r1, W1, E1, e1, _, _ = borrowed(out)
    volume = borrowed(volume)
    sums = (0.0, 0.0, 0.0)
    for i in range(g, rho.shape[0] - g):
        a, b = rho[i, 0, 0], r2[i, 0, 0]
        m = 0.5 * (a + b)
        r1[i, 0, 0] = m
        E1[i, 0, 0] = 0.5 * (a * E[i, 0, 0] + b * E2[i, 0, 0]) / m
        W1[i, 0, 0, 0] = 0.5 * (a * W[i, 0, 0, 0] + b * W2[i, 0, 0, 0]) / m
        internal(W1, E1, e1, i)
        sums = add_totals(sums, r1, W1, E1, volume, i)
    store_totals(sums, totals)


def line_step(state_kernel, T) -> dict:
    """Kernels ``order1`` and ``order2``: one step of a 1D single-material grid, accepted or
    rejected (see the module's docstring), with the EOS's ``state_kernel``; ``march``: many
    accepted steps, with the temperature dispatcher ``T`` (:mod:`shockmix.specialise`) for the
    peaks and probes."""

    @njit(**KERNEL)
    def finish(state, g, kinds, params):
        """The boundary and EOS stages once the interior cells of ``state`` have their rho, W, E
        and e: the ghost cells (whose e equals their source cell's: |W|^2 is the same mirrored),
        then the EOS on every cell; returns the EOS's count of inadmissible states."""
        rho, W, E, e, p, c = borrowed(state)
        fill_line(rho, g, kinds, 1.0)
        fill_line(E, g, kinds, 1.0)
        fill_line(e, g, kinds, 1.0)
        fill_line(W[:, :, :, 0], g, kinds, -1.0)
        n = rho.size
        return state_kernel(rho.reshape(n), e.reshape(n), params, p.reshape(n), c.reshape(n))

    @njit(**KERNEL)
    def pass1(a, b, Wb, Eb, volume, area0, g, kinds, dt, visc, h, out, totals):
        """One pass of order 1 from the state ``a`` into the interior cells of ``b`` (rho, W, E, e);
        adds the boundary outflow to ``out``, the new totals to ``totals``; returns the largest
        outflow fraction. A sweep over the faces for the Euler stage, the ghost cells of ``Wb``,
        ``Eb``, a sweep for the Lagrange and final stages."""
        rho, W, E, e, p, c = borrowed(a)
        rho_n, W_n, E_n, e_n, _, _ = borrowed(b)
        Wb, Eb, volume, area0 = borrowed(Wb), borrowed(Eb), borrowed(volume), borrowed(area0)
        n0 = rho.shape[0]
        p_lo = w_lo = q_lo = 0.0
        ends = np.zeros((2, 4))  # per boundary face: p_f, W_f, mass flux, donor cell
        for f in range(g, n0 - g + 1):
            p_hi, w_hi, q_hi = face1(rho, W, p, c, f, visc)
            if f > g:
                wb, eb = euler_cell(rho, W, E, p, volume, area0, f - 1, dt, p_lo, w_lo, q_lo, p_hi, w_hi, q_hi)
                Wb[f - 1, 0, 0, 0] = wb
                Eb[f - 1, 0, 0] = heated(eb, rho, W, e, c, volume, area0, f - 1, dt, h)
            p_lo, w_lo, q_lo = p_hi, w_hi, q_hi
            if f == g or f == n0 - g:
                ends[0 if f == g else 1, 0], ends[0 if f == g else 1, 1] = p_hi, w_hi
        fill_line(Eb, g, kinds, 1.0)
        fill_line(Wb[:, :, :, 0], g, kinds, -1.0)
        worst = 0.0
        sums = (0.0, 0.0, 0.0)
        m_lo, d_lo = 0.0, g
        for f in range(g, n0 - g + 1):
            m_hi, d_hi = mass_flux1(rho, Wb, area0, f, dt)
            if f > g:
                i = f - 1
                frac = final_cell(rho, volume, i, Wb[i, 0, 0, 0], Eb[i, 0, 0], m_lo, m_hi, Eb[d_lo, 0, 0], Eb[d_hi, 0, 0], Wb[d_lo, 0, 0, 0], Wb[d_hi, 0, 0, 0], rho_n, W_n, E_n)
                worst = max(worst, frac)
                internal(W_n, E_n, e_n, i)
                sums = add_totals(sums, rho_n, W_n, E_n, volume, i)
            m_lo, d_lo = m_hi, d_hi
            if f == g or f == n0 - g:
                ends[0 if f == g else 1, 2], ends[0 if f == g else 1, 3] = m_hi, d_hi
        for side in range(2):
            if kinds[0, side] != PERIODIC:
                f, d = g if side == 0 else n0 - g, int(ends[side, 3])
                add_outflow(out, -1.0 if side == 0 else 1.0, ends[side, 2], Wb[d, 0, 0, 0], ends[side, 0], ends[side, 1], Eb[d, 0, 0], area0[f], dt)
        store_totals(sums, totals)
        return worst

    @njit(**KERNEL)
    def pass2(a, b, volume, area0, g, kinds, dt, visc, h, limiter, out):
        """One pass of order 2 from the state ``a`` into the interior cells of ``b``, as
        :func:`pass1` (no totals: the Heun average follows): one sweep over the faces."""
        rho, W, E, e, p, c = borrowed(a)
        rho_n, W_n, E_n, e_n, _, _ = borrowed(b)
        volume, area0 = borrowed(volume), borrowed(area0)
        n0 = rho.shape[0]
        worst = 0.0
        p_lo = u_lo = q_lo = m_lo = e_lo = 0.0
        for f in range(g, n0 - g + 1):
            p_hi, u_hi, q_hi, m_hi, e_hi = face2(rho, W, e, p, c, area0, f, dt, limiter, visc)
            if (f == g and kinds[0, 0] != PERIODIC) or (f == n0 - g and kinds[0, 1] != PERIODIC):
                add_outflow(out, -1.0 if f == g else 1.0, m_hi, u_hi, p_hi, u_hi, e_hi, area0[f], dt)
            if f > g:
                i = f - 1
                wb, eb = euler_cell(rho, W, E, p, volume, area0, i, dt, p_lo, u_lo, q_lo, p_hi, u_hi, q_hi)
                eb = heated(eb, rho, W, e, c, volume, area0, i, dt, h)
                worst = max(worst, final_cell(rho, volume, i, wb, eb, m_lo, m_hi, e_lo, e_hi, u_lo, u_hi, rho_n, W_n, E_n))
                internal(W_n, E_n, e_n, i)
            p_lo, u_lo, q_lo, m_lo, e_lo = p_hi, u_hi, q_hi, m_hi, e_hi
        return worst

    @njit(**KERNEL)
    def order1(a, b, Wb, Eb, volume, area0, g, kinds, dt, av, h, params, limit, out, totals):
        """One step of order 1 from the state ``a`` into ``b`` (each ``(rho, W, E, e, p, c)``), whose
        domain totals (:func:`.fields.totals`) go to ``totals``; ``Wb``, ``Eb`` scratch."""
        frac = pass1(a, b, Wb, Eb, volume, area0, g, kinds, dt, viscosity(av), h, out, totals)
        if not frac <= limit:
            return OUTFLOW, 0, frac, 0
        n_bad = finish(b, g, kinds, params)
        return (INADMISSIBLE if n_bad else ACCEPTED), 0, frac, n_bad

    @njit(**KERNEL)
    def order2(a, b, spare, volume, area0, g, kinds, dt, av, h, limiter, params, limit, out, totals):
        """One step of order 2 (Heun): a pass from the state ``a`` into ``b``, one from there into
        ``spare`` (each ``(rho, W, E, e, p, c)``), their average in conserved variables into ``b``,
        whose totals go to ``totals``."""
        visc = viscosity(av)
        source, target = a, b
        frac = 0.0
        for which in range(2):
            frac = pass2(source, target, volume, area0, g, kinds, dt, visc, h, limiter, out)
            if not frac <= limit:
                return OUTFLOW, which, frac, 0
            n_bad = finish(target, g, kinds, params)
            if n_bad:
                return INADMISSIBLE, which, frac, n_bad
            source, target = b, spare
        for q in range(out.size):
            out[q] *= 0.5
        heun_average(a, spare, b, volume, g, totals)
        n_bad = finish(b, g, kinds, params)
        return (INADMISSIBLE_AVERAGE if n_bad else ACCEPTED), 1, frac, n_bad

    @njit(**INLINE_KERNEL)
    def beyond(best, a, sign):
        """The extreme of ``a`` beyond ``best`` (above with ``sign`` 1, below with -1) and its first
        index, as :meth:`shockmix.summary.Peaks._beyond`: over the finite values where ``a`` has a
        nan; (best, -1) where none lies beyond."""
        has_nan = False
        for v in a:
            has_nan = has_nan or v != v
        value, found = 0.0, False
        for v in a:
            if (not has_nan or abs(v) < np.inf) and (not found or sign * v > sign * value):
                value, found = v, True
        if not found or not sign * value > sign * best:
            return best, -1
        for i in range(a.size):
            if a[i] == value:
                return value, i
        return best, -1

    @njit(**KERNEL)
    def march(order, a, b, spare, Wb, Eb, volume, area0, g, kinds, av, h, limiter, params, limit, inv_dx, cfl, t, stop, steps, n,
              t_every, prms, peaks, times, dts, totals, flux, probe_cells, probes, scratch):
        """Up to ``steps`` accepted steps from time ``t`` (after ``n`` steps) towards ``stop``, as
        :meth:`shockmix.simulation.Simulation._step` takes them (CFL step, shortened to land on
        ``stop``), ending before the first attempt that would be rejected. ``a``, ``b``, ``spare``
        are the accepted state, the candidate and (order 2) the spare as ``(rho, W, E, e, p, c)``;
        an odd number of steps leaves the accepted state in the candidate's arrays.

        Per step ``k`` it records ``times[k]``, ``dts[k]``, ``totals[k]``, the cumulative boundary
        outflow ``flux[k + 1]`` (``flux[0]`` the outflow before) and, at the cells
        ``probe_cells``, p, rho and T into ``probes[k]`` (3 values a probe; 2D: a C-ordered array
        of 3 or more dimensions would break the contract of :class:`~.options.CellKernel`). It
        updates ``peaks``, rows (value, t, cell) of p, T and the lowest T, as
        :class:`shockmix.summary.Peaks` does (T after every ``t_every``-th step, in ``scratch``,
        one entry per cell). Returns the number of steps taken and the code of the attempt that
        ended the march (:data:`ACCEPTED` when it reached ``stop`` or ``steps``)."""
        code = ACCEPTED
        k = 0
        nq = totals.shape[1]
        interior = scratch[: a[0].shape[0] - 2 * g]
        while k < steps and t < stop:
            rate = 0.0
            W, c = a[1], a[5]
            for i in range(g, W.shape[0] - g):
                r = 0.0
                r += (abs(W[i, 0, 0, 0]) + c[i, 0, 0]) * inv_dx
                rate = max(rate, r)
            dt = min(cfl / rate if rate > 0.0 else np.inf, stop - t)
            out = np.zeros(nq)
            if order == 1:
                code, _, _, _ = order1(a, b, Wb, Eb, volume, area0, g, kinds, dt, av, h, params, limit, out, totals[k])
            else:
                code, _, _, _ = order2(a, b, spare, volume, area0, g, kinds, dt, av, h, limiter, params, limit, out, totals[k])
            if code != ACCEPTED:
                break
            a, b = b, a
            t = stop if dt == stop - t else t + dt
            n += 1
            times[k], dts[k] = t, dt
            for q in range(nq):
                flux[k + 1, q] = flux[k, q] + out[q]
            rho, e, p = a[0], a[3], a[4]
            for j in range(probe_cells.shape[0]):
                i = probe_cells[j]
                probes[k, 3 * j] = p[i, 0, 0]
                probes[k, 3 * j + 1] = rho[i, 0, 0]
                probes[k, 3 * j + 2] = T(0, rho[i, 0, 0], e[i, 0, 0], prms)
            value, i = beyond(peaks[0, 0], p[g : p.shape[0] - g, 0, 0], 1.0)
            if i >= 0:
                peaks[0, 0], peaks[0, 1], peaks[0, 2] = value, t, i
            if n % t_every == 0:
                for i in range(interior.size):
                    interior[i] = T(0, rho[g + i, 0, 0], e[g + i, 0, 0], prms)
                for row, sign in ((1, 1.0), (2, -1.0)):
                    value, i = beyond(peaks[row, 0], interior, sign)
                    if i >= 0:
                        peaks[row, 0], peaks[row, 1], peaks[row, 2] = value, t, i
            k += 1
        return k, code

    return {"order1": order1, "order2": order2, "march": march}
