"""Limited piecewise-linear (MUSCL) reconstruction shared by the second-order stages.

``limiter`` codes: minmod, monotonized central (MC), van Leer, superbee; all keep
reconstructed face values between the neighbouring cell values.
"""

from numba import njit

from .options import INLINE

MINMOD, MC, VAN_LEER, SUPERBEE = 0, 1, 2, 3
LIMITERS = {"minmod": MINMOD, "mc": MC, "van_leer": VAN_LEER, "superbee": SUPERBEE}


@njit(**INLINE)
def limited_slope(a, b, limiter):
    """Limited cell slope from the backward and forward differences ``a``, ``b``."""
    if a * b <= 0.0:
        return 0.0
    if limiter == MINMOD:
        return a if abs(a) < abs(b) else b
    if limiter == VAN_LEER:
        return 2.0 * a * b / (a + b)
    if limiter == SUPERBEE:
        s = 1.0 if a > 0.0 else -1.0
        a, b = abs(a), abs(b)
        return s * max(min(2.0 * a, b), min(a, 2.0 * b))
    s = 1.0 if a > 0.0 else -1.0
    return s * min(2.0 * abs(a), 2.0 * abs(b), 0.5 * abs(a + b))


@njit(**INLINE)
def half_slope(X, i, j, k, di, dj, dk, limiter):
    """Half the limited slope of the 3D array ``X`` at (i, j, k) along (di, dj, dk)."""
    x = X[i, j, k]
    return 0.5 * limited_slope(x - X[i - di, j - dj, k - dk], X[i + di, j + dj, k + dk] - x, limiter)


@njit(**INLINE)
def half_slope_w(W, q, i, j, k, di, dj, dk, limiter):
    """Half the limited slope of velocity component ``q``."""
    x = W[i, j, k, q]
    return 0.5 * limited_slope(x - W[i - di, j - dj, k - dk, q], W[i + di, j + dj, k + dk, q] - x, limiter)


#: contact detector of the density reconstruction (Colella & Woodward's, JCP 54, 1984, with
#: their K0 = 0.1 and c^2 in place of gamma p / rho): a cell is at a contact when its two
#: neighbours' pressures differ by at most CONTACT_PRESSURE c^2 |rho_{i+1} - rho_{i-1}| (an
#: acoustic wave has |dp| = c^2 |drho|) and their densities by at least CONTACT_JUMP of the smaller
CONTACT_PRESSURE = 0.1
CONTACT_JUMP = 0.1


@njit(**INLINE)
def half_slope_density(rho, p, c, i, j, k, di, dj, dk, limiter):
    """Half the limited density slope at (i, j, k): superbee at a contact (see
    :data:`CONTACT_PRESSURE`), ``limiter`` elsewhere."""
    x = rho[i, j, k]
    lo = rho[i - di, j - dj, k - dk]
    hi = rho[i + di, j + dj, k + dk]
    jump = abs(hi - lo)
    dp = abs(p[i + di, j + dj, k + dk] - p[i - di, j - dj, k - dk])
    if jump >= CONTACT_JUMP * min(lo, hi) and dp <= CONTACT_PRESSURE * c[i, j, k] * c[i, j, k] * jump:
        return 0.5 * limited_slope(x - lo, hi - x, SUPERBEE)
    return 0.5 * limited_slope(x - lo, hi - x, limiter)


@njit(**INLINE)
def half_slope_product(X, Y, i, j, k, di, dj, dk, limiter):
    """Half the limited slope of the product ``X Y`` (rho e) at (i, j, k)."""
    x = X[i, j, k] * Y[i, j, k]
    lo = X[i - di, j - dj, k - dk] * Y[i - di, j - dj, k - dk]
    hi = X[i + di, j + dj, k + dk] * Y[i + di, j + dj, k + dk]
    return 0.5 * limited_slope(x - lo, hi - x, limiter)
