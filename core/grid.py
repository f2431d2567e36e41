"""The uniform grid: cells, ghost layers and metrics.

Arrays are always 3D, indexed ``[i, j, k]`` for axes x, y, z (C order, z fastest).
An axis is *active* when it has more than one cell; only active axes carry ghost
layers and stages. Absent axes (a 1D or 2D grid) have one cell of unit extent.
In ``cylindrical`` (1D), ``axisymmetric`` (2D) and ``spherical`` (1D) grids axis 0 is
the radius r and axis 1 (axisymmetric) the axial coordinate z; metrics are per radian
(per steradian in spherical grids; :mod:`.geometry`), so :attr:`Grid.cell_volumes` and
every total are those of a 1-radian wedge (a 1-steradian cone).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .geometry import CURVILINEAR, METRICS


@dataclass(frozen=True)
class Grid:
    cells: tuple[int, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    geometry: str = "cartesian"
    n_ghost: int = 2
    volume: np.ndarray = field(init=False, repr=False, compare=False)
    area: tuple[np.ndarray, np.ndarray, np.ndarray] = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        volume, area = METRICS[self.geometry](self.shape, self.spacing3, float(self.lower[0]), int(self.ghosts[0]))
        object.__setattr__(self, "volume", volume)
        object.__setattr__(self, "area", area)

    @classmethod
    def from_config(cls, config) -> "Grid":
        return cls(tuple(config.cells), tuple(config.lower), tuple(config.upper), config.geometry)

    @property
    def ndim(self) -> int:
        return len(self.cells)

    @property
    def cells3(self) -> tuple[int, int, int]:
        return tuple(self.cells) + (1,) * (3 - self.ndim)

    @property
    def spacing3(self) -> tuple[float, float, float]:
        dx = tuple((hi - lo) / n for n, lo, hi in zip(self.cells, self.lower, self.upper))
        return dx + (1.0,) * (3 - self.ndim)

    @property
    def spacing(self) -> tuple[float, ...]:
        return self.spacing3[: self.ndim]

    @cached_property
    def active(self) -> tuple[bool, bool, bool]:
        return tuple(n > 1 for n in self.cells3)

    @cached_property
    def ghosts(self) -> np.ndarray:
        """Ghost layers per axis (int64[3]): ``n_ghost`` on active axes, 0 elsewhere."""
        return np.array([self.n_ghost if a else 0 for a in self.active], dtype=np.int64)

    @cached_property
    def shape(self) -> tuple[int, int, int]:
        return tuple(int(n + 2 * g) for n, g in zip(self.cells3, self.ghosts))

    @cached_property
    def interior(self) -> tuple[slice, ...]:
        """Slices of the padded 3D array that select the cells of the grid."""
        return tuple(slice(g, g + n) for g, n in zip(self.ghosts, self.cells3))

    @property
    def centers(self) -> list[np.ndarray]:
        """Cell centres per axis [m]."""
        return [lo + (np.arange(n) + 0.5) * dx for n, lo, dx in zip(self.cells, self.lower, self.spacing)]

    def center(self, index) -> list[float]:
        """Centre [m] of the cell with interior index ``index`` (one entry per axis), the same
        numbers as :attr:`centers` holds there."""
        return [float(lo + (i + 0.5) * dx) for i, lo, dx in zip(index, self.lower, self.spacing)]

    def mesh(self) -> list[np.ndarray]:
        """Cell centres broadcast to the grid's ``cells3`` shape, one array per axis."""
        c = [x.reshape([-1 if d == a else 1 for d in range(3)]) for a, x in enumerate(self.centers)]
        return c

    @property
    def curvilinear(self) -> bool:
        """True when axis 0 is the radius (``cylindrical``, ``axisymmetric`` or ``spherical``)."""
        return self.geometry in CURVILINEAR

    @property
    def cell_volumes(self) -> np.ndarray:
        """Volume of every cell of the grid [m^3] (per radian, or steradian, in curvilinear grids), shaped ``cells3``."""
        v = self.volume[self.interior[0]].reshape(-1, 1, 1)
        return np.broadcast_to(v, self.cells3)
