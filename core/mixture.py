"""Multi-material carrier cells: the closure-rule contract and the per-simulation
:class:`Mixture` (materials, material dispatchers, the EOS update of pure cells, the
averaging stage of mixed cells, statistics).

Closure rules are plugins (hook ``shockmix_closures``): a :class:`~shockmix.specs.ComponentSpec`
whose ``config_model`` subclasses :class:`shockmix.schemas.ClosureConfig` (tag field
``rule: Literal["<name>"]``) and whose ``build(config)`` returns a :class:`ClosureRule`.

The rule's ``make_solve(P, C2, EN, G, T)`` is a module-level Python function that receives
the material dispatchers (:mod:`shockmix.specialise`): ``P(m, rho, e, prms)`` pressure of
material slot ``m``, ``C2`` (c^2), ``EN(m, rho, p, prms)`` (energy from pressure), ``G``
(Grueneisen), ``T`` (temperature) and, to a ``make_solve`` that names a parameter ``S``
(parameters are bound by name), ``S(m, rho, e, prms) -> (p, c^2, Gamma)`` at once (the EOS's
``state_point`` where it has one: one call instead of three), and returns the cell solver, a numba function (defined
inside ``make_solve``, ``@njit`` without ``cache``: it is compiled and cached as part of the
kernel generated for the scene) with the signature::

    solve(prms, n, mat, Y, v0, e0, v, e, settings, v_out, e_out) -> (p, iterations, status)

for one mixed cell with ``n`` active constituents: ``mat[a]`` material index, ``Y[a]``
mass fraction (normalised over the active constituents), ``v0[a]``, ``e0[a]`` the
predictor specific volume and energy of each phase (``sum Y v0 = v``, ``sum Y e0 = e``),
``v = 1/rho`` and ``e`` the cell's specific volume and internal energy, ``prms`` the slots'
EOS classes and parameter arrays (:func:`~shockmix.specialise.material_params`; passed on
to the dispatchers as it is).
It writes the equilibrium ``v_out[a]``, ``e_out[a]`` and returns the pressure, its
iteration count and a status (``CONVERGED`` 0, ``UNCONVERGED`` 1: the best iterate or the
rule's fallback, ``FAILED`` 2: the predictor is kept). ``settings`` is the rule's
float64 array (``ClosureRule.settings``; by convention ``[tolerance, max_iterations, ...]``).

The core then closes volume and energy exactly (``v_out`` scaled so ``sum Y v = v``,
``e_out`` shifted so ``sum Y e = e``, both round-off corrections after a converged
solve), sets ``p = sum alpha_m p_m``, Wood's sound speed and the frozen speed, and
records the raw residuals of the rule, the pressure mismatch and the counts.

Tension: when a material of the scene gives ``spall_strength``, the mixture carries one more
slot, :data:`VOID` (no mass, no energy), which the averaging stage opens where a cell's
equilibrium falls below the spall strength, and keeps or closes afterwards
(:mod:`shockmix.kernels.tension`); its openings, closings, the cells holding it and the
largest void fraction are counted per step with the other statistics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Literal

import numpy as np
from pydantic import create_model

from .eos import EquationOfState
from .errors import SceneError
from .kernels import mixture as K
from .kernels.boundary import fill_ghosts, fill_ghosts_components
from .kernels.tension import tension_kernels
from .kernels.transport_fractions import constituent_masses
from .scene import build_eos
from .specs import ComponentSpec
from shockmix.schemas import ClosureConfig
from .specialise import history_columns, material_params, specialise

#: the closure rule of a multi-material scene without a ``closure`` key
DEFAULT_RULE = "pressure_relaxation"
#: name of the void constituent of scenes whose materials have a spall strength
VOID = "void"


@dataclass(frozen=True)
class ClosureRule:
    """What a closure plugin's ``build(config)`` returns (see the module docstring)."""

    name: str
    make_solve: Callable
    settings: np.ndarray
    summary: str = ""
    #: True when the rule needs each material's temperature (cv)
    needs_temperature: bool = False


def closure_rule(name: str, make_solve: Callable, summary: str, doc: str, needs_temperature: bool = False) -> ComponentSpec:
    """The :class:`ComponentSpec` of a closure rule whose parameters are the common ones
    (``tolerance``, ``max_iterations``): its config model ``<Name>Config`` (a
    :class:`~shockmix.schemas.ClosureConfig` with the tag ``rule: <name>`` and the docstring
    ``doc``) and its ``build``. A rule with parameters of its own writes both itself."""
    model = create_model(
        "".join(part.title() for part in name.split("_")) + "Config",
        __base__=ClosureConfig, __doc__=doc, __module__=make_solve.__module__, rule=(Literal[name], ...),
    )

    def build(config) -> ClosureRule:
        return ClosureRule(name, make_solve, config.settings(), summary, needs_temperature)

    return ComponentSpec(name, model, build, summary)


class ClosureStats:
    """Accumulated over the passes of one step attempt (order 2 equilibrates three times):
    the residual statistics (:data:`STAT_KEYS`), the repairs, and the flat padded index of the
    first cell whose closure did not converge or failed (-1: none), as attributes (counts
    int, residuals float) over one array folded by :func:`~shockmix.kernels.mixture.fold_stats`."""

    #: attribute -> statistics column (:mod:`shockmix.kernels.mixture`, ``STAT_*``)
    COLUMNS = {
        "mixed_cells": K.STAT_MIXED, "unconverged": K.STAT_UNCONVERGED, "failed": K.STAT_FAILED, "mismatch": K.STAT_MISMATCH,
        "energy_residual": K.STAT_ENERGY_RES, "volume_residual": K.STAT_VOLUME_RES, "iterations": K.STAT_ITERATIONS,
        "fallback": K.STAT_FALLBACK, "restarted": K.STAT_RESTARTED, "volume_repaired": K.STAT_VOLUME_REPAIRED,
        "first_failure": K.STAT_FIRST_FAILURE,
        # tension: cells where a void opened, closed; cells holding void after the stage; the largest void fraction
        "void_opened": K.STAT_VOID_OPENED, "void_closed": K.STAT_VOID_CLOSED, "void_cells": K.STAT_VOID_CELLS,
        "void_fraction": K.STAT_VOID_FRACTION,
        # cells in tension whose gas traces were kept out of the equilibrium
        "gas_held": K.STAT_GAS_HELD,
        # mixed cells unchanged since the previous step's equilibrium (kept, not solved again)
        "unchanged": K.STAT_UNCHANGED,
        # mixed cells solved again with the constituents the equilibrium left inadmissible held out
        "held_out": K.STAT_HELD_OUT,
    }
    RESIDUALS = ("mismatch", "energy_residual", "volume_residual", "void_fraction")

    def __init__(self) -> None:
        self.values = K.empty_stats()

    def add(self, stats: np.ndarray) -> None:
        """Fold in the per-chunk statistics of one averaging."""
        K.fold_stats(stats, K.FOLD, self.values)

    def __getattr__(self, key: str):
        try:
            col = ClosureStats.COLUMNS[key]
        except KeyError:
            raise AttributeError(key) from None
        x = self.values[col]
        return float(x) if key in ClosureStats.RESIDUALS else int(x)

    def row(self) -> np.ndarray:
        """The :data:`STAT_KEYS` columns (float)."""
        return self.values[ROW_COLUMNS]


STAT_KEYS = (
    "mixed_cells", "unconverged", "failed", "mismatch", "energy_residual", "volume_residual", "iterations",
    "void_opened", "void_closed", "void_cells", "void_fraction", "gas_held",
)
#: the STAT_KEYS that count cells (integers in the diagnostics)
COUNT_KEYS = ("mixed_cells", "unconverged", "failed", "iterations", "void_opened", "void_closed", "void_cells", "gas_held")
ROW_COLUMNS = np.array([ClosureStats.COLUMNS[key] for key in STAT_KEYS])


def carrier_materials(scene) -> set[str]:
    """The carrier: materials painted by the initial entries and those the sources create."""
    names = set()
    for entry in scene.initial:
        names.update([entry.material] if entry.material else [c.material for c in entry.constituents])
    for cfg in getattr(scene, "sources", ()):
        names.update(cfg.added_materials())
    return names


def inclusion_materials(scene) -> list[str]:
    """Materials of the inclusions and of the products of the scene's phase diagrams."""
    names = [cfg.material for cfg in getattr(scene, "inclusions", ())]
    for cfg in getattr(scene, "phase_diagrams", ()):
        names += [cfg.from_, cfg.to]
    return names


def used_materials(scene) -> list[str]:
    """Materials painted by the initial state (entries and constituents), of the inclusions
    and of their phase diagrams, in the order of ``scene.materials``."""
    used = carrier_materials(scene) | set(inclusion_materials(scene))
    return [name for name in scene.materials if name in used]


def spall_strengths(scene, names) -> list:
    """The ``spall_strength`` [Pa] of each material of ``names`` (None where it has none)."""
    return [getattr(scene.materials[name], "spall_strength", None) for name in names]


def needs_mixture(scene) -> bool:
    """More than one material, mixed initial cells, or a spall strength (the void it opens is a constituent)."""
    used = used_materials(scene)
    return len(used) > 1 or any(entry.constituents is not None for entry in scene.initial) or any(s is not None for s in spall_strengths(scene, used))


class Mixture:
    """Materials of a multi-material scene with their EOS, dispatchers and closure rule."""

    def __init__(self, sim, names: list[str]):
        scene, registry = sim.scene, sim.registry
        strengths = spall_strengths(scene, names)
        #: the void's slot (after the materials' when one has a spall strength; -1 without)
        self.void = len(names) if any(s is not None for s in strengths) else -1
        if self.void >= 0 and VOID in names:
            raise SceneError(f"{VOID!r} names the void constituent that spall opens; rename the material", f"materials.{VOID}")
        self.names = list(names) + ([VOID] if self.void >= 0 else [])
        self.index = {name: m for m, name in enumerate(self.names)}
        self.nm = len(self.names)
        self.eos = [build_eos(scene.materials[name], registry) for name in names]
        #: the kernels' spall table (:mod:`shockmix.kernels.mixture`): [void slot, per slot its
        #: spall strength [Pa] (inf: none), per slot 1 where its EOS holds tension, else 0]
        sigma = [math.inf if s is None else s for s in strengths] + [math.inf] * (self.void >= 0)
        tension = [float(eos.holds_tension) for eos in self.eos] + [0.0] * (self.void >= 0)
        self.spall = np.array([float(self.void)] + sigma + tension)
        #: per slot the history column of its parameters (-1: none) and the per-cell history
        #: values (padded, the inclusions write them; :mod:`shockmix.eos`, "history")
        cols = history_columns(self.eos)
        self._check_history(scene, cols)
        kind, table = material_params(self.eos)
        # (one cell's worth where no slot has a history: the kernels never read it then)
        self.history = np.zeros(((*sim.grid.shape,) if (cols >= 0).any() else (1, 1, 1)) + (len(self.eos),), order="F")
        for m in np.flatnonzero(cols >= 0):
            self.history[..., m] = table[m, cols[m]]
        #: the kernels' ``prms`` (:mod:`shockmix.kernels.mixture`)
        self.prms = (kind, table, cols, self.history)
        config = getattr(scene, "closure", None)
        rule_name = config.rule if config is not None else DEFAULT_RULE
        if rule_name not in registry["closure"]:
            raise SceneError(f"no closure rule {rule_name!r} is installed; installed: {sorted(registry['closure'])}", "closure.rule")
        spec = registry["closure"][rule_name]
        self.rule: ClosureRule = spec.build(config if config is not None else spec.config_model(rule=rule_name))
        self.settings = np.ascontiguousarray(self.rule.settings, dtype=np.float64)
        if self.rule.needs_temperature:
            for name, eos in zip(self.names, self.eos):
                if getattr(scene.materials[name], "cv", 0.0) is None:
                    raise SceneError(f"closure rule {rule_name!r} needs the temperature of every material; give cv", f"materials.{name}.cv")
        self.compiled = specialise(
            [type(eos) for eos in self.eos], [("", K.mixture_kernels, {"solve": self.rule.make_solve, "void_step": tension_kernels})], f"closure {rule_name}",
        )
        c = self.compiled
        #: the material dispatchers, callable from Python: ``kernels.pressure(m, rho, e, prms)``
        self.kernels = K.MaterialKernels(c.P, c.C2, c.EN, c.G, c.T)
        self.nchunks = K.n_chunks(sim.grid.shape)
        self.everywhere = np.ones(sim.grid.shape, dtype=np.int8, order="F")
        self.stats_rows = np.zeros((self.nchunks, K.N_STATS))
        #: the components of X the fractions stage transports (int8, 1: all)
        self.transported = np.ones(3 * self.nm, dtype=np.int8)
        self.step_stats = ClosureStats()
        self._masses = np.zeros(self.nm)
        #: slots whose EOS counts anomalies of the states it is given: their phase states are
        #: passed to it after each averaging (:meth:`~shockmix.eos.EquationOfState.count_states`)
        self.counted = [m for m, eos in enumerate(self.eos) if type(eos).count_states is not EquationOfState.count_states]

    def _check_history(self, scene, cols) -> None:
        """An EOS with a history (e.g. ``p_alpha``) is carried by inclusion particles: refused
        for a carrier material and for a phase diagram's product."""
        carriers = carrier_materials(scene)
        products = {cfg.to for cfg in getattr(scene, "phase_diagrams", ())}
        for name, col in zip(self.names, cols):
            if col >= 0 and (name in carriers or name in products):
                role = "a carrier material" if name in carriers else "the product of a phase diagram"
                eos = scene.materials[name].eos
                raise SceneError(f"{name!r} (eos {eos!r}) has a history that only inclusion particles carry; it is {role}", f"materials.{name}.eos")

    def reset_stats(self) -> None:
        """Start the statistics of a new step (attempt)."""
        self.step_stats = ClosureStats()

    # ------------------------------------------------------------------ indices
    def y(self, m: int) -> int:
        return m

    def phi(self, m: int) -> int:
        return self.nm + m

    def q(self, m: int) -> int:
        return 2 * self.nm + m

    # ------------------------------------------------------------------ kernels
    def fill_ghosts(self, sim, X) -> None:
        fill_ghosts_components(X, sim.grid.ghosts, sim.boundary_kinds)

    def eos_update(self, s) -> int:
        """p, c, cf of the pure cells of state ``s`` (e must be current); inadmissible count."""
        return int(self.compiled.pure_cells_state(self.nchunks, self.prms, s.rho, s.e, s.X, self.nm, self.spall, s.p, s.c, s.cf))

    def average(self, sim, s, mask: np.ndarray | None = None, previous=None) -> int:
        """The averaging stage on state ``s`` (on the cells where ``mask`` is nonzero: then the
        ghosts are filled from the interior afterwards; all cells without); with ``previous``
        (the accepted state, in equilibrium), the mixed cells whose state equals its bit for bit
        keep its equilibrium unsolved. Accumulates the statistics; returns the inadmissible count."""
        every = mask is None
        mask = self.everywhere if every else mask
        o = s if previous is None else previous
        n_bad = self.compiled.average_mixed_cells(
            self.nchunks, self.prms, s.rho, s.e, s.X, self.nm, sim.grid.ghosts, self.settings, self.spall, mask,
            previous is not None, o.rho, o.e, o.X, o.p, o.c, o.cf, s.p, s.c, s.cf, self.stats_rows,
        )
        if not every:
            self.fill_ghosts(sim, s.X)
            g, kinds = sim.grid.ghosts, sim.boundary_kinds
            for a in (s.p, s.c, s.cf):
                fill_ghosts(a, g, kinds, -1)
        self.step_stats.add(self.stats_rows)
        if self.counted:
            self._count_phase_states(sim, s)
        return int(n_bad)

    def _count_phase_states(self, sim, s) -> None:
        """The interior phase states (Y_m / phi_m, q_m / Y_m) of every counted material where it
        is more than a trace, passed to its EOS's ``count_states``."""
        nm, X = self.nm, s.X[sim.grid.interior]
        ysum = X[..., :nm].sum(axis=-1)
        for m in self.counted:
            y = X[..., m]
            present = y > K.Y_TRACE * ysum
            y = y[present]
            self.eos[m].count_states(y / X[..., self.phi(m)][present], X[..., self.q(m)][present] / y)

    def masses(self, sim, s) -> np.ndarray:
        constituent_masses(s.rho, s.X, sim.grid.volume, sim.grid.ghosts, self.nm, self._masses)
        return self._masses.copy()

    def temperature(self, s) -> np.ndarray:
        out = np.zeros_like(s.rho, order="F")
        self.compiled.mixture_temperature(self.nchunks, self.prms, s.rho, s.e, s.X, self.nm, self.spall, out)
        return out

    def temperature_at(self, s, cells: np.ndarray, out: np.ndarray) -> None:
        """Temperature [K] of the cells ``cells`` (padded indices, shape (n, 3)) into ``out`` (n, contiguous)."""
        self.compiled.cells_temperature(self.prms, s.rho, s.e, s.X, cells, self.nm, self.spall, out)

    def phase_pressures(self, s) -> np.ndarray:
        out = np.zeros(s.X.shape[:3] + (self.nm,), order="F")
        self.compiled.phase_pressures(self.prms, s.rho, s.e, s.X, self.nm, self.spall, out)
        return out

    # ------------------------------------------------------------------ initial state
    def paint(self, sim, entries_masks) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(rho, p, e, X) on ``cells3`` from the painted entries ``[(i, entry, mask), ...]``."""
        shape = sim.grid.cells3
        nm = self.nm
        rho, p, e = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
        X = np.zeros((*shape, 3 * nm))
        for i, entry, mask in entries_masks:
            parts = [(entry.material, 1.0, entry.rho)] if entry.constituents is None else [(c.material, c.alpha, c.rho) for c in entry.constituents]
            total_alpha = sum(a for _, a, _ in parts)
            r_mix = sum(a / total_alpha * r for _, a, r in parts)
            values = np.zeros(3 * nm)
            e_mix = 0.0
            for j, (name, alpha, r) in enumerate(parts):
                m = self.index[name]
                eos = self.eos[m]
                e_m = float(eos.internal_energy(r, entry.p))
                c_m = float(eos.sound_speed(r, e_m))
                if not (math.isfinite(e_m) and math.isfinite(c_m)):
                    key = f"initial.{i}" if entry.constituents is None else f"initial.{i}.constituents.{j}"
                    raise SceneError(f"rho = {r}, p = {entry.p} is not an admissible state of {name!r}", key)
                a = alpha / total_alpha
                y = a * r / r_mix
                values[m] = y
                values[nm + m] = a / r_mix
                values[2 * nm + m] = y * e_m
                e_mix += y * e_m
            rho[mask], p[mask], e[mask] = r_mix, entry.p, e_mix
            X[mask] = values
        return rho, p, e, X
