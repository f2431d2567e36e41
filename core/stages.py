"""Stages of one time step. Each is a small object with a ``name`` and
``run(sim, dt)``; the scheduler composes the list a scene needs
(:func:`compose_stages`). Stages read the accepted state ``sim.state`` and build the
candidate ``sim.candidate``; a stage whose admissibility check fails raises
:class:`~shockmix.errors.StepRejected` and the step is retried with a smaller ``dt``.
"""

from __future__ import annotations

import numpy as np

from .errors import StepRejected
from .kernels.boundary import fill_ghosts
from .kernels.fields import internal_energy
from .kernels.muscl import euler_stage2, final_stage2, lagrange_stage2
from .kernels.split_step import add_heat_flux, euler_stage, final_stage, lagrange_stage
from .kernels.transport_fractions import transport_fractions
from .stage_context import SourceStage, StageContext

#: the final stage keeps density positive while at most this fraction of a cell's mass leaves it
MAX_OUTFLOW_FRACTION = 0.5


def fill_state_ghosts(sim, rho, W, E) -> None:
    """Boundary fill of density, velocity (normal component mirrored) and energy."""
    g, kinds = sim.grid.ghosts, sim.boundary_kinds
    fill_ghosts(rho, g, kinds, -1)
    fill_ghosts(E, g, kinds, -1)
    for d in range(W.shape[3]):
        fill_ghosts(W[..., d], g, kinds, d)


def transported_fields(sim):
    """(rho, Ebar, X) that the Lagrange, final and fractions stages transport: the cell's, or
    the carrier's alone (per unit carrier mass) in scenes with inclusions."""
    inc = sim.inclusions
    if inc is None:
        return sim.state.rho, sim.Eb, sim.state.X
    return inc.rho_c, inc.Ec, inc.Xc


def inadmissible_cell(sim, state) -> str:
    """The first interior cell whose sound speed the EOS left NaN (inadmissible), described
    by :func:`describe_cell`, for the rejection message."""
    inner = sim.grid.interior
    bad = np.argwhere(np.isnan(state.c[inner]))
    if not len(bad):
        return "cell unknown"
    return describe_cell(sim, state, tuple(int(i) + g for i, g in zip(bad[0], sim.grid.ghosts)))


def describe_cell(sim, state, cell) -> str:
    """Cell ``cell`` (padded (i, j, k)) of ``state``: its interior index, position, density,
    specific internal energy, pressure, velocity and, in multi-material scenes, the mass
    fractions of its constituents."""
    cell = tuple(int(i) for i in cell)
    index = tuple(int(i - g) for i, g in zip(cell, sim.grid.ghosts))
    where = ", ".join(f"{x:.6g}" for x in sim.grid.center(index))
    velocity = ", ".join(f"{w:.4g}" for w in state.W[cell])
    text = f"cell {index[:sim.grid.ndim]} at ({where}) m: rho = {state.rho[cell]:.4g}, e = {state.e[cell]:.4g}, p = {state.p[cell]:.4g}, velocity ({velocity})"
    if sim.mixture is not None:
        Y = state.X[cell][: sim.mixture.nm]
        text += ", Y " + ", ".join(f"{name} {y:.3g}" for name, y in zip(sim.mixture.names, Y) if y > 0.0)
    return text


class EulerStage:
    name = "euler"
    summary = "pressure forces: intermediate velocity and energy (+ artificial viscosity, artificial heat flux)"

    def run(self, sim, dt):
        s, grid = sim.state, sim.grid
        if sim.limiter is None:
            euler_stage(s.rho, s.W, s.E, s.p, s.c, grid.volume, *grid.area, grid.ghosts, dt, sim.viscosity, sim.Wb, sim.Eb)
        else:
            euler_stage2(s.rho, s.W, s.E, s.p, s.c, s.c if s.cf is None else s.cf, grid.volume, *grid.area, grid.ghosts, dt, sim.viscosity, sim.limiter, sim.Wb, sim.Eb)
        if sim.heat_flux > 0.0:
            add_heat_flux(s.rho, s.W, s.e, s.c, grid.volume, *grid.area, grid.ghosts, dt, sim.heat_flux, sim.Eb)
        fill_state_ghosts(sim, s.rho, sim.Wb, sim.Eb)


class LagrangeStage:
    name = "lagrange"
    summary = "donor-cell mass fluxes through the faces"

    def run(self, sim, dt):
        grid = sim.grid
        if sim.limiter is None:
            lagrange_stage(transported_fields(sim)[0], sim.Wb, *grid.area, grid.ghosts, dt, sim.dM)
        else:
            s = sim.state
            lagrange_stage2(s.rho, s.W, s.e, s.p, s.c, s.c if s.cf is None else s.cf, *grid.area, grid.ghosts, dt, sim.limiter, sim.mixture is None, sim.dM, sim.u_face, sim.e_face)


class FinalStage:
    name = "final"
    summary = "transport of mass, momentum and energy; positivity check"

    def run(self, sim, dt):
        s, new, grid = sim.state, sim.candidate, sim.grid
        if sim.limiter is None:
            rho, Eb, _ = transported_fields(sim)
            frac = final_stage(rho, sim.Wb, Eb, sim.dM, grid.volume, grid.ghosts, new.rho, new.W, new.E, sim.row_scratch)
        else:
            frac = final_stage2(
                s.rho, sim.Wb, sim.Eb, s.W, sim.dM, sim.u_face, sim.e_face, grid.volume, grid.ghosts, sim.limiter, new.rho, new.W, new.E, sim.row_scratch
            )
        if not frac <= MAX_OUTFLOW_FRACTION:
            raise StepRejected(f"a cell would lose {frac:.3g} of its mass in one step (limit {MAX_OUTFLOW_FRACTION})")


class BoundaryStage:
    name = "boundary"
    summary = "ghost-cell fill of the new state"

    def run(self, sim, dt):
        new = sim.candidate
        fill_state_ghosts(sim, new.rho, new.W, new.E)


class EOSStage:
    name = "eos"
    summary = "internal energy, pressure and sound speed of the new state; admissibility check"

    def run(self, sim, dt):
        new = sim.candidate
        internal_energy(new.W, new.E, new.e)
        n_bad = sim.eos.update_state(new.rho, new.e, new.p, new.c)
        if n_bad:
            raise StepRejected(f"{n_bad} cell(s) left the admissible states of the EOS, first {inadmissible_cell(sim, new)}")


class FractionsStage:
    name = "fractions"
    summary = "transport of mass fractions, volumes and energies of the constituents by the mass fluxes"

    def run(self, sim, dt):
        new, grid = sim.candidate, sim.grid
        limiter = -1 if sim.limiter is None else sim.limiter
        rho, _, X = transported_fields(sim)
        transported = sim.mixture.transported if sim.inclusions is None else sim.inclusions.transported
        transport_fractions(rho, X, sim.dM, grid.volume, grid.ghosts, limiter, transported, new.X)
        sim.mixture.fill_ghosts(sim, new.X)


class MixtureEOSStage:
    name = "eos"
    summary = "internal energy; pressure and sound speed of the pure cells by their material's EOS; admissibility check"

    def run(self, sim, dt):
        new = sim.candidate
        internal_energy(new.W, new.E, new.e)
        n_bad = sim.mixture.eos_update(new)
        if n_bad:
            raise StepRejected(f"{n_bad} cell(s) left the admissible states of their EOS, first {inadmissible_cell(sim, new)}")


class AveragingStage:
    name = "averaging"

    def __init__(self, sim):
        self.summary = f"pressure equilibrium of the mixed cells by the closure rule {sim.mixture.rule.name!r}; Wood's mixture sound speed"

    def run(self, sim, dt):
        if sim.inclusions is not None:
            sim.inclusions.hold(sim.candidate)
        n_bad = sim.mixture.average(sim, sim.candidate, previous=sim.state)
        if n_bad:
            raise StepRejected(f"{n_bad} mixed cell(s) have no admissible equilibrium state, first {inadmissible_cell(sim, sim.candidate)}")
        if sim.inclusions is not None:
            sim.inclusions.scatter(sim, sim.candidate, sim.inclusions.trial)


class InclusionWorkStage:
    name = "inclusion_work"
    summary = "Euler-stage work shared by volume with the inclusions; carrier density, energy and fractions for the transport"

    def run(self, sim, dt):
        sim.inclusions.share_work(sim)


class InclusionStage:
    name = "inclusions"
    summary = "particles move with the interpolated velocity, carry mass, momentum and energy; cells = carrier + inclusions"

    def run(self, sim, dt):
        sim.inclusions.move(sim, dt)


class PhaseTransitionStage:
    name = "phase_transition"

    def __init__(self, sim):
        names = ", ".join(f"{sim.mixture.names[a]} -> {sim.mixture.names[b]}" for _, a, b in sim.inclusions.diagrams)
        self.summary = f"phase transitions of the inclusions ({names}); converted cells equilibrated again"

    def run(self, sim, dt):
        n_bad = sim.inclusions.transform(sim, dt)
        if n_bad:
            raise StepRejected(f"{n_bad} cell(s) have no admissible equilibrium after the phase transition, first {inadmissible_cell(sim, sim.candidate)}")


def compose_stages(sim) -> tuple:
    """The stages the scene of ``sim`` needs, in order: the large-particles split step
    (with, in multi-material scenes, the transport of the constituents after the final
    stage, the EOS of pure cells and the averaging stage of mixed cells; with inclusions,
    the work share before and the particle move after the carrier's transport, and the
    phase transitions after the averaging stage when there are phase diagrams), then one stage
    per entry of ``sources``, built by its plugin from a
    :class:`~shockmix.stage_context.StageContext` (the hooks it may define and what they see
    are documented there), at the end or, when the stage names one in its attribute
    ``before``, ahead of that stage."""
    if getattr(sim, "mixture", None) is None:
        split_step = (EulerStage(), LagrangeStage(), FinalStage(), BoundaryStage(), EOSStage())
    elif getattr(sim, "inclusions", None) is None:
        split_step = (EulerStage(), LagrangeStage(), FinalStage(), FractionsStage(), BoundaryStage(), MixtureEOSStage(), AveragingStage(sim))
    else:
        split_step = (
            EulerStage(), InclusionWorkStage(), LagrangeStage(), FinalStage(), FractionsStage(), InclusionStage(),
            BoundaryStage(), MixtureEOSStage(), AveragingStage(sim),
        ) + ((PhaseTransitionStage(sim),) if sim.inclusions.diagrams else ())
    stages = list(split_step)
    for cfg in getattr(sim.scene, "sources", ()):
        ctx = StageContext(sim)
        stage = SourceStage(sim.registry["source"][cfg.type].build(cfg, ctx), ctx)
        names = [s.name for s in stages]
        stages.insert(names.index(stage.before) if stage.before in names else len(stages), stage)
    return tuple(stages)
