"""The result summary of a run (``result.summary``, the ``/summary`` group of the run file,
the lines ``shockmix run`` prints): steps, rejected steps, wall time; the conservation
residual of every total with the boundary outflow apart; peak pressure and temperature
over the accepted steps; anomalies counted by the kernels; in scenes with a spall strength
the voids (cells where one opened, closed, the most cells holding one, the largest void
fraction); per phase transition its yield (and the mass all of them converted); per probe
its peaks.

Conservation: for each total ``Q`` (mass, momentum per axis, energy) the residual is
``Q(t) - Q(0) + outflow(t)`` with ``outflow`` the cumulative net outflow through the
domain boundary (``diagnostics["boundary_flux"]``), reported relative to the scale
``max(|Q(0)|, max_t |Q(t)|, max_t |outflow(t)|)`` (for momentum also ``sqrt(2 M(0) E(0))``,
the momentum of the whole mass carrying the whole energy as kinetic energy, so that a
momentum that stays near zero is measured against the flow's), largest over the steps. The radial
momentum of curvilinear grids has a geometric source (the hoop stress) and is left out.
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import CURVILINEAR

#: unit of the summary entries by name (dimensionless: "1"); see :func:`unit_of`
UNITS = {
    "steps": "1", "rejected": "1", "wall": "s", "time": "s", "t_end": "s", "residual": "1", "outflow": "1",
    "at_time": "s", "position": "m", "p_max": "Pa", "t_p_max": "s", "T_max": "K", "t_T_max": "s",
    "converted": "kg", "reverted": "kg", "product_mass": "kg", "yield": "1", "count": "1",
    "opened": "1", "closed": "1", "cells": "1", "fraction": "1", "gas_held": "1",
}
#: units of the totals (per radian, or steradian, in curvilinear grids)
TOTAL_UNITS = {"mass": "kg", "momentum": "kg m/s", "energy": "J"}


def axis_names(geometry: str, ndim: int) -> tuple[str, ...]:
    """Names of the grid's axes: r (and z) in curvilinear grids, x, y, z otherwise."""
    return ("r", "z")[:ndim] if geometry in CURVILINEAR else ("x", "y", "z")[:ndim]


#: the peak temperature is sampled every this many accepted steps (and at the initial and
#: final states): a mixture's temperature costs several stages' worth of time per cell
PEAK_T_EVERY = 10
#: quantities recorded at each probe every step
PROBE_FIELDS = ("p", "rho", "T")


class Peaks:
    """Largest pressure [Pa] (every accepted step), largest and lowest temperature [K] (every
    :data:`PEAK_T_EVERY` steps; the largest at the probes every step too:
    :func:`probe_temperature_peak`) of the accepted states, with time and cell centre. A lowest
    temperature below 0 K is a thermal state no EOS admits, which the summary shows."""

    def __init__(self, grid):
        self.p = (-np.inf, np.nan, None)
        self.T = (-np.inf, np.nan, None)
        self.T_min = (np.inf, np.nan, None)
        self.inner = grid.interior

    def update(self, sim, temperature: bool = True) -> None:
        s, inner = sim.state, self.inner
        p = s.p[inner]
        if p.max() > self.p[0]:
            self.p = self._beyond(self.p, p, sim, 1.0)
        if temperature:
            T = sim.eos.temperature(s.rho[inner], s.e[inner]) if sim.mixture is None else sim.mixture.temperature(s)[inner]
            T = np.asarray(T, dtype=float).reshape(sim.grid.cells3)
            self.T = self._beyond(self.T, T, sim, 1.0)
            self.T_min = self._beyond(self.T_min, T, sim, -1.0)

    @staticmethod
    def _beyond(best, a, sim, sign: float):
        """``best`` (value, time, position), or the extreme of ``a`` (cells3) with the time and
        its cell's centre where it lies beyond: above with ``sign`` 1, below with -1."""
        value = float(a.max() if sign > 0 else a.min())
        if math.isnan(value):  # cells without a temperature (no cv)
            finite = a[np.isfinite(a)]
            if not finite.size:
                return best
            value = float(finite.max() if sign > 0 else finite.min())
        if not sign * value > sign * best[0]:
            return best
        index = np.unravel_index(int(np.argmax(a == value)), a.shape)
        return value, sim.t, sim.grid.center(index)

    def state(self) -> list:
        """JSON-able state, for checkpoints (:meth:`load` restores it)."""
        return [list(self.p), list(self.T), list(self.T_min)]

    def load(self, state) -> None:
        """The state of :meth:`state` (a checkpoint written before the lowest temperature was
        kept has none: it starts again from the restored state)."""
        entries = [tuple(entry) for entry in state]
        self.p, self.T = entries[:2]
        if len(entries) > 2:
            self.T_min = entries[2]

    def as_dict(self) -> dict:
        named = (("p", self.p), ("T", self.T), ("T_min", self.T_min))
        return {name: {"value": v, "at_time": t, "position": x} for name, (v, t, x) in named if x is not None}


def conservation(sim, d: dict) -> dict:
    """Residual and outflow per total (see the module's docstring)."""
    names = ["mass", *[f"momentum_{a}" for a in axis_names(sim.grid.geometry, sim.grid.ndim)], "energy"]
    if not len(d["time"]):
        return {}
    totals = np.column_stack([d["mass"], d["momentum"], d["energy"]])
    initial = np.concatenate([[d["initial"]["mass"]], d["initial"]["momentum"], [d["initial"]["energy"]]])
    flux = d["boundary_flux"]
    flow_momentum = math.sqrt(2.0 * abs(initial[0] * initial[-1]))
    out = {}
    for q, name in enumerate(names):
        if name == "momentum_r":
            continue
        scale = max(abs(initial[q]), np.abs(totals[:, q]).max(), np.abs(flux[:, q]).max(), flow_momentum if name.startswith("momentum") else 0.0) or 1.0
        residual = np.abs(totals[:, q] - initial[q] + flux[:, q]).max() / scale
        out[name] = {"residual": float(residual), "outflow": float(flux[-1, q] / scale), "outflow_abs": float(flux[-1, q])}
    return out


def anomalies(d: dict) -> dict:
    """Per anomaly kind of the scene (:mod:`shockmix.anomalies`) its count summed over the
    accepted steps (steps that did not record it left out)."""
    return {name: {"count": int(np.sum(counts[counts >= 0]))} for name, counts in d["anomalies"].items()}


def spall(sim, d: dict) -> dict:
    """Scenes with a void slot (a spall strength): cell-steps where a void opened and closed,
    the most cells holding one in a step, the largest void volume fraction, and cell-steps
    whose gas traces were kept out of a tension equilibrium."""
    closure = d.get("closure")
    if sim.mixture is None or sim.mixture.void < 0 or not closure:
        return {}
    return {
        "opened": int(np.sum(closure["void_opened"])), "closed": int(np.sum(closure["void_closed"])),
        "cells": int(np.max(closure["void_cells"], initial=0)), "fraction": float(np.max(closure["void_fraction"], initial=0.0)),
        "gas_held": int(np.sum(closure["gas_held"])),
    }


def yields(sim, d: dict) -> dict:
    """Per phase transition ``from->to``: the product's mass at the end [kg] and its share of
    the initial parent + product mass (the yield)."""
    diagrams = getattr(sim.scene, "phase_diagrams", None) or ()
    if not diagrams or "constituent_mass" not in d or not len(d["constituent_mass"]):
        return {}
    names, mass, m0 = list(d["materials"]), d["constituent_mass"], d["initial"]["constituent_mass"]
    out = {}
    for cfg in diagrams:
        a, b = names.index(cfg.from_), names.index(cfg.to)
        total = m0[a] + m0[b]
        out[f"{cfg.from_}->{cfg.to}"] = {"yield": float(mass[-1, b] / total) if total > 0 else float("nan"), "product_mass": float(mass[-1, b])}
    return out


def probe_peaks(sim, d: dict) -> dict:
    """Per probe: largest pressure and temperature and when."""
    if "probes" not in d or not len(d["probes"]):
        return {}

    t, data = d["time"], d["probes"]
    ip, iT = PROBE_FIELDS.index("p"), PROBE_FIELDS.index("T")
    out = {}
    for k, probe in enumerate(sim.scene.output.probes):
        entry = {}
        for field, i in (("p", ip), ("T", iT)):
            series = data[:, k, i]
            if np.isfinite(series).any():
                n = int(np.nanargmax(series))
                entry[f"{field}_max"], entry[f"t_{field}_max"] = float(series[n]), float(t[n])
        out[probe.name] = entry
    return out


def probe_temperature_peak(sim, d: dict, peak):
    """``peak`` (value, time, position) raised to the hottest probe reading where one is
    hotter: probes are read every step, the domain's temperature every :data:`PEAK_T_EVERY`."""
    if "probes" not in d or not len(d["probes"]):
        return peak

    T = d["probes"][:, :, PROBE_FIELDS.index("T")]
    if not np.isfinite(T).any() or not np.nanmax(T) > peak[0]:
        return peak
    n, k = np.unravel_index(int(np.nanargmax(T)), T.shape)
    cell = sim.probe_cells[k]
    return float(T[n, k]), float(d["time"][n]), sim.grid.center([i - g for i, g in zip(cell, sim.grid.ghosts)])


def summarize(sim, d: dict) -> dict:
    """The summary of ``sim`` (its diagnostics ``d`` as :meth:`Diagnostics.as_dict` gives them)."""
    sim.peaks.update(sim)  # the final state's temperature
    sim.peaks.T = probe_temperature_peak(sim, d, sim.peaks.T)
    out = {
        "axes": list(axis_names(sim.grid.geometry, sim.grid.ndim)),
        "steps": sim.n, "rejected": int(d["rejected"]), "wall": float(sim.wall), "time": float(sim.t), "t_end": float(sim.t_end),
        "on_anomaly": sim.scene.run.on_anomaly,
        "conservation": conservation(sim, d),
        "peaks": sim.peaks.as_dict(),
    }
    for key, part in (("anomalies", anomalies(d)), ("spall", spall(sim, d)), ("yield", yields(sim, d)), ("probes", probe_peaks(sim, d))):
        if part:
            out[key] = part
    if "converted" in d:
        out["converted"] = float(np.sum(d["converted"]))  # by all phase transitions [kg]
        out["reverted"] = float(np.sum(d["reverted"]))  # back to the parents [kg]
    return out


def unit_of(keys: tuple) -> str:
    """The unit of the summary entry at ``keys`` (its path of nested names): a peak's ``value``
    by its quantity (Pa, K), an ``outflow_abs`` by its total, others by :data:`UNITS`."""
    name, parent = keys[-1], keys[-2] if len(keys) > 1 else ""
    if name == "value":
        return {"p": "Pa", "T": "K", "T_min": "K"}[parent]
    if name == "outflow_abs":
        return TOTAL_UNITS[parent.partition("_")[0]]
    return UNITS[name]


def si(value: float, unit: str) -> str:
    """``value`` with an SI prefix: si(3.2e10, "Pa") -> "32 GPa"."""
    if value == 0.0 or not math.isfinite(value):
        return f"{value:g} {unit}"
    exp = min(max(int(math.floor(math.log10(abs(value)) / 3)), -4), 4)
    return f"{value / 10 ** (3 * exp):.4g} {'pnum kMGT'[exp + 4].strip()}{unit}"


#: the summary's peak lines: (key in ``summary["peaks"]``, label, format of the value)
PEAK_LINES = (
    ("p", "peak p", lambda v: si(v, "Pa")),
    ("T", "peak T", lambda v: f"{v:.5g} K"),
    ("T_min", "lowest T", lambda v: f"{v:.5g} K" + (" (below 0 K: no admissible thermal state)" if v < 0.0 else "")),
)


def lines(summary: dict) -> list[str]:
    """The summary as the lines ``shockmix run`` prints."""
    s = summary
    out = [f"t = {s['time']:.6g} s after {s['steps']} steps ({s['rejected']} rejected) in {s['wall']:.2f} s"]
    if s["conservation"]:
        worst = max(c["residual"] for c in s["conservation"].values())
        out.append(f"conservation residual {worst:.1e} (largest relative of {', '.join(s['conservation'])}, boundary outflow accounted for)")
        parts = [f"{name} {c['outflow_abs']:.4g} {TOTAL_UNITS[name.partition('_')[0]]} ({c['outflow'] * 100:.3g} %)" for name, c in s["conservation"].items()]
        out.append("boundary outflow (net, out of the domain): " + ", ".join(parts))
    for name, label, show in PEAK_LINES:
        peak = s["peaks"].get(name)
        if peak:
            where = ", ".join(f"{a} = {x:.4g} m" for a, x in zip(s["axes"], peak["position"]))
            out.append(f"{label} {show(peak['value'])} at t = {si(peak['at_time'], 's')}, {where}")
    if s.get("anomalies"):
        counted = {name: entry["count"] for name, entry in s["anomalies"].items()}
        found = ", ".join(f"{name.replace('_', ' ')} {n}" for name, n in counted.items() if n)
        out.append(f"anomalies (cell-steps, run.on_anomaly: {s['on_anomaly']}): {found or f'none of {len(counted)} kinds'}")
    if s.get("spall"):
        v = s["spall"]
        out.append(
            f"spall (cell-steps): void opened {v['opened']}, closed {v['closed']}; at most {v['cells']} cells voided, "
            f"void fraction <= {v['fraction']:.3g}; gas traces held out of tension {v['gas_held']}"
        )
    for name, entry in s.get("yield", {}).items():
        out.append(f"yield {name}: {entry['yield'] * 100:.2f} % ({entry['product_mass']:.4g} kg of product)")
    if "converted" in s:
        out.append(f"mass converted by the phase transitions: {s['converted']:.4g} kg" + (f", back-converted {s['reverted']:.4g} kg" if s.get("reverted") else ""))
    for name, entry in s.get("probes", {}).items():
        parts = [f"p max {si(entry['p_max'], 'Pa')} at {si(entry['t_p_max'], 's')}"] if "p_max" in entry else []
        parts += [f"T max {entry['T_max']:.5g} K at {si(entry['t_T_max'], 's')}"] if "T_max" in entry else []
        out.append(f"probe {name}: " + ", ".join(parts))
    return out
