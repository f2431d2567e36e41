"""Hermite interpolation on the table's node blocks (numba kernels, ``params`` read-only)."""

from __future__ import annotations

import math

from numba import njit

from shockmix.plugin import NJIT

from .layout import NODE

@njit(**NJIT)
def hermite(t):
    """Cubic Hermite basis at t in [0, 1]: (h00, h01, h10, h11) and their t-derivatives."""
    t2 = t * t
    t3 = t2 * t
    return (2.0 * t3 - 3.0 * t2 + 1.0, -2.0 * t3 + 3.0 * t2, t3 - 2.0 * t2 + t, t3 - t2,
            6.0 * t2 - 6.0 * t, -6.0 * t2 + 6.0 * t, 3.0 * t2 - 4.0 * t + 1.0, 3.0 * t2 - 2.0 * t)


@njit(**NJIT)
def hermite1(params, k0, k1, h, hb):
    """Value and derivative of the 1D Hermite cubic between (value, derivative) pairs at
    params[k0], params[k1] (cell width h, basis hb)."""
    a0, a1, b0, b1, da0, da1, db0, db1 = hb
    f0, d0, f1, d1 = params[k0], params[k0 + 1], params[k1], params[k1 + 1]
    return a0 * f0 + a1 * f1 + h * (b0 * d0 + b1 * d1), (da0 * f0 + da1 * f1) / h + db0 * d0 + db1 * d1


@njit(**NJIT)
def cell(w, n):
    """Cell index of grid coordinate w on n nodes (clipped) and the local coordinate."""
    i = int(math.floor(w))
    if i < 0:
        i = 0
    elif i > n - 2:
        i = n - 2
    return i, w - i


@njit(**NJIT)
def patch(params, on, ns, i, j, t, u, h1, h2, q):
    """Bicubic Hermite patch of quantity q (NODE_P or NODE_T) in cell (i, j) of a node block
    (n1 x ns nodes at offset on): value and derivatives along both coordinates."""
    a0, a1, b0, b1, da0, da1, db0, db1 = hermite(t)
    c0, c1, d0, d1, dc0, dc1, dd0, dd1 = hermite(u)
    k00 = on + NODE * (i * ns + j) + q
    k01 = k00 + NODE
    k10 = k00 + NODE * ns
    k11 = k10 + NODE
    f0 = c0 * params[k00] + c1 * params[k01] + h2 * (d0 * params[k00 + 2] + d1 * params[k01 + 2])
    f1 = c0 * params[k10] + c1 * params[k11] + h2 * (d0 * params[k10 + 2] + d1 * params[k11 + 2])
    g0 = c0 * params[k00 + 1] + c1 * params[k01 + 1] + h2 * (d0 * params[k00 + 3] + d1 * params[k01 + 3])
    g1 = c0 * params[k10 + 1] + c1 * params[k11 + 1] + h2 * (d0 * params[k10 + 3] + d1 * params[k11 + 3])
    fs0 = (dc0 * params[k00] + dc1 * params[k01]) / h2 + dd0 * params[k00 + 2] + dd1 * params[k01 + 2]
    fs1 = (dc0 * params[k10] + dc1 * params[k11]) / h2 + dd0 * params[k10 + 2] + dd1 * params[k11 + 2]
    gs0 = (dc0 * params[k00 + 1] + dc1 * params[k01 + 1]) / h2 + dd0 * params[k00 + 3] + dd1 * params[k01 + 3]
    gs1 = (dc0 * params[k10 + 1] + dc1 * params[k11 + 1]) / h2 + dd0 * params[k10 + 3] + dd1 * params[k11 + 3]
    f = a0 * f0 + a1 * f1 + h1 * (b0 * g0 + b1 * g1)
    f1_ = (da0 * f0 + da1 * f1) / h1 + db0 * g0 + db1 * g1
    f2_ = a0 * fs0 + a1 * fs1 + h1 * (b0 * gs0 + b1 * gs1)
    return f, f1_, f2_
