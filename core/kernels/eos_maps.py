"""Whole-array maps of EOS point kernels, for the Python-level methods of
:class:`~shockmix.eos.EquationOfState` (initial states, output fields, probes, a plugin's
own inverses).

:func:`point_map` is a kernel factory (:mod:`shockmix.specialise`): specialised to one point
kernel, its map is cached on disk like every other kernel, so a new process loads it instead
of compiling a map per kernel.
"""

from numba import njit

from .options import KERNEL


def point_map(fn) -> dict:
    """``map(a, b, params, out)``: ``out[i] = fn(a[i], b[i], params)`` on flat arrays, for a
    point kernel ``fn(a, b, params)`` (a module-level numba function)."""

    @njit(**KERNEL)
    def apply(a, b, params, out):
        for i in range(a.size):
            out[i] = fn(a[i], b[i], params)

    return {"map": apply}
