"""Particle-in-cell kernels of the inclusions (Harlow's PIC, homogenized into the
large-particles cells).

Particle arrays (length N, one entry per inclusion): ``pos[p, d]`` position [m] per grid
axis (3 columns, unused axes 0), ``mass[p]`` [kg] (per radian, or steradian, in curvilinear grids),
``mat[p]`` the mixture slot of the parent material, ``prod[p]`` the slot of its phase
diagram's product (-1: none), ``frac[p]`` the product's share of the mass [-], ``v[p, a]``
and ``en[p, a]`` the specific volume [m^3/kg] and internal energy [J/kg] of phase ``a``
(0 parent, 1 product), ``hist[p]`` the history value of the parent phase where its EOS has
one (:mod:`shockmix.eos`, "history"; 0 elsewhere), ``alive[p]`` False once it has left the
domain.

Mixture slots follow :mod:`.mixture` (``X[..., m]`` = Y_m, ``X[..., M + m]`` = phi_m,
``X[..., 2 M + m]`` = q_m, per unit cell mass); ``carrier[m]`` is :data:`CARRIER` for the
slots of carrier materials (transported by the mass fluxes), :data:`VOID` for the void slot
(transported like them, but taking no share of the work: :mod:`.tension`), 0 for inclusion
slots (summed from the particles). The cell density counts both; the carrier arrays of the transport (``rho_c``,
``Ec``, ``Xc``: per unit carrier mass) leave the inclusions out.

Threads and reproducibility: loops that touch one particle or one cell run over numba's
threads directly. Deposits (particles adding to cells) run *slab by slab*: the particles are
sorted (stably, by index) into slabs of ``width`` cells along the last active axis by the
cell of their lowest cloud-in-cell corner (:func:`sort_into_slabs`); a particle of slab ``s``
touches cells ``s w .. s w + w`` of that axis only, so the slabs of one parity run at once
without sharing a cell; the edge slabs, whose shares may fold across the domain (periodic
sides), run last, in order. Every cell thus sums its shares in one fixed order whatever the
thread count: results are bit-identical on 1 and N threads.
"""

import math

import numpy as np
from numba import njit, prange

from .boundary import PERIODIC, REFLECTIVE
from .mixture import history_table
from .options import INLINE, KERNEL, NJIT, PARALLEL, cell_kernel, chunked

#: particles per task of the per-particle parallel loops
PARTICLE_CHUNK = 256
#: ``carrier`` codes of the mixture slots besides 0 (an inclusion slot)
CARRIER, VOID = 1, 2


@njit(**INLINE)
def _phase_mass(mass, frac, p, a):
    return mass[p] * (1.0 - frac[p]) if a == 0 else mass[p] * frac[p]


@njit(**INLINE)
def _slot(mat, prod, p, a):
    return mat[p] if a == 0 else prod[p]


@njit(**INLINE)
def _fold(b, d, ghosts, kinds, shape):
    """A cell index one layer beyond the interior along ``d`` mapped to the interior cell that
    receives its share: the periodic image, else the nearest interior cell (the mirror)."""
    g = ghosts[d]
    n = shape[d] - 2 * g
    if b < g:
        return b + n if kinds[d, 0] == PERIODIC else g
    if b >= g + n:
        return b - n if kinds[d, 1] == PERIODIC else g + n - 1
    return b


@njit(**INLINE)
def cic_weights(pos, p, lower, inv_dx, ghosts, kinds, shape, fold, idx, wts):
    """Cloud-in-cell weights of particle ``p``: the up to 8 cells around it (linear in each
    active axis between cell centres) in ``idx[c, :]`` with weights ``wts[c]`` summing to 1;
    with ``fold`` the shares of ghost cells go to the interior cells that own them (for
    deposits), without it the raw ghost indices are kept (for interpolating a field whose
    ghosts hold the boundary values). Returns the number of cells."""
    b0, w0 = _cic_axis(pos, p, lower, inv_dx, ghosts, 0)
    b1, w1 = _cic_axis(pos, p, lower, inv_dx, ghosts, 1)
    b2, w2 = _cic_axis(pos, p, lower, inv_dx, ghosts, 2)
    a0, a1, a2 = ghosts[0] != 0, ghosts[1] != 0, ghosts[2] != 0
    # per axis the lower and upper cell (folded once for a deposit)
    l0, h0 = (_fold(b0, 0, ghosts, kinds, shape), _fold(b0 + 1, 0, ghosts, kinds, shape)) if fold and a0 else (b0, b0 + 1)
    l1, h1 = (_fold(b1, 1, ghosts, kinds, shape), _fold(b1 + 1, 1, ghosts, kinds, shape)) if fold and a1 else (b1, b1 + 1)
    l2, h2 = (_fold(b2, 2, ghosts, kinds, shape), _fold(b2 + 1, 2, ghosts, kinds, shape)) if fold and a2 else (b2, b2 + 1)
    n = 0
    for c2 in range(2 if a2 else 1):
        for c1 in range(2 if a1 else 1):
            for c0 in range(2 if a0 else 1):
                weight = 1.0
                if a0:
                    weight *= w0 if c0 else 1.0 - w0
                if a1:
                    weight *= w1 if c1 else 1.0 - w1
                if a2:
                    weight *= w2 if c2 else 1.0 - w2
                idx[n, 0] = h0 if c0 else l0
                idx[n, 1] = h1 if c1 else l1
                idx[n, 2] = h2 if c2 else l2
                wts[n] = weight
                n += 1
    return n


@njit(**INLINE)
def _cic_axis(pos, p, lower, inv_dx, ghosts, a):
    """(padded index of the cell centre below particle ``p`` along axis ``a``, its weight of the
    next cell); (0, 0) on an inactive axis."""
    if ghosts[a] == 0:
        return 0, 0.0
    s = (pos[p, a] - lower[a]) * inv_dx[a] - 0.5 + ghosts[a]
    b = int(math.floor(s))
    return b, s - b


@njit(**INLINE)
def _kinetic(W, i, j, k):
    kin = 0.0
    for d in range(W.shape[3]):
        kin += 0.5 * W[i, j, k, d] * W[i, j, k, d]
    return kin


@cell_kernel(NJIT)
def sort_into_slabs(pos, alive, lower, inv_dx, ghosts, axis, width, start, order):
    """Counting sort of the live particles into slabs of ``width`` cells along ``axis`` by the
    padded index of their lowest cloud-in-cell corner: slab ``s`` holds
    ``order[start[s]:start[s + 1]]``, in increasing particle index."""
    nsl = start.size - 1
    start[:] = 0
    for p in range(alive.size):
        if alive[p]:
            start[_slab(pos, p, lower, inv_dx, ghosts, axis, width, nsl) + 1] += 1
    for s in range(nsl):
        start[s + 1] += start[s]
    fill = start[:-1].copy()
    for p in range(alive.size):
        if alive[p]:
            s = _slab(pos, p, lower, inv_dx, ghosts, axis, width, nsl)
            order[fill[s]] = p
            fill[s] += 1


@njit(**INLINE)
def _slab(pos, p, lower, inv_dx, ghosts, axis, width, nsl):
    b = int(math.floor((pos[p, axis] - lower[axis]) * inv_dx[axis] - 0.5 + ghosts[axis]))
    return min(max(b, 0) // width, nsl - 1)


@njit(**INLINE)
def _slab_colour(start, edge, colour):
    """(first slab, count) of the interior slabs of parity ``colour`` (slabs strictly between
    the edge slabs ``edge[0]`` and ``edge[1]``), taken two apart."""
    first = edge[0] + 1 + colour
    return first, max(0, (edge[1] - first + 1) // 2)


@cell_kernel(PARALLEL)
def share_work(rho, Wb, Eb, e, X, carrier, pos, mass, frac, v, en, alive, lower, inv_dx, ghosts, kinds, volume, acc, rho_c, Ec, Xc, start, order, edge):
    """The Euler stage's work on each cell, ``de = Ebar - |Wbar|^2/2 - e``, shared by volume
    (the isostrain p dV work): each inclusion phase gains ``sum_c w_c rho_c de_c v_a`` per
    unit mass (w_c its cloud-in-cell weights), each carrier constituent ``alpha_m de`` (its
    q_m); then the carrier fields of the transport on the interior cells: ``rho_c = rho -
    (inclusion mass)/V``, ``Ec`` such that the cell's total energy is the carrier's plus its
    share of the inclusions' (internal + kinetic) exactly, and ``Xc`` (carrier slots per unit
    carrier mass, inclusion slots 0). ``acc[..., 0:2]`` is scratch (inclusion mass and energy
    per cell); ``start``, ``order``:
    the slabs of :func:`sort_into_slabs`, ``edge`` its first and last edge slab."""
    n0, n1, n2 = rho.shape
    nm = carrier.size
    acc[...] = 0.0
    for colour in range(2):
        first, count = _slab_colour(start, edge, colour)
        for t in prange(count):
            _share_work_slab(rho, Wb, Eb, e, mass, frac, v, en, pos, lower, inv_dx, ghosts, kinds, acc, start, order, np.int64(first + 2 * t))
    for s in range(start.size - 1):
        if s <= edge[0] or s >= edge[1]:
            _share_work_slab(rho, Wb, Eb, e, mass, frac, v, en, pos, lower, inv_dx, ghosts, kinds, acc, start, order, np.int64(s))
    for r in prange(n1 * n2):
        j, k = r % n1, r // n1
        if not (ghosts[1] <= j < n1 - ghosts[1] and ghosts[2] <= k < n2 - ghosts[2]):
            continue
        for i in range(ghosts[0], n0 - ghosts[0]):
            rr = rho[i, j, k]
            inv_v = 1.0 / volume[i]
            rc = rr - acc[i, j, k, 0] * inv_v
            de = Eb[i, j, k] - _kinetic(Wb, i, j, k) - e[i, j, k]
            rho_c[i, j, k] = rc
            Ec[i, j, k] = (rr * Eb[i, j, k] - acc[i, j, k, 1] * inv_v) / rc
            scale = rr / rc
            for m in range(nm):
                if carrier[m]:
                    phi = X[i, j, k, nm + m]
                    work = rr * phi * de if carrier[m] == CARRIER else 0.0  # the void takes none
                    Xc[i, j, k, m] = X[i, j, k, m] * scale
                    Xc[i, j, k, nm + m] = phi * scale
                    Xc[i, j, k, 2 * nm + m] = (X[i, j, k, 2 * nm + m] + work) * scale
                else:
                    Xc[i, j, k, m] = 0.0
                    Xc[i, j, k, nm + m] = 0.0
                    Xc[i, j, k, 2 * nm + m] = 0.0


@njit(**NJIT)
def _share_work_slab(rho, Wb, Eb, e, mass, frac, v, en, pos, lower, inv_dx, ghosts, kinds, acc, start, order, s):
    """Slab ``s`` of :func:`share_work`: each particle gains its cells' work (read from the
    fields, not from ``acc``), then adds its mass and energy to ``acc`` (one cloud-in-cell
    evaluation for both)."""
    idx = np.empty((8, 3), dtype=np.int64)
    wts = np.empty(8)
    shape = (acc.shape[0], acc.shape[1], acc.shape[2])
    for n in range(start[s], start[s + 1]):
        p = order[n]
        nc = cic_weights(pos, p, lower, inv_dx, ghosts, kinds, shape, True, idx, wts)
        work = 0.0
        for c in range(nc):
            i, j, k = idx[c, 0], idx[c, 1], idx[c, 2]
            work += wts[c] * rho[i, j, k] * (Eb[i, j, k] - _kinetic(Wb, i, j, k) - e[i, j, k])
        e_p = 0.0
        for a in range(2):
            ma = _phase_mass(mass, frac, p, a)
            if ma > 0.0:
                en[p, a] += work * v[p, a]
                e_p += ma * en[p, a]
        for c in range(nc):
            i, j, k = idx[c, 0], idx[c, 1], idx[c, 2]
            acc[i, j, k, 0] += wts[c] * mass[p]
            acc[i, j, k, 1] += wts[c] * (e_p + mass[p] * _kinetic(Wb, i, j, k))


@cell_kernel(PARALLEL)
def advance_particles(Wb, pos, mass, frac, en, alive, lower, upper, inv_dx, ghosts, kinds, dt, scratch):
    """Advance every particle with the intermediate velocity ``Wbar`` interpolated to its
    position (cloud-in-cell weights, forward Euler over dt [s]). A particle carries its
    share of its cells' momentum and energy, ``m sum_c w_c Wbar_c`` and ``m (e + sum_c w_c
    |Wbar_c|^2/2)``, into ``scratch[p, 0:3]`` (momentum per unit mass) and ``scratch[p, 3]``
    (energy [J]), deposited at the new position by :func:`deposit_moved`. Boundaries:
    periodic sides wrap, reflective sides mirror the position; through a transmissive side
    the particle leaves the domain (``alive`` False)."""
    nd = Wb.shape[3]
    shape = (Wb.shape[0], Wb.shape[1], Wb.shape[2])
    for q in prange(-(-mass.size // PARTICLE_CHUNK)):
        _advance_chunk(Wb, pos, mass, frac, en, alive, lower, upper, inv_dx, ghosts, kinds, dt, scratch, np.int64(q))


@njit(**NJIT)
def _advance_chunk(Wb, pos, mass, frac, en, alive, lower, upper, inv_dx, ghosts, kinds, dt, scratch, q):
    idx = np.empty((8, 3), dtype=np.int64)
    wts = np.empty(8)
    vel = np.empty(3)
    for p in range(q * PARTICLE_CHUNK, min(mass.size, (q + 1) * PARTICLE_CHUNK)):
        if alive[p]:
            _advance(Wb, pos, mass, frac, en, alive, lower, upper, inv_dx, ghosts, kinds, dt, scratch, idx, wts, vel, p)


@njit(**INLINE)
def _advance(Wb, pos, mass, frac, en, alive, lower, upper, inv_dx, ghosts, kinds, dt, scratch, idx, wts, vel, p):
    nd = Wb.shape[3]
    shape = (Wb.shape[0], Wb.shape[1], Wb.shape[2])
    for d in range(3):
        scratch[p, d] = 0.0
        vel[d] = 0.0
    kin = 0.0
    # the velocity from the raw cells (ghosts hold the boundary values), the carried shares from
    # the cells that own them (the same weights)
    nc = cic_weights(pos, p, lower, inv_dx, ghosts, kinds, shape, False, idx, wts)
    for c in range(nc):
        for d in range(nd):
            vel[d] += wts[c] * Wb[idx[c, 0], idx[c, 1], idx[c, 2], d]
    for c in range(nc):
        i = _fold(idx[c, 0], 0, ghosts, kinds, shape) if ghosts[0] else idx[c, 0]
        j = _fold(idx[c, 1], 1, ghosts, kinds, shape) if ghosts[1] else idx[c, 1]
        k = _fold(idx[c, 2], 2, ghosts, kinds, shape) if ghosts[2] else idx[c, 2]
        kin += wts[c] * _kinetic(Wb, i, j, k)
        for d in range(nd):
            scratch[p, d] += wts[c] * Wb[i, j, k, d]
    scratch[p, 3] = mass[p] * (kin + (1.0 - frac[p]) * en[p, 0] + frac[p] * en[p, 1])
    out = False
    for d in range(nd):
        x = pos[p, d] + vel[d] * dt
        lo, hi = lower[d], upper[d]
        if x < lo or x >= hi:
            side = 0 if x < lo else 1
            kind = kinds[d, side]
            if kind == PERIODIC:
                x = x + (hi - lo) if side == 0 else x - (hi - lo)
            elif kind == REFLECTIVE:
                x = 2.0 * lo - x if side == 0 else 2.0 * hi - x
                if x >= hi:  # the mirror of a point just past the upper face
                    x = np.nextafter(hi, lo)
            else:
                out = True
        pos[p, d] = x
    if out:
        alive[p] = False


@cell_kernel(PARALLEL)
def deposit_moved(mass, pos, lower, inv_dx, ghosts, kinds, acc, start, order, edge, scratch):
    """The moved particles' mass, momentum and energy (``scratch`` of
    :func:`advance_particles`) by their weights at the new position: ``acc[..., 0]`` the
    inclusion mass, ``acc[..., 1:1+nd]`` momentum and ``acc[..., 1+nd]`` energy per cell."""
    acc[...] = 0.0
    for colour in range(2):
        first, count = _slab_colour(start, edge, colour)
        for t in prange(count):
            _deposit_moved_slab(mass, pos, lower, inv_dx, ghosts, kinds, acc, start, order, scratch, np.int64(first + 2 * t))
    for s in range(start.size - 1):
        if s <= edge[0] or s >= edge[1]:
            _deposit_moved_slab(mass, pos, lower, inv_dx, ghosts, kinds, acc, start, order, scratch, np.int64(s))


@njit(**NJIT)
def _deposit_moved_slab(mass, pos, lower, inv_dx, ghosts, kinds, acc, start, order, scratch, s):
    nd = acc.shape[3] - 2
    shape = (acc.shape[0], acc.shape[1], acc.shape[2])
    idx = np.empty((8, 3), dtype=np.int64)
    wts = np.empty(8)
    for n in range(start[s], start[s + 1]):
        p = order[n]
        nc = cic_weights(pos, p, lower, inv_dx, ghosts, kinds, shape, True, idx, wts)
        for c in range(nc):
            i, j, k = idx[c, 0], idx[c, 1], idx[c, 2]
            acc[i, j, k, 0] += wts[c] * mass[p]
            for d in range(nd):
                acc[i, j, k, 1 + d] += wts[c] * mass[p] * scratch[p, d]
            acc[i, j, k, 1 + nd] += wts[c] * scratch[p, 3]


@cell_kernel(PARALLEL)
def homogenize(rho, W, E, X, carrier, ghosts, volume, acc):
    """Cells = carrier (``rho``, ``W``, ``E`` of the carrier's transport, ``X`` per unit
    carrier mass on entry) + the inclusions' shares at the end of the step (``acc`` of
    :func:`deposit_moved`), in place on the interior cells: density, velocity and energy
    of the whole cell; carrier slots of ``X`` rescaled to per unit cell mass."""
    n0, n1, n2 = rho.shape
    nd = W.shape[3]
    nm = carrier.size
    for r in prange(n1 * n2):
        j, k = r % n1, r // n1
        if not (ghosts[1] <= j < n1 - ghosts[1] and ghosts[2] <= k < n2 - ghosts[2]):
            continue
        for i in range(ghosts[0], n0 - ghosts[0]):
            inv_v = 1.0 / volume[i]
            rc = rho[i, j, k]
            r_new = rc + acc[i, j, k, 0] * inv_v
            for d in range(nd):
                W[i, j, k, d] = (rc * W[i, j, k, d] + acc[i, j, k, 1 + d] * inv_v) / r_new
            E[i, j, k] = (rc * E[i, j, k] + acc[i, j, k, 1 + nd] * inv_v) / r_new
            rho[i, j, k] = r_new
            scale = rc / r_new
            for m in range(nm):
                if carrier[m]:
                    X[i, j, k, m] *= scale
                    X[i, j, k, nm + m] *= scale
                    X[i, j, k, 2 * nm + m] *= scale


@cell_kernel(PARALLEL)
def deposit_slots(rho, X, carrier, pos, mass, frac, v, en, mat, prod, alive, lower, inv_dx, ghosts, kinds, volume, start, order, edge, mask):
    """Inclusion slots of ``X`` (mass fraction, volume and energy per unit cell mass) summed
    from the particles' cloud-in-cell shares, at the cell density ``rho``, in the interior
    cells where ``mask`` (padded, int8) is nonzero; the others keep theirs."""
    n0, n1, n2 = rho.shape
    nm = carrier.size
    for r in prange(n1 * n2):
        j, k = r % n1, r // n1
        if not (ghosts[1] <= j < n1 - ghosts[1] and ghosts[2] <= k < n2 - ghosts[2]):
            continue
        for i in range(ghosts[0], n0 - ghosts[0]):
            if not mask[i, j, k]:
                continue
            for m in range(nm):
                if not carrier[m]:
                    X[i, j, k, m] = 0.0
                    X[i, j, k, nm + m] = 0.0
                    X[i, j, k, 2 * nm + m] = 0.0
    for colour in range(2):
        first, count = _slab_colour(start, edge, colour)
        for t in prange(count):
            _deposit_slots_slab(rho, X, pos, mass, frac, v, en, mat, prod, lower, inv_dx, ghosts, kinds, volume, start, order, mask, np.int64(first + 2 * t))
    for s in range(start.size - 1):
        if s <= edge[0] or s >= edge[1]:
            _deposit_slots_slab(rho, X, pos, mass, frac, v, en, mat, prod, lower, inv_dx, ghosts, kinds, volume, start, order, mask, np.int64(s))


@njit(**NJIT)
def _deposit_slots_slab(rho, X, pos, mass, frac, v, en, mat, prod, lower, inv_dx, ghosts, kinds, volume, start, order, mask, s):
    nm = X.shape[3] // 3
    idx = np.empty((8, 3), dtype=np.int64)
    wts = np.empty(8)
    for n in range(start[s], start[s + 1]):
        p = order[n]
        nc = cic_weights(pos, p, lower, inv_dx, ghosts, kinds, rho.shape, True, idx, wts)
        for c in range(nc):
            i, j, k = idx[c, 0], idx[c, 1], idx[c, 2]
            if not mask[i, j, k]:
                continue
            share = wts[c] / (rho[i, j, k] * volume[i])
            for a in range(2):
                ma = _phase_mass(mass, frac, p, a)
                if ma > 0.0:
                    m = _slot(mat, prod, p, a)
                    X[i, j, k, m] += ma * share
                    X[i, j, k, nm + m] += ma * v[p, a] * share
                    X[i, j, k, 2 * nm + m] += ma * en[p, a] * share


@cell_kernel(NJIT)
def deposit_totals(pos, mass, frac, v, en, alive, lower, inv_dx, ghosts, kinds, acc):
    """Inclusion mass [kg], volume [m^3] and internal energy [J] per cell from the particles'
    cloud-in-cell shares, into ``acc[..., 0:3]`` (padded, interior cells)."""
    shape = (acc.shape[0], acc.shape[1], acc.shape[2])
    idx = np.empty((8, 3), dtype=np.int64)
    wts = np.empty(8)
    acc[...] = 0.0
    for p in range(mass.size):
        if not alive[p]:
            continue
        volume = mass[p] * ((1.0 - frac[p]) * v[p, 0] + frac[p] * v[p, 1])
        energy = mass[p] * ((1.0 - frac[p]) * en[p, 0] + frac[p] * en[p, 1])
        nc = cic_weights(pos, p, lower, inv_dx, ghosts, kinds, shape, True, idx, wts)
        for c in range(nc):
            i, j, k = idx[c, 0], idx[c, 1], idx[c, 2]
            acc[i, j, k, 0] += wts[c] * mass[p]
            acc[i, j, k, 1] += wts[c] * volume
            acc[i, j, k, 2] += wts[c] * energy


@cell_kernel(PARALLEL)
def scatter_states(X, X0, pos, mass, frac, v, en, mat, prod, alive, lower, inv_dx, ghosts, kinds):
    """Each particle phase takes the change of its slot's state in its cells from ``X0`` (the
    deposit) to ``X`` (the equilibrium), averaged with its cloud-in-cell weights over the cells
    where the slot holds mass: dv = d(phi)/Y, de = d(q)/Y (Brackbill's FLIP update: the
    increments, not the states, are interpolated, so a particle's own volume and energy are
    not smoothed across cells; Bakhvalov's homogenization is the cell's equilibrium).
    Returns the number of particle phases whose increment would make their volume
    non-positive (they keep their state)."""
    nchunks = -(-mass.size // PARTICLE_CHUNK)
    dropped = np.zeros(nchunks, dtype=np.int64)
    for q in prange(nchunks):
        dropped[q] = _scatter_chunk(X, X0, pos, mass, frac, v, en, mat, prod, alive, lower, inv_dx, ghosts, kinds, np.int64(q))
    return dropped.sum()


@njit(**NJIT)
def _scatter_chunk(X, X0, pos, mass, frac, v, en, mat, prod, alive, lower, inv_dx, ghosts, kinds, q):
    idx = np.empty((8, 3), dtype=np.int64)
    wts = np.empty(8)
    dropped = 0
    for p in range(q * PARTICLE_CHUNK, min(mass.size, (q + 1) * PARTICLE_CHUNK)):
        if alive[p]:
            dropped += _scatter(X, X0, pos, mass, frac, v, en, mat, prod, lower, inv_dx, ghosts, kinds, idx, wts, p)
    return dropped


@njit(**INLINE)
def _scatter(X, X0, pos, mass, frac, v, en, mat, prod, lower, inv_dx, ghosts, kinds, idx, wts, p):
    nm = X.shape[3] // 3
    shape = (X.shape[0], X.shape[1], X.shape[2])
    nc = cic_weights(pos, p, lower, inv_dx, ghosts, kinds, shape, True, idx, wts)
    dropped = 0
    for a in range(2):
        if not _phase_mass(mass, frac, p, a) > 0.0:
            continue
        m = _slot(mat, prod, p, a)
        wsum = 0.0
        dv = 0.0
        de = 0.0
        for c in range(nc):
            i, j, k = idx[c, 0], idx[c, 1], idx[c, 2]
            y = X[i, j, k, m]
            if y > 0.0 and X[i, j, k, nm + m] > 0.0:
                wsum += wts[c]
                dv += wts[c] * (X[i, j, k, nm + m] - X0[i, j, k, nm + m]) / y
                de += wts[c] * (X[i, j, k, 2 * nm + m] - X0[i, j, k, 2 * nm + m]) / y
        if wsum > 0.0:
            if v[p, a] + dv / wsum > 0.0:
                v[p, a] += dv / wsum
                en[p, a] += de / wsum
            else:
                dropped += 1
    return dropped


@cell_kernel(NJIT)
def deposit_history(pos, mass, frac, mat, hist, alive, cols, table, lower, inv_dx, ghosts, kinds, out, weight):
    """``out[i, j, k, m]``: the history value of slot m in each cell (padded, interior cells;
    the caller fills the ghosts), the cloud-in-cell mean of its particles' ``hist`` weighted by
    their parent-phase mass, for the slots with ``cols[m] >= 0``; the slot's initial value
    ``table[m, cols[m]]`` where no parent mass of it is. ``weight`` is scratch like ``out``.
    Serial: every cell sums its shares in particle order."""
    out[...] = 0.0
    weight[...] = 0.0
    idx = np.empty((8, 3), dtype=np.int64)
    wts = np.empty(8)
    n0, n1, n2, nm = out.shape
    for p in range(mass.size):
        m = mat[p]
        ma = mass[p] * (1.0 - frac[p])
        if not alive[p] or cols[m] < 0 or not ma > 0.0:
            continue
        nc = cic_weights(pos, p, lower, inv_dx, ghosts, kinds, (n0, n1, n2), True, idx, wts)
        for c in range(nc):
            i, j, k = idx[c, 0], idx[c, 1], idx[c, 2]
            out[i, j, k, m] += wts[c] * ma * hist[p]
            weight[i, j, k, m] += wts[c] * ma
    for m in range(nm):
        if cols[m] < 0:
            continue
        for k in range(n2):
            for j in range(n1):
                for i in range(n0):
                    w = weight[i, j, k, m]
                    out[i, j, k, m] = out[i, j, k, m] / w if w > 0.0 else table[m, cols[m]]


def history_kernels(H) -> dict:
    """``update_history(prms, v, en, mat, frac, hist, alive)``: every particle whose parent
    slot m has a history (``prms[2][m] >= 0``) and some parent mass takes h <- min(h,
    H(m, rho, e, params with h)) at its parent phase's state (:mod:`shockmix.eos`,
    "history"), bound to the material dispatcher ``H`` (:mod:`shockmix.specialise`)."""

    @njit(**KERNEL)
    def update_history(prms, v, en, mat, frac, hist, alive):
        cols = prms[2]
        table = history_table(prms)
        cp = (prms[0], table)
        for p in range(mat.size):
            m = mat[p]
            if not alive[p] or cols[m] < 0 or not frac[p] < 1.0:
                continue
            table[m, cols[m]] = hist[p]
            h = H(m, 1.0 / v[p, 0], en[p, 0], cp)
            if h < hist[p]:
                hist[p] = h
        return 0

    return {"update_history": update_history}


@cell_kernel(NJIT)
def inclusion_mass(mass, alive):
    """Total mass of the particles still in the domain [kg] (serial, index order)."""
    total = 0.0
    for p in range(mass.size):
        if alive[p]:
            total += mass[p]
    return total


@njit(**NJIT)
def no_back_step(p, T, x, dt, params):
    """The back step of a phase diagram that has none: the product fraction ``x`` kept."""
    return x


@njit(**INLINE)
def _mix_into(v, en, p, a, y, dx, y_new, rho, e):
    """Phase ``a`` of particle ``p``, holding the mass fraction ``y``, receives ``dx`` at (rho,
    e) and holds ``y_new`` (= y + dx): its specific volume and energy become the mass-weighted
    means."""
    if y > 0.0:
        v[p, a] = (y * v[p, a] + dx / rho) / y_new
        en[p, a] = (y * en[p, a] + dx * e) / y_new
    else:
        v[p, a] = 1.0 / rho
        en[p, a] = e


@njit(**INLINE)
def _touch(pos, p, lower, inv_dx, ghosts, kinds, touched, idx, wts):
    nc = cic_weights(pos, p, lower, inv_dx, ghosts, kinds, touched.shape, True, idx, wts)
    for c in range(nc):
        touched[idx[c, 0], idx[c, 1], idx[c, 2]] = 1


def phase_kernels(P, T, step, transform, back_step, back_transform) -> dict:
    """The phase-transition kernel bound to the material dispatchers ``P``, ``T`` and a phase
    diagram's ``step``, ``transform`` (parent -> product) and ``back_step``, ``back_transform``
    (product -> parent; :func:`no_back_step` and any transform for a diagram without one;
    :mod:`shockmix.specialise`)."""

    @chunked
    @njit(**KERNEL)
    def phase_step(prms, params, p_onset, T_back, src, dst, pos, mass, frac, v, en, mat, prod, hist, alive, dt, lower, inv_dx, ghosts, kinds, converted, reverted, touched, q):
        """Phase transition of the particles of chunk ``q`` (:data:`PARTICLE_CHUNK` particles)
        whose parent slot is ``src`` and product slot ``dst``. Forward: the phase diagram's
        ``step(p, T, x, dt, params) -> x_new >= x`` at the parent phase's (p, T) advances the
        product fraction; the converted mass takes the state ``transform(rho_from, e_from,
        params_from, params_to) -> (rho_to, e_to)`` (the slots' rows of ``prms[1]``) and mixes,
        mass-weighted, into the particle's product phase; particles whose parent pressure is at
        most ``p_onset`` (the diagram's ``onset_pressure``) convert nothing and skip the
        temperature. Back (particles that did not convert forward in this step, whose product
        temperature exceeds ``T_back``, the diagram's ``back_onset_temperature``; inf: never):
        ``back_step(p, T, x, dt, params) -> x_new <= x`` at the product phase's (p, T); the
        reverted mass takes the state ``back_transform(rho_to, e_to, params_to, params_from)``
        and mixes into the parent phase. The cell's energy is untouched: the averaging stage
        that follows re-equilibrates the cell (the surroundings do the p dV work of the volume
        change). Writes the chunk's converted and reverted mass [kg] to ``converted[q]`` and
        ``reverted[q]``, sets ``touched`` (padded, int8) to 1 in the cloud-in-cell cells of
        every particle that changed, and returns the number of particles whose conversion (in
        either direction) had no admissible state (they keep their phases). ``prms`` is the
        mixture kernels' (:mod:`.mixture`): a parent with a history is evaluated with the
        particle's ``hist``."""
        table = history_table(prms)
        col = prms[2][src]
        cp = (prms[0], table)
        total = 0.0
        back = 0.0
        failed = 0
        idx = np.empty((8, 3), dtype=np.int64)
        wts = np.empty(8)
        for p in range(q * PARTICLE_CHUNK, min(mass.size, (q + 1) * PARTICLE_CHUNK)):
            if not alive[p] or mat[p] != src or prod[p] != dst:
                continue
            if col >= 0:
                table[src, col] = hist[p]
            x = frac[p]
            if x < 1.0:
                rho_from = 1.0 / v[p, 0]
                e_from = en[p, 0]
                pp = P(src, rho_from, e_from, cp)
                if pp > p_onset:
                    x_new = step(pp, T(src, rho_from, e_from, cp), x, dt, params)
                    if x_new > x:
                        rho_to, e_to = transform(rho_from, e_from, table[src], table[dst])
                        if not (rho_to > 0.0 and math.isfinite(e_to)):
                            failed += 1
                            continue
                        _mix_into(v, en, p, 1, x, x_new - x, x_new, rho_to, e_to)
                        frac[p] = x_new
                        total += mass[p] * (x_new - x)
                        _touch(pos, p, lower, inv_dx, ghosts, kinds, touched, idx, wts)
                        continue
            if x > 0.0 and T_back < math.inf:
                rho_to = 1.0 / v[p, 1]
                e_to = en[p, 1]
                T_to = T(dst, rho_to, e_to, cp)
                if not T_to > T_back:
                    continue
                x_new = back_step(P(dst, rho_to, e_to, cp), T_to, x, dt, params)
                if not x_new < x:
                    continue
                rho_from, e_from = back_transform(rho_to, e_to, table[dst], table[src])
                if not (rho_from > 0.0 and math.isfinite(e_from)):
                    failed += 1
                    continue
                _mix_into(v, en, p, 0, 1.0 - x, x - x_new, 1.0 - x_new, rho_from, e_from)
                frac[p] = x_new
                back += mass[p] * (x - x_new)
                _touch(pos, p, lower, inv_dx, ghosts, kinds, touched, idx, wts)
        converted[q] = total
        reverted[q] = back
        return failed

    return {"phase_step": phase_step}
