"""Start-up: time to the first step of every built-in scene in a second process (warm
kernel cache), the whole run of the README's first command (``shockmix run -o dupont.h5
--force``: the flagship ``dupont-cylinder``) in a second process with the share of its
output, and ``shockmix run sod`` in a fresh process with a cold and a warm cache.

* time to first step: a child ``python`` script imports shockmix, loads the scene,
  builds the ``Simulation`` and takes one step; measured from just before the child is
  spawned to the end of that step (``time.time()`` in both processes), so it includes
  interpreter start-up; the child also reports its phases and its CPU time (user + system).
* second process: each scene is first taken to its first step once in the same kernel
  cache (compiling whatever that cache lacks; not timed), then the timed children run.
* README run: the console script, spawn to exit, in a temporary folder; then the same
  command in a child that times the run file's methods (``RunFile.create``,
  ``write_snapshot``, ``close``: the output).
* cold: a new, empty ``SHOCKMIX_CACHE_DIR`` (and ``NUMBA_CACHE_DIR``).

Warm runs use the kernel cache of this environment (``SHOCKMIX_CACHE_DIR``, else
``~/.cache/shockmix``). Children run with byte-code caching on (``PYTHONDONTWRITEBYTECODE``
removed), as an installed package runs; the OS file cache is as it is.

    python -m benchmarks.startup [--quick]
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .common import QUIET, LoadMeter, begin, markdown_table, median, quiet_repeats, met, parse_args, spread, write_report

NAME, TITLE = "startup", "Start-up"
WARM_REPEATS = {False: 3, True: 1}
COLD_REPEATS = {False: 2, True: 1}  # each in its own empty cache directory
#: scenes of the quick run (all built-in scenes otherwise)
QUICK_SCENES = ("sod", "dupont-cylinder")
FLAGSHIP = "dupont-cylinder"
TARGETS = {
    "first step": 2.0,  # time to first step of any built-in scene, second process [s], at most
    "README run": 5.0,  # wall of `shockmix run -o dupont.h5 --force`, second process [s], at most
    "warm": 2.0,  # total wall of `shockmix run sod` [s], at most
    "cold": 30.0,
}
#: thread settings of the total-wall runs: numba's default (one thread per core) and one thread
VARIANTS = (("default", {}), ("NUMBA_NUM_THREADS=1", {"NUMBA_NUM_THREADS": "1"}))

FIRST_STEP = """\
import json, os, sys, time
t0 = time.time()
import shockmix
from shockmix.simulation import Simulation
t1 = time.time()
scene = shockmix.load_scene(sys.argv[1])
t2 = time.time()
sim = Simulation(scene)
t3 = time.time()
sim.step()
t4 = time.time()
cpu = sum(os.times()[:2])
print(json.dumps({"start": t0, "import": t1 - t0, "load_scene": t2 - t1, "Simulation": t3 - t2, "first step": t4 - t3, "end": t4, "cpu": cpu}))
"""
PHASES = ("import", "load_scene", "Simulation", "first step")

TIMED_OUTPUT = """\
import contextlib, io, json, sys, time
from shockmix.io import hdf5
spent = [0.0, 0.0]
def timed(fn):
    def wrapper(*args, **kwargs):
        wall, cpu = time.perf_counter(), time.process_time()
        try:
            return fn(*args, **kwargs)
        finally:
            spent[0] += time.perf_counter() - wall
            spent[1] += time.process_time() - cpu
    return wrapper
hdf5.RunFile.create = classmethod(timed(hdf5.RunFile.create.__func__))
hdf5.RunFile.write_snapshot = timed(hdf5.RunFile.write_snapshot)
hdf5.RunFile.close = timed(hdf5.RunFile.close)
from shockmix.cli import main
with contextlib.redirect_stdout(io.StringIO()) as out:
    code = main(sys.argv[1:])
steps = next(line for line in out.getvalue().splitlines() if " steps" in line)
print(json.dumps({"code": code, "output": spent[0], "output cpu": spent[1], "steps": steps}))
"""


def cli() -> list[str]:
    """The ``shockmix`` console script next to this interpreter, else ``python -m shockmix.cli``."""
    script = Path(sys.executable).with_name("shockmix")
    return [str(script)] if script.exists() else [sys.executable, "-m", "shockmix.cli"]


def warm_cache() -> Path:
    from shockmix import jitcache

    return jitcache.cache_dir()


def _child(command: list[str], cache: Path, env: dict, cwd: Path | None = None) -> tuple[str, float]:
    """Run ``command`` with its kernel caches in ``cache`` and ``env``; its stdout and CPU time
    [s], or an error quoting its stderr."""
    environ = {**os.environ, **env, "SHOCKMIX_CACHE_DIR": str(cache), "NUMBA_CACHE_DIR": str(cache / "numba-other")}
    environ.pop("PYTHONDONTWRITEBYTECODE", None)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run(command, env=environ, capture_output=True, text=True, cwd=cwd)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        tail = "\n".join(out.stderr.strip().splitlines()[-8:])
        raise RuntimeError(f"{command[0]} ... exited with {out.returncode}:\n{tail}")
    return out.stdout, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def time_to_first_step(scene: str, cache: Path, env: dict) -> tuple[dict, float]:
    """Phases [s] of the child script (``to first step`` counts from the spawn), and the
    other load meanwhile [cores]."""
    meter, spawn = LoadMeter(), time.time()
    stdout, _ = _child([sys.executable, "-c", FIRST_STEP, scene], cache, env)
    phases = json.loads(stdout.strip().splitlines()[-1])
    phases["interpreter"] = phases["start"] - spawn
    phases["to first step"] = phases["end"] - spawn
    return phases, meter.others()


def total_run(args: list[str], cache: Path, env: dict, cwd: Path | None = None) -> tuple[tuple[float, float], float]:
    """(wall [s], CPU [s]) of ``shockmix <args>``, spawn to exit, and the other load meanwhile [cores]."""
    meter, start = LoadMeter(), time.perf_counter()
    _, cpu = _child([*cli(), *args], cache, env, cwd)
    return (time.perf_counter() - start, cpu), meter.others()


def _fresh(tmp: Path, prefix: str):
    """Successive new cache directories under ``tmp``: ``prefix-0``, ``prefix-1``, ..."""
    count = iter(range(10**6))
    return lambda: tmp / f"{prefix}-{next(count)}"


def builtin_scenes() -> list[str]:
    from shockmix.registry import builtin_registry

    return sorted(builtin_registry().scenes)


def measure_scenes(scenes, repeats: int, cache: Path) -> dict:
    """``{scene: (phases of the used runs, their other loads, calls)}``, second process, warm."""
    out = {}
    for scene in scenes:
        print(f"  {scene}: first step in a second process ...", flush=True)
        time_to_first_step(scene, cache, {})  # compiles what the cache lacks
        out[scene] = quiet_repeats(lambda: time_to_first_step(scene, cache, {}), repeats, repeats)
    return out


def measure_readme(repeats: int, cache: Path, tmp: Path) -> tuple[tuple, list]:
    """The README's first command in a second process: (walls and CPU, loads, calls), and the
    output times of the instrumented children."""
    args = ["run", "-o", "dupont.h5", "--force"]
    total_run(args, cache, {}, tmp)  # compiles what the cache lacks
    walls = quiet_repeats(lambda: total_run(args, cache, {}, tmp), repeats, repeats)
    outputs = [json.loads(_child([sys.executable, "-c", TIMED_OUTPUT, *args], cache, {}, tmp)[0].strip().splitlines()[-1]) for _ in range(repeats)]
    return walls, outputs


def measure_sod(quick: bool, tmp: Path) -> tuple[dict, dict, float]:
    """``first[cache]`` and ``total[(threads, cache)]`` of ``sod``: (results, other loads,
    calls) of the cold and warm runs, and the size of one cache [MiB]. Cold runs each get a
    new cache directory; warm runs reuse the first cold total run's."""
    cold_n, warm_n = COLD_REPEATS[quick], WARM_REPEATS[quick]
    first, total = {}, {}
    new = _fresh(tmp, "first")
    first["cold"] = quiet_repeats(lambda: time_to_first_step("sod", new(), {}), cold_n, cold_n + 2)
    for variant, env in VARIANTS:
        new = _fresh(tmp, f"run-{len(total)}")
        total[(variant, "cold")] = quiet_repeats(lambda: total_run(["run", "sod"], new(), env), cold_n, cold_n + 2)
        warm = tmp / f"run-{len(total) - 1}-0"
        total[(variant, "warm")] = quiet_repeats(lambda: total_run(["run", "sod"], warm, env), warm_n)
    first["warm"] = quiet_repeats(lambda: time_to_first_step("sod", tmp / "run-0-0", {}), warm_n)
    cache_mb = sum(f.stat().st_size for f in (tmp / "run-0-0").rglob("*") if f.is_file()) / 2**20
    return first, total, cache_mb


def _first_step_row(label: str, runs, loads, calls, target: float | None = None) -> tuple:
    cols = [median(r[k] for r in runs) for k in ("interpreter", *PHASES, "to first step")]
    row = (label, f"{len(runs)} of {calls}", *(f"{c:.3f}" for c in cols), spread([r["to first step"] for r in runs]),
           f"{median(r['cpu'] for r in runs):.2f}", f"{max(loads):.2f}")
    return row if target is None else (*row, met(cols[-1], target, at_least=False))


FIRST_STEP_HEADERS = ["runs used of run", "interpreter", *PHASES, "to first step (median)", "spread", "child CPU (median)",
                      "other load, max of used [cores]"]


def main(argv=None) -> str:
    def scenes_flag(ap):
        ap.add_argument("--scenes", help="comma-separated built-in scenes to take to their first step (default: all; --quick: "
                        f"{', '.join(QUICK_SCENES)})")

    args = parse_args(__doc__.splitlines()[0], argv, scenes_flag)
    machine = begin(args.quick)
    repeats = WARM_REPEATS[args.quick]
    cache = warm_cache()
    scenes = args.scenes.split(",") if args.scenes else list(QUICK_SCENES) if args.quick else builtin_scenes()
    print(f"startup: {len(scenes)} scenes in second processes (kernel cache {cache}) ...", flush=True)
    per_scene = measure_scenes(scenes, repeats, cache)
    with tempfile.TemporaryDirectory(prefix="shockmix-bench-") as tmp:
        print("startup: the README's first command in a second process ...", flush=True)
        (walls, wall_loads, wall_calls), outputs = measure_readme(repeats, cache, Path(tmp))
        print("startup: sod, cold and warm ...", flush=True)
        first, total, cache_mb = measure_sod(args.quick, Path(tmp))

    scene_rows = [_first_step_row(scene, *per_scene[scene], TARGETS["first step"]) for scene in scenes]
    missing = sorted(set(builtin_scenes()) - set(scenes))
    worst = max(float(row[7]) for row in scene_rows)
    readme_wall = median(w for w, _ in walls)
    output = median(o["output"] for o in outputs)
    readme_rows = [(f"{len(walls)} of {wall_calls}", f"{readme_wall:.2f}", spread([w for w, _ in walls]),
                    f"{median(c for _, c in walls):.2f}", f"{output:.3f}", f"{median(o['output cpu'] for o in outputs):.3f}",
                    f"{max(wall_loads):.2f}", f"<= {TARGETS['README run']:g} s", met(readme_wall, TARGETS["README run"], at_least=False))]
    sod_rows = [_first_step_row(label, *first[label]) for label in first]
    total_rows = []
    for (variant, kind), (runs, loads, calls) in total.items():
        value, target = median(w for w, _ in runs), TARGETS[kind]
        total_rows.append((kind, variant, f"{len(runs)} of {calls}", f"{value:.2f}", spread([w for w, _ in runs]),
                           f"{median(c for _, c in runs):.2f}", f"{max(loads):.2f}", f"<= {target:g} s", met(value, target, at_least=False)))
    body = [
        "\n\n".join(__doc__.split("\n\n")[1:3]).strip(),
        "",
        "## Time to first step of every built-in scene, second process [s]",
        "",
        f"Numba's default thread count; kernel cache: the environment's (warm). {repeats} timed run(s) per scene, "
        "all used (the load is reported, not waited out).",
        "",
        markdown_table(["scene", *FIRST_STEP_HEADERS, f"target <= {TARGETS['first step']:g} s"], scene_rows),
        "",
        *([f"Not measured in this run (`--scenes`): {', '.join(missing)}.", ""] if missing else []),
        "## The README's first command, second process [s]",
        "",
        f"Command: `{' '.join(cli())} run -o dupont.h5 --force` ({outputs[0]['steps'].strip()}). Output: the time",
        "spent in the run file's methods (HDF5 and the XDMF sidecar), in a separate child running the same command.",
        "",
        markdown_table(["runs used of run", "wall (median)", "spread", "child CPU (median)", "output wall (median)",
                        "output CPU (median)", "other load, max of used [cores]", "target", "status"], readme_rows),
        "",
        "## Time to first step of `sod`, cold and warm cache [s]",
        "",
        markdown_table(["cache", *FIRST_STEP_HEADERS], sod_rows),
        "",
        "## Total wall of `shockmix run sod` [s]",
        "",
        f"Command: `{' '.join(cli())} run sod`. The targets apply to the default thread count; the one-thread",
        "rows show how much of the wall is numba's thread start-up and synchronisation (with 2 cores, a",
        "parallel region waits for a core whenever another process holds one: see *other load*, the CPU",
        "other processes and hypervisor steal took during the runs).",
        "",
        f"Runs are repeated until enough saw less than {QUIET} cores of other load (cold: at most 2 more, warm: at",
        "most 2x as many) and only those are used; where too few were quiet, all are.",
        "",
        markdown_table(["cache", "threads", "runs used of run", "wall (median)", "spread", "child CPU (median)",
                        "other load, max of used [cores]", "target", "status"], total_rows),
        "",
        f"Numba cache written by one cold run of `sod`: {cache_mb:.1f} MiB (in a temporary directory, removed afterwards).",
    ]
    path = write_report(args.out, NAME, TITLE, "\n".join(body), machine, args.quick)
    return f"{path}: slowest first step {worst:.2f} s, README run {readme_wall:.2f} s (output {output:.2f} s)"


if __name__ == "__main__":
    print(main())
