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
from .options import INLINE, KERNEL, NJIT, PARALLEL, borrowed, cell_kernel, chunked, keep_alive

#: particles per task of the per-particle parallel loops
PARTICLE_CHUNK = 256
#: parallel tasks of a deposit's slabs of one parity (a task runs its slabs in order; slabs of one
#: parity touch no common cell, so the grouping changes no sum)
SLAB_TASKS = 16
#: ``carrier`` codes of the mixture slots besides 0 (an inclusion slot)
CARRIER, VOID = 1, 2


@njit(**INLINE)
def _phase_mass(mass, frac, a):
    """The mass of phase ``a`` (0 parent, 1 product) of a particle of ``mass`` whose product holds ``frac``."""
    return mass * (1.0 - frac) if a == 0 else mass * frac


@njit(**INLINE)
def _fold(b, g, n, low_kind, high_kind):
    """A cell index one layer beyond the interior of an axis (``g`` ghost layers, ``n``
    interior cells, boundary codes ``low_kind``, ``high_kind``) mapped to the interior cell
    that receives its share: the periodic image, else the nearest interior cell (the mirror)."""
    if b < g:
        return b + n if low_kind == PERIODIC else g
    if b >= g + n:
        return b - n if high_kind == PERIODIC else g + n - 1
    return b


@njit(**INLINE)
def _axis_cells(x, lo, inv_h, g, n, low_kind, high_kind):
    """Along an active axis: (padded index of the cell centre below position ``x``, that cell
    folded, the next cell folded, the next cell's weight) for the cloud-in-cell weights."""
    s = (x - lo) * inv_h - 0.5 + g
    b = int(math.floor(s))
    return b, _fold(b, g, n, low_kind, high_kind), _fold(b + 1, g, n, low_kind, high_kind), s - b


@cell_kernel(PARALLEL)
def locate(pos, alive, lower, inv_dx, ghosts, kinds, shape, cells, raw, wts, count):
    """Cloud-in-cell cells of every particle (linear in each active axis between cell
    centres): ``count[p]`` cells (0 once it has left the domain) with weights ``wts[p, c]``
    summing to 1, ``cells[p, c, :]`` their padded (i, j, k) with the shares of ghost cells
    folded to the interior cells that own them (for deposits and for reading cell states),
    ``raw[p, c, :]`` unfolded (for interpolating a field whose ghosts hold the boundary
    values). Cells are listed with axis 0 fastest; a weight is the product of its axes'
    factors in axis order. ``shape`` is the padded grid shape. The kernels of this module read
    these arrays (helpers called per particle take scalars only: numba increments and
    decrements the reference count of every array passed to an inlined helper at each call)."""
    pos, alive, lower, inv_dx, ghosts, kinds, shape, cells, raw, wts, count = borrowed((pos, alive, lower, inv_dx, ghosts, kinds, shape, cells, raw, wts, count))
    for q in prange(-(-alive.size // PARTICLE_CHUNK)):
        _locate_chunk(pos, alive, lower, inv_dx, ghosts, kinds, shape, cells, raw, wts, count, np.int64(q))


@njit(**NJIT)
def _locate_chunk(pos, alive, lower, inv_dx, ghosts, kinds, shape, cells, raw, wts, count, q):
    g0, g1, g2 = ghosts[0], ghosts[1], ghosts[2]
    n0, n1, n2 = shape[0] - 2 * g0, shape[1] - 2 * g1, shape[2] - 2 * g2
    for p in range(q * PARTICLE_CHUNK, min(alive.size, (q + 1) * PARTICLE_CHUNK)):
        if not alive[p]:
            count[p] = 0
            continue
        b0, l0, h0, w0 = _axis_cells(pos[p, 0], lower[0], inv_dx[0], g0, n0, kinds[0, 0], kinds[0, 1]) if g0 else (0, 0, 0, 0.0)
        b1, l1, h1, w1 = _axis_cells(pos[p, 1], lower[1], inv_dx[1], g1, n1, kinds[1, 0], kinds[1, 1]) if g1 else (0, 0, 0, 0.0)
        b2, l2, h2, w2 = _axis_cells(pos[p, 2], lower[2], inv_dx[2], g2, n2, kinds[2, 0], kinds[2, 1]) if g2 else (0, 0, 0, 0.0)
        c = 0
        for c2 in range(2 if g2 else 1):
            for c1 in range(2 if g1 else 1):
                for c0 in range(2 if g0 else 1):
                    weight = 1.0
                    if g0:
                        weight *= w0 if c0 else 1.0 - w0
                    if g1:
                        weight *= w1 if c1 else 1.0 - w1
                    if g2:
                        weight *= w2 if c2 else 1.0 - w2
                    cells[p, c, 0] = h0 if c0 else l0
                    cells[p, c, 1] = h1 if c1 else l1
                    cells[p, c, 2] = h2 if c2 else l2
                    raw[p, c, 0] = b0 + c0  # b and c are 0 on an inactive axis
                    raw[p, c, 1] = b1 + c1
                    raw[p, c, 2] = b2 + c2
                    wts[p, c] = weight
                    c += 1
        count[p] = c


@cell_kernel(NJIT)
def sort_into_slabs(count, raw, axis, width, edge, start, order):
    """Counting sort of the live particles (``count`` > 0, :func:`locate`) into slabs of
    ``width`` cells along ``axis`` by the padded index of their lowest cloud-in-cell corner
    (unfolded, ``raw``), the slabs in the order the deposits run them (:func:`_slab_rank`):
    the slab of rank r holds ``order[start[r]:start[r + 1]]``, in increasing particle index.
    ``edge``: the first and the last edge slab."""
    nsl = start.size - 1
    start[:] = 0
    for p in range(count.size):
        if count[p]:
            start[_slab_rank(_slab(raw[p, 0, axis], width, nsl), edge[0], edge[1]) + 1] += 1
    for r in range(nsl):
        start[r + 1] += start[r]
    fill = start[:-1].copy()
    for p in range(count.size):
        if count[p]:
            r = _slab_rank(_slab(raw[p, 0, axis], width, nsl), edge[0], edge[1])
            order[fill[r]] = p
            fill[r] += 1


@njit(**INLINE)
def _slab(b, width, nsl):
    return min(max(b, 0) // width, nsl - 1)


@njit(**INLINE)
def _parity_counts(edge0, edge1):
    """Numbers of interior slabs (strictly between the edge slabs) of parity 0 and 1."""
    inner = max(0, edge1 - edge0 - 1)
    return (inner + 1) // 2, inner // 2


@njit(**INLINE)
def _slab_rank(s, edge0, edge1):
    """Where the deposits run slab ``s``: first the interior slabs of parity 0 (edge0 + 1,
    edge0 + 3, ...), then those of parity 1, then the edge slabs (``s <= edge0`` or ``s >=
    edge1``, whose shares may fold across periodic sides), each group in increasing order."""
    n0, n1 = _parity_counts(edge0, edge1)
    if edge0 < s < edge1:
        k = s - edge0 - 1
        return k // 2 if k % 2 == 0 else n0 + k // 2
    if s <= edge0:
        return n0 + n1 + s
    return n0 + n1 + edge0 + 1 + s - max(edge1, edge0 + 1)


@njit(**INLINE)
def _slab_colour(edge, colour):
    """(rank of the first slab, count, tasks) of the interior slabs of parity ``colour``,
    and the number of parallel tasks they are run in (:func:`_slab_task`)."""
    n0, n1 = _parity_counts(edge[0], edge[1])
    count = n1 if colour else n0
    return (n0 if colour else 0), count, min(count, SLAB_TASKS)


@njit(**INLINE)
def _slab_task(start, base, count, tasks, t):
    """Positions in ``order`` (lo, hi) of the particles of task ``t``: consecutive slabs of one
    parity, whose particles are contiguous in ``order`` (:func:`sort_into_slabs`)."""
    return start[base + t * count // tasks], start[base + (t + 1) * count // tasks]


@njit(**INLINE)
def _edge_slabs(start, edge):
    """Positions in ``order`` (lo, hi) of the particles of the edge slabs (run last, in order)."""
    n0, n1 = _parity_counts(edge[0], edge[1])
    return start[n0 + n1], start[start.size - 1]


@njit(**INLINE)
def _half_square(a, b, c):
    """|w|^2 / 2 of the velocity (a, b, c) [m/s] (0 for the components of inactive axes),
    summed in axis order."""
    kin = 0.5 * a * a
    kin += 0.5 * b * b
    kin += 0.5 * c * c
    return kin


@cell_kernel(PARALLEL)
def share_work(rho, Wb, Eb, e, X, carrier, mass, frac, v, en, cells, wts, count, volume, ghosts, kin, acc, rho_c, Ec, Xc, start, order, edge):
    """The Euler stage's work on each cell, ``de = Ebar - |Wbar|^2/2 - e``, shared by volume
    (the isostrain p dV work): each inclusion phase gains ``sum_c w_c rho_c de_c v_a`` per
    unit mass (w_c its cloud-in-cell weights), each carrier constituent ``alpha_m de`` (its
    q_m); then the carrier fields of the transport on the interior cells: ``rho_c = rho -
    (inclusion mass)/V``, ``Ec`` such that the cell's total energy is the carrier's plus its
    share of the inclusions' (internal + kinetic) exactly, and ``Xc`` (carrier slots per unit
    carrier mass, inclusion slots 0). Writes ``kin`` (|Wbar|^2/2 per interior cell, read by
    :func:`advance_particles`); ``acc[..., 0:2]`` is scratch (inclusion mass and energy per
    cell). ``cells``, ``wts``, ``count``: :func:`locate`; ``start``, ``order``: the slabs of
    :func:`sort_into_slabs`, ``edge`` its first and last edge slab."""
    rho, Wb, Eb, e, X, carrier, mass, frac, v, en, cells, wts, count, volume, ghosts, kin, acc, rho_c, Ec, Xc, start, order, edge = borrowed((rho, Wb, Eb, e, X, carrier, mass, frac, v, en, cells, wts, count, volume, ghosts, kin, acc, rho_c, Ec, Xc, start, order, edge))
    n0, n1, n2 = rho.shape
    nd = Wb.shape[3]
    nm = carrier.size
    acc[...] = 0.0
    for r in prange(n1 * n2):
        j, k = r % n1, r // n1
        if ghosts[1] <= j < n1 - ghosts[1] and ghosts[2] <= k < n2 - ghosts[2]:
            for i in range(ghosts[0], n0 - ghosts[0]):
                kin[i, j, k] = _half_square(Wb[i, j, k, 0], Wb[i, j, k, 1] if nd > 1 else 0.0, Wb[i, j, k, 2] if nd > 2 else 0.0)
    for colour in range(2):
        base, n_slabs, tasks = _slab_colour(edge, colour)
        for t in prange(tasks):
            lo, hi = _slab_task(start, base, n_slabs, tasks, t)
            _share_work_slab(rho, Eb, e, kin, mass, frac, v, en, cells, wts, count, acc, order, lo, hi)
    first, last = _edge_slabs(start, edge)
    _share_work_slab(rho, Eb, e, kin, mass, frac, v, en, cells, wts, count, acc, order, first, last)
    for r in prange(n1 * n2):
        j, k = r % n1, r // n1
        if not (ghosts[1] <= j < n1 - ghosts[1] and ghosts[2] <= k < n2 - ghosts[2]):
            continue
        for i in range(ghosts[0], n0 - ghosts[0]):
            rr = rho[i, j, k]
            inv_v = 1.0 / volume[i]
            rc = rr - acc[i, j, k, 0] * inv_v
            de = Eb[i, j, k] - kin[i, j, k] - e[i, j, k]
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
def _share_work_slab(rho, Eb, e, kin, mass, frac, v, en, cells, wts, count, acc, order, lo, hi):
    """The particles ``order[lo:hi]`` of :func:`share_work`: each gains its cells' work (read
    from the fields, not from ``acc``), then adds its mass and energy to ``acc``."""
    for n in range(lo, hi):
        p = order[n]
        work = 0.0
        for c in range(count[p]):
            i, j, k = cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]
            work += wts[p, c] * rho[i, j, k] * (Eb[i, j, k] - kin[i, j, k] - e[i, j, k])
        e_p = 0.0
        for a in range(2):
            ma = _phase_mass(mass[p], frac[p], a)
            if ma > 0.0:
                en[p, a] += work * v[p, a]
                e_p += ma * en[p, a]
        for c in range(count[p]):
            i, j, k = cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]
            acc[i, j, k, 0] += wts[p, c] * mass[p]
            acc[i, j, k, 1] += wts[p, c] * (e_p + mass[p] * kin[i, j, k])


@cell_kernel(PARALLEL)
def advance_particles(Wb, kin, pos, mass, frac, en, alive, cells, raw, wts, count, lower, upper, kinds, dt, scratch):
    """Advance every particle with the intermediate velocity ``Wbar`` interpolated to its
    position (cloud-in-cell weights of :func:`locate`, from the raw cells: ghosts hold the
    boundary values; forward Euler over dt [s]). A particle carries its share of its cells'
    momentum and energy, ``m sum_c w_c Wbar_c`` and ``m (e + sum_c w_c kin_c)`` (``kin``:
    :func:`share_work`), from the cells that own them, into ``scratch[p, 0:3]`` (momentum per
    unit mass) and ``scratch[p, 3]`` (energy [J]), deposited at the new position by
    :func:`deposit_moved`. Boundaries: periodic sides wrap, reflective sides mirror the
    position; through a transmissive side the particle leaves the domain (``alive`` False)."""
    Wb, kin, pos, mass, frac, en, alive, cells, raw, wts, count, lower, upper, kinds, scratch = borrowed((Wb, kin, pos, mass, frac, en, alive, cells, raw, wts, count, lower, upper, kinds, scratch))
    for q in prange(-(-mass.size // PARTICLE_CHUNK)):
        _advance_chunk(Wb, kin, pos, mass, frac, en, alive, cells, raw, wts, count, lower, upper, kinds, dt, scratch, np.int64(q))


@njit(**NJIT)
def _advance_chunk(Wb, kin, pos, mass, frac, en, alive, cells, raw, wts, count, lower, upper, kinds, dt, scratch, q):
    nd = Wb.shape[3]
    for p in range(q * PARTICLE_CHUNK, min(mass.size, (q + 1) * PARTICLE_CHUNK)):
        if not alive[p]:
            continue
        for d in range(3):
            scratch[p, d] = 0.0
        kp = 0.0
        for c in range(count[p]):
            i, j, k = cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]
            kp += wts[p, c] * kin[i, j, k]
            for d in range(nd):
                scratch[p, d] += wts[p, c] * Wb[i, j, k, d]
        scratch[p, 3] = mass[p] * (kp + (1.0 - frac[p]) * en[p, 0] + frac[p] * en[p, 1])
        out = False
        for d in range(nd):
            vel = 0.0
            for c in range(count[p]):
                vel += wts[p, c] * Wb[raw[p, c, 0], raw[p, c, 1], raw[p, c, 2], d]
            x = pos[p, d] + vel * dt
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
def deposit_moved(mass, cells, wts, count, acc, start, order, edge, scratch):
    """The moved particles' mass, momentum and energy (``scratch`` of
    :func:`advance_particles`) by their weights at the new position (:func:`locate`):
    ``acc[..., 0]`` the inclusion mass, ``acc[..., 1:1+nd]`` momentum and ``acc[..., 1+nd]``
    energy per cell."""
    mass, cells, wts, count, acc, start, order, edge, scratch = borrowed((mass, cells, wts, count, acc, start, order, edge, scratch))
    acc[...] = 0.0
    for colour in range(2):
        base, n_slabs, tasks = _slab_colour(edge, colour)
        for t in prange(tasks):
            lo, hi = _slab_task(start, base, n_slabs, tasks, t)
            _deposit_moved_slab(mass, cells, wts, count, acc, order, scratch, lo, hi)
    first, last = _edge_slabs(start, edge)
    _deposit_moved_slab(mass, cells, wts, count, acc, order, scratch, first, last)


@njit(**NJIT)
def _deposit_moved_slab(mass, cells, wts, count, acc, order, scratch, lo, hi):
    nd = acc.shape[3] - 2
    for n in range(lo, hi):
        p = order[n]
        for c in range(count[p]):
            i, j, k = cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]
            w = wts[p, c]
            acc[i, j, k, 0] += w * mass[p]
            for d in range(nd):
                acc[i, j, k, 1 + d] += w * mass[p] * scratch[p, d]
            acc[i, j, k, 1 + nd] += w * scratch[p, 3]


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
def deposit_slots(rho, X, carrier, mass, frac, v, en, mat, prod, cells, wts, count, ghosts, volume, start, order, edge, mask):
    """Inclusion slots of ``X`` (mass fraction, volume and energy per unit cell mass) summed
    from the particles' cloud-in-cell shares (:func:`locate`), at the cell density ``rho``, in
    the interior cells where ``mask`` (padded, int8) is nonzero; the others keep theirs."""
    rho, X, carrier, mass, frac, v, en, mat, prod, cells, wts, count, ghosts, volume, start, order, edge, mask = borrowed((rho, X, carrier, mass, frac, v, en, mat, prod, cells, wts, count, ghosts, volume, start, order, edge, mask))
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
        base, n_slabs, tasks = _slab_colour(edge, colour)
        for t in prange(tasks):
            lo, hi = _slab_task(start, base, n_slabs, tasks, t)
            _deposit_slots_slab(rho, X, mass, frac, v, en, mat, prod, cells, wts, count, volume, order, mask, lo, hi)
    first, last = _edge_slabs(start, edge)
    _deposit_slots_slab(rho, X, mass, frac, v, en, mat, prod, cells, wts, count, volume, order, mask, first, last)


@njit(**NJIT)
def _deposit_slots_slab(rho, X, mass, frac, v, en, mat, prod, cells, wts, count, volume, order, mask, lo, hi):
    nm = X.shape[3] // 3
    for n in range(lo, hi):
        p = order[n]
        for c in range(count[p]):
            i, j, k = cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]
            if not mask[i, j, k]:
                continue
            share = wts[p, c] / (rho[i, j, k] * volume[i])
            for a in range(2):
                ma = _phase_mass(mass[p], frac[p], a)
                if ma > 0.0:
                    m = mat[p] if a == 0 else prod[p]
                    X[i, j, k, m] += ma * share
                    X[i, j, k, nm + m] += ma * v[p, a] * share
                    X[i, j, k, 2 * nm + m] += ma * en[p, a] * share


@cell_kernel(NJIT)
def deposit_totals(mass, frac, v, en, cells, wts, count, acc):
    """Inclusion mass [kg], volume [m^3] and internal energy [J] per cell from the particles'
    cloud-in-cell shares (:func:`locate`), into ``acc[..., 0:3]`` (padded, interior cells)."""
    acc[...] = 0.0
    for p in range(mass.size):
        volume = mass[p] * ((1.0 - frac[p]) * v[p, 0] + frac[p] * v[p, 1])
        energy = mass[p] * ((1.0 - frac[p]) * en[p, 0] + frac[p] * en[p, 1])
        for c in range(count[p]):
            i, j, k = cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]
            acc[i, j, k, 0] += wts[p, c] * mass[p]
            acc[i, j, k, 1] += wts[p, c] * volume
            acc[i, j, k, 2] += wts[p, c] * energy


@cell_kernel(PARALLEL)
def scatter_states(X, X0, mass, frac, v, en, mat, prod, cells, wts, count, mask):
    """Each particle phase takes the change of its slot's state in its cells (:func:`locate`)
    from ``X0`` (the deposit) to ``X`` (the equilibrium), averaged with its cloud-in-cell
    weights over the cells where the slot holds mass: dv = d(phi)/Y, de = d(q)/Y (Brackbill's
    FLIP update: the increments, not the states, are interpolated, so a particle's own volume
    and energy are not smoothed across cells; Bakhvalov's homogenization is the cell's
    equilibrium). Only the particles with a cell where ``mask`` (padded, int8) is nonzero take
    part: the equilibrium changed no other cell, so the others' increments are 0. Returns the
    number of particle phases whose increment would make their volume non-positive (they keep
    their state)."""
    X, X0, mass, frac, v, en, mat, prod, cells, wts, count, mask = borrowed((X, X0, mass, frac, v, en, mat, prod, cells, wts, count, mask))
    nchunks = -(-mass.size // PARTICLE_CHUNK)
    dropped = np.zeros(nchunks, dtype=np.int64)
    for q in prange(nchunks):
        dropped[q] = _scatter_chunk(X, X0, mass, frac, v, en, mat, prod, cells, wts, count, mask, np.int64(q))
    return dropped.sum()


@njit(**NJIT)
def _scatter_chunk(X, X0, mass, frac, v, en, mat, prod, cells, wts, count, mask, q):
    nm = X.shape[3] // 3
    dropped = 0
    for p in range(q * PARTICLE_CHUNK, min(mass.size, (q + 1) * PARTICLE_CHUNK)):
        changed = False
        for c in range(count[p]):
            changed = changed or mask[cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]] != 0
        if not changed:
            continue
        for a in range(2):
            if not _phase_mass(mass[p], frac[p], a) > 0.0:
                continue
            m = mat[p] if a == 0 else prod[p]
            wsum = 0.0
            dv = 0.0
            de = 0.0
            for c in range(count[p]):
                i, j, k = cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]
                y = X[i, j, k, m]
                if y > 0.0 and X[i, j, k, nm + m] > 0.0:
                    w = wts[p, c]
                    wsum += w
                    dv += w * (X[i, j, k, nm + m] - X0[i, j, k, nm + m]) / y
                    de += w * (X[i, j, k, 2 * nm + m] - X0[i, j, k, 2 * nm + m]) / y
            if wsum > 0.0:
                if v[p, a] + dv / wsum > 0.0:
                    v[p, a] += dv / wsum
                    en[p, a] += de / wsum
                else:
                    dropped += 1
    return dropped


@cell_kernel(NJIT)
def deposit_history(mass, frac, mat, hist, cells, wts, count, cols, table, out, weight):
    """``out[i, j, k, m]``: the history value of slot m in each cell (padded, interior cells;
    the caller fills the ghosts), the cloud-in-cell mean (:func:`locate`) of its particles'
    ``hist`` weighted by their parent-phase mass, for the slots with ``cols[m] >= 0``; the
    slot's initial value ``table[m, cols[m]]`` where no parent mass of it is. ``weight`` is
    scratch like ``out``. Serial: every cell sums its shares in particle order."""
    out[...] = 0.0
    weight[...] = 0.0
    n0, n1, n2, nm = out.shape
    for p in range(mass.size):
        m = mat[p]
        ma = mass[p] * (1.0 - frac[p])
        if not count[p] or cols[m] < 0 or not ma > 0.0:
            continue
        for c in range(count[p]):
            i, j, k = cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]
            out[i, j, k, m] += wts[p, c] * ma * hist[p]
            weight[i, j, k, m] += wts[p, c] * ma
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


def phase_kernels(P, T, step, transform, back_step, back_transform) -> dict:
    """The phase-transition kernel bound to the material dispatchers ``P``, ``T`` and a phase
    diagram's ``step``, ``transform`` (parent -> product) and ``back_step``, ``back_transform``
    (product -> parent; :func:`no_back_step` and any transform for a diagram without one;
    :mod:`shockmix.specialise`)."""

    @chunked
    @njit(**KERNEL)
    def phase_step(prms, params, p_onset, T_back, src, dst, mass, frac, v, en, mat, prod, hist, alive, cells, count, dt, converted, reverted, touched, q):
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
        every particle that changed (``cells``, ``count``: :func:`locate`), and returns the number of particles whose conversion (in
        either direction) had no admissible state (they keep their phases). ``prms`` is the
        mixture kernels' (:mod:`.mixture`): a parent with a history is evaluated with the
        particle's ``hist``."""
        prms, params, mass, frac, v, en, mat, prod, hist = borrowed((prms, params, mass, frac, v, en, mat, prod, hist))
        alive, cells, count, converted, reverted, touched = borrowed((alive, cells, count, converted, reverted, touched))
        owned = history_table(prms)
        table = borrowed(owned)
        col = prms[2][src]
        cp = (prms[0], table)
        total = 0.0
        back = 0.0
        failed = 0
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
                        for c in range(count[p]):
                            touched[cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]] = 1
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
                for c in range(count[p]):
                    touched[cells[p, c, 0], cells[p, c, 1], cells[p, c, 2]] = 1
        converted[q] = total
        reverted[q] = back
        keep_alive(owned)
        return failed

    return {"phase_step": phase_step}
