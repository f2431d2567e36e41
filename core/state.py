"""Cell fields of one time level on padded 3D arrays in Fortran order (x fastest;
see :mod:`shockmix.grid`); the velocity is ``W[i, j, k, d]``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np


@dataclass
class State:
    """Density rho [kg/m^3], velocity W[..., d] [m/s], specific total energy E and internal
    energy e [J/kg], pressure p [Pa] and sound speed c [m/s], ghost cells included.

    Multi-material scenes add the mixture fields ``X[..., c]`` (3 per material: mass
    fraction, volume per unit mass, constituent energy per unit mass; see
    :mod:`shockmix.kernels.mixture`) and ``cf``, the frozen sound speed ``sqrt(sum Y_m c_m^2)``
    [m/s] (the CFL speed; ``c`` is then Wood's mixture speed). Both are ``None`` otherwise."""

    rho: np.ndarray
    W: np.ndarray
    E: np.ndarray
    e: np.ndarray
    p: np.ndarray
    c: np.ndarray
    X: Optional[np.ndarray] = None
    cf: Optional[np.ndarray] = None

    @classmethod
    def allocate(cls, shape: tuple[int, int, int], ndim: int, n_materials: int = 0) -> "State":
        def z(s):
            return np.zeros(s, order="F")

        if n_materials:
            return cls(z(shape), z((*shape, ndim)), z(shape), z(shape), z(shape), z(shape), z((*shape, 3 * n_materials)), z(shape))
        return cls(z(shape), z((*shape, ndim)), z(shape), z(shape), z(shape), z(shape))

    def copy_from(self, other: "State") -> None:
        for name in ("rho", "W", "E", "e", "p", "c", "X", "cf"):
            if getattr(self, name) is not None:
                getattr(self, name)[...] = getattr(other, name)
