"""The heterogeneous overhead: what multi-material cells, inclusions, the averaging stage and
phase change cost beside the single-material split step on the same grid.

``python -m benchmarks.heterogeneous [--quick]`` writes ``docs/benchmarks/heterogeneous.md``:

* the *heterogeneous overhead factor*: ms per step of a heterogeneous scene divided by the ms
  per step of a single-material scene on the same grid (same geometry, cells, boundaries;
  an ideal-gas shock tube), timed in alternating subprocesses, medians;
* cell-steps per second per core of the flagship's step;
* the per-stage profile of each heterogeneous scene;
* 1- and 2-thread scaling of ``dupont-cylinder-2d`` at 120 x 240;
* time to the first step of every built-in scene in a first and a second process (one
  fresh numba cache for the whole benchmark), and the wall of the README's first command
  (``shockmix run``, the 1D flagship) in a second process.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

from .common import machine_info, markdown_table, median, parse_args, spread, write_report
from .stage_cost import stage_profile

NAME, TITLE = "heterogeneous", "Heterogeneous overhead: mixtures, inclusions, averaging, phase change"

TWO_GAS = {
    "grid": {"cells": [800], "lower": [0.0], "upper": [1.0]},
    "materials": {"air": {"eos": "ideal_gas", "gamma": 1.4}, "helium": {"eos": "ideal_gas", "gamma": 1.667}},
    "initial": [
        {"material": "air", "rho": 1.0, "p": 1.0},
        {"constituents": [{"material": "air", "alpha": 0.5, "rho": 1.0}, {"material": "helium", "alpha": 0.5, "rho": 0.14}],
         "p": 1.0, "region": {"box": {"lower": [0.3], "upper": [0.5]}}},
        {"material": "helium", "rho": 0.0138, "p": 0.1, "region": {"box": {"lower": [0.5], "upper": [1.0]}}},
    ],
    "boundaries": {"x": ["transmissive", "transmissive"]},
    "numerics": {"artificial_viscosity": {"a": 0.9, "b": 0.5}},
    "run": {"t_end": 0.2},
}

#: (label, scene, overrides, advance to [s] before timing, steps timed)
SCENES = (
    ("dupont-cylinder (1D, 600)", "dupont-cylinder", [], 2.5e-6, 300),
    ("dupont-cylinder-2d (120 x 240)", "dupont-cylinder-2d", ["grid.cells=[120, 240]"], 2.0e-6, 10),
    ("two gases (1D, 800)", TWO_GAS, [], 0.05, 300),
)

#: run in a subprocess: ms per step of a scene after advancing it to a time (warm kernels)
TIMER = """
import json, math, statistics, sys, time
import shockmix
from benchmarks.common import step_times
scene, overrides, advance, steps, repeats = json.loads(sys.argv[1])
sim = shockmix.Simulation(shockmix.load_scene(scene, overrides))
with sim.threads():
    for _ in range(5):
        sim.step()
    while sim.t < advance:
        sim.step()
    times = step_times(sim, steps, repeats)
d = sim.diagnostics.as_dict()
its = d["closure"]["iterations"][-steps:].sum() / max(d["closure"]["mixed_cells"][-steps:].sum(), 1) if "closure" in d else 0.0
print(json.dumps({"ms": statistics.median(times), "all": times, "cells": math.prod(sim.grid.cells),
                  "mixed": float(d["closure"]["mixed_cells"][-steps:].mean()) if "closure" in d else 0.0, "iterations": its}))
"""

FIRST_STEP = """
import sys, time
t0 = float(sys.argv[2])
import shockmix
sim = shockmix.Simulation(shockmix.load_scene(sys.argv[1]))
sim.step()
print(time.time() - t0)
"""


def twin(scene, overrides) -> tuple[dict, list]:
    """The single-material scene on the grid of ``scene`` (with ``overrides``): an ideal-gas
    shock tube along the first axis, the same geometry, cells and boundaries."""
    import shockmix

    model = shockmix.load_scene(scene, overrides)
    g = model.grid
    mid = [0.5 * (lo + hi) for lo, hi in zip(g.lower, g.upper)]
    upper_half = {"box": {"lower": [mid[0]] + list(g.lower[1:]), "upper": list(g.upper)}}
    return {
        "grid": {"geometry": g.geometry, "cells": list(g.cells), "lower": list(g.lower), "upper": list(g.upper)},
        "materials": {"gas": {"eos": "ideal_gas", "gamma": 1.4}},
        "initial": [{"material": "gas", "rho": 1.0, "p": 1.0e5}, {"material": "gas", "rho": 0.125, "p": 1.0e4, "region": upper_half}],
        "boundaries": model.boundaries.model_dump(),
        "numerics": {"artificial_viscosity": {"a": 0.9, "b": 0.5}},
        "run": {"t_end": 1.0},
    }, []


def _python(code: str, args: list, env: dict | None = None) -> str:
    out = subprocess.run([sys.executable, "-c", code, *args], env=env, check=True, capture_output=True, text=True)
    return out.stdout.strip().splitlines()[-1]


def time_scene(scene, overrides, advance, steps, repeats, env) -> dict:
    return json.loads(_python(TIMER, [json.dumps([scene, overrides, advance, steps, repeats])], env))


def main(argv=None) -> str:
    args = parse_args(__doc__, argv)
    repeats, pairs = (2, 1) if args.quick else (3, 3)
    cache = tempfile.mkdtemp(prefix="shockmix-bench-cache-")
    env = dict(os.environ, SHOCKMIX_CACHE_DIR=cache)
    #: start-up as on a user's machine: Python's bytecode cache on (this machine's environment
    #: sets PYTHONDONTWRITEBYTECODE, which makes every process compile shockmix's modules anew)
    user_env = {key: value for key, value in env.items() if key != "PYTHONDONTWRITEBYTECODE"}
    rows, summary, profiles = [], [], []
    for label, scene, overrides, advance, steps in SCENES:
        steps = max(5, steps // (5 if args.quick else 1))
        single, _ = twin(scene, overrides)
        het, one = [], []
        for _ in range(pairs):
            het.append(time_scene(scene, overrides, advance, steps, repeats, env))
            one.append(time_scene(single, [], 0.0, steps, repeats, env))
        ms_h, ms_1 = median(r["ms"] for r in het), median(r["ms"] for r in one)
        cells = het[0]["cells"]
        factor = ms_h / ms_1
        summary.append(f"{scene if isinstance(scene, str) else 'two gases'} {factor:.1f}x")
        rows.append([
            label, f"{ms_h:.3g}", spread([r["ms"] for r in het]), f"{ms_1:.3g}", spread([r["ms"] for r in one]),
            f"{factor:.1f}", f"{ms_h * 1e3 / cells:.3g}", f"{cells / ms_h * 1e3:.3g}", f"{het[0]['mixed']:.0f}", f"{het[0]['iterations']:.2f}",
        ])
        if isinstance(scene, str):
            prof = stage_profile(scene, overrides, steps)
            profiles.append([label, ", ".join(f"{k} {v:.3g}" for k, v in sorted(prof.items(), key=lambda kv: -kv[1]))])
    # threads
    scene2d = SCENES[1]
    thread_rows = []
    by_threads = {}
    for n in (1, 2):
        envn = dict(env, NUMBA_NUM_THREADS=str(n))
        runs = [time_scene(scene2d[1], scene2d[2], scene2d[3], max(5, scene2d[4] // (5 if args.quick else 1)), repeats, envn) for _ in range(pairs)]
        by_threads[n] = median(r["ms"] for r in runs)
        thread_rows.append([n, f"{by_threads[n]:.3g}", spread([r["ms"] for r in runs])])
    speedup = by_threads[1] / by_threads[2]
    summary.append(f"2-thread speed-up {speedup:.2f}")
    # start-up: first and second process of every built-in scene (one fresh cache)
    import shockmix

    names = sorted(shockmix.default_registry()["scene"])
    start_rows = []
    for name in names:
        first = float(_python(FIRST_STEP, [name, repr(time.time())], user_env))
        second = [float(_python(FIRST_STEP, [name, repr(time.time())], user_env)) for _ in range(1 if args.quick else 5)]
        start_rows.append([name, f"{first:.2f}", f"{median(second):.2f}", spread(second)])
    worst = max(float(r[2]) for r in start_rows)
    summary.append(f"second-process first step <= {worst:.2f} s")
    no_bytecode = [float(_python(FIRST_STEP, ["dupont-cylinder", repr(time.time())], env)) for _ in range(1 if args.quick else 5)]
    # the README's first command, second process
    out = os.path.join(cache, "dupont.h5")
    readme = []
    for _ in range(1 if args.quick else 3):
        t0 = time.perf_counter()
        subprocess.run([os.path.join(os.path.dirname(sys.executable), "shockmix"), "run", "-o", out, "--force"], env=user_env, check=True, capture_output=True)
        readme.append(time.perf_counter() - t0)
    summary.append(f"shockmix run {median(readme):.2f} s")
    body = [
        "Heterogeneous scenes against a single-material scene on the same grid (an ideal-gas shock tube with the same",
        "geometry, cells and boundaries), each timed in its own subprocess after advancing to a time where the heterogeneous",
        f"scene's shock is inside its mixed cells, alternating, {pairs} pair(s) of {repeats} repeats; medians.",
        "",
        markdown_table(
            ["scene", "ms/step", "spread", "single-material ms/step", "spread", "overhead factor", "us per cell-step",
             "cell-steps per s", "mixed cells (mean)", "closure iterations per mixed cell"],
            rows,
        ),
        "",
        "## Per-stage profile [ms/step]",
        "",
        markdown_table(["scene", "stages"], profiles),
        "",
        f"## Threads: {scene2d[0]}",
        "",
        markdown_table(["NUMBA_NUM_THREADS", "ms/step", "spread"], thread_rows),
        "",
        f"Two-thread speed-up: {speedup:.2f}.",
        "",
        "## Start-up: time to the first step [s]",
        "",
        "A child process imports shockmix, builds the scene's Simulation and takes one step; spawn to end of that step.",
        "First: the first process of that scene on a numba cache shared with the scenes before it in this table (the",
        "first row compiles the core kernels too); second: later processes. Children run with Python's bytecode cache on,",
        "as on a user's machine: this machine's environment sets PYTHONDONTWRITEBYTECODE, removed from theirs; with it",
        f"set, every process compiles shockmix's modules from source (`dupont-cylinder`, second process: {median(no_bytecode):.2f} s,",
        f"spread {spread(no_bytecode)}).",
        "",
        markdown_table(["scene", "first process", "second process (median)", "spread"], start_rows),
        "",
        f"`shockmix run -o dupont.h5 --force` (the README's first command's run) in a second process: {median(readme):.2f} s wall"
        f" (spread {spread(readme)}).",
    ]
    write_report(args.out, NAME, TITLE, "\n".join(body), machine_info(), args.quick)
    return "; ".join(summary)


if __name__ == "__main__":
    print(main())
