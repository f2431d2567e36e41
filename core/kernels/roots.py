"""Root bracketing for the scalar Newton solves of plugins (numba, inlined)."""

from __future__ import annotations

import math

from numba import njit

from .options import INLINE


@njit(**INLINE)
def newton_step(x, f, df, lo, hi, ends=True):
    """One safeguarded Newton step on f(x) = 0 for f increasing in x: the bracket (lo, hi)
    shrinks to the side of x that holds the root (f > 0: hi = x, else lo = x), and the next
    iterate is x - f / df where df > 0 and that lies in the new bracket, else its midpoint (or
    2 x while hi is infinite). ``ends``: an iterate on an end of the bracket is accepted (so
    an exact root stays put); ``False`` bisects instead (the older solves of the carbon,
    graphite-diamond and Peng-Robinson plugins, kept so for bit-identical results).
    Returns (x_new, lo, hi)."""
    if f > 0.0:
        hi = x
    else:
        lo = x
    x_new = x - f / df if df > 0.0 else math.nan
    if not ((lo <= x_new <= hi) if ends else (lo < x_new < hi)):
        x_new = 0.5 * (lo + hi) if math.isfinite(hi) else 2.0 * x
    return x_new, lo, hi
