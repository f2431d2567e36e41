"""The split step of 1D single-material scenes as one compiled call.

:class:`FusedLineStep` runs the stages of such a scene's step (Euler, Lagrange, final,
boundary, EOS; both Heun passes and the average at order 2) through the kernels of
:mod:`shockmix.kernels.line_step`, specialised to the scene's EOS and cached on disk, and
equal bit for bit to running the stages one by one. The stage list stays the scene's
composition (``shockmix run --dry-run`` prints it); a scene takes the fused step only where
it adds nothing to it: one material, one axis, no source stages, an EOS that keeps no
counters (:meth:`~shockmix.eos.EquationOfState.anomaly_counts`), does not override
``update_state``, and whose ``state_kernel`` and ``temperature_point`` are module-level numba
functions. Every other scene runs its stages. :meth:`FusedLineStep.march` takes many steps in
one call (:meth:`shockmix.simulation.Simulation.advance`).
"""

from __future__ import annotations

import numpy as np

from .eos import EquationOfState
from .errors import PluginError, StepRejected
from .kernels.line_step import ACCEPTED, INADMISSIBLE, INADMISSIBLE_AVERAGE, OUTFLOW, line_step
from .specialise import material_params, specialise
from .stages import MAX_OUTFLOW_FRACTION, BoundaryStage, EOSStage, EulerStage, FinalStage, LagrangeStage, inadmissible_cell
from .summary import PEAK_T_EVERY, PROBE_FIELDS

#: the stage list whose step the fused kernels run
FUSED_STAGES = (EulerStage, LagrangeStage, FinalStage, BoundaryStage, EOSStage)
#: a march (:meth:`FusedLineStep.march`) takes at most this many cell-steps (about 0.5 s), so that
#: the run file's writes and a stop signal are taken between marches
MARCH_CELL_STEPS = 20_000_000


def fields(state) -> tuple:
    """(rho, W, E, e, p, c) of a state."""
    return state.rho, state.W, state.E, state.e, state.p, state.c


class FusedLineStep:
    """The compiled step of one simulation (:func:`fused_line_step` decides whether it has one)."""

    def __init__(self, sim, kernels):
        self.sim = sim
        self.order1, self.order2, self.kernel_march = kernels.order1, kernels.order2, kernels.march
        self.prms = material_params([sim.eos])
        self.probe_cells = np.ascontiguousarray(sim.probe_cells[:, 0])
        self.scratch = np.empty(sim.grid.cells[0])
        self.g = int(sim.grid.ghosts[0])
        self.area0 = sim.grid.area[0]
        #: domain totals of the latest candidate state (:meth:`Simulation.totals`'s order)
        self.totals = np.zeros(2 + sim.grid.ndim)

    def advance(self, dt: float) -> None:
        """Build ``sim.candidate`` at t + dt and add the step's boundary outflow to
        ``sim.step_outflow``, as the stages would (the candidate's totals to :attr:`totals`);
        raises :class:`StepRejected` with their messages."""
        sim = self.sim
        s, new, grid = sim.state, sim.candidate, sim.grid
        common = (grid.volume, self.area0, self.g, sim.boundary_kinds, dt, sim.viscosity, sim.heat_flux)
        if sim.limiter is None:
            code, which, frac, n_bad = self.order1(fields(s), fields(new), sim.Wb, sim.Eb, *common, sim.eos.params, MAX_OUTFLOW_FRACTION, sim.step_outflow, self.totals)
        else:
            code, which, frac, n_bad = self.order2(
                fields(s), fields(new), fields(sim.spare), *common, sim.limiter, sim.eos.params, MAX_OUTFLOW_FRACTION, sim.step_outflow, self.totals
            )
        if code == ACCEPTED:
            return
        if code == OUTFLOW:
            raise StepRejected(f"a cell would lose {frac:.3g} of its mass in one step (limit {MAX_OUTFLOW_FRACTION})")
        if code == INADMISSIBLE:
            state = new if which == 0 else sim.spare
            raise StepRejected(f"{n_bad} cell(s) left the admissible states of the EOS, first {inadmissible_cell(sim, state)}")
        assert code == INADMISSIBLE_AVERAGE
        raise StepRejected(f"{n_bad} cell(s) outside the admissible states of the EOS")


    def march(self) -> int:
        """Accepted steps towards the next output time or ``t_end`` in one compiled call, at most
        :data:`MARCH_CELL_STEPS` cell-steps and ``run.max_steps`` in all; each recorded in the
        diagnostics and peaks as :meth:`Simulation.step` records it, bit for bit. It ends before
        the first step whose attempt would be rejected (the caller then takes that step with
        :meth:`Simulation.step`, which halves it). Returns the number of steps taken."""
        sim = self.sim
        d, grid, scene = sim.diagnostics, sim.grid, sim.scene
        steps = min(scene.run.max_steps - sim.n, max(1, MARCH_CELL_STEPS // grid.cells[0]))
        nq = 2 + grid.ndim
        times, dts, totals = np.empty(steps), np.empty(steps), np.empty((steps, nq))
        flux = np.empty((steps + 1, nq))
        flux[0] = d.boundary_flux[-1] if d.boundary_flux else 0.0
        probes = np.empty((steps, len(self.probe_cells) * len(PROBE_FIELDS)))
        peaks = np.array([[best[0], np.nan, -1.0] for best in (sim.peaks.p, sim.peaks.T, sim.peaks.T_min)])
        spare = sim.candidate if sim.spare is None else sim.spare
        k, _ = self.kernel_march(
            1 if sim.limiter is None else 2, fields(sim.state), fields(sim.candidate), fields(spare), sim.Wb, sim.Eb,
            grid.volume, self.area0, self.g, sim.boundary_kinds, sim.viscosity, sim.heat_flux, sim.limiter or 0, sim.eos.params,
            MAX_OUTFLOW_FRACTION, float(sim.inv_dx[0]), scene.run.cfl, sim.t, sim.next_stop(), steps, sim.n, PEAK_T_EVERY,
            self.prms, peaks, times, dts, totals, flux, self.probe_cells, probes, self.scratch,
        )
        if not k:
            return 0
        if k % 2:
            sim.state, sim.candidate = sim.candidate, sim.state
        sim.t, sim.dt, sim.n = float(times[k - 1]), float(dts[k - 1]), sim.n + k
        d.time.extend(times[:k].tolist())
        d.dt.extend(dts[:k].tolist())
        d.totals.extend(totals[:k])
        d.boundary_flux.extend(flux[1 : k + 1])
        sim.attempt_anomalies = np.zeros(0, dtype=np.int64)
        d.anomalies.extend([sim.attempt_anomalies] * k)
        if len(self.probe_cells):
            d.probes.extend(probes[:k].reshape(k, len(self.probe_cells), len(PROBE_FIELDS)))
        for name, (value, t, i) in zip(("p", "T", "T_min"), peaks):
            if i >= 0:
                setattr(sim.peaks, name, (float(value), float(t), grid.center((int(i),))))
        return k


def fused_line_step(sim) -> FusedLineStep | None:
    """The fused step of ``sim``, or None where its stages must run one by one (see the
    module's docstring)."""
    eos = getattr(sim, "eos", None)
    if sim.mixture is not None or sim.grid.ndim != 1 or tuple(type(stage) for stage in sim.stages) != FUSED_STAGES:
        return None
    cls = type(eos)
    if cls.update_state is not EquationOfState.update_state or eos.anomaly_counts():
        return None
    try:
        kernels = specialise([cls], [("", line_step, {"state_kernel": cls.state_kernel})], f"fused 1D split step ({cls.__name__})")
    except PluginError:
        return None
    return FusedLineStep(sim, kernels)
