"""The equation-of-state contract.

An EOS plugin supplies numba scalar kernels on mass-specific SI quantities
(density ``rho`` [kg/m^3], specific internal energy ``e`` [J/kg], pressure ``p`` [Pa],
temperature ``T`` [K]), each taking a float64 parameter array ``params`` last:

* ``pressure_point(rho, e, params) -> p``
* ``sound_speed2_point(rho, e, params) -> c^2`` [m^2/s^2]
* ``temperature_point(rho, e, params) -> T``
* ``energy_point(rho, p, params) -> e`` (the inverse used for initial states;
  analytic wherever the form allows)
* ``gruneisen_point(rho, e, params) -> Gamma = (1/rho) dp/de|_rho`` [-]
* optionally ``state_point(rho, e, params) -> (p, c^2, Gamma)``: the three at once, equal
  bit for bit to the kernels above, for an EOS whose terms cost most where they are shared
  (the mixture kernels call it once per phase state; without it the engine calls the three)

and one cached whole-array kernel for the hot loop,
``state_kernel(rho, e, params, p_out, c_out) -> n_bad`` on flat arrays, writing
pressure and sound speed and returning the number of inadmissible states
(rho <= 0, non-finite p or c^2 < 0; c is set to nan there). The scheduler calls it
once per step; no Python runs per cell.

Each instance declares its admissible ``bounds`` (:class:`Bounds`): the density and
specific-internal-energy ranges inside which its kernels are valid. EOS with a
meaningful temperature inverse also implement ``state_from_pT(p, T) -> (rho, e)``.
A class whose admissible states all have ``p > 0`` (a gas: it cannot follow a mixture
into tension) sets ``holds_tension = False`` (:mod:`shockmix.kernels.tension`).

History (optional): an EOS whose state depends on the path, not on (rho, e) alone (the
irreversible compaction of a porous solid, ``p_alpha``), binds a kernel
``history_point(rho, e, params) -> h'`` and sets ``history_column``: ``params[history_column]``
is the history value h (its build-time value the initial one). The engine carries h per
inclusion particle (the parent phase; an inclusion material only), writes it into that
column before every evaluation of the particle's state or of its cell's phase (the cell's h
the mass-weighted cloud-in-cell mean of its particles'), and after every averaging takes
h <- min(h, history_point(rho, e, params)) at each particle's new state: a history that may
only fall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, ClassVar, Mapping

import numpy as np
from numba import njit

from .kernels.eos_maps import point_map
from .kernels.options import INLINE
from .specialise import specialise


#: the kernels an EOS class binds (``class MyEOS(EquationOfState, kernels=globals())``)
KERNELS = ("pressure_point", "sound_speed2_point", "temperature_point", "energy_point", "gruneisen_point", "state_kernel")
#: kernels a class may bind besides (None where it does not)
OPTIONAL_KERNELS = ("state_point", "history_point")


@njit(**INLINE)
def admissible_sound_speed(rho, p, c2):
    """sqrt(c^2) [m/s] where the state is admissible (rho > 0, finite p, c^2 >= 0), else nan;
    for the ``state_kernel`` loops of EOS plugins."""
    if rho > 0.0 and c2 >= 0.0 and math.isfinite(p):
        return math.sqrt(c2)
    return math.nan


@njit(**INLINE)
def store_state(k, rho, p, c2, p_out, c_out):
    """Store the state of element ``k`` of a ``state_kernel`` loop: ``p_out[k] = p`` and
    ``c_out[k] = sqrt(c2)`` where the state is admissible (rho > 0, finite p, c^2 >= 0), else
    nan; returns 1 for an inadmissible state, else 0 (their sum is the kernel's ``n_bad``)."""
    p_out[k] = p
    c_out[k] = admissible_sound_speed(rho, p, c2)
    return 1 if math.isnan(c_out[k]) else 0


@njit(**INLINE)
def state_loop(p_c2, rho, e, params, p_out, c_out):
    """The body of a ``state_kernel`` whose EOS has a kernel ``p_c2(rho, e, params) -> (p, c^2)``:
    ``return state_loop(p_c2, rho, e, params, p_out, c_out)`` (inlined into the plugin's own
    cached kernel, which numba caches as it takes no function argument itself)."""
    n_bad = 0
    for i in range(rho.size):
        p, c2 = p_c2(rho[i], e[i], params)
        n_bad += store_state(i, rho[i], p, c2, p_out, c_out)
    return n_bad


#: point kernel -> its cached map (:meth:`EquationOfState._map`)
_POINT_MAPS: dict = {}


@dataclass(frozen=True)
class Bounds:
    """Admissible ranges: density [kg/m^3] and specific internal energy [J/kg]."""

    rho: tuple[float, float] = (0.0, math.inf)
    e: tuple[float, float] = (-math.inf, math.inf)

    def contains(self, rho, e) -> np.ndarray:
        rho, e = np.asarray(rho), np.asarray(e)
        return (rho > self.rho[0]) & (rho <= self.rho[1]) & (e >= self.e[0]) & (e <= self.e[1])


class EquationOfState:
    """An EOS instance: a plugin's kernels bound to one parameter array.

    Methods take array-likes (broadcast together) and return float64 arrays, through maps
    of the point kernels specialised to the class and cached on disk
    (:mod:`shockmix.kernels.eos_maps`); only ``state_kernel`` sits in the time step.
    """

    pressure_point: ClassVar[Callable]
    sound_speed2_point: ClassVar[Callable]
    temperature_point: ClassVar[Callable]
    energy_point: ClassVar[Callable]
    gruneisen_point: ClassVar[Callable]
    state_kernel: ClassVar[Callable]
    state_point: ClassVar[Callable | None] = None
    #: the history kernel and the column of ``params`` holding the history (see above)
    history_point: ClassVar[Callable | None] = None
    history_column: ClassVar[int] = -1
    #: False where every admissible state has p > 0 (ideal gas, detonation products)
    holds_tension: ClassVar[bool] = True

    def __init_subclass__(cls, kernels: Mapping | None = None, **kwargs):
        """``kernels=globals()`` of a plugin module binds its kernels by the names in :data:`KERNELS`."""
        super().__init_subclass__(**kwargs)
        if kernels is not None:
            for name in KERNELS:
                setattr(cls, name, kernels[name])
            for name in OPTIONAL_KERNELS:
                if name in kernels:
                    setattr(cls, name, kernels[name])

    def __init__(self, config: Any, params: np.ndarray, bounds: Bounds = Bounds()):
        self.config = config
        self.params = np.ascontiguousarray(params, dtype=np.float64)
        self.bounds = bounds

    @property
    def name(self) -> str:
        return self.config.eos

    def _map(self, kernel: Callable, a, b) -> np.ndarray:
        """The point kernel ``kernel(a, b, params)`` (a module-level numba function) over ``a``,
        ``b`` broadcast together, by its cached map."""
        apply = _POINT_MAPS.get(kernel)
        if apply is None:
            cls = type(self)
            apply = _POINT_MAPS[kernel] = specialise([cls], [("", point_map, {"fn": kernel})], f"map of {kernel.py_func.__qualname__} ({cls.__name__})").map
        a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
        out = np.empty(a.shape)
        apply(np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel(), self.params, out.reshape(-1))
        return out

    def pressure(self, rho, e) -> np.ndarray:
        """Pressure [Pa] from density [kg/m^3] and specific internal energy [J/kg]."""
        return self._map(type(self).pressure_point, rho, e)

    def sound_speed(self, rho, e) -> np.ndarray:
        """Sound speed [m/s] (nan where c^2 <= 0)."""
        c2 = self._map(type(self).sound_speed2_point, rho, e)
        return np.sqrt(np.where(c2 > 0.0, c2, np.nan))

    def temperature(self, rho, e) -> np.ndarray:
        """Temperature [K]."""
        return self._map(type(self).temperature_point, rho, e)

    def internal_energy(self, rho, p) -> np.ndarray:
        """Specific internal energy [J/kg] from density [kg/m^3] and pressure [Pa]."""
        return self._map(type(self).energy_point, rho, p)

    def gruneisen(self, rho, e) -> np.ndarray:
        """Grüneisen parameter (1/rho) dp/de at constant density [-]."""
        return self._map(type(self).gruneisen_point, rho, e)

    def state_from_pT(self, p, T) -> tuple[np.ndarray, np.ndarray]:
        """Density [kg/m^3] and specific internal energy [J/kg] at pressure [Pa] and
        temperature [K], where the model defines them."""
        raise NotImplementedError(f"{self.name} does not define a (p, T) inverse")

    def update_state(self, rho: np.ndarray, e: np.ndarray, p_out: np.ndarray, c_out: np.ndarray) -> int:
        """Fill ``p_out`` and ``c_out`` from ``rho``, ``e`` (any shape, all four contiguous in
        the same order, C or Fortran); return the number of inadmissible states."""
        flat = [a.reshape(-1, order="A") for a in (rho, e, p_out, c_out)]
        if not (np.shares_memory(flat[2], p_out) and np.shares_memory(flat[3], c_out)):
            raise ValueError("p_out and c_out must be contiguous arrays")
        return type(self).state_kernel(flat[0], flat[1], self.params, flat[2], flat[3])

    def anomaly_counts(self) -> dict[str, int]:
        """What this EOS has counted (name -> evaluations since it was built or reset), e.g.
        states clamped into a table; none by default. The scheduler reports the increase of
        each per step (:mod:`shockmix.anomalies`)."""
        return {}

    def count_states(self, rho, e) -> None:
        """Count, in :meth:`anomaly_counts`, the anomalies of the states (rho, e) that kernels
        evaluated without counting (the phase states of mixed cells, after each averaging);
        nothing by default."""

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.config!r}>"
