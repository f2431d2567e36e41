"""Convergence of the flagships with resolution: `dupont-cylinder` (1D) at 300, 600, 1200, 2400
and 4800 cells to 10 us, `dupont-cylinder-2d` at 0.5, 0.25 and 0.125 mm cells to 12 us. Per run:
the shock's arrival and first peak pressure at the mid-radius probe, the peak temperature of
the carbon, the diamond yield against time; per figure the observed order of convergence and
the coarsest resolution converged to 2 %.

    python -m benchmarks.convergence [--quick] [--only 1d|2d] [--resolutions K]

``--quick``: 1D at 300-1200 cells, 2D at 0.5 and 0.25 mm to 7 us; ``--resolutions K``: the K
coarsest of each study. The report is rewritten after every run, so a study cut short keeps
the runs it finished.
"""

from __future__ import annotations

import copy
import json
import math
import time

import numpy as np

import shockmix
from shockmix.signals import stop_between_steps

from .common import LoadMeter, begin, markdown_table, parse_args, write_report

NAME, TITLE = "convergence", "Convergence of the flagships with resolution"
#: the shock has arrived at a probe when its pressure first exceeds this [Pa]
ARRIVAL = 1.0e9
#: a peak is the first maximum after which the pressure falls below this share of it
PEAK_DROP = 0.8
#: the carbon's temperature is sampled every this many steps (and at the end)
T_EVERY = 5
#: a long run prints its progress every this many steps
PROGRESS_EVERY = 500
#: a figure is converged at a resolution when the next finer one changes it by at most this
TOLERANCE = 0.02
#: yields are reported at these times [s]
YIELD_TIMES = (2e-6, 4e-6, 6e-6, 8e-6, 10e-6, 12e-6)
#: (scene, grid.cells per resolution, cell size per resolution [m], t_end [s], t_end with --quick [s])
STUDIES = {
    "1d": ("dupont-cylinder", [[300], [600], [1200], [2400], [4800]], [1e-4, 5e-5, 2.5e-5, 1.25e-5, 6.25e-6], 1.0e-5, 1.0e-5),
    "2d": ("dupont-cylinder-2d", [[60, 120], [120, 240], [240, 480]], [5e-4, 2.5e-4, 1.25e-4], 1.2e-5, 7.0e-6),
}
QUICK_RUNS = {"1d": 3, "2d": 2}


def phase_temperatures(eos, rho, e, hist) -> np.ndarray:
    """T [K] of particle phase states (rho, e); an EOS with a history (``p_alpha``) at each
    particle's history value ``hist``."""
    column = type(eos).history_column if type(eos).history_point is not None else -1
    if column < 0:
        return eos.temperature(rho, e)
    T = np.empty_like(rho)
    at = copy.copy(eos)
    for h in np.unique(hist):
        pick = hist == h
        at.params = eos.params.copy()
        at.params[column] = h
        T[pick] = at.temperature(rho[pick], e[pick])
    return T


def carbon_temperature(sim) -> tuple[float, int]:
    """(hottest carbon [K], number of phase states without a temperature): the largest
    temperature over the inclusion particles' phases that hold mass (the parent where its
    share is positive, the product where it is); a state outside its EOS's temperature range
    (NaN) is counted, not compared."""
    inc = sim.inclusions
    P, eos = inc.particles, sim.mixture.eos
    hottest, undefined = -math.inf, 0
    for phase, held in ((0, P.frac < 1.0), (1, P.frac > 0.0)):
        slots = P.mat if phase == 0 else P.prod
        for slot in np.unique(slots[P.alive & held & (slots >= 0)]):
            pick = P.alive & held & (slots == slot)
            T = phase_temperatures(eos[slot], 1.0 / P.v[pick, phase], P.en[pick, phase], P.hist[pick])
            finite = np.isfinite(T)
            undefined += int(T.size - np.count_nonzero(finite))
            if finite.any():
                hottest = max(hottest, float(np.max(T[finite])))
    return hottest, undefined


def arrival_and_peak(t: np.ndarray, p: np.ndarray) -> tuple[float, float]:
    """(arrival time [s], first peak pressure [Pa]) of a probe's pressure history."""
    above = np.flatnonzero(p >= ARRIVAL)
    if not above.size:
        return math.nan, math.nan
    first, peak = above[0], -math.inf
    for k in range(first, p.size):
        peak = max(peak, p[k])
        if p[k] < PEAK_DROP * peak:
            break
    return float(t[first]), float(peak)


def run(scene_name: str, cells: list[int], t_end: float) -> dict:
    """One run of ``scene_name`` on ``cells`` to ``t_end``: the figures, timings and drifts."""
    scene = shockmix.load_scene(scene_name, [f"grid.cells={json.dumps(cells)}", f"run.t_end={t_end}", "output.times=[]"])
    sim = shockmix.Simulation(scene)
    hottest = list(carbon_temperature(sim))

    def sample(s):
        T, undefined = carbon_temperature(s)
        hottest[0], hottest[1] = max(hottest[0], T), max(hottest[1], undefined)

    def observe(s):
        if s.n % T_EVERY == 0:
            sample(s)
        if s.n % PROGRESS_EVERY == 0:
            print(f"  step {s.n}, t = {s.t * 1e6:.4g} us, {time.perf_counter() - start:.0f} s", flush=True)
        request.check()

    meter, cpu, start, stop = LoadMeter(), time.process_time(), time.perf_counter(), None
    with stop_between_steps() as request:  # SIGINT/SIGTERM: the figures of the run so far
        try:
            result = sim.run(observe)
        except shockmix.NumericalFailure as exc:
            stop, result = str(exc), sim.result()
        except KeyboardInterrupt as exc:
            stop, result = f"interrupted by {exc} at t = {sim.t * 1e6:.4g} us", sim.result()
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    sample(sim)
    d = result.diagnostics
    t = d["time"]
    k = [probe.name for probe in scene.output.probes].index("mid-radius")
    arrival, peak = arrival_and_peak(t, d["probes"][:, k, 0])
    names = list(d["materials"])
    mass = d["constituent_mass"]
    parent, product = names.index("graphite"), names.index("diamond")
    total = mass[:, parent] + mass[:, product]
    yields = {f"{tt * 1e6:.0f}": float(np.interp(tt, t, mass[:, product] / total)) for tt in YIELD_TIMES if tt <= t[-1] * (1 + 1e-9)}
    drift = max(abs(d["mass"][-1] - d["mass"][0] + d["boundary_flux"][-1, 0]) / d["mass"][0],
                abs(d["energy"][-1] - d["energy"][0] + d["boundary_flux"][-1, -1]) / d["energy"][0])
    return {
        "cells": cells, "t": float(sim.t), "steps": int(sim.n), "stop": stop, "wall": wall, "cpu": cpu, "others": meter.others(),
        "arrival": arrival, "peak": peak, "T_carbon": hottest[0], "T_undefined": hottest[1], "yield": yields, "drift": float(drift),
    }


def observed_orders(values: list[float]) -> list[str]:
    """Observed order log2(|F_2h - F_4h| / |F_h - F_2h|) at each resolution from the third on."""
    out = ["", ""]
    for a, b, c in zip(values, values[1:], values[2:]):
        coarse, fine = abs(b - a), abs(c - b)
        out.append(f"{math.log2(coarse / fine):.2f}" if coarse > 0 and fine > 0 else "n/a")
    return out[: len(values)]


def converged_at(values: list[float], labels: list[str]) -> str:
    """The coarsest resolution whose figure the next finer one changes by at most :data:`TOLERANCE`."""
    for label, a, b in zip(labels, values, values[1:]):
        if math.isfinite(a) and math.isfinite(b) and abs(a - b) <= TOLERANCE * abs(b):
            return label
    return "not yet"


#: how the report's columns are measured
REPORT_NOTES = (
    f"Arrival: the first pressure above {ARRIVAL / 1e9:g} GPa at the mid-radius probe; first peak: its first maximum after which the",
    f"pressure falls below {PEAK_DROP:g} of it; carbon T: the hottest inclusion phase holding mass, sampled every {T_EVERY} steps;",
    "carbon states without T: the most phase states at one sample outside their EOS's temperature range (not compared).",
    "Drift: the largest of the relative mass and energy residuals at the end, the boundary outflow accounted for. Wall and CPU",
    "time of the stepping on one process (a process's first run includes compiling the step's kernels); other load: mean",
    "load of other processes [cores].",
)
FIGURES = (("arrival", "arrival at mid-radius [us]", 1e6), ("peak", "first peak p at mid-radius [GPa]", 1e-9), ("T_carbon", "peak carbon T [K]", 1.0))


def study_section(key: str, runs: list[dict], sizes: list[float]) -> list[str]:
    labels = [f"{h * 1e6:.4g} um" for h in sizes[: len(runs)]]
    rows = []
    for label, r in zip(labels, runs):
        rows.append([label, "x".join(map(str, r["cells"])), f"{r['t'] * 1e6:.3g}", r["steps"], "finished" if r["stop"] is None else f"**stopped**: {r['stop']}",
                     f"{r['wall']:.0f}", f"{r['cpu']:.0f}", f"{r['others']:.1f}", f"{r['drift']:.1e}", r.get("T_undefined", "")]
                    + [f"{r[name] * scale:.5g}" for name, _, scale in FIGURES])
    out = [f"### {STUDIES[key][0]}", "", markdown_table(
        ["cell", "cells", "t [us]", "steps", "end", "wall [s]", "CPU [s]", "other load", "drift", "carbon states without T (most at once)"] + [title for _, title, _ in FIGURES], rows), ""]
    order_rows = []
    for name, title, scale in FIGURES:
        values = [r[name] * scale for r in runs]
        order_rows.append([title, *observed_orders(values), converged_at(values, labels)])
    out += ["Observed orders (from the third resolution on) and the coarsest resolution converged to 2 %:", "",
            markdown_table(["figure", *labels, "converged to 2 % at"], order_rows), ""]
    times = sorted({tt for r in runs for tt in r["yield"]}, key=float)
    yield_rows = [[label, *(f"{r['yield'][tt] * 100:.2f}" if tt in r["yield"] else "" for tt in times)] for label, r in zip(labels, runs)]
    yields_at = {tt: [r["yield"].get(tt, math.nan) for r in runs] for tt in times}
    yield_rows.append(["converged to 2 % at", *(converged_at(yields_at[tt], labels) for tt in times)])
    out += ["Diamond yield [%] (diamond mass over graphite + diamond) against time [us]:", "", markdown_table(["cell", *times], yield_rows), ""]
    return out


def main(argv=None) -> str:
    import argparse

    extra = argparse.ArgumentParser(add_help=False)
    extra.add_argument("--only", choices=sorted(STUDIES))
    extra.add_argument("--resolutions", type=int, default=None)
    known, rest = extra.parse_known_args(argv)
    args = parse_args(__doc__.splitlines()[0], rest)
    machine = begin(args.quick)
    body = [__doc__.split("\n\n")[0].strip(), "", *REPORT_NOTES, ""]
    done, summary = [], []
    for key in ([known.only] if known.only else list(STUDIES)):
        name, grids, sizes, t_end, t_quick = STUDIES[key]
        grids = grids[: QUICK_RUNS[key]] if args.quick else grids[: known.resolutions]
        runs = []
        for cells in grids:
            print(f"convergence: {name} on {cells} to {(t_quick if args.quick else t_end) * 1e6:.3g} us ...", flush=True)
            runs.append(run(name, cells, t_quick if args.quick else t_end))
            print(f"  {runs[-1]['steps']} steps, {runs[-1]['wall']:.0f} s, stop: {runs[-1]['stop']}", flush=True)
            path = write_report(args.out, NAME if not known.only else f"{NAME}-{known.only}", TITLE,
                                "\n".join(body + done + study_section(key, runs, sizes)), machine, args.quick)
        done += study_section(key, runs, sizes)
        summary.append(f"{name}: {len(runs)} resolutions, finest {runs[-1]['wall']:.0f} s")
    return f"{path}: " + "; ".join(summary)


if __name__ == "__main__":
    print(main())
