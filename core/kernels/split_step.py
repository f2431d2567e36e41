"""The three stages of the large-particles split step (Belotserkovskii & Davydov),
in finite-volume form on padded 3D arrays in Fortran order (x fastest), indexed
``[i, j, k]``; ``W[i, j, k, d]`` is velocity component ``d``.

For cell ``c`` with neighbours ``L``/``R`` along axis ``d``, face ``f`` between them:

  Euler    p_f = (p_L + p_R)/2 + q_f,  W_f = (W_L + W_R)/2                (W^n)
           Wbar_d = W_d - dt/(rho V) [p_R' A_R - p_L' A_L - (p_c + q_c) (A_R - A_L)]
           Ebar   = E   - dt/(rho V) sum_d [p_f W_f,d A_f]_L^R
  Lagrange dM_f = rho_donor Wbar_f,d A_f dt,  Wbar_f = (Wbar_L + Wbar_R)/2,
           donor = upwind cell of the face
  final    rho^{n+1} V = rho V - sum_f dM_f
           rho^{n+1} V X^{n+1} = rho V Xbar - sum_f Xbar_donor dM_f   (X = W_d, E)

The hoop term ``(p_c + q_c) (A_R - A_L)`` vanishes exactly in Cartesian grids. In
curvilinear grids the face viscous pressure ``q`` is a stress normal to its face (uniaxial
along r: ``q_c = 0``, the viscous force ``-(1/A) d(A q)/dr`` and the heating ``-q du/dr``, no
work on the convergence ``u/r`` of the flow), except in the cell on the axis (lower face
area exactly 0), where the compression is isotropic and ``q_c = (q_L + q_R)/2`` makes q a
scalar pressure: without it nothing pushes back on the axis cell, whose velocity then stays
near the inflow's. With a heat flux coefficient ``h > 0``, :func:`add_heat_flux` then adds
the artificial heat flux ``H_f`` of :func:`heat_flux` through every face to the energy:
``Ebar -= dt/(rho V) sum_d [H_f A_f]_L^R`` (a separate pass: the Euler stage without it
keeps its speed).
``dM[i, j, k, d]`` is the flux through the lower face of cell ``(i, j, k)`` along
``d``, positive along +d. Every face value is computed with its two cells in
(lower, upper) order, so both cells of a face see the same bits and the sums
telescope: mass, momentum and energy are conserved to round-off.

Loops run over rows ``(j, k)`` (threaded with ``prange``) and, innermost and
contiguous, over ``i``.
"""

from numba import njit, prange

from .options import INLINE, PARALLEL, cell_kernel


@njit(**INLINE)
def _offset(d):
    return (1, 0, 0) if d == 0 else ((0, 1, 0) if d == 1 else (0, 0, 1))


@njit(**INLINE)
def row(r, ghosts, n1, extra1=0):
    """(j, k) of interior row ``r`` (rows of axis 1 and 2, ``extra1`` more along axis 1)."""
    m1 = n1 - 2 * ghosts[1] + extra1
    return ghosts[1] + r % m1, ghosts[2] + r // m1


@njit(**INLINE)
def n_rows(shape, ghosts, extra1=0, extra2=0):
    return (shape[1] - 2 * ghosts[1] + extra1) * (shape[2] - 2 * ghosts[2] + extra2)


@njit(**INLINE)
def _face_area(d, a0, a1, a2):
    """Area of the lower face along ``d`` of a cell whose lower faces along axes 0, 1, 2 have
    the areas ``a0``, ``a1``, ``a2`` (``area0[i]``, ``area1[i]``, ``area2[i]`` of its row ``i`` of
    axis 0). The helpers of the stages take scalars: numba increments and decrements the
    reference count of every array passed to an inlined helper, at each call, in serial code."""
    if d == 0:
        return a0
    return a1 if d == 1 else a2


@njit(**INLINE)
def face_areas(d, a0, a0_hi, a1, a2):
    """Areas ``(A_lo, A_hi)`` of the lower and upper faces along ``d`` of a cell (``a0_hi`` its
    upper face along axis 0; along axes 1 and 2 both faces have the area, which depends on
    axis 0 only)."""
    a_lo = _face_area(d, a0, a1, a2)
    return a_lo, (a0_hi if d == 0 else a_lo)


@njit(**INLINE)
def pressure_force(p_lo, p_hi, p_c, a_lo, a_hi):
    """R = [p_f A_f]_lo^hi - p_c (A_hi - A_lo): minus the net pressure force along one axis,
    hoop term included (Wbar = W - dt R / (rho V)).

    With equal face areas (Cartesian axes, z in r-z) it is p_hi A - p_lo A, products of face
    values that both cells of a face share bit for bit, so momentum telescopes; with unequal
    areas (the r axis) it is (p_hi - p_c) A_hi - (p_lo - p_c) A_lo, exactly zero for a
    uniform pressure, so a fluid at rest stays at rest bit for bit.
    """
    if a_hi == a_lo:
        return p_hi * a_hi - p_lo * a_lo
    return (p_hi - p_c) * a_hi - (p_lo - p_c) * a_lo


@njit(**INLINE)
def transported(X, net, flux, new_mass):
    """X^{n+1} from rho^{n+1} V X^{n+1} = rho V X - flux with rho^{n+1} V = rho V - net,
    written X + (X net - flux) / (rho^{n+1} V): a cell that exchanges nothing keeps X bit for bit."""
    return X + (X * net - flux) / new_mass


@njit(**INLINE)
def viscous_pressure(du, rho_l, rho_r, c_l, c_r, av):
    """Artificial viscous pressure q of a face [Pa], ``av = (a, b, a_x, s_x)`` (a tuple:
    :func:`viscosity`), ``du`` the jump of the normal velocity, ``rho_l, rho_r, c_l, c_r``
    the two cells' density and sound speed: q = rho_f (a c_f + b |du|) |du| in compression
    (du < 0); q = -rho_f c_f du (a_x + s_x du / (du + c_f)) in expansion (du > 0): a linear
    acoustic term and one that grows to rho_f c_f du only in expansions faster than sound."""
    if (du < 0.0 and (av[0] > 0.0 or av[1] > 0.0)) or (du > 0.0 and (av[2] > 0.0 or av[3] > 0.0)):
        rho_f = 0.5 * (rho_l + rho_r)
        c_f = 0.5 * (c_l + c_r)
        if du < 0.0:
            return rho_f * (av[0] * c_f - av[1] * du) * (-du)
        return -rho_f * c_f * du * (av[2] + av[3] * du / (du + c_f))
    return 0.0


@njit(**INLINE)
def viscosity(av):
    """The coefficients ``(a, b, a_x, s_x)`` of the array ``av`` as a tuple, for :func:`viscous_pressure`."""
    return av[0], av[1], av[2], av[3]


@njit(**INLINE)
def heat_flux(du, rho_l, rho_r, c_l, c_r, e_l, e_r, h):
    """Artificial heat flux through a face [W/m^2], positive along +d, after Noh (J. Comput.
    Phys. 72, 78, 1987): ``H = h rho_m c_m (e_L - e_R)`` where the face is in compression
    (normal velocity jump ``du < 0``), 0 elsewhere; ``rho_m``, ``c_m`` the smaller of the two
    cells' density and sound speed, ``e`` the specific internal energy. Noh's
    ``h rho c dx de/dx`` with the gradient over the face; the smaller values bound the energy a
    cell exchanges per step by ``h CFL (A_lo + A_hi) dx / V`` of its own (2 h CFL; 3 h CFL in
    a sphere's centre cell)."""
    if du < 0.0:
        return h * min(rho_l, rho_r) * min(c_l, c_r) * (e_l - e_r)
    return 0.0


@cell_kernel(PARALLEL)
def add_heat_flux(rho, W, e, c, volume, area0, area1, area2, ghosts, dt, h, Eb):
    """``Eb -= dt/(rho V) sum_d [H_f A_f]_lower^upper`` with the heat flux :func:`heat_flux` of
    coefficient ``h`` of the state ``rho, W, e, c`` (ghosts included; interior cells of ``Eb``,
    the caller fills its ghosts)."""
    n0, n1 = rho.shape[0], rho.shape[1]
    g0 = ghosts[0]
    for r in prange(n_rows(rho.shape, ghosts)):
        j, k = row(r, ghosts, n1)
        for i in range(g0, n0 - g0):
            dE = 0.0
            for d in range(3):
                if ghosts[d] == 0:
                    continue
                di, dj, dk = _offset(d)
                a_lo, a_hi = face_areas(d, area0[i], area0[i + 1], area1[i], area2[i])
                iL, jL, kL, iR, jR, kR = i - di, j - dj, k - dk, i + di, j + dj, k + dk
                h_lo = heat_flux(W[i, j, k, d] - W[iL, jL, kL, d], rho[iL, jL, kL], rho[i, j, k], c[iL, jL, kL], c[i, j, k], e[iL, jL, kL], e[i, j, k], h)
                h_hi = heat_flux(W[iR, jR, kR, d] - W[i, j, k, d], rho[i, j, k], rho[iR, jR, kR], c[i, j, k], c[iR, jR, kR], e[i, j, k], e[iR, jR, kR], h)
                dE += h_hi * a_hi - h_lo * a_lo
            Eb[i, j, k] -= dt / (rho[i, j, k] * volume[i]) * dE


@njit(**INLINE)
def hoop_viscosity(q_lo, q_hi, a_lo):
    """Viscous part ``q_c`` of the hoop term of a cell along r: the mean of its face viscous
    pressures in the cell on the axis (``a_lo = 0``, isotropic compression), 0 elsewhere
    (a stress normal to the faces)."""
    return 0.5 * (q_lo + q_hi) if a_lo == 0.0 else 0.0


@cell_kernel(PARALLEL)
def euler_stage(rho, W, E, p, c, volume, area0, area1, area2, ghosts, dt, av, Wb, Eb):
    """Stage 1: intermediate velocity ``Wb`` and energy ``Eb`` from pressure forces (with the
    artificial viscosity ``av``)."""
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
                iL, jL, kL, iR, jR, kR = i - di, j - dj, k - dk, i + di, j + dj, k + dk
                a_lo, a_hi = face_areas(d, area0[i], area0[i + 1], area1[i], area2[i])
                w_l, w_c, w_r = W[iL, jL, kL, d], W[i, j, k, d], W[iR, jR, kR, d]
                q_lo = viscous_pressure(w_c - w_l, rho[iL, jL, kL], rho[i, j, k], c[iL, jL, kL], c[i, j, k], visc)
                q_hi = viscous_pressure(w_r - w_c, rho[i, j, k], rho[iR, jR, kR], c[i, j, k], c[iR, jR, kR], visc)
                p_lo = 0.5 * (p[iL, jL, kL] + p[i, j, k]) + q_lo
                p_hi = 0.5 * (p[i, j, k] + p[iR, jR, kR]) + q_hi
                w_lo = 0.5 * (w_l + w_c)
                w_hi = 0.5 * (w_c + w_r)
                p_c = p[i, j, k] + hoop_viscosity(q_lo, q_hi, a_lo)
                Wb[i, j, k, d] -= scale * pressure_force(p_lo, p_hi, p_c, a_lo, a_hi)
                dE += p_hi * w_hi * a_hi - p_lo * w_lo * a_lo
            Eb[i, j, k] = E[i, j, k] - scale * dE


@cell_kernel(PARALLEL)
def lagrange_stage(rho, Wb, area0, area1, area2, ghosts, dt, dM):
    """Stage 2: donor-cell mass flux through every face of the grid's active axes."""
    n0, n1 = rho.shape[0], rho.shape[1]
    for d in range(3):
        if ghosts[d] == 0:
            continue
        di, dj, dk = _offset(d)
        for r in prange(n_rows(rho.shape, ghosts, dj, dk)):
            j, k = row(r, ghosts, n1, dj)
            for i in range(ghosts[0], n0 - ghosts[0] + di):
                wf = 0.5 * (Wb[i - di, j - dj, k - dk, d] + Wb[i, j, k, d])
                donor = rho[i - di, j - dj, k - dk] if wf >= 0.0 else rho[i, j, k]
                dM[i, j, k, d] = donor * wf * _face_area(d, area0[i], area1[i], area2[i]) * dt


@njit(**INLINE)
def _donor(flux, i, j, k, di, dj, dk):
    """The donor cell of the lower face of (i, j, k) along the axis of the unit offset
    (di, dj, dk), whose mass flux is ``flux``: the upwind one."""
    if flux >= 0.0:
        return i - di, j - dj, k - dk
    return i, j, k


@cell_kernel(PARALLEL)
def final_stage(rho, Wb, Eb, dM, volume, ghosts, rho_new, W_new, E_new, worst):
    """Stage 3: transport of mass, momentum and energy by the mass fluxes.

    Returns the largest fraction of a cell's mass that leaves it in this step (the
    positivity check: the step is admissible while it stays at most 1/2); ``worst``
    (one entry per row) is scratch for the per-row maxima.
    """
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
            eflux = 0.0
            wflux0 = 0.0
            wflux1 = 0.0
            wflux2 = 0.0
            for d in range(3):
                if ghosts[d] == 0:
                    continue
                di, dj, dk = _offset(d)
                m_lo = dM[i, j, k, d]
                m_hi = dM[i + di, j + dj, k + dk, d]
                a, b, e = _donor(m_hi, i + di, j + dj, k + dk, di, dj, dk)
                x, y, z = _donor(m_lo, i, j, k, di, dj, dk)
                net += m_hi - m_lo
                out += max(m_hi, 0.0) - min(m_lo, 0.0)
                eflux += Eb[a, b, e] * m_hi - Eb[x, y, z] * m_lo
                wflux0 += Wb[a, b, e, 0] * m_hi - Wb[x, y, z, 0] * m_lo
                if nd > 1:
                    wflux1 += Wb[a, b, e, 1] * m_hi - Wb[x, y, z, 1] * m_lo
                if nd > 2:
                    wflux2 += Wb[a, b, e, 2] * m_hi - Wb[x, y, z, 2] * m_lo
            new_mass = mass - net
            rho_new[i, j, k] = rho[i, j, k] - net / volume[i]
            E_new[i, j, k] = transported(Eb[i, j, k], net, eflux, new_mass)
            W_new[i, j, k, 0] = transported(Wb[i, j, k, 0], net, wflux0, new_mass)
            if nd > 1:
                W_new[i, j, k, 1] = transported(Wb[i, j, k, 1], net, wflux1, new_mass)
            if nd > 2:
                W_new[i, j, k, 2] = transported(Wb[i, j, k, 2], net, wflux2, new_mass)
            w = max(w, out / mass)
        worst[r] = w
    return worst[:rows].max()
