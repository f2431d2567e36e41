"""Throughput: cell-updates per second of the split step, against a memory roofline.

For 1D, 2D and 3D periodic boxes holding a smooth density / pressure / velocity
perturbation, ``cells x steps / wall time`` of ``Simulation.step()`` after a warm-up
(set-up and compilation excluded), at 1 and 2 numba threads, the thread counts
interleaved repeat by repeat so that both see the same machine load. Beside it, in the
same run: the STREAM triad ``a[:] = b + s*c`` (numba ``prange``, ~200 MB of arrays,
3 x 8 bytes per element), a model of the bytes the step's kernels move per cell-update
(:func:`traffic_model`), the fraction of the triad roofline that gives, and a per-stage
profile of the step.

    python -m benchmarks.throughput [--quick]
"""

from __future__ import annotations

import math
import time
from collections import defaultdict

import numpy as np
from numba import njit, prange

import shockmix
from shockmix.simulation import Simulation

from .common import (
    QUIET,
    LoadMeter,
    begin,
    markdown_table,
    median,
    met,
    parse_args,
    quiet_repeats,
    set_threads,
    spread,
    thread_counts,
    wall,
    write_report,
)

NAME, TITLE = "throughput", "Throughput"

#: (label, cells, steps per repeat) of the full and the --quick run
PROBLEMS = {
    False: (("1D", [1_000_000], 8), ("2D", [1024, 1024], 6), ("3D", [128, 128, 128], 4)),
    True: (("1D", [100_000], 10), ("2D", [256, 256], 10), ("3D", [48, 48, 48], 10)),
}
REPEATS = {False: 5, True: 3}
WARMUP_STEPS = 3
TRIAD_BYTES = 200e6
TRIAD_REPEATS = 10

#: (description, problem, threads, minimum M cell-updates/s); and the 3D 2-thread speed-up
RATE_TARGETS = (("1D, 1 thread", "1D", 1, 60.0), ("3D, 2 threads", "3D", 2, 40.0))
SPEEDUP_TARGET = ("3D", 1.7)


# ------------------------------------------------------------------- problem
def periodic_scene(cells: list[int]) -> dict:
    """A periodic unit box of ideal gas; :func:`perturb` paints the smooth initial state."""
    nd = len(cells)
    return {
        "grid": {"geometry": "cartesian", "cells": list(cells), "lower": [0.0] * nd, "upper": [1.0] * nd},
        "materials": {"gas": {"eos": "ideal_gas", "gamma": 1.4}},
        "initial": [{"material": "gas", "rho": 1.0, "velocity": [0.0] * nd, "p": 1.0}],
        "boundaries": {axis: ["periodic", "periodic"] for axis in "xyz"[:nd]},
        "run": {"t_end": 1.0e9, "cfl": 0.4},
    }


def perturb(sim: Simulation) -> None:
    """Load a smooth periodic state: rho, p = 1 +- 0.2 sin/cos of the summed phase, and a
    0.1 velocity wave per axis, so that every face flux and donor choice is non-trivial."""
    grid = sim.grid
    x = [np.broadcast_to(m, grid.cells3) for m in grid.mesh()]
    phase = sum(2.0 * math.pi * xd for xd in x)
    rho = 1.0 + 0.2 * np.sin(phase)
    p = 1.0 + 0.2 * np.cos(phase)
    W = np.stack([0.1 * np.sin(2.0 * math.pi * xd + d) for d, xd in enumerate(x)])
    E = sim.eos.internal_energy(rho, p) + 0.5 * np.sum(W * W, axis=0)
    sim.restore(rho, W, E, 0.0, 0)


def make_simulation(cells: list[int]) -> Simulation:
    sim = Simulation(shockmix.load_scene(periodic_scene(cells)))
    perturb(sim)
    return sim


# ------------------------------------------------------------------- triad
@njit(parallel=True, nogil=True, cache=True)
def _triad(a, b, c, s):
    for i in prange(a.size):
        a[i] = b[i] + s * c[i]


def triad_bandwidth(threads: list[int], repeats: int = TRIAD_REPEATS) -> tuple[dict[int, list[float]], float]:
    """STREAM triad bandwidth [GB/s] per thread count, ``3 x 8`` bytes per element, and
    the cores other processes used meanwhile."""
    n = int(TRIAD_BYTES / 24)
    a, b, c = np.zeros(n), np.random.default_rng(0).random(n), np.random.default_rng(1).random(n)
    _triad(a, b, c, 3.0)
    rates = defaultdict(list)
    meter = LoadMeter()
    for _ in range(repeats):
        for t in threads:
            set_threads(t)
            rates[t].append(24.0 * n / wall(lambda: _triad(a, b, c, 3.0)) / 1e9)
    return rates, meter.others()


# ------------------------------------------------------------------- traffic model
MODEL_NOTE = """\
Reads + writes of each kernel called per step (core/simulation.py `step`, core/stages.py),
each 8-byte value counted once as the triad counts its bytes (no write-allocate). Each array
is assumed streamed once per kernel (neighbour values from cache). Counted: the 1D metric
arrays (`volume[i]`, `area0[i]` hold one value per cell only in 1D); the face fluxes `dM`
(padded by one face per axis, so a size-2 extent on every inactive axis: where that puts
used values s > 8 bytes apart along the inner loop, its traffic is scaled by s/8, as read
from the allocated array's strides); the ghost cells the internal-energy and EOS kernels
sweep; ghost fills at cache-line (64 B) granularity along the contiguous axis. Not
counted: per-row scratch. Artificial viscosity (off here) would add the sound speed to
the Euler stage's reads."""


def traffic_model(sim: Simulation) -> list[tuple[str, float]]:
    """Bytes moved per cell-update by each kernel of one step (see :data:`MODEL_NOTE`)."""
    grid, nd = sim.grid, sim.grid.ndim
    n = float(np.prod(grid.cells3))
    padded = float(np.prod(grid.shape)) / n
    metric = 1.0 if nd == 1 else 0.0
    if sim.fused is not None:  # the 1D fused step (order 1): two sweeps and the EOS
        viscous = 1.0 if np.any(sim.viscosity > 0.0) else 0.0
        fields = [
            ("max_signal_rate (CFL): W, c", 2, 0),
            ("fused step, Euler sweep: rho, W, E, p (+c, viscosity), volume, area -> Wb, Eb", 6 + viscous, 2),
            ("fused step, Lagrange and final sweep: rho, Wb, Eb, volume, area -> rho, W, E, e (+ totals)", 5, 4),
            ("fused step, EOS state_kernel (padded): rho, e -> p, c", 2 * padded, 2 * padded),
        ]
        return [(name, 8.0 * (r + w)) for name, r, w in fields]
    dm = _dm_spread(sim)
    viscous = 1.0 if np.any(sim.viscosity > 0.0) else 0.0
    fill = _ghost_fill_bytes(sim) / n  # per array, bytes per cell
    arrays = nd + 2  # rho, W (nd components), E
    fields = [  # (kernel, 8-byte values per cell read, written)
        ("max_signal_rate (CFL): W, c", nd + 1, 0),
        ("euler_stage: rho, W, E, p (+c, viscosity) -> Wb, Eb", 3 + nd + viscous + 2 * metric, nd + 1),
        ("lagrange_stage: per axis Wb_d, rho -> dM_d", 2 * nd + metric, nd * dm),
        ("final_stage: rho, Wb, Eb, dM -> rho, W, E", 2 + nd + nd * dm + metric, 2 + nd),
        ("internal_energy (padded): W, E -> e", (nd + 1) * padded, padded),
        ("EOS state_kernel (padded): rho, e -> p, c", 2 * padded, 2 * padded),
        ("totals (diagnostics): rho, W, E", nd + 2 + metric, 0),
    ]
    rows = [(name, 8.0 * (r + w)) for name, r, w in fields]
    rows.insert(2, ("fill_ghosts of rho, Wb, Eb (after euler)", arrays * fill))
    rows.insert(5, ("fill_ghosts of rho, W, E (boundary stage)", arrays * fill))
    return rows


def _contiguous_axis(sim: Simulation) -> int:
    """The active axis along which the cell arrays are contiguous (the kernels' inner loop)."""
    strides = sim.state.rho.strides
    return min((d for d in range(3) if sim.grid.ghosts[d] > 0), key=lambda d: strides[d])


def _dm_spread(sim: Simulation) -> float:
    """Cache-line bytes per useful byte of ``dM`` along the inner loop: its stride there
    over 8 bytes, at most 8 (a whole line per value)."""
    dM, shape = sim.dM, tuple(s + 1 for s in sim.grid.shape)
    spatial = next(o for o in range(dM.ndim - 2) if tuple(dM.shape[o : o + 3]) == shape)
    return min(dM.strides[spatial + _contiguous_axis(sim)] / 8.0, 8.0)


def _ghost_fill_bytes(sim: Simulation) -> float:
    """Bytes one ``fill_ghosts`` call moves: planes of ghosts across the outer axes, and
    one cache line read and one written per row and side along the contiguous axis."""
    shape, g, inner = sim.grid.shape, sim.grid.ghosts, _contiguous_axis(sim)
    total = 0.0
    for d in range(3):
        if g[d] == 0:
            continue
        plane = np.prod(shape) / shape[d]
        total += plane * 2 * (64 * 2 if d == inner else g[d] * 8 * 2)
    return total


# ------------------------------------------------------------------- measurement
def time_steps(sim: Simulation, steps: int) -> float:
    """Wall time [s] of ``steps`` calls of ``sim.step()``."""
    start = time.perf_counter()
    for _ in range(steps):
        sim.step()
    return time.perf_counter() - start


class _TimedStage:
    """A stage that logs the wall time of each ``run``."""

    def __init__(self, stage, log):
        self.stage, self.log = stage, log
        self.name, self.summary = stage.name, getattr(stage, "summary", "")

    def run(self, sim, dt):
        start = time.perf_counter()
        self.stage.run(sim, dt)
        self.log[f"stage {self.name}"].append(time.perf_counter() - start)


def profile_steps(sim: Simulation, steps: int) -> dict[str, float]:
    """Median wall time [s] per step of each stage, the CFL reduction and the totals,
    from ``steps`` real ``sim.step()`` calls (wrapped, not re-implemented)."""
    log = defaultdict(list)

    def timed(name, fn):
        def call(*args):
            start = time.perf_counter()
            out = fn(*args)
            log[name].append(time.perf_counter() - start)
            return out

        return call

    stages = sim.stages
    sim.stages = tuple(_TimedStage(stage, log) for stage in stages)
    sim.stable_dt = timed("max_signal_rate (CFL)", sim.stable_dt)
    sim.totals = timed("totals (diagnostics)", sim.totals)
    if sim.fused is not None:  # 1D: every stage, the EOS and the totals in one call
        sim.fused.advance = timed("fused step (every stage, EOS, totals)", sim.fused.advance)
    try:
        whole = [wall(sim.step) for _ in range(steps)]
    finally:
        sim.stages = stages
        del sim.stable_dt, sim.totals
        if sim.fused is not None:
            del sim.fused.advance
    parts = {name: median(times) for name, times in log.items()}
    parts["rest (scheduler, Python)"] = max(median(whole) - sum(parts.values()), 0.0)
    parts["whole step"] = median(whole)
    return parts


def measure(label, cells, steps, repeats, threads):
    """Rates [M cell-updates/s] per thread count (interleaved repeats), per-stage
    profiles per thread count, and the traffic model of one problem."""
    sim = make_simulation(cells)
    n = int(np.prod(cells))
    for t in threads:
        set_threads(t)
        time_steps(sim, WARMUP_STEPS)
    meter = LoadMeter()

    def one_repeat():
        """Each thread count once, side by side: ({threads: seconds}, worst other load)."""
        walls, loads = {}, []
        for t in threads:
            set_threads(t)
            meter.reset()
            walls[t] = time_steps(sim, steps)
            loads.append(meter.others())
        return walls, max(loads)

    used, loads, calls = quiet_repeats(one_repeat, repeats)
    times = {t: [w[t] for w in used] for t in threads}
    profiles = {}
    for t in threads:
        set_threads(t)
        profiles[t] = profile_steps(sim, steps)
    rates = {t: [n * steps / s / 1e6 for s in ts] for t, ts in times.items()}
    speedup = median(a / b for a, b in zip(times[threads[0]], times[threads[-1]])) if len(threads) > 1 else math.nan
    return {"label": label, "cells": cells, "steps": steps, "rates": rates, "speedup": speedup, "calls": calls, "loads": loads,
            "profiles": profiles, "traffic": traffic_model(sim), "n": n}


# ------------------------------------------------------------------- report
def report(results, triad_run, threads, quick) -> str:
    triad, triad_others = triad_run
    bw = {t: median(v) for t, v in triad.items()}
    out = ["## Cell-updates per second", ""]
    rows = []
    for r in results:
        bpc = sum(b for _, b in r["traffic"])
        for t in threads:
            rate = median(r["rates"][t])
            achieved = rate * 1e6 * bpc / 1e9
            rows.append((r["label"], "x".join(map(str, r["cells"])), t, f"{r['steps']} x {len(r['rates'][t])} of {r['calls']}", f"{rate:.2f}",
                         spread(r["rates"][t]), f"{bpc:.0f}", f"{achieved:.2f}", f"{bw[t]:.1f}", f"{bw[t] * 1e3 / bpc:.1f}",
                         f"{100 * achieved / bw[t]:.1f} %", f"{max(r['loads']):.2f}"))
    out += [markdown_table(["problem", "cells", "threads", "steps x repeats used of run", "M cell-updates/s (median)", "spread",
                            "model bytes/cell-update", "effective GB/s", "triad GB/s", "roofline bound M/s", "of roofline",
                            "other load, max of used [cores]"], rows), ""]
    out += ["*roofline bound*: triad bandwidth / modelled bytes per cell-update, the rate of a step whose",
            "kernels all ran at triad bandwidth; *of roofline*: the measured rate's share of it.",
            "*other load*: CPU that other processes (and hypervisor steal) took during a repeat; with 2 cores, near 1",
            "means a 2-thread run shared a core with other work, which ruins its figure. Repeats (both thread counts",
            f"side by side) are run until enough of them saw less than {QUIET} cores of other load (at most 2x as many)",
            "and only those are used (*steps x repeats used of run*); if too few were quiet, all are used.", ""]
    out += ["Two-thread speed-up (median of the per-repeat time ratios, thread counts interleaved):", ""]
    out += [markdown_table(["problem", "speed-up 2 vs 1 thread"], [(r["label"], f"{r['speedup']:.2f}x") for r in results]), ""]

    by_label = {r["label"]: r for r in results}
    target_rows = []
    for what, label, t, goal in RATE_TARGETS:
        if label in by_label and t in threads:
            r = by_label[label]
            value, bound = median(r["rates"][t]), bw[t] * 1e3 / sum(b for _, b in r["traffic"])
            target_rows.append((f"{what}: >= {goal:g} M cell-updates/s", f"{value:.2f}", f"{bound:.1f}", met(value, goal)))
    label, goal = SPEEDUP_TARGET
    if label in by_label and len(threads) > 1:
        value = by_label[label]["speedup"]
        bound = bw[threads[-1]] / bw[threads[0]]
        target_rows.append((f"{label} two-thread speed-up >= {goal}x", f"{value:.2f}x", f"{bound:.2f}x", met(value, goal)))
    out += ["## Targets", "", markdown_table(["target", "measured", "limit if memory-bound", "status"], target_rows), ""]
    out += ["The limit of a rate is its roofline bound above (the step as it is, every kernel at triad bandwidth);",
            "that of the speed-up is the triad's own 2-thread speed-up (a compute-bound step can scale further).", ""]
    if quick:
        out += ["(Targets refer to the full problem sizes; a `--quick` run checks nothing.)", ""]

    out += ["## STREAM triad", "", "`a[:] = b + s*c`, numba `prange`, float64 arrays of "
            f"{TRIAD_BYTES / 1e6:.0f} MB in all, 24 bytes per element, {TRIAD_REPEATS} repeats interleaved over thread counts.", ""]
    out += [markdown_table(["threads", "GB/s (median)", "spread"], [(t, f"{bw[t]:.1f}", spread(triad[t])) for t in threads]), ""]
    out += [f"Measured before and after the problems; other load up to {triad_others:.2f} cores meanwhile.", ""]
    out += ["Where the last-level cache (machine table) holds 200 MB, this is that cache's bandwidth, not DRAM's;",
            "the simulation's arrays (about 20 float64 fields per cell, 0.2-0.4 GB here) are of the same size.", ""]

    out += ["## Bytes per cell-update (model)", "", MODEL_NOTE, ""]
    names = list(dict.fromkeys(name for r in results for name, _ in r["traffic"]))  # 1D's fused step has kernels of its own
    rows = [(name, *(f"{dict(r['traffic'])[name]:.1f}" if name in dict(r["traffic"]) else "-" for r in results)) for name in names]
    rows.append(("**total**", *(f"**{sum(b for _, b in r['traffic']):.0f}**" for r in results)))
    out += [markdown_table(["kernel", *(r["label"] for r in results)], rows), ""]

    out += ["## Where a step's time goes", "", "Median wall time per step [ms] of each part (share of the whole step),",
            "from real `Simulation.step()` calls with the stages, `stable_dt`, `totals` and (1D) the fused step wrapped in timers.", ""]
    cols = [(r, t) for r in results for t in threads]
    parts = list(dict.fromkeys(part for r, t in cols for part in r["profiles"][t]))
    rows = []
    for part in parts:
        row = [part]
        for r, t in cols:
            prof = r["profiles"][t]
            row.append(f"{1e3 * prof[part]:.2f} ({100 * prof[part] / prof['whole step']:.0f} %)" if part in prof else "-")
        rows.append(row)
    out += [markdown_table(["part", *(f"{r['label']} {t}T" for r, t in cols)], rows), ""]
    top = {}
    for r, t in cols:
        prof = {k: v for k, v in r["profiles"][t].items() if k != "whole step"}
        name = max(prof, key=prof.get)
        top[f"{r['label']} {t}T"] = f"{name} ({100 * prof[name] / r['profiles'][t]['whole step']:.0f} %)"
    out += ["Largest part: " + "; ".join(f"{k}: {v}" for k, v in top.items()) + ".", ""]
    return "\n".join(out)


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    machine = begin(args.quick)
    threads = thread_counts()
    triad, triad_others = triad_bandwidth(threads)
    results = []
    for label, cells, steps in PROBLEMS[args.quick]:
        print(f"throughput: {label} {cells} ...", flush=True)
        results.append(measure(label, cells, steps, REPEATS[args.quick], threads))
        print("  " + ", ".join(f"{t}T {median(v):.2f} M/s" for t, v in results[-1]["rates"].items()), flush=True)
    triad_after, others_after = triad_bandwidth(threads)  # bracket the run: the machine's load drifts
    for t in threads:
        triad[t] += triad_after[t]
    triad_others = max(triad_others, others_after)
    path = write_report(args.out, NAME, TITLE, report(results, (triad, triad_others), threads, args.quick), machine, args.quick)
    set_threads(threads[-1])
    best = {r["label"]: max(median(v) for v in r["rates"].values()) for r in results}
    return f"{path}: " + ", ".join(f"{k} {v:.1f}" for k, v in best.items()) + " M cell-updates/s (best thread count)"


if __name__ == "__main__":
    print(main())
