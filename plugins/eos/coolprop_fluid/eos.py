"""The EOS objects of the CoolProp plugin: the table (numba kernels) and the direct HEOS
reference (Python, per state; validation only)."""

from __future__ import annotations

import math

import numpy as np

from shockmix.plugin import EquationOfState, NumericalFailure, SceneError, StepRejected

from . import kernels
from .heos import coolprop
from .layout import COUNTERS, H_OUT_MODE, N_CLAMPED, N_OUT, OUT_E, OUT_ERROR, OUT_RHO


class OutOfTableError(StepRejected, NumericalFailure):
    """A state outside the CoolProp table with ``out_of_table: error``. Inside a time step
    it rejects the step (retried with a smaller dt); elsewhere it is a NumericalFailure."""

    def __init__(self, message: str):
        NumericalFailure.__init__(self, message)


class CoolPropTableEOS(EquationOfState, kernels=vars(kernels)):
    """The tabulated CoolProp fluid (``mode: table``). ``params`` is the table (read-only
    to the kernels); what the EOS counts is in ``counters`` (:data:`~.layout.COUNTERS`)."""

    def __init__(self, config, params, bounds, info, fluid):
        super().__init__(config, params, bounds)
        self.info, self.fluid = info, fluid
        self.counters = np.zeros(len(COUNTERS))
        self.reset_counters()

    @property
    def clamped(self) -> int:
        """Number of kernel evaluations clamped into the table since the last reset (clamp mode)."""
        return int(self.counters[N_CLAMPED])

    @property
    def out_of_table(self) -> int:
        """Number of evaluations outside the table since the last reset (error mode)."""
        return int(self.counters[N_OUT])

    def anomaly_counts(self) -> dict[str, int]:
        return {"clamped": self.clamped, "out_of_table": self.out_of_table}

    def count_states(self, rho, e) -> None:
        """Count the clamped states among (rho, e) (error mode: raise for the first one outside)."""
        self.pressure(rho, e)

    def reset_counters(self) -> None:
        self.counters[:] = 0.0, 0.0, math.nan, math.nan

    def _describe_out(self) -> str:
        rho, e = self.counters[OUT_RHO], self.counters[OUT_E]
        i = self.info
        return (
            f"state rho = {rho:.6g} kg/m^3, e = {e:.6g} J/kg is outside the CoolProp table of {self.fluid} "
            f"(rho {i['rho_min']:.4g} ... {i['rho_max']:.4g} kg/m^3, T {i['T_min']:.5g} ... {i['T_max']:.5g} K); "
            f"widen table.rho_min / table.T_min / table.T_max / table.p_max or set out_of_table: clamp"
        )

    def _counted(self, run) -> None:
        """Run ``run()`` (a counting kernel); in error mode raise :class:`OutOfTableError` naming
        the first state it found outside the table (and count none of them)."""
        before = self.counters[N_OUT]
        if before == 0.0:
            self.counters[OUT_RHO] = self.counters[OUT_E] = math.nan
        result = run()
        if self.params[H_OUT_MODE] == OUT_ERROR and self.counters[N_OUT] > before:
            message = self._describe_out()
            self.counters[N_OUT] = before
            raise OutOfTableError(message)
        return result

    def _map(self, kernel, a, b):
        which = _QUANTITY.get(kernel)
        if which is None:  # energy_point: not counted
            return super()._map(kernel, a, b)
        a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
        out = np.empty(a.shape)
        flat = np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel()
        self._counted(lambda: kernels.counted_map(which, *flat, self.params, self.counters, out.reshape(-1)))
        return out

    def internal_energy(self, rho, p):
        """e(rho, p) [J/kg]: nan where (rho, p) is not a state of the table."""
        return super().internal_energy(rho, p)

    def update_state(self, rho, e, p_out, c_out) -> int:
        flat = [a.reshape(-1, order="A") for a in (rho, e, p_out, c_out)]
        if not (np.shares_memory(flat[2], p_out) and np.shares_memory(flat[3], c_out)):
            raise ValueError("p_out and c_out must be contiguous arrays")
        return self._counted(lambda: kernels.counted_state_kernel(flat[0], flat[1], self.params, self.counters, flat[2], flat[3]))

    def state_from_pT(self, p, T):
        """(rho, e) of the table at (p, T): HEOS' (p, T) flash as the first guess, then
        Newton on the table itself (so that the table maps the result back to p and T)."""
        CP = coolprop()
        p, T = np.broadcast_arrays(np.asarray(p, dtype=float), np.asarray(T, dtype=float))
        AS = CP.AbstractState("HEOS", self.fluid)
        rho0, e0 = np.empty(p.size), np.empty(p.size)
        for k, (pk, Tk) in enumerate(zip(p.ravel(), T.ravel())):
            try:
                AS.update(CP.PT_INPUTS, pk, Tk)
                rho0[k], e0[k] = AS.rhomass(), AS.umass()
            except ValueError:
                rho0[k] = e0[k] = math.nan
        rho, e = np.empty(p.size), np.empty(p.size)
        kernels.state_from_pT_kernel(np.ascontiguousarray(p.ravel()), np.ascontiguousarray(T.ravel()), rho0, e0, self.params, rho, e)
        return rho.reshape(p.shape), e.reshape(p.shape)

    def phase(self, rho, e) -> np.ndarray:
        """0 single phase, 1 two-phase (equilibrium mixture), 2 outside the table."""
        rho, e = np.broadcast_arrays(np.asarray(rho, dtype=float), np.asarray(e, dtype=float))
        out = np.empty(rho.shape)
        kernels.map_status(np.ascontiguousarray(rho).ravel(), np.ascontiguousarray(e).ravel(), self.params, out.reshape(-1))
        return out.astype(int)


#: the point kernels the counting map evaluates instead (by :data:`~.kernels.QUANTITIES` index)
_QUANTITY = {kernels.pressure_point: 0, kernels.sound_speed2_point: 1, kernels.temperature_point: 2, kernels.gruneisen_point: 3}


class CoolPropDirectEOS(EquationOfState):
    """HEOS called per state (``mode: direct``): a reference for validation through
    :func:`shockmix.make_eos`. Nothing here is a numba kernel: a Simulation refuses it
    (``update_state`` raises) unless built with ``allow_time_steps=True``, which only
    the validation path :func:`shockmix.validation.coolprop.reference_registry` does
    (a Python loop over CoolProp per cell and step, some 50 us each: small grids only).

    Two-phase states: HEOS' equilibrium flash for p and T; the HEM sound speed as
    ``c^2 = (dp/drho)_s``, by central differences of that flash along the isentrope
    direction (drho, de = p / rho^2 drho)."""

    def __init__(self, config, fluid: str, allow_time_steps: bool = False):
        super().__init__(config, np.zeros(1))
        CP = coolprop()
        self.CP, self.fluid, self.allow_time_steps = CP, fluid, allow_time_steps
        self.AS = CP.AbstractState("HEOS", fluid)
        self.evaluations = 0

    def _state(self, rho, e):
        """(p, c, T, Gamma) of HEOS at (rho, e); nan where HEOS fails."""
        AS, CP = self.AS, self.CP
        self.evaluations += 1
        try:
            AS.update(CP.DmassUmass_INPUTS, rho, e)
            p, T = AS.p(), AS.T()
            if 0.0 <= AS.Q() <= 1.0:
                d = 1e-6 * rho
                AS.update(CP.DmassUmass_INPUTS, rho + d, e + p / rho**2 * d)
                p1 = AS.p()
                AS.update(CP.DmassUmass_INPUTS, rho - d, e - p / rho**2 * d)
                p0 = AS.p()
                de = 1e-7 * max(abs(e), 1e3)
                AS.update(CP.DmassUmass_INPUTS, rho, e + de)
                pe1 = AS.p()
                AS.update(CP.DmassUmass_INPUTS, rho, e - de)
                gam = (pe1 - AS.p()) / (2 * de * rho)
                c2 = (p1 - p0) / (2 * d)
                return p, math.sqrt(c2) if c2 > 0 else math.nan, T, gam
            return p, AS.speed_sound(), T, AS.first_partial_deriv(CP.iP, CP.iUmass, CP.iDmass) / rho
        except ValueError:
            return math.nan, math.nan, math.nan, math.nan

    def _loop(self, k, rho, e):
        rho, e = np.broadcast_arrays(np.asarray(rho, dtype=float), np.asarray(e, dtype=float))
        out = np.array([self._state(r, x)[k] for r, x in zip(rho.ravel(), e.ravel())]).reshape(rho.shape)
        return out

    def pressure(self, rho, e):
        return self._loop(0, rho, e)

    def sound_speed(self, rho, e):
        return self._loop(1, rho, e)

    def temperature(self, rho, e):
        return self._loop(2, rho, e)

    def gruneisen(self, rho, e):
        return self._loop(3, rho, e)

    def internal_energy(self, rho, p):
        AS, CP = self.AS, self.CP
        rho, p = np.broadcast_arrays(np.asarray(rho, dtype=float), np.asarray(p, dtype=float))
        out = np.empty(rho.size)
        for k, (r, pk) in enumerate(zip(rho.ravel(), p.ravel())):
            try:
                AS.update(CP.DmassP_INPUTS, r, pk)
                out[k] = AS.umass()
            except ValueError:
                out[k] = math.nan
        return out.reshape(rho.shape)

    def state_from_pT(self, p, T):
        AS, CP = self.AS, self.CP
        p, T = np.broadcast_arrays(np.asarray(p, dtype=float), np.asarray(T, dtype=float))
        rho, e = np.empty(p.size), np.empty(p.size)
        for k, (pk, Tk) in enumerate(zip(p.ravel(), T.ravel())):
            AS.update(CP.PT_INPUTS, pk, Tk)
            rho[k], e[k] = AS.rhomass(), AS.umass()
        return rho.reshape(p.shape), e.reshape(p.shape)

    def update_state(self, rho, e, p_out, c_out) -> int:
        if not self.allow_time_steps:
            raise SceneError(
                "mode: direct calls CoolProp per state and is a reference for validation (shockmix.make_eos), "
                "not for time steps; use mode: table (the default) in a simulation",
                "mode",
            )
        flat = [a.reshape(-1, order="A") for a in (rho, e, p_out, c_out)]
        n_bad = 0
        for k in range(flat[0].size):
            p, c, _, _ = self._state(flat[0][k], flat[1][k])
            flat[2][k], flat[3][k] = p, c
            if not (math.isfinite(p) and c > 0.0):
                n_bad += 1
        return n_bad
