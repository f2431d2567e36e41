"""Work-precision: shockmix (order 1 and 2) against pyro2 and PyClaw, where installed:
wall time of the stepping loop against the L1 error of density, on Sod's shock tube
(the built-in ``sod`` scene, N = 100 ... 3200 cells) and on the 2D Sedov blast (the
``sedov-2d`` scene, N x N = 50^2 ... 200^2 cells; shockmix and pyro2, PyClaw's 2D
Euler solvers are not set up here).

The references are cell averages of the exact solutions (:mod:`shockmix.exact`): the
Riemann solution for Sod, the Sedov-Taylor similarity solution for the blast. The wall
time to reach a given L1 is interpolated (or, outside the measured range, extrapolated)
log-log; the ratios of those times compare the codes at equal accuracy.

The peers (``pip install -e ".[bench]"``, see docs/benchmarks/README.md) run when they
import; the report names the missing ones. Nothing is installed from here.

    python -m benchmarks.work_precision [--quick]
"""

from __future__ import annotations

import math
import time

import numpy as np

from shockmix.errors import NumericalFailure
from shockmix.exact import ExactRiemannSolver, RiemannState, cell_averaged, sedov_profile

from . import peers
from .common import LoadMeter, begin, markdown_table, median, parse_args, set_threads, spread, write_report

NAME, TITLE = "work_precision", "Work-precision (Sod, Sedov): shockmix, pyro2, PyClaw"
SOD_SIZES = {False: (100, 200, 400, 800, 1600, 3200), True: (100, 200, 400)}
SEDOV_SIZES = {False: (50, 100, 200), True: (50, 100)}
REPEATS = {False: 3, True: 1}
#: a run longer than this [s] is not repeated (pyro2 takes minutes on the largest grids)
REPEAT_BELOW = 10.0
#: short runs are repeated up to MOST_REPEATS x the repeats while their total stays below
#: SHORT [s]: a load spike on a shared machine skews a millisecond run most
MOST_REPEATS, SHORT = 3, 1.0
SOD_GOALS = (3e-3, 1e-3)
SEDOV_GOALS = (0.6, 0.5)
#: extrapolate a time-to-goal at most this factor in L1 beyond the measured range
EXTRAPOLATE = 2.0
#: every code on one thread (pyro2 and PyClaw are serial; 1D grids gain nothing from more)
THREADS = 1
#: sub-samples per cell and axis of the exact Sedov solution
SEDOV_SUBSAMPLES = 8
BASE = "shockmix order 2"


# ----------------------------------------------------------------- references
def sod_reference(problem: peers.Riemann1D):
    (rl, ul, pl), (rr, ur, pr) = problem.left, problem.right
    solver = ExactRiemannSolver(RiemannState(rl, ul, pl, problem.gamma), RiemannState(rr, ur, pr, problem.gamma))

    def rho(n):
        return cell_averaged(solver, problem.edges(n), problem.x0, problem.t_end)["rho"]

    return rho


def sedov_reference(problem: peers.Sedov2D):
    def rho(n, sub=SEDOV_SUBSAMPLES):
        dx = problem.dx(n)
        x = (problem.centers(n)[:, None] + dx * ((np.arange(sub) + 0.5) / sub - 0.5)).ravel()
        r = np.hypot(x[:, None], x[None, :])
        exact = sedov_profile(r, problem.energy, problem.rho0, problem.t_end, problem.gamma, 2)["rho"]
        return exact.reshape(n, sub, n, sub).mean(axis=(1, 3))

    return rho


# ------------------------------------------------------------------ analysis
def fit_order(ns, errors) -> float:
    """Observed order q in L1 ~ N^-q (least squares in log-log)."""
    return -float(np.polyfit(np.log(ns), np.log(errors), 1)[0])


def time_to_reach(goal, errors, times, tail: int = 3) -> tuple[float, str]:
    """Wall time at which L1 = ``goal``: piecewise log-log interpolation between the
    bracketing runs, else the log-log fit over the ``tail`` runs at that end of the range
    (the small grids are overhead-bound, so a fit over all runs would flatter the cost)."""
    le, lt = np.log(errors), np.log(times)
    for i in range(len(errors) - 1):
        lo, hi = sorted((le[i], le[i + 1]))
        if lo <= np.log(goal) <= hi and le[i] != le[i + 1]:
            return float(np.exp(np.interp(np.log(goal), le[i : i + 2][::-1], lt[i : i + 2][::-1]))), "interpolated"
    tail = min(tail, len(errors))
    end = slice(-tail, None) if goal < errors[-1] else slice(0, tail)
    slope, icpt = np.polyfit(le[end], lt[end], 1)
    nearest = errors[-1] if goal < errors[-1] else errors[0]
    if not slope < 0.0 or not 1.0 / EXTRAPOLATE <= goal / nearest <= EXTRAPOLATE:
        return math.nan, f"not reached (L1 {min(errors):.3g} ... {max(errors):.3g}, no monotone trend to extrapolate)"
    return float(np.exp(icpt + slope * np.log(goal))), f"**extrapolated** (fit of {tail} runs)"


# -------------------------------------------------------------------- runs
def series(codes, problem, sizes, reference, cell_area, repeats, method, log):
    """Measure every code on every size, the codes side by side at each N (so that
    changing load on a shared machine hits them alike): ``repeats`` runs per point
    (one where a run exceeds :data:`REPEAT_BELOW`), after a warm-up run of each code on
    the smallest grid (compilation, caches). A code that fails with its default settings
    in the warm-up runs its ``<method>_fallback`` where it has one, else drops out.
    Returns {label: [(n, steps, walls, L1)]}, {label: note}."""
    runs, notes = {}, {}
    for code in codes:
        run, label = getattr(code, method), code.label
        try:
            run(problem, sizes[0])
        except NumericalFailure as err:
            fallback = getattr(code, f"{method}_fallback", None)
            if fallback is None:
                notes[label] = f"{label} failed at N = {sizes[0]} ({err}); left out"
                continue
            what, suffix, run = fallback
            label = f"{code.label}, {suffix}"
            notes[label] = (f"{code.label} failed with its default settings at N = {sizes[0]} ({err}); "
                            f"ran with {what} instead")
            run(problem, sizes[0])
        runs[label] = run
    results = {label: [] for label in runs}
    for n in sizes:
        ref, area = reference(n), cell_area(n)
        for label, run in list(runs.items()):
            walls, result = [], None
            try:
                while (len(walls) < repeats and (not walls or walls[-1] < REPEAT_BELOW)
                       or len(walls) < MOST_REPEATS * repeats and sum(walls) < SHORT):
                    result = run(problem, n)
                    walls.append(result.wall)
            except NumericalFailure as err:
                notes[label] = (notes.get(label, "") + f" {label} failed at N = {n} ({err}); larger N left out").strip()
                del runs[label]
                continue
            err = float(np.sum(np.abs(result.rho - ref)) * area)
            results[label].append((n, result.steps, walls, err))
            log(f"{label}: N = {n}: {median(walls):.4g} s ({len(walls)} run(s)), {result.steps} steps, L1 = {err:.3e}")
    return {label: rows for label, rows in results.items() if rows}, notes


# ------------------------------------------------------------------ report
def result_table(results) -> str:
    rows = []
    for label, runs in results.items():
        for n, steps, walls, err in runs:
            t = median(walls)
            rows.append((label, n, steps, f"{t:.3g}", spread(walls) if len(walls) > 1 else "1 run",
                         f"{1e6 * t / steps:.0f}", f"{err:.3e}"))
    return markdown_table(["code", "N", "steps", "wall [s] (median)", "spread", "us/step", "L1(rho)"], rows)


def compact_table(results, sizes) -> str:
    """N down, codes across: wall [s] / L1."""
    labels = list(results)
    by = {label: {n: (median(w), e) for n, _, w, e in runs} for label, runs in results.items()}
    rows = []
    for n in sizes:
        row = [n]
        for label in labels:
            t, e = by[label].get(n, (None, None))
            row.append("-" if t is None else f"{t:.3g} s / {e:.2e}")
        rows.append(row)
    return markdown_table(["N", *(f"{label}: wall / L1" for label in labels)], rows)


def reach_tables(results, goals) -> tuple[str, str, dict]:
    """Time to each goal per code, and the ratios of shockmix order 2 (each variant) to each other code."""
    reach = {}
    for label, runs in results.items():
        errors = [r[3] for r in runs]
        times = [median(r[2]) for r in runs]
        reach[label] = [time_to_reach(g, errors, times) for g in goals] if len(runs) >= 2 else None
    def cell(r, i):
        if r is None:
            return "-"
        t, how = r[i]
        return how if math.isnan(t) else f"{t:.3g} ({how})"

    rows = [(label, *(cell(r, i) for i in range(len(goals)))) for label, r in reach.items()]
    t1 = markdown_table(["code", *(f"wall [s] to L1 = {g:g}" for g in goals)], rows)
    ratio_rows = []
    for base in [label for label in reach if label.startswith(BASE) and reach[label]]:  # with a fallback's or CFL's suffix
        for label, r in reach.items():
            if not label.startswith(BASE) and r:
                ratio_rows.append((f"{base} / {label}", *(f"{reach[base][i][0] / r[i][0]:.3g}".replace("nan", "-")
                                                          for i in range(len(goals)))))
    t2 = markdown_table(["ratio of wall times at equal L1", *(f"L1 = {g:g}" for g in goals)], ratio_rows) if ratio_rows else ""
    return t1, t2, reach


def orders(results) -> str:
    return ", ".join(f"{label} {fit_order([r[0] for r in runs], [r[3] for r in runs]):.2f}"
                     for label, runs in results.items() if len(runs) >= 2)


STYLE = {"shockmix order 1": ("C0", "o"), "shockmix order 2": ("C1", "s"), "shockmix order 2, CFL 0.6": ("C4", "v"),
         "pyro2": ("C2", "^"), "PyClaw": ("C3", "D")}


def plot(path, panels):
    """``panels``: (title, results, goals) per row: work-precision left, convergence right."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(panels), 2, figsize=(11, 4.2 * len(panels)), squeeze=False)
    for (title, results, goals), (ax1, ax2) in zip(panels, axes):
        for label, runs in results.items():
            color, marker = STYLE.get(label, STYLE.get(label.split(",")[0], (None, "x")))
            ns = [r[0] for r in runs]
            errors = [r[3] for r in runs]
            times = [median(r[2]) for r in runs]
            ax1.loglog(times, errors, marker=marker, color=color, label=label)
            for n, t, e in zip(ns, times, errors):
                ax1.annotate(str(n), (t, e), textcoords="offset points", xytext=(3, 3), fontsize=7, color=color)
            ax2.loglog(ns, errors, marker=marker, color=color, label=label)
        for g in goals:
            ax1.axhline(g, color="grey", ls=":", lw=0.8)
        ax1.set(xlabel="wall time of the stepping loop [s]", ylabel="L1(rho)", title=f"{title}: work-precision")
        ax2.set(xlabel="cells per axis N", ylabel="L1(rho)", title=f"{title}: convergence")
        for ax in (ax1, ax2):
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    started = time.perf_counter()
    machine = begin(args.quick)
    set_threads(THREADS)
    codes, absent = peers.codes()
    for label, why in absent:
        print(f"work_precision: peer {label} missing: {why}", flush=True)
    repeats = REPEATS[args.quick]

    def log(text):
        print(f"work_precision: {text}", flush=True)

    sod = peers.Riemann1D.from_scene("sod")
    sedov = peers.Sedov2D.from_scene("sedov-2d")
    meter = LoadMeter()
    sod_sizes, sedov_sizes = SOD_SIZES[args.quick], SEDOV_SIZES[args.quick]
    sod_results, sod_notes = series(codes, sod, sod_sizes, sod_reference(sod), lambda n: 1.0 / n * (sod.upper - sod.lower),
                                    repeats, "sod", log)
    sod_load = meter.others()
    meter.reset()
    sedov_results, sedov_notes = series([c for c in codes if c.has_2d], sedov, sedov_sizes, sedov_reference(sedov),
                                        lambda n: sedov.dx(n) ** 2, repeats, "sedov", log)
    sedov_load = meter.others()

    png = args.out / "work_precision.png"
    args.out.mkdir(parents=True, exist_ok=True)
    plot(png, [("Sod", sod_results, SOD_GOALS), ("Sedov 2D", sedov_results, SEDOV_GOALS)])
    sod_reach, sod_ratio, sod_reached = reach_tables(sod_results, SOD_GOALS)
    sedov_reach, sedov_ratio, _ = reach_tables(sedov_results, SEDOV_GOALS)
    elapsed = time.perf_counter() - started

    code_rows = [(c.label, c.version, f"{c.cfl:g}", c.settings) for c in codes]
    code_rows += [(label, "**missing**", "-", why) for label, why in absent]
    notes = [f"- {where}: {note}" for where, got in (("Sod", sod_notes), ("Sedov", sedov_notes))
             for label, note in got.items()]
    (rl, ul, pl), (rr, ur, pr) = sod.left, sod.right
    body = [
        "Codes (one thread each; the peers run when importable: `pip install -e \".[bench]\"`, see the "
        "[index](README.md)):",
        "",
        markdown_table(["code", "version", "CFL", "settings"], code_rows),
        "",
        f"Time: the stepping loop only (shockmix `while sim.proceed: sim.advance()`, which marches many steps per "
        f"compiled call in 1D single-material scenes (`shockmix.fused_step`), pyro2 `while not sim.finished(): "
        f"single_step()`, PyClaw `solver.evolve_to_time`), set-up excluded, after a warm-up run of each code on the "
        f"smallest grid (numba compilation excluded); codes side by side at each N; median of {repeats} repeats per point (up to "
        f"{MOST_REPEATS * repeats} while they take less than {SHORT:g} s together; a single run where one exceeds "
        f"{REPEAT_BELOW:g} s; the spread column gives min-max). Error: L1(rho) = sum |rho - rho_ref| dV against cell "
        f"averages of the exact solution. The time to reach an L1 goal is interpolated log-log between the bracketing "
        f"runs (extrapolated from the 3 nearest runs where marked). Whole benchmark: {elapsed / 60:.1f} min.",
        "",
        *(["Notes:", "", *notes, ""] if notes else []),
        "## Sod",
        "",
        f"Scene `sod`: gamma = {sod.gamma:g}, (rho, u, p) = ({rl:g}, {ul:g}, {pl:g}) | ({rr:g}, {ur:g}, {pr:g}) at "
        f"x0 = {sod.x0:g} on [{sod.lower:g}, {sod.upper:g}], transmissive/outflow/extrapolation boundaries, "
        f"t = {sod.t_end:g}. pyro2 runs on N x {peers.SOD_PYRO_NY} cells (square cells, periodic in y; its "
        f"`sod` problem with these states); its density is the same in every row and the y-average is used. "
        f"pyro2's 1D figures carry the cost of that thin 2D grid: it updates (N + 8) x {peers.SOD_PYRO_NY + 8} cells "
        f"with its 4 ghost cells a side, and sweeps in y too. "
        f"Reference: exact Riemann solution, 32 sub-samples per cell. Other load (other processes, hypervisor steal) "
        f"averaged {sod_load:.2f} cores.",
        "",
        compact_table(sod_results, sod_sizes),
        "",
        result_table(sod_results),
        "",
        f"Observed order (least-squares slope of log L1 vs log N): {orders(sod_results)}.",
        "",
        sod_reach,
        "",
        sod_ratio,
        "",
        "## Sedov 2D",
        "",
        f"Scene `sedov-2d`: [-{sedov.half:g}, {sedov.half:g}]^2, rho0 = {sedov.rho0:g}, p0 = {sedov.p0:g}, gamma = "
        f"{sedov.gamma:g}, E = {sedov.energy:.6g} J/m as internal energy in the central {peers.SEDOV_CELLS} x "
        f"{peers.SEDOV_CELLS} cells at every N (the scene's box at N = 200; it shrinks with the cells so that the runs "
        f"converge to the point blast), outflow boundaries, t = {sedov.t_end:g}. pyro2 takes the same initial data "
        f"(a custom problem via `Pyro.add_problem`). Reference: the similarity solution, "
        f"{SEDOV_SUBSAMPLES} x {SEDOV_SUBSAMPLES} sub-samples per cell. Other load averaged {sedov_load:.2f} cores.",
        "",
        compact_table(sedov_results, sedov_sizes),
        "",
        result_table(sedov_results),
        "",
        f"Observed order: {orders(sedov_results)}.",
        "",
        sedov_reach,
        "",
        sedov_ratio,
        "",
        f"![work-precision]({png.name})",
    ]
    path = write_report(args.out, NAME, TITLE, "\n".join(body), machine, args.quick)
    summary = []
    for label, r in sod_reached.items():
        if r:
            summary.append(f"{label}: " + ", ".join(f"L1 {g:g} " + ("not reached" if math.isnan(t) else f"in {t:.3g} s")
                                                  for g, (t, _) in zip(SOD_GOALS, r)))
    return f"{path} ({elapsed:.0f} s); Sod: " + "; ".join(summary)


if __name__ == "__main__":
    print(main())
