"""Inclusions: small particles (Harlow's particle-in-cell) homogenized into the carrier
cells of the large-particles method, and the phase transitions of their material.

Scene keys::

    inclusions:                    # seeds particles
      - material: graphite         # a material of the scene (not a carrier material)
        region: {...}              # cells whose centre lies inside; the whole domain when absent
        volume_fraction: 0.05      # of each seeded cell [-]
        per_cell: 4                # particles per seeded cell
        rho: 2266.0                # initial density [kg/m^3]; p, T and velocity are the carrier's
    phase_diagrams:                # plugins (hook shockmix_phase_diagrams), tag: type
      - {type: graphite_diamond, from: graphite, to: diamond, overpressure: 1.6e10}

A step with inclusions (order 1) runs, after the Euler stage, ``inclusion_work`` (the
Euler stage's work shared by volume between the carrier constituents and the particles;
the carrier's own density, energy and mixture fields for the transport), the Lagrange,
final and fractions stages on the carrier alone, ``inclusions`` (particles move with the
intermediate velocity interpolated to their position and carry their mass, momentum and
energy to the cell they end in; the cell becomes carrier plus inclusions), then the usual
boundary, EOS and averaging stages, whose equilibrium states the particles take; with
phase diagrams, ``phase_transition`` converts parent mass beyond the phase boundary and
equilibrates the converted cells again. Mass, momentum and energy are conserved to
round-off: every quantity leaves one cell exactly as it enters another.

A phase diagram plugin's built object provides, for the kernels, ``transform_step_point(p, T,
x, dt, params) -> x_new`` (the product's mass fraction after dt at (p, T)),
``transform_point(rho_from, e_from, params_from, params_to) -> (rho_to, e_to)`` (the state of
converted mass), ``params`` (float64 array) and ``bind(eos_from, eos_to)`` (a copy bound to
the scene's EOS objects of the two materials); optionally a back-conversion (product ->
parent): ``back_step_point(p, T, x, dt, params) -> x_new <= x`` at the product's (p, T) and
``back_onset_temperature`` [K] (no back-conversion at or below it; inf, the default: none),
the reverted mass taking the state of ``transform_factory`` bound the other way round
(product slot as ``from``) or of ``back_transform_point``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SceneError
from .kernels import particles as K
from .kernels.boundary import fill_ghosts
from .mixture import carrier_materials
from .specialise import SlotFactory, specialise

#: about this many slabs per deposit (see :mod:`.kernels.particles`)
SLABS = 64
#: the arrays of :class:`Particles`, also written to checkpoints (prefix ``inclusions_``)
PARTICLE_ARRAYS = ("pos", "mass", "mat", "prod", "frac", "v", "en", "hist", "alive")


@dataclass
class Particles:
    """Struct of arrays of the inclusions (see :mod:`shockmix.kernels.particles`)."""

    pos: np.ndarray
    mass: np.ndarray
    mat: np.ndarray
    prod: np.ndarray
    frac: np.ndarray
    v: np.ndarray
    en: np.ndarray
    #: history value of the parent phase (:mod:`shockmix.eos`, "history"; 0 without)
    hist: np.ndarray
    alive: np.ndarray

    def copy(self) -> "Particles":
        return Particles(**{name: getattr(self, name).copy() for name in PARTICLE_ARRAYS})

    def copy_from(self, other: "Particles") -> None:
        for name in PARTICLE_ARRAYS:
            getattr(self, name)[...] = getattr(other, name)

    @property
    def count(self) -> int:
        """Particles still in the domain."""
        return int(np.count_nonzero(self.alive))


def cell_offsets(n: int, ndim: int) -> np.ndarray:
    """``n`` positions inside the unit cell (n, ndim), the same in every cell: evenly spaced in
    1D, the additive recurrence of the generalised golden ratio in 2D/3D (M. Roberts, 2018:
    alpha_d = phi_D^-(d+1), phi_D the root of x^(D+1) = x + 1), a low-discrepancy layout
    without a random seed."""
    s = np.arange(n)[:, None]
    if ndim == 1:
        return (s + 0.5) / n
    phi = 2.0
    for _ in range(60):
        phi = (1.0 + phi) ** (1.0 / (ndim + 1))
    alpha = phi ** -np.arange(1, ndim + 1)
    return (0.5 + s * alpha[None, :]) % 1.0


def _transform(diagram, src: int, dst: int, back: bool = False):
    """What the engine binds as the diagram's conversion from slot ``src`` to ``dst``: its
    ``transform_factory`` on the EOS kernels of the two slots where it has one, else its
    ``transform_point`` (``back_transform_point`` for the back-conversion; a module-level
    numba function)."""
    factory = getattr(diagram, "transform_factory", None)
    if factory is not None:
        return SlotFactory(factory, src, dst)
    return getattr(diagram, "back_transform_point", diagram.transform_point) if back else diagram.transform_point


def _phase_bindings(diagram, src: int, dst: int) -> dict:
    """The plugin functions of :func:`shockmix.kernels.particles.phase_kernels` for a diagram:
    without a ``back_step_point`` the back-conversion is :func:`~shockmix.kernels.particles.no_back_step`
    (and its transform, never called, the forward one)."""
    has_back = hasattr(diagram, "back_step_point")
    return {
        "step": diagram.transform_step_point, "transform": _transform(diagram, src, dst),
        "back_step": diagram.back_step_point if has_back else K.no_back_step,
        "back_transform": _transform(diagram, dst, src, True) if has_back else _transform(diagram, src, dst),
    }


class Inclusions:
    """The particles of a scene, their scratch arrays, and the operations of the stages."""

    def __init__(self, sim, mixture):
        scene, grid = sim.scene, sim.grid
        if scene.numerics.order != 1:
            raise SceneError("inclusions run with the first-order method only (numerics.order: 1)", "numerics.order")
        carriers = carrier_materials(scene)
        for i, cfg in enumerate(scene.inclusions):
            if cfg.material not in scene.materials:
                raise SceneError(f"unknown material {cfg.material!r}; the scene defines {sorted(scene.materials)}", f"inclusions.{i}.material")
            if cfg.material in carriers:
                raise SceneError(f"{cfg.material!r} is a carrier material of the initial state; an inclusion material must not be", f"inclusions.{i}.material")
        self.mixture = mixture
        self.carrier = np.array([K.CARRIER if name in carriers else 0 for name in mixture.names], dtype=np.int64)
        if mixture.void >= 0:
            self.carrier[mixture.void] = K.VOID
        #: components of X the fractions stage transports: the carrier's (the inclusion slots are
        #: 0 in the carrier fields and summed from the particles after the transport)
        nm = mixture.nm
        self.transported = np.array([self.carrier[c % nm] != 0 for c in range(3 * nm)], dtype=np.int8)
        self.diagrams = self._bind_diagrams(sim, mixture, carriers)
        #: ``d<q>_phase_step``: the phase-transition kernel of diagram q (:mod:`shockmix.specialise`)
        self.compiled = specialise(
            [type(eos) for eos in mixture.eos],
            [(f"d{q}_", K.phase_kernels, _phase_bindings(d, src, dst)) for q, (d, src, dst) in enumerate(self.diagrams)],
            f"phase transitions {[type(d).__name__ for d, _, _ in self.diagrams]}",
        ) if self.diagrams else None
        #: per diagram, the arguments of its phase-transition kernel that are fixed for the run:
        #: (kernel, params, onset pressure [Pa], back-conversion onset temperature [K], from, to)
        self.phase_steps = [
            (getattr(self.compiled, f"d{q}_phase_step"), d.params, float(getattr(d, "onset_pressure", -np.inf)),
             float(getattr(d, "back_onset_temperature", np.inf)), src, dst)
            for q, (d, src, dst) in enumerate(self.diagrams)
        ]
        #: ``update_history``, where a slot's EOS has a history (:func:`~.kernels.particles.history_kernels`)
        self.histories = specialise([type(eos) for eos in mixture.eos], [("", K.history_kernels, {})], "inclusion histories") if (mixture.prms[2] >= 0).any() else None
        self.history_weight = np.zeros_like(mixture.history) if self.histories is not None else None
        self.lower = np.array(list(grid.lower) + [0.0] * (3 - grid.ndim))
        self.upper = np.array(list(grid.upper) + [1.0] * (3 - grid.ndim))
        self.ndim = grid.ndim
        shape = grid.shape
        self.acc = np.zeros((*shape, 2 + grid.ndim), order="F")
        self.rho_c = np.zeros(shape, order="F")
        self.Ec = np.zeros(shape, order="F")
        self.Xc = np.zeros((*shape, 3 * mixture.nm), order="F")
        #: the mixture fields before the latest equilibrium solve (see :meth:`hold`)
        self.X0 = np.zeros((*shape, 3 * mixture.nm), order="F")
        #: cells of the particles that converted in the latest phase-transition stage
        self.touched = np.zeros(shape, dtype=np.int8, order="F")
        self.particles: Particles | None = None
        self.trial: Particles | None = None
        # deposits run slab by slab along the last active axis (see :mod:`.kernels.particles`)
        axis = max(d for d in range(3) if grid.ghosts[d] > 0)
        width = max(1, shape[axis] // SLABS)
        g, n = int(grid.ghosts[axis]), grid.cells3[axis]
        self.slab_axis, self.slab_width = axis, width
        self.slab_start = np.zeros(-(-shape[axis] // width) + 1, dtype=np.int64)
        self.slab_edge = np.array([g // width, (g + n - 1) // width], dtype=np.int64)
        self.order = np.zeros(0, dtype=np.int64)
        self.scratch = np.zeros((0, 4))
        #: cloud-in-cell cells of the particles last located (see :meth:`locate`)
        self.corners = 2 ** grid.ndim
        self.cells = np.zeros((0, self.corners, 3), dtype=np.int64)
        self.raw = np.zeros_like(self.cells)
        self.weights = np.zeros((0, self.corners))
        self.count = np.zeros(0, dtype=np.int64)
        self.located: Particles | None = None
        #: |Wbar|^2 / 2 per cell of the step attempt's Euler stage [J/kg] (:func:`~.kernels.particles.share_work`)
        self.kin = np.zeros(shape, order="F")
        self.converted_chunks = np.zeros(0)
        self.reverted_chunks = np.zeros(0)
        #: particle phases whose FLIP increment would have made their volume non-positive
        #: (they kept their state), in the averagings of the latest step attempt
        self.dropped_increments = 0
        #: the latest step's converted and back-converted mass [kg] and particles whose
        #: conversion (either way) found no admissible state (they keep their phases)
        self.converted = 0.0
        self.reverted = 0.0
        self.failed_conversions = 0

    def _bind_diagrams(self, sim, mixture, carriers) -> list:
        """[(built diagram bound to the scene's EOS, from slot, to slot)] per ``phase_diagrams`` entry."""
        out, parents = [], set()
        for i, cfg in enumerate(getattr(sim.scene, "phase_diagrams", ())):
            key = f"phase_diagrams.{i}"
            for part, name in (("from", cfg.from_), ("to", cfg.to)):
                if name not in sim.scene.materials:
                    raise SceneError(f"unknown material {name!r}; the scene defines {sorted(sim.scene.materials)}", f"{key}.{part}")
                if name in carriers:
                    raise SceneError(f"{name!r} is a carrier material; phase diagrams apply to inclusions", f"{key}.{part}")
            if cfg.from_ in parents:
                raise SceneError(f"{cfg.from_!r} already has a phase diagram", f"{key}.from")
            parents.add(cfg.from_)
            src, dst = mixture.index[cfg.from_], mixture.index[cfg.to]
            try:
                diagram = sim.registry["phase_diagram"][cfg.type].build(cfg).bind(mixture.eos[src], mixture.eos[dst])
            except TypeError as err:
                raise SceneError(str(err), key) from None
            out.append((diagram, src, dst))
        return out

    # ------------------------------------------------------------------ initial state
    def seed(self, sim, rho, p, e, X):
        """Particles of the ``inclusions`` entries on the painted carrier (``cells3`` arrays
        ``rho``, ``p``, ``e``, ``X``): ``per_cell`` particles holding ``volume_fraction`` of each
        seeded cell, at the carrier's pressure. Returns the cell's (rho, e, X) with the carrier
        in the volume the particles' deposit leaves and the carrier slots per unit cell mass;
        the inclusion slots are deposited from the particles afterwards."""
        grid, mixture = sim.grid, self.mixture
        shape = grid.cells3
        mesh = grid.mesh()
        frac_total = np.zeros(shape)
        parts = []
        for i, cfg in enumerate(sim.scene.inclusions):
            mask = np.ones(shape, bool) if cfg.region is None else np.broadcast_to(cfg.region.shape.contains(mesh), shape)
            frac_total[mask] += cfg.volume_fraction
            if np.any(frac_total >= 1.0):
                raise SceneError("the inclusions fill a cell's whole volume; volume fractions must sum to less than 1", f"inclusions.{i}.volume_fraction")
            m = mixture.index[cfg.material]
            eos = mixture.eos[m]
            cells = np.argwhere(mask)
            p_cells = p[tuple(cells.T)]
            e_inc = np.asarray(eos.internal_energy(np.full(len(cells), cfg.rho), p_cells), dtype=float)
            c_inc = np.asarray(eos.sound_speed(np.full(len(cells), cfg.rho), e_inc), dtype=float)
            if not (np.all(np.isfinite(e_inc)) and np.all(np.isfinite(c_inc))):
                raise SceneError(f"rho = {cfg.rho} at the carrier's pressure is not an admissible state of {cfg.material!r}", f"inclusions.{i}.rho")
            outside = ~eos.bounds.contains(cfg.rho, e_inc)
            if outside.any():
                n = int(np.argmax(outside))
                raise SceneError(
                    f"rho = {cfg.rho} at the carrier's pressure {p_cells[n]:.4g} Pa gives e = {e_inc[n]:.4g} J/kg, outside the admissible "
                    f"states of {cfg.material!r} (e in [{eos.bounds.e[0]:.4g}, {eos.bounds.e[1]:.4g}] J/kg, rho in ({eos.bounds.rho[0]:.6g}, "
                    f"{eos.bounds.rho[1]:.6g}] kg/m^3); give the inclusions a density admissible at that pressure", f"inclusions.{i}.rho",
                )
            parts.append((cfg, m, mask, cells, e_inc))
        if not parts:
            return rho, e, X
        self.particles = self._make_particles(sim, parts)
        self.trial = self.particles.copy()
        # the carrier holds the volume the particles' cloud-in-cell shares leave, so that the
        # initial state is in equilibrium wherever the deposit is smoothed (region edges, axis)
        P, acc = self.particles, np.zeros((*grid.shape, 3), order="F")
        cells, weights, count = self._located(sim, P)
        K.deposit_totals(P.mass, P.frac, P.v, P.en, cells, weights, count, acc)
        vol = grid.cell_volumes
        inc_mass, inc_volume, inc_energy = (acc[(*grid.interior, c)] / vol for c in range(3))
        if np.any(inc_volume >= 1.0):
            raise SceneError("the inclusions fill a cell's whole volume; volume fractions must sum to less than 1", "inclusions")
        carrier_mass = (1.0 - inc_volume) * rho
        total = carrier_mass + inc_mass
        return total, (carrier_mass * e + inc_energy) / total, X * (carrier_mass / total)[..., None]

    def _make_particles(self, sim, parts) -> Particles:
        grid = sim.grid
        nd = grid.ndim
        vol = grid.cell_volumes
        chunks = []
        for cfg, m, mask, cells, e_inc in parts:
            n = cfg.per_cell
            offsets = cell_offsets(n, nd)
            lower_corner = np.array(grid.lower) + cells[:, :nd] * np.array(grid.spacing)
            pos = (lower_corner[:, None, :] + offsets[None, :, :] * np.array(grid.spacing)).reshape(-1, nd)
            mass = np.repeat(cfg.volume_fraction * cfg.rho * vol[tuple(cells.T)] / n, n)
            en = np.repeat(e_inc, n)
            chunks.append((pos, mass, m, en, 1.0 / cfg.rho))
        count = sum(len(c[1]) for c in chunks)
        prod_of = {src: dst for _, src, dst in self.diagrams}
        P = Particles(
            pos=np.zeros((count, 3)), mass=np.zeros(count), mat=np.zeros(count, np.int64), prod=np.full(count, -1, np.int64),
            frac=np.zeros(count), v=np.zeros((count, 2)), en=np.zeros((count, 2)), hist=np.zeros(count), alive=np.ones(count, np.bool_),
        )
        start = 0
        for pos, mass, m, en, v in chunks:
            sl = slice(start, start + len(mass))
            P.pos[sl, :nd], P.mass[sl], P.mat[sl], P.prod[sl] = pos, mass, m, prod_of.get(m, -1)
            P.v[sl, :], P.en[sl, 0], P.en[sl, 1] = v, en, en
            start += len(mass)
        P.hist[:] = self._initial_history(P.mat)
        return P

    def _initial_history(self, mat: np.ndarray) -> np.ndarray:
        """The build-time history value of each particle's parent slot (0 without a history)."""
        _, table, cols, _ = self.mixture.prms
        return np.where(cols[mat] >= 0, table[mat, np.maximum(cols[mat], 0)], 0.0)

    def deposit_history(self, sim, P: Particles) -> None:
        """The cells' history values (``mixture.history``) from the particles ``P``, ghosts filled."""
        if self.histories is None:
            return
        cells, weights, count = self._located(sim, P)
        _, table, cols, out = self.mixture.prms
        K.deposit_history(P.mass, P.frac, P.mat, P.hist, cells, weights, count, cols, table, out, self.history_weight)
        self.mixture.fill_ghosts(sim, out)

    # ------------------------------------------------------------------ kernels
    def locate(self, sim, P: Particles) -> None:
        """Cloud-in-cell cells and weights and the deposit slabs of the particles ``P`` at their
        current positions (:func:`~.kernels.particles.locate`); every kernel that reads the
        particles' cells takes them from here, until ``P`` moves or another set is located."""
        n = P.mass.size
        if self.order.size != n:
            self.order = np.zeros(n, dtype=np.int64)
            self.scratch = np.zeros((n, 4))
            self.converted_chunks = np.zeros(-(-n // K.PARTICLE_CHUNK))
            self.reverted_chunks = np.zeros_like(self.converted_chunks)
            self.cells = np.zeros((n, self.corners, 3), dtype=np.int64)
            self.raw = np.zeros_like(self.cells)
            self.weights = np.zeros((n, self.corners))
            self.count = np.zeros(n, dtype=np.int64)
        K.locate(P.pos, P.alive, self.lower, sim.inv_dx, sim.grid.ghosts, sim.boundary_kinds, sim.grid.shape, self.cells, self.raw, self.weights, self.count)
        K.sort_into_slabs(self.count, self.raw, self.slab_axis, self.slab_width, self.slab_edge, self.slab_start, self.order)
        self.located = P

    def _located(self, sim, P: Particles) -> tuple:
        """(cells, weights, count) of the particles ``P`` (located first where they are not)."""
        if self.located is not P:
            self.locate(sim, P)
        return self.cells, self.weights, self.count

    def deposit(self, sim, s, P: Particles, mask: np.ndarray | None = None) -> None:
        """Inclusion slots of ``s.X`` from the particles ``P`` (in the cells where ``mask`` is
        nonzero; all without), ghosts filled."""
        cells, weights, count = self._located(sim, P)
        K.deposit_slots(
            s.rho, s.X, self.carrier, P.mass, P.frac, P.v, P.en, P.mat, P.prod, cells, weights, count, sim.grid.ghosts,
            sim.grid.volume, self.slab_start, self.order, self.slab_edge, self.mixture.everywhere if mask is None else mask,
        )
        self.mixture.fill_ghosts(sim, s.X)
        self.deposit_history(sim, P)

    def hold(self, s) -> None:
        """Keep the mixture fields of ``s`` before an equilibrium solve, for :meth:`scatter`."""
        self.X0[...] = s.X

    def scatter(self, sim, s, P: Particles | None = None, mask: np.ndarray | None = None) -> None:
        """Particles take the change of their cells' phase states since :meth:`hold` (those
        with a cell where ``mask`` is nonzero: the cells equilibrated again; all without)."""
        P = self.particles if P is None else P
        cells, weights, count = self._located(sim, P)
        mask = self.mixture.everywhere if mask is None else mask
        self.dropped_increments += K.scatter_states(s.X, self.X0, P.mass, P.frac, P.v, P.en, P.mat, P.prod, cells, weights, count, mask)
        if self.histories is not None:
            # the history may only fall: each particle's at its new state
            self.histories.update_history(self.mixture.prms, P.v, P.en, P.mat, P.frac, P.hist, P.alive)

    def share_work(self, sim) -> None:
        """Start of a step attempt: the trial particles from the accepted ones, the Euler stage's
        work shared, the carrier fields of the transport (ghosts filled)."""
        self.trial.copy_from(self.particles)
        self.dropped_increments = 0
        s, P, grid = sim.state, self.trial, sim.grid
        if self.located is self.particles:
            self.located = P  # the same positions, bit for bit: the same cells
        else:
            self.locate(sim, P)
        self.deposit_history(sim, P)
        ghosts = grid.ghosts
        K.share_work(
            s.rho, sim.Wb, sim.Eb, s.e, s.X, self.carrier, P.mass, P.frac, P.v, P.en, self.cells, self.weights, self.count,
            grid.volume, ghosts, self.kin, self.acc, self.rho_c, self.Ec, self.Xc, self.slab_start, self.order, self.slab_edge,
        )
        kinds = sim.boundary_kinds
        fill_ghosts(self.rho_c, ghosts, kinds, -1)
        fill_ghosts(self.Ec, ghosts, kinds, -1)
        self.mixture.fill_ghosts(sim, self.Xc)

    def move(self, sim, dt: float) -> None:
        """Particles advanced; the candidate cells become carrier + inclusions."""
        new, P, grid = sim.candidate, self.trial, sim.grid
        cells, weights, count = self._located(sim, P)
        K.advance_particles(sim.Wb, self.kin, P.pos, P.mass, P.frac, P.en, P.alive, cells, self.raw, weights, count, self.lower, self.upper, sim.boundary_kinds, dt, self.scratch)
        self.locate(sim, P)
        K.deposit_moved(P.mass, self.cells, self.weights, self.count, self.acc, self.slab_start, self.order, self.slab_edge, self.scratch)
        K.homogenize(new.rho, new.W, new.E, new.X, self.carrier, grid.ghosts, grid.volume, self.acc)
        self.deposit(sim, new, P)

    def transform(self, sim, dt: float) -> int:
        """Phase transitions of the trial particles on the candidate state (the converted and
        back-converted mass [kg] of the step in :attr:`converted`, :attr:`reverted`); the
        changed cells are equilibrated again. Returns the number of inadmissible cells of that
        equilibrium."""
        new, P, mixture = sim.candidate, self.trial, self.mixture
        converted, reverted, failed = 0.0, 0.0, 0
        cells, _, count = self._located(sim, P)
        self.touched[...] = 0
        for phase_step, params, onset, back_onset, src, dst in self.phase_steps:
            f = phase_step(
                self.converted_chunks.size, mixture.prms, params, onset, back_onset, src, dst, P.mass, P.frac, P.v, P.en, P.mat, P.prod, P.hist, P.alive,
                cells, count, dt, self.converted_chunks, self.reverted_chunks, self.touched,
            )
            converted, reverted = converted + float(self.converted_chunks.sum()), reverted + float(self.reverted_chunks.sum())
            failed += int(f)
        self.converted, self.reverted, self.failed_conversions = converted, reverted, failed
        if converted > 0.0 or reverted > 0.0:
            # only the cells of changed particles change: they alone are deposited and
            # equilibrated again
            self.deposit(sim, new, P, mask=self.touched)
            self.hold(new)
            n_bad = mixture.average(sim, new, mask=self.touched)
            self.scatter(sim, new, P, mask=self.touched)
            return int(n_bad)
        return 0

    def accept(self) -> None:
        """The trial particles become the accepted ones (after an accepted step)."""
        self.particles, self.trial = self.trial, self.particles

    # ------------------------------------------------------------------ output
    def snapshot(self) -> dict:
        """Arrays of the particles in the domain: positions (n, ndim) [m], mass [kg], volume
        [m^3], material (parent slot), phase (product mass fraction)."""
        P = self.particles
        keep = P.alive
        volume = P.mass * ((1.0 - P.frac) * P.v[:, 0] + P.frac * P.v[:, 1])
        return {
            "positions": P.pos[keep, : self.ndim], "mass": P.mass[keep], "volume": volume[keep],
            "material": P.mat[keep], "phase": P.frac[keep],
        }

    def checkpoint(self) -> dict:
        return {f"inclusions_{name}": getattr(self.particles, name).copy() for name in PARTICLE_ARRAYS}

    def restore(self, extras) -> None:
        """The particles of a checkpoint (one written before histories existed: their initial values)."""
        arrays = {name: np.array(extras[f"inclusions_{name}"]) for name in PARTICLE_ARRAYS if f"inclusions_{name}" in extras}
        if "hist" not in arrays:
            arrays["hist"] = self._initial_history(arrays["mat"])
        self.particles = Particles(**arrays)
        self.particles.alive = self.particles.alive.astype(np.bool_)
        self.trial = self.particles.copy()

    def total_mass(self) -> float:
        return float(K.inclusion_mass(self.particles.mass, self.particles.alive))
