"""The split-step scheduler: :class:`Simulation` owns the grid, the state and the
stage list, takes CFL-limited steps and retries rejected ones with smaller steps.

Use it as ``while sim.proceed: sim.step()`` (one step a call), ``while sim.proceed:
sim.advance()`` (up to the next output time a call, where the scene has a fused step) or
``sim.run()``.
"""

from __future__ import annotations

import contextlib
import json
import math
import time
from dataclasses import dataclass, field

import numba
import numpy as np

from shockmix.schemas.scene import DEFAULT_HEAT_FLUX, INCLUSION_EXPANSION

from .anomalies import AnomalyCounter
from .errors import NumericalFailure, SceneError, StepRejected
from .fused_step import fused_line_step
from .grid import Grid
from .inclusions import Inclusions
from .kernels.boundary import BOUNDARY_CODES, TRANSMISSIVE, fill_ghosts
from .kernels.boundary_flux import boundary_outflow
from .kernels.fields import internal_energy, max_signal_rate, totals
from .kernels.muscl import heun_average
from .kernels.options import ONE_THREAD, one_thread
from .kernels.reconstruction import LIMITERS
from .kernels.transport_fractions import heun_average_fractions
from .mixture import COUNT_KEYS, STAT_KEYS, Mixture, needs_mixture, used_materials
from .registry import Registry, default_registry
from .scene import build_eos
from .stages import compose_stages, describe_cell, fill_state_ghosts, transported_fields
from .state import State
from .summary import PEAK_T_EVERY, PROBE_FIELDS, Peaks, summarize

FIELDS_3D = ("rho", "p", "e", "E", "c")
#: grids with fewer cells step on one thread: waking numba's workers for each of the ~10
#: parallel kernels of a step costs more than they save there (and stalls on a loaded machine)
SERIAL_CELLS = 32768
#: a multi-material cell counts as this many cells against :data:`SERIAL_CELLS` (its
#: averaging and particles cost ~10-50x a single-material cell's split step)
MIXTURE_WEIGHT = 16
#: per-constituent fields of multi-material scenes: ``alpha/<material>``, ``Y/<material>``, ``mass/<material>``
CONSTITUENT_FIELDS = ("alpha", "Y", "mass")


@dataclass
class Diagnostics:
    """Per accepted step: time [s], dt [s], and domain totals (mass [kg], momentum per
    axis [kg m/s], energy [J]); ``initial`` holds the totals of the initial state."""

    initial: np.ndarray
    time: list = field(default_factory=list)
    dt: list = field(default_factory=list)
    totals: list = field(default_factory=list)
    rejected: int = 0
    #: multi-material scenes: material names, the initial constituent masses [kg], and per
    #: accepted step the constituent masses and the averaging-stage statistics
    materials: tuple = ()
    initial_constituents: np.ndarray | None = None
    constituent_mass: list = field(default_factory=list)
    closure: list = field(default_factory=list)
    #: scenes with inclusions: per accepted step the particles in the domain and the mass
    #: converted by phase transitions and back-converted (product -> parent) [kg]
    inclusions: list = field(default_factory=list)
    converted: list = field(default_factory=list)
    reverted: list = field(default_factory=list)
    #: ``output.probes``: per accepted step an array (probes x PROBE_FIELDS)
    probes: list = field(default_factory=list)
    #: per accepted step the cumulative net outflow through the domain boundary since t = 0
    #: [mass [kg], momentum per axis [kg m/s], energy [J]] (per radian in cylindrical and axisymmetric grids, per steradian in spherical ones)
    boundary_flux: list = field(default_factory=list)
    #: the anomaly kinds of the scene (:mod:`shockmix.anomalies`) and per accepted step their
    #: counts (-1: not recorded, in steps resumed from a file that has no anomaly table)
    anomaly_names: tuple = ()
    anomalies: list = field(default_factory=list)

    def as_dict(self) -> dict:
        t = np.array(self.totals).reshape(-1, self.initial.size)
        d = {
            "time": np.array(self.time),
            "dt": np.array(self.dt),
            "mass": t[:, 0],
            "momentum": t[:, 1:-1],
            "energy": t[:, -1],
            "initial": {"mass": self.initial[0], "momentum": self.initial[1:-1], "energy": self.initial[-1]},
            "rejected": self.rejected,
            "boundary_flux": np.array(self.boundary_flux, dtype=float).reshape(-1, self.initial.size),
        }
        counts = np.array(self.anomalies, dtype=np.int64).reshape(len(self.time), len(self.anomaly_names))
        d["anomalies"] = {name: counts[:, i] for i, name in enumerate(self.anomaly_names)}
        if self.materials:
            d["materials"] = self.materials
            d["initial"]["constituent_mass"] = self.initial_constituents
            d["constituent_mass"] = np.array(self.constituent_mass).reshape(-1, len(self.materials))
            c = np.array(self.closure, dtype=float).reshape(-1, len(STAT_KEYS))
            d["closure"] = {key: c[:, i].astype(int) if key in COUNT_KEYS else c[:, i] for i, key in enumerate(STAT_KEYS)}
        if self.inclusions:
            d["inclusions"] = np.array(self.inclusions, dtype=int)
            d["converted"] = np.array(self.converted)
            d["reverted"] = np.array(self.reverted)
        if self.probes:
            d["probes"] = np.array(self.probes)
        return d


@dataclass(frozen=True)
class Result:
    """Final state of a run: ``fields`` (name -> array shaped like the grid, no ghosts),
    ``centers`` (cell centres per axis [m]), ``time`` [s], ``steps``, ``diagnostics``, and
    ``summary`` (:mod:`shockmix.summary`: conservation residual, peaks, yields, anomalies)."""

    fields: dict
    centers: list
    time: float
    steps: int
    diagnostics: dict
    stages: tuple
    summary: dict = field(default_factory=dict)


def heat_flux_coefficient(numerics, single_material: bool, curvilinear: bool) -> float:
    """The artificial heat flux coefficient h of the Euler stage (``numerics.artificial_heat_flux``;
    when absent :data:`DEFAULT_HEAT_FLUX` at order 1 in single-material curvilinear scenes,
    where a shock can focus on the axis or centre, else 0). The heat flux conducts the cells'
    specific internal energy, a temperature only within one material: a multi-material scene
    that asks for it is refused."""
    h = numerics.artificial_heat_flux
    if h is None:
        return DEFAULT_HEAT_FLUX if numerics.order == 1 and single_material and curvilinear else 0.0
    if h > 0.0 and not single_material:
        raise SceneError(f"the artificial heat flux acts in single-material scenes only (it conducts the specific internal energy); got {h} in a multi-material scene", "numerics.artificial_heat_flux")
    return float(h)


def viscosity_coefficients(numerics, inclusions: bool) -> np.ndarray:
    """``(a, b, expansion, strong_expansion)`` of the Euler stage's artificial viscosity
    (``numerics.artificial_viscosity``; zeros where there is none). A scene with inclusions
    whose ``numerics`` has no ``artificial_viscosity`` key gets the default's linear term in
    expansion too, :data:`INCLUSION_EXPANSION`: with the default alone ``dupont-cylinder`` at
    4800 cells stopped at 4.0 us (docs/numerics.md, "Grid-scale modes")."""
    av = numerics.artificial_viscosity
    if av is None:
        return np.zeros(4)
    expansion = INCLUSION_EXPANSION if inclusions and "artificial_viscosity" not in numerics.model_fields_set else av.expansion
    return np.array([av.a, av.b, expansion, av.strong_expansion])


class Simulation:
    def __init__(self, scene, registry: Registry | None = None):
        self.scene = scene
        self.registry = registry or default_registry()
        self.grid = grid = Grid.from_config(scene.grid)
        self.boundary_kinds = np.full((3, 2), TRANSMISSIVE, dtype=np.int64)
        for d in range(grid.ndim):
            self.boundary_kinds[d] = [BOUNDARY_CODES[k] for k in getattr(scene.boundaries, "xyz"[d])]
        self.inv_dx = np.array([1.0 / h for h in grid.spacing3])
        self.viscosity = viscosity_coefficients(scene.numerics, bool(scene.inclusions))
        single = not needs_mixture(scene)
        #: coefficient h of the artificial heat flux of the Euler stage (0: none)
        self.heat_flux = heat_flux_coefficient(scene.numerics, single, grid.curvilinear)
        #: multi-material scenes: the materials, their EOS and the closure rule; None with one material
        self.mixture = None if single else Mixture(self, used_materials(scene))
        if self.mixture is None:
            self.material = scene.initial[0].material
            self.eos = build_eos(scene.materials[self.material], self.registry)
        else:
            self.material, self.eos = None, None
        #: the inclusions (PIC) of the scene; None without
        self.inclusions = Inclusions(self, self.mixture) if getattr(scene, "inclusions", None) else None
        self.anomalies = AnomalyCounter(self)
        #: the anomaly counts of the latest step attempt
        self.attempt_anomalies = np.zeros(len(self.anomalies.names), dtype=np.int64)
        if self.inclusions is None and getattr(scene, "phase_diagrams", None):
            raise SceneError("phase diagrams apply to inclusions; the scene has no inclusions", "phase_diagrams")
        nm = 0 if self.mixture is None else self.mixture.nm
        #: limiter code of the second-order variant; None for the paper's first-order method
        self.limiter = LIMITERS[scene.numerics.limiter] if scene.numerics.order == 2 else None
        self.state = State.allocate(grid.shape, grid.ndim, nm)
        self.candidate = State.allocate(grid.shape, grid.ndim, nm)
        self.spare = State.allocate(grid.shape, grid.ndim, nm) if self.limiter is not None else None
        self.Wb = np.zeros_like(self.state.W)
        self.Eb = np.zeros(grid.shape, order="F")
        self.dM = np.zeros((grid.shape[0] + 1, grid.shape[1] + 1, grid.shape[2] + 1, 3), order="F")
        #: order 2: the donor's normal velocity and specific internal energy on every face (Lagrange stage)
        self.u_face = np.zeros_like(self.dM) if self.limiter is not None else None
        self.e_face = np.zeros_like(self.dM) if self.limiter is not None else None
        self.row_scratch = np.zeros((grid.shape[1] + 1) * (grid.shape[2] + 1))
        self._totals = np.zeros(2 + grid.ndim)
        #: boundary outflow of the step being tried (the mean of its passes at order 2)
        self.step_outflow = np.zeros(2 + grid.ndim)
        self.stages = compose_stages(self)
        self.serial = math.prod(grid.cells) * (1 if self.mixture is None else MIXTURE_WEIGHT) < SERIAL_CELLS
        #: source stages that raise the signal speed before each CFL estimate
        self._speed_limiters = [stage for stage in self.stages if hasattr(stage, "limit_signal_speed")]
        #: padded (i, j, k) of the cell holding each ``output.probes`` point
        self.probe_cells = np.array(
            [[min(int((x - lo) / h), n - 1) + g for x, lo, h, n, g in zip(pr.point, grid.lower, grid.spacing, grid.cells, grid.ghosts)] + [0] * (3 - grid.ndim)
             for pr in scene.output.probes],
            dtype=np.int64,
        ).reshape(-1, 3)
        self._probe_index = tuple(self.probe_cells.T)
        #: the step of the stages as one compiled call (:mod:`shockmix.fused_step`); None: they run one by one
        self.fused = fused_line_step(self)
        self.t = 0.0
        self.n = 0
        self.dt = math.nan
        #: wall time spent in :meth:`step` [s]
        self.wall = 0.0
        with self.threads():  # the step's thread policy: a process loads the kernels of one twin
            self._paint_initial()
            self.diagnostics = self._new_diagnostics()
            #: peak pressure and temperature and the lowest temperature of the accepted states
            self.peaks = Peaks(grid)
            self.peaks.update(self)

    # ----------------------------------------------------------------- set-up
    def _new_diagnostics(self) -> Diagnostics:
        d = Diagnostics(self.totals(), anomaly_names=self.anomalies.names)
        if self.mixture is not None:
            d.materials = tuple(self.mixture.names)
            d.initial_constituents = self.mixture.masses(self, self.state)
        return d

    def _paint_initial(self):
        grid, s, scene = self.grid, self.state, self.scene
        shape = grid.cells3
        if self.mixture is not None:
            return self._paint_mixture()
        rho, p = np.full(shape, np.nan), np.full(shape, np.nan)
        W = np.zeros((grid.ndim, *shape))
        mesh = grid.mesh()
        for i, entry in enumerate(scene.initial):
            mask = np.ones(shape, bool) if entry.region is None else np.broadcast_to(entry.region.shape.contains(mesh), shape)
            self._check_admissible(i, entry)
            rho[mask], p[mask] = entry.rho, entry.p
            for d, w in enumerate(entry.velocity or [0.0] * grid.ndim):
                W[d][mask] = w
        if np.isnan(rho).any():
            raise SceneError(f"{int(np.isnan(rho).sum())} cell(s) are covered by no entry; give the first entry no region", "initial")
        inner = grid.interior
        e = self.eos.internal_energy(rho, p)
        s.rho[inner] = rho
        s.W[(*inner, slice(None))] = np.moveaxis(W, 0, -1)
        s.E[inner] = e + 0.5 * np.sum(W * W, axis=0)
        self._refresh(s)

    def _paint_mixture(self):
        grid, s, scene = self.grid, self.state, self.scene
        shape = grid.cells3
        W = np.zeros((grid.ndim, *shape))
        mesh = grid.mesh()
        painted = []
        for i, entry in enumerate(scene.initial):
            mask = np.ones(shape, bool) if entry.region is None else np.broadcast_to(entry.region.shape.contains(mesh), shape)
            painted.append((i, entry, mask))
            for d, w in enumerate(entry.velocity or [0.0] * grid.ndim):
                W[d][mask] = w
        rho, p, e, X = self.mixture.paint(self, painted)
        if np.isnan(rho).any():
            raise SceneError(f"{int(np.isnan(rho).sum())} cell(s) are covered by no entry; give the first entry no region", "initial")
        if self.inclusions is not None:
            rho, e, X = self.inclusions.seed(self, rho, p, e, X)
        inner = grid.interior
        s.rho[inner] = rho
        s.W[(*inner, slice(None))] = np.moveaxis(W, 0, -1)
        s.E[inner] = e + 0.5 * np.sum(W * W, axis=0)
        s.X[(*inner, slice(None))] = X
        if self.inclusions is not None:
            fill_state_ghosts(self, s.rho, s.W, s.E)
            self.inclusions.deposit(self, s, self.inclusions.particles)
        self._refresh(s)

    def _check_admissible(self, i, entry):
        e = self.eos.internal_energy(entry.rho, entry.p)
        c = self.eos.sound_speed(entry.rho, e)
        if not (np.isfinite(e) and np.isfinite(c)):
            b = self.eos.bounds
            raise SceneError(
                f"rho = {entry.rho} kg/m^3, p = {entry.p} Pa is not an admissible state of {self.material!r} "
                f"(eos {self.eos.name}: rho in ({b.rho[0]:.6g}, {b.rho[1]:.6g}] kg/m^3, e in [{b.e[0]:.6g}, {b.e[1]:.6g}] J/kg)",
                f"initial.{i}",
            )

    def _refresh(self, s: State, error=NumericalFailure):
        """Ghost cells, internal energy, EOS, and each stage's ``refresh(sim, state)`` (a
        source that alters p and c re-applies itself) for a state set from outside;
        ``error`` is raised when a cell is not admissible."""
        fill_state_ghosts(self, s.rho, s.W, s.E)
        internal_energy(s.W, s.E, s.e)
        if self.mixture is None:
            n_bad = self.eos.update_state(s.rho, s.e, s.p, s.c)
        else:
            self.mixture.fill_ghosts(self, s.X)
            n_bad = self.mixture.eos_update(s)
            if self.inclusions is not None:
                self.inclusions.hold(s)
            n_bad += self.mixture.average(self, s)
            if self.inclusions is not None:
                self.inclusions.scatter(self, s)
        if n_bad:
            raise error(f"{n_bad} cell(s) outside the admissible states of the EOS")
        for stage in self.stages:
            if hasattr(stage, "refresh"):
                stage.refresh(self, s)

    def restore(self, rho, W, E, t: float, n: int, history=None, extras=None) -> None:
        """Load a state (cells only: rho, E shaped ``cells3``, W shaped ``(ndim, *cells3)``) at time ``t`` after ``n`` steps and,
        from a checkpoint, the diagnostics ``history`` (time, dt, mass, momentum, energy).

        Multi-material scenes also need ``extras`` (:meth:`checkpoint_extras`): the mixture
        fields ``X`` (shaped ``(3 M, *cells3)``) and, for a bit-for-bit continuation, the
        equilibrium ``p``, ``c``, ``cf`` of the stored state (without them the averaging
        stage runs on the loaded state)."""
        s, inner = self.state, self.grid.interior
        s.rho[inner], s.W[(*inner, slice(None))], s.E[inner] = rho, np.moveaxis(W, 0, -1), E
        self.t, self.n = t, n  # before the refresh: a stage's refresh (a source) reads sim.t
        if self.mixture is None:
            self._refresh(s)
        else:
            if extras is None or "X" not in extras:
                raise SceneError("a multi-material state needs its mixture fields X to be restored")
            s.X[(*inner, slice(None))] = np.moveaxis(np.asarray(extras["X"]), 0, -1)
            if self.inclusions is not None:
                self.inclusions.restore(extras)
                self.inclusions.deposit_history(self, self.inclusions.particles)
            if all(k in extras for k in ("p", "c", "cf")):
                self._load_equilibrium(s, extras)
            else:
                self._refresh(s)
        d = self.diagnostics = self._new_diagnostics()
        if history is not None and "probes" in history:
            d.probes = list(history["probes"][...])
        if history is not None:
            d.time, d.dt = list(history["time"][...]), list(history["dt"][...])
            d.totals = list(np.column_stack([history["mass"][...], history["momentum"][...], history["energy"][...]]))
            d.rejected = int(history.attrs["rejected"])
            flux = history["boundary_flux"][...] if "boundary_flux" in history else np.full((len(d.time), d.initial.size), np.nan)
            d.boundary_flux = list(flux)
            d.initial = np.asarray(history.attrs["initial"])
            d.anomalies = list(self._recorded_anomalies(history, len(d.time)))
            if self.mixture is not None:
                if "constituent_mass" in history:
                    d.constituent_mass = list(history["constituent_mass"][...])
                    d.closure = list(history["closure"][...])
                    d.initial_constituents = np.asarray(history["initial_constituents"][...])
                    if self.inclusions is not None:
                        d.inclusions = list(history["inclusions"][...])
                        d.converted = list(history["converted"][...])
                        d.reverted = list(history["reverted"][...]) if "reverted" in history else [0.0] * len(d.time)
                else:
                    d.constituent_mass = [np.full(self.mixture.nm, np.nan)] * len(d.time)
                    d.closure = [np.full(len(STAT_KEYS), np.nan)] * len(d.time)

    def _recorded_anomalies(self, history, steps: int) -> np.ndarray:
        """The anomaly table of a checkpoint's ``history`` in the columns of this scene's kinds
        (-1 for kinds the file did not record)."""
        out = np.full((steps, len(self.anomalies.names)), -1, dtype=np.int64)
        if "anomalies" in history:
            table = history["anomalies"][...]
            for j, name in enumerate(json.loads(history["anomalies"].attrs["names"])):
                if name in self.anomalies.names:
                    out[:, self.anomalies.names.index(name)] = table[:, j]
        return out

    def _load_equilibrium(self, s: State, extras) -> None:
        """Ghosts, e, and the stored p, c, cf of a restored multi-material state: the ghost
        cells copy their source cells, so filling them equals re-evaluating them."""
        inner, g, kinds = self.grid.interior, self.grid.ghosts, self.boundary_kinds
        fill_state_ghosts(self, s.rho, s.W, s.E)
        self.mixture.fill_ghosts(self, s.X)
        internal_energy(s.W, s.E, s.e)
        for name in ("p", "c", "cf"):
            a = getattr(s, name)
            a[inner] = extras[name]
            fill_ghosts(a, g, kinds, -1)
        for stage in self.stages:
            if hasattr(stage, "refresh"):
                stage.refresh(self, s)

    def diagnostics_rows(self, start: int = 0) -> dict:
        """The per-step datasets of the run file's ``/diagnostics`` (one row per accepted
        step, rows ``start`` on): ``time``, ``dt``, ``mass``, ``momentum`` (steps x axes),
        ``energy``, ``boundary_flux``; ``probes`` (steps x probes x :data:`PROBE_FIELDS`)
        with ``output.probes``; ``anomalies`` (steps x kinds); in multi-material scenes
        ``constituent_mass`` (steps x M) and ``closure`` (steps x the
        :data:`~shockmix.mixture.STAT_KEYS`); with inclusions ``inclusions`` (particle count),
        ``converted`` and ``reverted`` (mass converted by phase transitions and back-converted
        [kg])."""
        d = self.diagnostics
        totals = np.array(d.totals[start:], dtype=float).reshape(-1, d.initial.size)
        out = {
            "time": np.array(d.time[start:], dtype=float), "dt": np.array(d.dt[start:], dtype=float),
            "mass": totals[:, 0], "momentum": totals[:, 1:-1], "energy": totals[:, -1],
            "boundary_flux": np.array(d.boundary_flux[start:], dtype=float).reshape(-1, d.initial.size),
        }
        if len(self.probe_cells):
            out["probes"] = np.array(d.probes[start:], dtype=float).reshape(-1, len(self.probe_cells), len(PROBE_FIELDS))
        if d.anomaly_names:
            out["anomalies"] = np.array(d.anomalies[start:], dtype=np.int64).reshape(-1, len(d.anomaly_names))
        if self.mixture is None:
            return out
        out["constituent_mass"] = np.array(d.constituent_mass[start:], dtype=float).reshape(-1, self.mixture.nm)
        out["closure"] = np.array(d.closure[start:], dtype=float).reshape(-1, len(STAT_KEYS))
        if self.inclusions is not None:
            out["inclusions"] = np.array(d.inclusions[start:], dtype=np.int64)
            out["converted"] = np.array(d.converted[start:], dtype=float)
            out["reverted"] = np.array(d.reverted[start:], dtype=float)
        return out

    def checkpoint_extras(self) -> dict:
        """Arrays besides rho, W, E that a checkpoint of this simulation must hold (cells only):
        none with one material; the mixture fields ``X`` (``(3 M, *cells3)``) and the
        equilibrium ``p``, ``c``, ``cf`` in multi-material scenes."""
        if self.mixture is None:
            return {}
        s, inner = self.state, self.grid.interior
        out = {"X": np.moveaxis(s.X[(*inner, slice(None))], -1, 0).copy(), "p": s.p[inner].copy(), "c": s.c[inner].copy(), "cf": s.cf[inner].copy()}
        if self.inclusions is not None:
            out.update(self.inclusions.checkpoint())
        return out

    # --------------------------------------------------------------- stepping
    @property
    def t_end(self) -> float:
        return self.scene.run.t_end

    @property
    def proceed(self) -> bool:
        return self.t < self.t_end and self.n < self.scene.run.max_steps

    def next_stop(self) -> float:
        """The next output time or ``t_end``: steps are shortened to land on it exactly."""
        return min([t for t in self.scene.output.times if t > self.t] + [self.t_end])

    def stable_dt(self) -> float:
        s = self.state
        for stage in self._speed_limiters:
            stage.limit_signal_speed(self, s)
        # multi-material scenes: the frozen speed sqrt(sum Y_m c_m^2) of mixed cells, at least Wood's
        rate = max_signal_rate(s.W, s.c if s.cf is None else s.cf, self.inv_dx, self.grid.ghosts, self.row_scratch)
        return self.scene.run.cfl / rate if rate > 0.0 else math.inf

    def step(self) -> float:
        """Advance one accepted step; returns its dt [s]. Grids below :data:`SERIAL_CELLS`
        cells run on one thread (a loop of steps is cheaper inside :meth:`threads`)."""
        start = time.perf_counter()
        try:
            if ONE_THREAD[0] or not self._one_thread():
                return self._step()
            with one_thread():
                return self._step()
        finally:
            self.wall += time.perf_counter() - start

    def advance(self) -> int:
        """Advance towards the next output time or ``t_end``: where the scene has a fused step,
        several accepted steps in one compiled call (:meth:`~shockmix.fused_step.FusedLineStep.march`),
        the same steps :meth:`step` takes and recorded alike; otherwise, and for a step that the
        march would reject, one :meth:`step`. Returns the number of steps taken."""
        if self.fused is not None:
            start = time.perf_counter()
            try:
                k = self.fused.march()
            finally:
                self.wall += time.perf_counter() - start
            if k:
                return k
        self.step()
        return 1

    @contextlib.contextmanager
    def threads(self):
        """Context in which this simulation's kernels use the threads it should: one, with the
        serial twins of the parallel kernels (:func:`~shockmix.kernels.options.one_thread`), on
        grids below :data:`SERIAL_CELLS` cells or where numba has one thread; numba's setting
        otherwise (restored on exit)."""
        if ONE_THREAD[0] or not self._one_thread():
            yield
            return
        with one_thread():
            yield

    def _one_thread(self) -> bool:
        """Whether this simulation steps on one thread: below :data:`SERIAL_CELLS` cells, or where
        numba has one."""
        return self.serial or numba.get_num_threads() == 1

    def _step(self) -> float:
        stop = self.next_stop()
        dt = min(self.stable_dt(), stop - self.t)
        why = None
        for _ in range(self.scene.run.max_rejections + 1):
            try:
                self._advance(dt)
                self._check_anomalies()
                break
            except StepRejected as err:
                why = err
                self.diagnostics.rejected += 1
                dt *= 0.5
        else:
            raise NumericalFailure(f"step {self.n + 1} at t = {self.t:.6g} s rejected {self.scene.run.max_rejections + 1} times: {why}")
        self.state, self.candidate = self.candidate, self.state
        if self.inclusions is not None:
            self.inclusions.accept()
        self.t = stop if dt == stop - self.t else self.t + dt
        self.n += 1
        self.dt = dt
        d = self.diagnostics
        d.time.append(self.t)
        d.dt.append(dt)
        d.totals.append(self.totals() if self.fused is None else self.fused.totals.copy())
        d.boundary_flux.append((d.boundary_flux[-1] if d.boundary_flux else 0.0) + self.step_outflow)
        d.anomalies.append(self.attempt_anomalies)
        if self.mixture is not None:
            d.constituent_mass.append(self.mixture.masses(self, self.state))
            d.closure.append(self.mixture.step_stats.row())
        if self.inclusions is not None:
            d.inclusions.append(self.inclusions.particles.count)
            d.converted.append(self.inclusions.converted)
            d.reverted.append(self.inclusions.reverted)
        if len(self.probe_cells):
            d.probes.append(self.probe_values())
        self.peaks.update(self, temperature=self.n % PEAK_T_EVERY == 0)
        return dt

    def probe_values(self) -> np.ndarray:
        """(probes x :data:`PROBE_FIELDS`) of the accepted state; T is nan without cv."""
        s, cells = self.state, self._probe_index
        out = np.empty((len(PROBE_FIELDS), len(self.probe_cells)))
        out[0] = s.p[cells]
        out[1] = s.rho[cells]
        if self.mixture is None:
            out[2] = self.eos.temperature(s.rho[cells], s.e[cells])
        else:
            self.mixture.temperature_at(s, self.probe_cells, out[2])
        return out.T

    def _advance(self, dt: float) -> None:
        """Build the candidate state at t + dt: one pass of the stages (order 1), or two
        passes averaged in conserved variables (Heun's SSP-RK2, order 2); all in one compiled
        call where the scene has a fused step (:mod:`shockmix.fused_step`)."""
        if self.mixture is not None:
            self.mixture.reset_stats()
        self.anomalies.start()
        self.step_outflow[:] = 0.0
        if self.fused is not None:
            return self.fused.advance(dt)
        for stage in self.stages:
            stage.run(self, dt)
        self._add_outflow(dt)
        if self.spare is None:
            return
        t0, start, first = self.t, self.state, self.candidate
        self.state, self.candidate, self.t = first, self.spare, t0 + dt
        try:
            for stage in self.stages:
                stage.run(self, dt)
            self._add_outflow(dt)
            self.step_outflow *= 0.5  # Heun: U^{n+1} = U^n - (F_0 + F_1) / 2
        finally:
            self.state, self.candidate = start, first
        try:
            g = self.grid.ghosts
            if self.mixture is not None:
                heun_average_fractions(start.rho, start.X, self.spare.rho, self.spare.X, g, first.X)
            heun_average(start.rho, start.W, start.E, self.spare.rho, self.spare.W, self.spare.E, g, first.rho, first.W, first.E)
            self._refresh(first, StepRejected)
        finally:
            self.t = t0

    def _check_anomalies(self) -> None:
        """Count the anomalies of the attempt just advanced; with ``run.on_anomaly: reject``
        raise :class:`StepRejected` if it has failures, naming the first failed cell."""
        row = self.attempt_anomalies = self.anomalies.attempt(self)
        if self.anomalies.policy != "reject" or not self.anomalies.failure_count(row):
            return
        first = self.mixture.step_stats.first_failure if self.mixture is not None else -1
        where = f", first {describe_cell(self, self.candidate, np.unravel_index(first, self.grid.shape, order='F'))}" if first >= 0 else ""
        raise StepRejected(f"{self.anomalies.describe_failures(row)}{where} (run.on_anomaly: reject; 'warn' accepts such steps and counts them)")

    def _add_outflow(self, dt: float) -> None:
        """Add the boundary outflow of the pass just run (from ``self.state``) to :attr:`step_outflow`."""
        s, grid = self.state, self.grid
        order1 = self.limiter is None
        Eb = transported_fields(self)[1] if order1 else self.Eb
        boundary_outflow(
            s.rho, s.W, s.p, s.c, s.c if s.cf is None else s.cf, self.Wb, Eb, self.dM,
            self.dM if order1 else self.u_face, self.dM if order1 else self.e_face,
            *grid.area, grid.ghosts, self.boundary_kinds, dt, self.viscosity, -1 if order1 else self.limiter, self.step_outflow,
        )

    def run(self, observer=None) -> Result:
        """Step to ``t_end`` (or ``max_steps``); ``observer(sim)`` is called after each step."""
        with self.threads():
            while self.proceed:
                if observer is None:
                    self.advance()
                    continue
                self.step()
                observer(self)
        return self.result()

    # ----------------------------------------------------------------- output
    def totals(self) -> np.ndarray:
        """Domain totals [mass, momentum..., energy] of the accepted state."""
        s = self.state
        totals(s.rho, s.W, s.E, self.grid.volume, self.grid.ghosts, self._totals)
        return self._totals.copy()

    def field(self, name: str) -> np.ndarray:
        """One field of the accepted state on the grid's cells (no ghosts), shaped ``cells``."""
        s, inner = self.state, self.grid.interior
        if name in FIELDS_3D:
            a = getattr(s, name)[inner]
        elif name in ("u", "v", "w"):
            a = s.W[(*inner, "uvw".index(name))]
        elif name == "T":
            a = self.eos.temperature(s.rho[inner], s.e[inner]) if self.mixture is None else self.mixture.temperature(s)[inner]
        elif name.partition("/")[0] in CONSTITUENT_FIELDS and name.partition("/")[2]:
            kind, _, material = name.partition("/")
            names = self.constituents
            if material not in names:
                raise KeyError(name)
            if self.mixture is None:
                a = np.ones(self.grid.cells3) * (self.grid.cell_volumes * s.rho[inner] if kind == "mass" else 1.0)
            else:
                m = self.mixture.index[material]
                if kind == "alpha":
                    a = s.rho[inner] * s.X[(*inner, self.mixture.phi(m))]
                else:
                    a = s.X[(*inner, m)] * (self.grid.cell_volumes * s.rho[inner] if kind == "mass" else 1.0)
        else:
            raise KeyError(name)
        return np.array(a).reshape(self.grid.cells)

    @property
    def constituents(self) -> list[str]:
        """The carrier materials of the scene (one in a single-material scene)."""
        return [self.material] if self.mixture is None else list(self.mixture.names)

    def field_names(self, names) -> list[str]:
        """``names`` (``output.fields``) with ``alpha`` expanded to ``alpha/<material>`` per constituent."""
        out = []
        for name in names:
            out.extend([f"{name}/{m}" for m in self.constituents] if name in CONSTITUENT_FIELDS else [name])
        return out

    def result(self) -> Result:
        names = ["rho", *"uvw"[: self.grid.ndim], "p", "e", "E", "c"]
        if "T" in self.scene.output.fields:
            names.append("T")
        if self.mixture is not None:
            names += self.field_names(CONSTITUENT_FIELDS)
        diagnostics = self.diagnostics.as_dict()
        return Result(
            fields={name: self.field(name) for name in names},
            centers=self.grid.centers,
            time=self.t,
            steps=self.n,
            diagnostics=diagnostics,
            stages=tuple(stage.name for stage in self.stages),
            summary=summarize(self, diagnostics),
        )
