"""Transport of the per-mass mixture quantities ``X[..., c]`` (mass fractions Y_m, specific
volume fractions phi_m = alpha_m / rho, constituent energies q_m = Y_m e_m; see
:mod:`.mixture`) by the mass fluxes ``dM`` of the Lagrange stage, exactly as the final stage
transports the velocity:

    rho^{n+1} V X^{n+1} = rho V X - sum_f X_donor dM_f

with the donor cell's value (order 1) or its limited linear reconstruction at the face
(order 2, with the scene's limiter, as :func:`.muscl.lagrange_stage2` reconstructs the
mixture's rho and e in multi-material scenes). The mass fractions need
no Euler-stage value (Xbar = X). The new mass ``rho V - sum_f dM_f`` is summed in the same
order as the final stage, so each constituent's mass ``sum rho Y_m V`` telescopes exactly
like the total mass.
"""

import numpy as np
from numba import njit, prange

from .reconstruction import half_slope_w
from .options import INLINE, NJIT, PARALLEL, cell_kernel
from .split_step import _donor, _offset, n_rows, row


@njit(**INLINE)
def _donor_index(flux, i, j, k, di, dj, dk):
    """(donor cell, sign of its slope term) of the face below cell (i, j, k) along the axis of
    the unit offset (di, dj, dk), whose mass flux is ``flux`` (:func:`.split_step._donor`)."""
    a, b, c = _donor(flux, i, j, k, di, dj, dk)
    return a, b, c, (1.0 if flux >= 0.0 else -1.0)


@cell_kernel(PARALLEL)
def transport_fractions(rho, X, dM, volume, ghosts, limiter, transported, X_new):
    """``X_new`` (interior cells) from ``X`` of time level n and the mass fluxes, for the
    components ``c`` with ``transported[c]`` nonzero (the others are left as they are);
    ``limiter`` < 0 selects the first-order donor value, otherwise the limiter code of order 2.
    The faces' donors and mass fluxes are found once per cell, then every component is
    transported through them."""
    n0, n1 = rho.shape[0], rho.shape[1]
    g0 = ghosts[0]
    nc = X.shape[3]
    axes = np.zeros(3, dtype=np.int64)
    na = 0
    for d in range(3):
        if ghosts[d] != 0:
            axes[na] = d
            na += 1
    if na == 1 and limiter < 0:
        _transport_one_axis(rho, X, dM, volume, ghosts, transported, X_new, axes[0])
        return
    for r in prange(n_rows(rho.shape, ghosts)):
        j, k = row(r, ghosts, n1)
        # per active axis t, face s (0 lower, 1 upper): donor cell, sign of the slope, mass flux
        donor = np.empty((3, 2, 3), dtype=np.int64)
        sign = np.empty((3, 2))
        flow = np.empty((3, 2))
        for i in range(g0, n0 - g0):
            mass = rho[i, j, k] * volume[i]
            net = 0.0
            for t in range(na):
                d = axes[t]
                di, dj, dk = _offset(d)
                net += dM[i + di, j + dj, k + dk, d] - dM[i, j, k, d]
                flow[t, 0] = dM[i, j, k, d]
                flow[t, 1] = dM[i + di, j + dj, k + dk, d]
                a, b, e, sh = _donor_index(flow[t, 1], i + di, j + dj, k + dk, di, dj, dk)
                donor[t, 1, 0], donor[t, 1, 1], donor[t, 1, 2], sign[t, 1] = a, b, e, sh
                a, b, e, sl = _donor_index(flow[t, 0], i, j, k, di, dj, dk)
                donor[t, 0, 0], donor[t, 0, 1], donor[t, 0, 2], sign[t, 0] = a, b, e, sl
            new_mass = mass - net
            for q in range(nc):
                if not transported[q]:
                    continue
                flux = 0.0
                for t in range(na):
                    xh = X[donor[t, 1, 0], donor[t, 1, 1], donor[t, 1, 2], q]
                    xl = X[donor[t, 0, 0], donor[t, 0, 1], donor[t, 0, 2], q]
                    if limiter >= 0:
                        di, dj, dk = _offset(axes[t])
                        xh += sign[t, 1] * half_slope_w(X, q, donor[t, 1, 0], donor[t, 1, 1], donor[t, 1, 2], di, dj, dk, limiter)
                        xl += sign[t, 0] * half_slope_w(X, q, donor[t, 0, 0], donor[t, 0, 1], donor[t, 0, 2], di, dj, dk, limiter)
                    flux += xh * flow[t, 1] - xl * flow[t, 0]
                X_new[i, j, k, q] = (mass * X[i, j, k, q] - flux) / new_mass


@njit(**NJIT)
def _transport_one_axis(rho, X, dM, volume, ghosts, transported, X_new, d):
    """:func:`transport_fractions` at order 1 on a grid with the one active axis ``d`` (a 1D
    grid): the two donors and fluxes of a cell in scalars, the same arithmetic (bit for bit)."""
    n0, n1 = rho.shape[0], rho.shape[1]
    g0 = ghosts[0]
    nc = X.shape[3]
    di, dj, dk = _offset(d)
    for r in range(n_rows(rho.shape, ghosts)):
        j, k = row(r, ghosts, n1)
        for i in range(g0, n0 - g0):
            mass = rho[i, j, k] * volume[i]
            f_lo = dM[i, j, k, d]
            f_hi = dM[i + di, j + dj, k + dk, d]
            new_mass = mass - (f_hi - f_lo)
            ah, bh, ch = _donor(f_hi, i + di, j + dj, k + dk, di, dj, dk)
            al, bl, cl = _donor(f_lo, i, j, k, di, dj, dk)
            for q in range(nc):
                if transported[q]:
                    flux = X[ah, bh, ch, q] * f_hi - X[al, bl, cl, q] * f_lo
                    X_new[i, j, k, q] = (mass * X[i, j, k, q] - flux) / new_mass


@cell_kernel(PARALLEL)
def heun_average_fractions(rho0, X0, rho2, X2, ghosts, X):
    """Heun average of the per-mass quantities in conserved form: rho X = (rho0 X0 + rho2 X2)/2."""
    n0, n1 = rho0.shape[0], rho0.shape[1]
    nc = X.shape[3]
    for r in prange(n_rows(rho0.shape, ghosts)):
        j, k = row(r, ghosts, n1)
        for i in range(ghosts[0], n0 - ghosts[0]):
            a, b = rho0[i, j, k], rho2[i, j, k]
            m = 0.5 * (a + b)
            for q in range(nc):
                X[i, j, k, q] = 0.5 * (a * X0[i, j, k, q] + b * X2[i, j, k, q]) / m


@cell_kernel(NJIT)
def constituent_masses(rho, X, volume, ghosts, nm, out):
    """Mass of every constituent in the domain, sum rho Y_m V [kg], into ``out[m]``
    (serial, fixed order: reproducible)."""
    n0, n1, n2 = rho.shape
    for m in range(nm):
        acc = 0.0
        for kk in range(ghosts[2], n2 - ghosts[2]):
            for jj in range(ghosts[1], n1 - ghosts[1]):
                for ii in range(ghosts[0], n0 - ghosts[0]):
                    acc += rho[ii, jj, kk] * volume[ii] * X[ii, jj, kk, m]
        out[m] = acc
