"""Second-order variant of the split step (``numerics.order: 2``).

Same stages and flux form as :mod:`.split_step`, with limited piecewise-linear
(MUSCL) face values, in the spirit of D. V. Sadin's hybrid large-particle schemes
(e.g. Comput. Math. Math. Phys. 56, 2016); the construction below is shockmix's own.
Each face carries the linearised (acoustic) Riemann problem between the reconstructed
states ``L+`` and ``R-`` (limited slopes of p, u, rho, rho e; :mod:`.reconstruction`),

    p* = (p_L+ + p_R-)/2 - Z_f (u_R- - u_L+)/2,   u* = (u_L+ + u_R-)/2 - (p_R- - p_L+)/(2 Z_f)

with ``Z_f = rho_f c_f`` the acoustic impedance of the face, sampled at the face as
Godunov's method samples its Riemann solution (Toro's PVRS, *Riemann Solvers and
Numerical Methods for Fluid Dynamics*, 3rd ed., section 9.3): the state on the upwind
side ``K`` of the contact, behind ``K``'s acoustic wave (the "star" state), or ``K``'s
own state when that wave is supersonic (``|u_K| >= c_K`` towards the face).

* Euler stage: ``p_f``, ``u_f`` of that sampled state.
* Lagrange stage: ``dM_f = rho_d u_f A_f dt`` with the star density ``rho_d`` (the
  reconstructed upwind density moved along the acoustic isentrope, :func:`star_density`);
  the donor's specific internal energy ``e_d = e_K + p_K (rho_d - rho_K) / rho_K^2``
  (isentropic) and normal velocity ``u_f`` go to face arrays.
* Final stage: the donor W is ``u_f`` normal to the face and the reconstructed upwind
  tangential components; the donor E is ``e_d + |W_d|^2 / 2``.

Transporting the star state, not the upwind reconstructed state, is what makes the
dissipation upwind per wave: with the reconstructed upwind state as donor (the previous
construction) the acoustic waves are damped at ``c + |u|`` (Lagrangian acoustic
dissipation ``c`` plus donor-cell ``|u|``) instead of ``|u -+ c|``, 33 times too much for the
slow wave of the Sod rarefaction's tail. In single-material scenes the internal energy is
reconstructed as ``rho e`` (uniform across a contact of an ideal or stiffened gas, so a
contact keeps its pressure) and the density slope is superbee at contacts
(:func:`.reconstruction.half_slope_density`). Multi-material scenes reconstruct ``rho`` and
the specific ``e`` with the scene's limiter, like the constituents' ``Y``, ``phi``, ``q``
(:mod:`.transport_fractions`), and keep the reconstructed upwind density as the donor's
(no star correction): the constituents' volumes ``phi`` travel per unit mass, so a star
density would strain water and air alike, and the fixed-volume closure then fails (the
water-air tube with ``energy_redistribution``, at step 29).

Each pass is a forward-Euler step ``U + dt L(U)`` of one spatial operator (all face values
from time level n), which is what makes the average of two passes second order in time.
The final stage's loop stays separate from :func:`.split_step.final_stage`: one kernel for
both orders measured 20 % slower in the first-order final stage (16.4 against 13.6 ms per
1e6 cells, one thread).

Time integration (two such passes averaged in conserved variables, Heun's SSP-RK2)
is done by the scheduler. Measured (``tests/test_second_order.py``): orders 1.95 (density
advection) and 1.93 (linear acoustics) on smooth periodic problems; Sod at N = 400:
L1(rho) = 8.50e-4.
"""

from numba import njit, prange

from .options import INLINE, PARALLEL, PARALLEL_ONLY, cell_kernel
from .reconstruction import half_slope, half_slope_density, half_slope_product, half_slope_w
from .split_step import _face_area, _offset, face_areas, hoop_viscosity, n_rows, pressure_force, row, transported, viscosity, viscous_pressure

@njit(**INLINE)
def _riemann(p, c, cs, W, d, iL, jL, kL, iR, jR, kR, di, dj, dk, z, limiter):
    """Linearised (acoustic) Riemann problem between the reconstructed states ``L+``, ``R-``
    of a face, sampled at the face: ``(p_f, u_f, x, p_K)``. ``K`` is the upwind side of
    the contact (the lower cell when ``u_f >= 0``), ``x`` the strength of its acoustic
    wave (velocity jump over c_K, positive in compression), ``p_K`` its reconstructed
    pressure. A supersonic face (``|u_K| >= cs_K`` towards it) takes the upwind state (``x = 0``);
    ``cs`` is ``c`` in single-material scenes and the frozen speed in mixtures (the CFL speed,
    ``State.cf``: a mixed cell's low Wood speed would make it "supersonic" and cut the acoustic
    coupling of its faces)."""
    pL = p[iL, jL, kL] + half_slope(p, iL, jL, kL, di, dj, dk, limiter)
    pR = p[iR, jR, kR] - half_slope(p, iR, jR, kR, di, dj, dk, limiter)
    uL = W[iL, jL, kL, d] + half_slope_w(W, d, iL, jL, kL, di, dj, dk, limiter)
    uR = W[iR, jR, kR, d] - half_slope_w(W, d, iR, jR, kR, di, dj, dk, limiter)
    if not z > 0.0:
        return 0.5 * (pL + pR), 0.5 * (uL + uR), 0.0, pL
    ps = 0.5 * (pL + pR) - 0.5 * z * (uR - uL)
    us = 0.5 * (uL + uR) - 0.5 * (pR - pL) / z
    if us >= 0.0:
        cK = c[iL, jL, kL]
        if uL >= cs[iL, jL, kL]:
            return pL, uL, 0.0, pL
        return ps, us, (uL - us) / cK, pL
    cK = c[iR, jR, kR]
    if uR <= -cs[iR, jR, kR]:
        return pR, uR, 0.0, pR
    return ps, us, (us - uR) / cK, pR


@njit(**INLINE)
def _impedance(rho, c, iL, jL, kL, iR, jR, kR):
    return 0.25 * (rho[iL, jL, kL] + rho[iR, jR, kR]) * (c[iL, jL, kL] + c[iR, jR, kR])


@njit(**INLINE)
def _acoustic_face(p, rho, c, cs, W, d, iL, jL, kL, iR, jR, kR, di, dj, dk, limiter, av):
    """(p_f, u_f) of the sampled acoustic Riemann problem between reconstructed face
    states, and the artificial viscous pressure q of the face (added to p_f)."""
    z = _impedance(rho, c, iL, jL, kL, iR, jR, kR)
    pf, uf, _, _ = _riemann(p, c, cs, W, d, iL, jL, kL, iR, jR, kR, di, dj, dk, z, limiter)
    return pf, uf, viscous_pressure(W[iR, jR, kR, d] - W[iL, jL, kL, d], rho[iL, jL, kL], rho[iR, jR, kR], c[iL, jL, kL], c[iR, jR, kR], av)


@njit(**INLINE)
def star_density(rK, x):
    """Density behind an acoustic wave of strength ``x`` from ``rK``: the constant-c isentrope
    ``rK exp(x)`` to second order in ``x``, as ``1 + x + x^2/2`` in compression and
    ``1 / (1 - x + x^2/2)`` in expansion: positive for any strength, no exponential growth in
    strong collisions, and no ``exp`` call (measured at about 1/6 of the Lagrange stage's time)."""
    if x >= 0.0:
        return rK * (1.0 + x * (1.0 + 0.5 * x))
    return rK / (1.0 - x * (1.0 - 0.5 * x))


@cell_kernel(PARALLEL_ONLY)
def euler_stage2(rho, W, E, p, c, cs, volume, area0, area1, area2, ghosts, dt, av, limiter, Wb, Eb):
    """Stage 1, second order: pressure forces with the sampled acoustic face states (viscosity
    and axis cell as in :func:`.split_step.euler_stage`)."""
    n0, n1 = rho.shape[0], rho.shape[1]
    g0 = ghosts[0]
    nd = W.shape[3]
    visc = viscosity(av)
    for r in prange(n_rows(rho.shape, ghosts)):
        j, k = row(r, ghosts, n1)
        for i in range(g0, n0 - g0):
            scale = dt / (rho[i, j, k] * volume[i])
            dE = 0.0
            for d in range(nd):
                Wb[i, j, k, d] = W[i, j, k, d]
            for d in range(3):
                if ghosts[d] == 0:
                    continue
                di, dj, dk = _offset(d)
                a_lo, a_hi = face_areas(d, area0[i], area0[i + 1], area1[i], area2[i])
                p_lo, w_lo, q_lo = _acoustic_face(p, rho, c, cs, W, d, i - di, j - dj, k - dk, i, j, k, di, dj, dk, limiter, visc)
                p_hi, w_hi, q_hi = _acoustic_face(p, rho, c, cs, W, d, i, j, k, i + di, j + dj, k + dk, di, dj, dk, limiter, visc)
                p_lo += q_lo
                p_hi += q_hi
                Wb[i, j, k, d] -= scale * pressure_force(p_lo, p_hi, p[i, j, k] + hoop_viscosity(q_lo, q_hi, a_lo), a_lo, a_hi)
                dE += p_hi * w_hi * a_hi - p_lo * w_lo * a_lo
            Eb[i, j, k] = E[i, j, k] - scale * dE


@cell_kernel(PARALLEL_ONLY)
def lagrange_stage2(rho, W, e, p, c, cs, area0, area1, area2, ghosts, dt, limiter, single, dM, u_face, e_face):
    """Stage 2, second order: mass fluxes ``dM = rho_f u_f A dt`` with the face velocity
    and the upwind star density of the sampled acoustic Riemann problem; the donor's
    normal velocity ``u_f`` and specific internal energy (reconstructed upwind ``e`` moved
    along the isentrope, de = p drho / rho^2) go to ``u_face``, ``e_face``."""
    n0, n1 = rho.shape[0], rho.shape[1]
    for d in range(3):
        if ghosts[d] == 0:
            continue
        di, dj, dk = _offset(d)
        for r in prange(n_rows(rho.shape, ghosts, dj, dk)):
            j, k = row(r, ghosts, n1, dj)
            for i in range(ghosts[0], n0 - ghosts[0] + di):
                iL, jL, kL = i - di, j - dj, k - dk
                z = _impedance(rho, c, iL, jL, kL, i, j, k)
                _, uf, x, pK = _riemann(p, c, cs, W, d, iL, jL, kL, i, j, k, di, dj, dk, z, limiter)
                if uf >= 0.0:
                    a, b, q, s = iL, jL, kL, 1.0
                else:
                    a, b, q, s = i, j, k, -1.0
                if single:
                    rK = rho[a, b, q] + s * half_slope_density(rho, p, c, a, b, q, di, dj, dk, limiter)
                    eK = (rho[a, b, q] * e[a, b, q] + s * half_slope_product(rho, e, a, b, q, di, dj, dk, limiter)) / rK
                else:
                    rK = rho[a, b, q] + s * half_slope(rho, a, b, q, di, dj, dk, limiter)
                    eK = e[a, b, q] + s * half_slope(e, a, b, q, di, dj, dk, limiter)
                rd = star_density(rK, x) if single else rK  # see the module's docstring
                dM[i, j, k, d] = rd * uf * _face_area(d, area0[i], area1[i], area2[i]) * dt
                u_face[i, j, k, d] = uf
                e_face[i, j, k, d] = eK + pK / (rK * rK) * (rd - rK)


@njit(**INLINE)
def _face_values(W, dM, u_face, e_face, d, i, j, k, di, dj, dk, limiter, nd):
    """Donor (E, W_0, W_1, W_2) at the lower face of (i, j, k) along d: the face velocity
    normal to it, the reconstructed upwind tangential components, the energy of the
    Lagrange stage's donor state."""
    if dM[i, j, k, d] >= 0.0:
        a, b, e, s = i - di, j - dj, k - dk, 1.0
    else:
        a, b, e, s = i, j, k, -1.0
    w0 = W[a, b, e, 0] + s * half_slope_w(W, 0, a, b, e, di, dj, dk, limiter) if d != 0 else u_face[i, j, k, d]
    w1 = 0.0
    if nd > 1:
        w1 = W[a, b, e, 1] + s * half_slope_w(W, 1, a, b, e, di, dj, dk, limiter) if d != 1 else u_face[i, j, k, d]
    w2 = 0.0
    if nd > 2:
        w2 = W[a, b, e, 2] + s * half_slope_w(W, 2, a, b, e, di, dj, dk, limiter) if d != 2 else u_face[i, j, k, d]
    return e_face[i, j, k, d] + 0.5 * (w0 * w0 + w1 * w1 + w2 * w2), w0, w1, w2


@cell_kernel(PARALLEL_ONLY)
def final_stage2(rho, Wb, Eb, W, dM, u_face, e_face, volume, ghosts, limiter, rho_new, W_new, E_new, worst):
    """Stage 3, second order: transport of the donor values of the Lagrange stage's face
    states (:func:`_face_values`) by the mass fluxes. Returns the largest outflow fraction of a cell's
    mass, as :func:`.split_step.final_stage`."""
    n0, n1 = rho.shape[0], rho.shape[1]
    g0 = ghosts[0]
    nd = Wb.shape[3]
    rows = n_rows(rho.shape, ghosts)
    for r in prange(rows):
        j, k = row(r, ghosts, n1)
        w = 0.0
        for i in range(g0, n0 - g0):
            mass = rho[i, j, k] * volume[i]
            net = 0.0
            out = 0.0
            fe = 0.0
            f0 = 0.0
            f1 = 0.0
            f2 = 0.0
            for d in range(3):
                if ghosts[d] == 0:
                    continue
                di, dj, dk = _offset(d)
                m_lo = dM[i, j, k, d]
                m_hi = dM[i + di, j + dj, k + dk, d]
                eh, h0, h1, h2 = _face_values(W, dM, u_face, e_face, d, i + di, j + dj, k + dk, di, dj, dk, limiter, nd)
                el, l0, l1, l2 = _face_values(W, dM, u_face, e_face, d, i, j, k, di, dj, dk, limiter, nd)
                net += m_hi - m_lo
                out += max(m_hi, 0.0) - min(m_lo, 0.0)
                fe += eh * m_hi - el * m_lo
                f0 += h0 * m_hi - l0 * m_lo
                f1 += h1 * m_hi - l1 * m_lo
                f2 += h2 * m_hi - l2 * m_lo
            new_mass = mass - net
            rho_new[i, j, k] = rho[i, j, k] - net / volume[i]
            E_new[i, j, k] = transported(Eb[i, j, k], net, fe, new_mass)
            W_new[i, j, k, 0] = transported(Wb[i, j, k, 0], net, f0, new_mass)
            if nd > 1:
                W_new[i, j, k, 1] = transported(Wb[i, j, k, 1], net, f1, new_mass)
            if nd > 2:
                W_new[i, j, k, 2] = transported(Wb[i, j, k, 2], net, f2, new_mass)
            w = max(w, out / mass)
        worst[r] = w
    return worst[:rows].max()


@cell_kernel(PARALLEL)
def heun_average(rho0, W0, E0, rho2, W2, E2, ghosts, rho, W, E):
    """Heun (SSP-RK2) average in conserved variables: rho = (rho0 + rho2)/2,
    rho W = (rho0 W0 + rho2 W2)/2, rho E likewise (into ``rho, W, E``, interior)."""
    n0, n1 = rho.shape[0], rho.shape[1]
    nd = W.shape[3]
    for r in prange(n_rows(rho.shape, ghosts)):
        j, k = row(r, ghosts, n1)
        for i in range(ghosts[0], n0 - ghosts[0]):
            a, b = rho0[i, j, k], rho2[i, j, k]
            m = 0.5 * (a + b)
            rho[i, j, k] = m
            E[i, j, k] = 0.5 * (a * E0[i, j, k] + b * E2[i, j, k]) / m
            for q in range(nd):
                W[i, j, k, q] = 0.5 * (a * W0[i, j, k, q] + b * W2[i, j, k, q]) / m

