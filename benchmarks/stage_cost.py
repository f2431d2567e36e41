"""Cost per step of each kind of scene and of each of its stages: what a scene pays for the
stages it needs, and that a scene skips the ones it does not (no inclusion kernels without
inclusions, no mixture kernels with one material).

``python -m benchmarks.stage_cost [--quick] [--baseline DIR]`` writes
``docs/benchmarks/stage_cost.md``. With ``--baseline DIR`` (a folder holding an importable
``shockmix`` package of another checkout, e.g. the parent commit laid out by
``git worktree add`` plus a folder ``shockmix`` made of its ``core/`` with ``plugins/`` and
``schemas/`` inside), the single-material scenes are also timed with that code, in
alternating subprocesses, and the ratio new/baseline is reported (medians).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

from .common import machine_info, markdown_table, median, parse_args, spread, write_report

NAME, TITLE = "stage_cost", "Stage cost: per scene and per stage"

#: (scene, overrides, steps timed): single-material scenes first (the ones compared to a baseline)
SCENES = (
    ("sod", ["grid.cells=[400]"], 400),
    ("sedov-2d", ["grid.cells=[200, 200]"], 40),
    ("water-air-shock-tube", [], 200),
    ("dupont-cylinder", [], 300),
)
SINGLE = 2

#: run in a subprocess: median ms/step of a scene after 20 warm-up steps
TIMER = """
import contextlib, json, statistics, sys, time
import shockmix
from benchmarks.common import step_times
name, overrides, steps, repeats = json.loads(sys.argv[1])
sim = shockmix.Simulation(shockmix.load_scene(name, overrides))
# a loop of steps as Simulation.run and the driver step it (a baseline may predate threads())
with sim.threads() if hasattr(sim, "threads") else contextlib.nullcontext():
    for _ in range(20):
        sim.step()
    times = step_times(sim, steps, repeats)
print(json.dumps({"ms_per_step": statistics.median(times), "all": times, "stages": [s.name for s in sim.stages]}))
"""


def time_scene(name, overrides, steps, repeats, pythonpath=None) -> dict:
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    out = subprocess.run([sys.executable, "-c", TIMER, json.dumps([name, overrides, steps, repeats])], env=env, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def stage_profile(name, overrides, steps) -> dict:
    """Seconds per step spent in each stage (wall clock around ``stage.run``)."""
    import shockmix

    sim = shockmix.Simulation(shockmix.load_scene(name, overrides))
    with sim.threads():
        for _ in range(20):
            sim.step()
    spent = {stage.name: 0.0 for stage in sim.stages}
    for stage in sim.stages:
        run = stage.run

        def timed(s, dt, run=run, key=stage.name):
            t0 = time.perf_counter()
            run(s, dt)
            spent[key] += time.perf_counter() - t0

        stage.run = timed
    with sim.threads():
        for _ in range(steps):
            sim.step()
    return {key: value / steps * 1e3 for key, value in spent.items()}


def main(argv=None) -> str:
    import argparse

    ap = argparse.ArgumentParser(add_help=False)
    ap.add_argument("--baseline")
    extra, rest = ap.parse_known_args(argv)
    args = parse_args(__doc__, rest)
    repeats = 3 if args.quick else 5
    scale = 0.25 if args.quick else 1.0
    rows, summary = [], []
    for k, (name, overrides, steps) in enumerate(SCENES):
        steps = max(10, int(steps * scale))
        new, old = [], []
        for _ in range(3 if extra.baseline and k < SINGLE else 1):
            new.append(time_scene(name, overrides, steps, repeats))
            if extra.baseline and k < SINGLE:
                old.append(time_scene(name, overrides, steps, repeats, extra.baseline))
        ms = median(r["ms_per_step"] for r in new)
        profile = stage_profile(name, overrides, steps)
        top = ", ".join(f"{key} {value:.3g}" for key, value in sorted(profile.items(), key=lambda kv: -kv[1])[:4])
        ratio = ""
        if old:
            ms_old = median(r["ms_per_step"] for r in old)
            ratio = f"{ms / ms_old:.2f} ({ms_old:.3g} ms baseline)"
            summary.append(f"{name} {ms / ms_old:.2f}x baseline")
        rows.append([name, " ".join(overrides) or "as built", " -> ".join(new[0]["stages"]), f"{ms:.3g}", spread([r["ms_per_step"] for r in new]), ratio, top])
    headers = ["scene", "overrides", "stages", "ms/step (median)", "spread of medians", "new / baseline", "largest stages [ms/step]"]
    body = [
        "Median wall time per step after 20 warm-up steps (compilation excluded), each scene in its own process, and the",
        "time per stage from a wall clock around each stage. A single-material scene runs only the split step; a scene",
        "without inclusions runs no particle kernel (the stage lists below).",
        "",
        markdown_table(headers, rows),
    ]
    if extra.baseline:
        body += ["", f"Baseline: `{extra.baseline}`, timed in alternating subprocesses (3 pairs), medians."]
    write_report(args.out, NAME, TITLE, "\n".join(body), machine_info(), args.quick)
    return "; ".join(summary) or f"{len(rows)} scenes timed"


if __name__ == "__main__":
    print(main())
