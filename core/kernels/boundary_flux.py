"""Net outflow through the domain boundary in one pass of the split step.

For each face on the boundary of the domain (lower face ``g`` and upper face ``g + n``
of every active axis; periodic sides are skipped: what leaves one enters the other) the
same face values the stages use, with the sign of the outward normal (``-1`` lower,
``+1`` upper):

  Euler    momentum_d += s dt p_f A_f,  energy += s dt p_f W_f,d A_f
  final    mass += s dM_f,  momentum_q += s W_donor,q dM_f,  energy += s E_donor dM_f

``p_f``, ``W_f`` are those of :func:`.split_step.euler_stage` (order 1) or the sampled
acoustic face state of :func:`.muscl.euler_stage2` (order 2); the donors those of the
final stage of that order. Reflective faces have ``W_f = 0`` and ``dM_f = 0``: they carry
the pressure momentum flux only. The artificial heat flux crosses no boundary face (a
transmissive or reflective ghost cell has the interior cell's ``e``; periodic sides are
skipped). Summed over the cells, the stages change the domain
totals by minus this outflow to round-off, except the radial momentum of curvilinear
grids, which also has the hoop source ``p_c (A_hi - A_lo)``. Units: kg, kg m/s, J (per
radian in curvilinear grids).
"""


from .boundary import PERIODIC
from .muscl import _acoustic_face, _face_values
from .options import NJIT, cell_kernel
from .split_step import _donor, _face_area, _offset, viscosity, viscous_pressure


@cell_kernel(NJIT)
def boundary_outflow(rho, W, p, c, cs, Wb, Eb, dM, u_face, e_face, area0, area1, area2, ghosts, kinds, dt, av, limiter, out):
    """Add the pass's outflow [mass, momentum per component, energy] to ``out``.

    ``rho, W, p, c, cs`` are the pass's starting state, ``Wb, Eb`` the Euler stage's
    intermediate values transported by the final stage, ``dM`` the Lagrange stage's mass
    fluxes; ``limiter < 0`` selects order 1 (``u_face``, ``e_face`` unused), otherwise order 2.
    Summed in a fixed order (no threads), reproducible bit for bit."""
    nd = W.shape[3]
    visc = viscosity(av)
    for d in range(3):
        g = ghosts[d]
        if g == 0:
            continue
        di, dj, dk = _offset(d)
        n = rho.shape[d] - 2 * g
        for side in range(2):
            if kinds[d, side] == PERIODIC:
                continue
            s = -1.0 if side == 0 else 1.0
            face = g if side == 0 else g + n
            lo = [ghosts[0], ghosts[1], ghosts[2]]
            hi = [rho.shape[0] - ghosts[0], rho.shape[1] - ghosts[1], rho.shape[2] - ghosts[2]]
            lo[d], hi[d] = face, face + 1
            for k in range(lo[2], hi[2]):
                for j in range(lo[1], hi[1]):
                    for i in range(lo[0], hi[0]):
                        iL, jL, kL = i - di, j - dj, k - dk
                        area = _face_area(d, area0[i], area1[i], area2[i])
                        m = dM[i, j, k, d]
                        if limiter < 0:
                            pf = 0.5 * (p[iL, jL, kL] + p[i, j, k]) + viscous_pressure(W[i, j, k, d] - W[iL, jL, kL, d], rho[iL, jL, kL], rho[i, j, k], c[iL, jL, kL], c[i, j, k], visc)
                            wf = 0.5 * (W[iL, jL, kL, d] + W[i, j, k, d])
                            a, b, e = _donor(m, i, j, k, di, dj, dk)
                            Ed = Eb[a, b, e]
                            w0 = Wb[a, b, e, 0]
                            w1 = Wb[a, b, e, 1] if nd > 1 else 0.0
                            w2 = Wb[a, b, e, 2] if nd > 2 else 0.0
                        else:
                            pf, wf, q = _acoustic_face(p, rho, c, cs, W, d, iL, jL, kL, i, j, k, di, dj, dk, limiter, visc)
                            pf += q
                            Ed, w0, w1, w2 = _face_values(W, dM, u_face, e_face, d, i, j, k, di, dj, dk, limiter, nd)
                        out[0] += s * m
                        out[1] += s * (w0 * m)
                        if nd > 1:
                            out[2] += s * (w1 * m)
                        if nd > 2:
                            out[3] += s * (w2 * m)
                        out[1 + d] += s * (dt * pf * area)
                        out[1 + nd] += s * (dt * pf * wf * area + Ed * m)
