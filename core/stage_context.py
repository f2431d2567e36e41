"""The narrow view a source plugin gets of a simulation: :class:`StageContext`.

A source plugin's ``build(config, ctx)`` receives the context to validate its
configuration and size its data; the stage it returns then receives the same context in
its hooks:

* ``run(ctx)`` (required): inside the step's retry loop, after the EOS update of the
  candidate state (or, with ``before = "<stage name>"``, ahead of that stage).
  ``ctx.state`` is the candidate at ``ctx.t + ctx.dt``; the stage must depend only on
  the accepted state, ``ctx.t`` and ``ctx.dt``, since a rejected step is retried with
  a smaller ``dt``. ``ctx.reject(message)`` rejects the step.
* ``refresh(ctx)`` (optional): ``ctx.state`` was set from outside (initial state,
  restart, the average of the second-order scheme) at time ``ctx.t``; a source that
  alters ``p`` and ``c`` re-applies itself.
* ``limit_signal_speed(ctx)`` (optional): before each CFL estimate, ``ctx.state`` the
  accepted state at ``ctx.t``; the stage may raise ``ctx.state.signal_speed`` [m/s]
  (the speed the CFL condition reads) where its own signals travel faster.

Everything a stage reads or writes goes through this object; it never sees the
``Simulation``, so the core may change behind it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .errors import SceneError, StepRejected
from .kernels.boundary import fill_ghosts
from .scene import build_eos


@dataclass(frozen=True)
class StageState:
    """The arrays of one time level a source stage may read and write, padded 3D grids in
    Fortran order (ghost cells included): density ``rho`` [kg/m^3], specific internal
    energy ``e`` [J/kg], pressure ``p`` [Pa], sound speed ``c`` [m/s] and
    ``signal_speed`` [m/s], the speed the CFL estimate reads (``c`` in single-material
    scenes, the frozen speed ``cf`` in multi-material ones), specific total energy ``E``
    [J/kg] (a source that changes ``e`` changes ``E`` alike, and refreshes ``p`` and ``c``
    through its material's EOS). Multi-material scenes add
    ``X[i, j, k, q]``: for material slot ``m`` of ``M`` (:meth:`StageContext.material_index`)
    the mass fraction at ``q = m``, the volume per unit mixture mass at ``q = M + m``
    [m^3/kg] and the constituent energy per unit mixture mass at ``q = 2 M + m`` [J/kg]
    (``None`` with one material)."""

    rho: np.ndarray
    e: np.ndarray
    E: np.ndarray
    p: np.ndarray
    c: np.ndarray
    signal_speed: np.ndarray
    X: Optional[np.ndarray]

    @classmethod
    def of(cls, state) -> "StageState":
        return cls(state.rho, state.e, state.E, state.p, state.c, state.c if state.cf is None else state.cf, state.X)


class StageContext:
    """What a source stage sees of its simulation (see the module docstring)."""

    def __init__(self, sim):
        self._sim = sim
        #: the validated scene (read-only)
        self.scene = sim.scene
        #: the grid (read-only): ``ndim``, ``cells``, ``spacing``, ``mesh()``, ``shape`` (padded), ``interior``
        self.grid = sim.grid
        #: the carrier materials, in slot order (one name in single-material scenes)
        self.materials: tuple[str, ...] = tuple(sim.constituents)
        #: True when the cells hold several materials (``state.X`` exists)
        self.multi_material = sim.mixture is not None
        #: start time of the step [s] and its length [s] (nan outside ``run``)
        self.t = 0.0
        self.dt = math.nan
        #: the arrays of the stage's hook (see :class:`StageState`)
        self.state: StageState | None = None
        self._views: dict[int, tuple] = {}  # id(State) -> (State, StageState): the core swaps a few State objects

    @property
    def n_materials(self) -> int:
        """M, the number of material slots of ``state.X`` (0 with one material)."""
        return self._sim.mixture.nm if self.multi_material else 0

    def material_index(self, name: str) -> int:
        """The slot of carrier material ``name`` in ``state.X``."""
        if not self.multi_material:
            raise SceneError(f"material {name!r}: a single-material scene has no material slots")
        return self._sim.mixture.index[name]

    def make_eos(self, config):
        """The EOS object of a validated material config (``ctx.scene.materials[name]``)."""
        return build_eos(config, self._sim.registry)

    def fill_ghosts(self, a: np.ndarray) -> None:
        """Fill the ghost cells of a padded scalar array ``a`` by the scene's boundaries
        (mirrored values at reflective walls, wrapped at periodic ones)."""
        fill_ghosts(a, self.grid.ghosts, self._sim.boundary_kinds, -1)

    @staticmethod
    def reject(message: str) -> None:
        """Reject the current step (it is retried with half the dt)."""
        raise StepRejected(message)

    def at(self, state, t: float, dt: float = math.nan) -> "StageContext":
        """Point the context at ``state`` at time ``t`` (the core calls this before each hook;
        a State's arrays are never reallocated, so its view is built once)."""
        view = self._views.get(id(state))
        if view is None or view[0] is not state:
            view = self._views[id(state)] = (state, StageState.of(state))
        self.state, self.t, self.dt = view[1], t, dt
        return self


class SourceStage:
    """The core's wrapper of a source plugin's stage: the ``(sim, dt)`` protocol of the
    core's stages on the outside, the context hooks on the inside; any other attribute is
    the plugin stage's own (``sim.stages[i].unburnt``)."""

    def __init__(self, stage, ctx: StageContext):
        self.stage, self.ctx = stage, ctx
        self.name = stage.name
        self.summary = getattr(stage, "summary", "")
        self.before = getattr(stage, "before", None)
        # the core looks for these hooks by name: bound only where the plugin defines them
        if hasattr(stage, "refresh"):
            self.refresh = self._refresh
        if hasattr(stage, "limit_signal_speed"):
            self.limit_signal_speed = self._limit_signal_speed

    def __getattr__(self, name):
        return getattr(self.__dict__["stage"], name)

    def run(self, sim, dt) -> None:
        self.stage.run(self.ctx.at(sim.candidate, sim.t, dt))

    def _refresh(self, sim, state) -> None:
        self.stage.refresh(self.ctx.at(state, sim.t))

    def _limit_signal_speed(self, sim, state) -> None:
        self.stage.limit_signal_speed(self.ctx.at(state, sim.t))
