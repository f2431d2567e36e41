"""Helpers shared by the benchmarks: command-line flags, timing, thread counts, machine
description and the markdown report writer.

Every benchmark module has a ``main(argv=None)`` that measures, writes
``docs/benchmarks/<name>.md`` (and figures) and returns a one-line summary.
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import os
import math
import platform
import resource
import statistics
import time
from pathlib import Path
from typing import Callable, Iterable, Sequence

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs" / "benchmarks"

#: the reports ``python -m benchmarks`` writes, in run order: (module, title, what it measures)
REPORTS = (
    ("throughput", "Throughput",
     "cell-updates per second in 1D/2D/3D at 1 and 2 threads, against a STREAM-triad roofline; per-stage profile"),
    ("work_precision", "Work-precision",
     "L1(rho) against the exact solution versus wall time, shockmix order 1/2 beside pyro2 and PyClaw (where "
     "installed): Sod N = 100 ... 3200, Sedov 2D N = 50 ... 200"),
    ("startup", "Start-up", "time to first step of every built-in scene and wall of the README's first command (with its output share) in a second process; `shockmix run sod`, cold and warm kernel cache"),
    ("stage_cost", "Stage cost", "ms per step of single-material, multi-material and inclusion scenes, and per stage"),
    ("heterogeneous", "Heterogeneous overhead",
     "ms per step of the flagships and a two-gas scene against a single-material scene on the same grid; stages, threads, start-up"),
)


# ------------------------------------------------------------------ arguments
def parse_args(description: str, argv=None, extra: Callable[[argparse.ArgumentParser], None] | None = None) -> argparse.Namespace:
    """The flags every benchmark takes: ``--quick`` (small smoke run) and ``--out``; ``extra``
    adds a benchmark's own."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--quick", action="store_true", help="small problems and few repeats: a smoke run of a minute or so")
    ap.add_argument("--out", type=Path, default=DOCS, help=f"report folder (default {DOCS.relative_to(ROOT)})")
    if extra is not None:
        extra(ap)
    return ap.parse_args(argv)


# --------------------------------------------------------------------- timing
def wall(fn: Callable[[], object]) -> float:
    """Wall time [s] of one call of ``fn``."""
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def step_times(sim, steps: int, repeats: int) -> list[float]:
    """ms per step of ``repeats`` runs of ``steps`` steps of ``sim`` (for the timing
    subprocesses of the benchmarks, inside ``sim.threads()``)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            sim.step()
        times.append((time.perf_counter() - start) / steps * 1e3)
    return times


def median(values: Iterable[float]) -> float:
    return statistics.median(list(values))


def spread(values: Sequence[float]) -> str:
    """``min-max`` of repeated measurements, for the tables."""
    return f"{min(values):.3g}-{max(values):.3g}"


class LoadMeter:
    """CPU used by *other* processes since :meth:`reset`, in cores: the machine's busy
    time (``/proc/stat``) minus this process's and its reaped children's. On a shared
    machine it tells which measurements ran beside other work; nan without ``/proc``."""

    def __init__(self):
        self.reset()

    def reset(self) -> None:
        self._t, self._busy, self._own = time.perf_counter(), _machine_busy(), _own_cpu()

    def others(self) -> float:
        busy, own, elapsed = _machine_busy(), _own_cpu(), time.perf_counter() - self._t
        if math.isnan(busy) or elapsed <= 0.0:
            return math.nan
        return max((busy - self._busy) - (own - self._own), 0.0) / elapsed


def _machine_busy() -> float:
    """Busy CPU seconds of all cores since boot (user + nice + system + irq + softirq + steal)."""
    try:
        with open("/proc/stat") as f:
            ticks = [int(x) for x in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return math.nan
    user, nice, system, _idle, _iowait, irq, softirq, steal = ticks + [0] * (8 - len(ticks))
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def _own_cpu() -> float:
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


QUIET = 0.25  # cores of other load below which a measurement counts as undisturbed
#: whether :func:`quiet_repeats` may add runs; :func:`begin` clears it when the machine
#: stayed busy through the initial wait (more runs would only lengthen a noisy report)
RETRY = {"allowed": True}


def quiet_repeats(run: Callable[[], tuple[object, float]], repeats: int, most: int | None = None) -> tuple[list, list, int]:
    """Call ``run()`` -> ``(result, other_load)`` until ``repeats`` results were measured
    beside less than :data:`QUIET` cores of other load, or ``most`` (2 x repeats) calls.
    Returns the undisturbed results and their loads (all of them where too few were
    undisturbed), and the number of calls."""
    most = (most or 2 * repeats) if RETRY["allowed"] else repeats
    results, loads = [], []
    while len(results) < most and sum(load < QUIET for load in loads) < repeats:
        result, load = run()
        results.append(result)
        loads.append(load)
    quiet = [(r, load) for r, load in zip(results, loads) if load < QUIET]
    if len(quiet) < repeats:
        quiet = list(zip(results, loads))
    return [r for r, _ in quiet], [load for _, load in quiet], len(results)


def wait_for_quiet(threshold: float = QUIET, max_wait: float = 60.0) -> float:
    """Wait (up to ``max_wait`` s, in 1 s windows) until other processes use less than
    ``threshold`` cores; returns their load in the last window."""
    deadline = time.perf_counter() + max_wait
    meter = LoadMeter()
    while True:
        meter.reset()
        time.sleep(1.0)
        load = meter.others()
        if not load >= threshold or time.perf_counter() > deadline:
            return load
        print(f"  (other processes use {load:.1f} cores; waiting for a quieter machine)", flush=True)


def thread_counts(wanted: Sequence[int] = (1, 2)) -> list[int]:
    """The thread counts of ``wanted`` that numba can run here (at most NUMBA_NUM_THREADS)."""
    import numba

    return [n for n in wanted if n <= numba.config.NUMBA_NUM_THREADS]


def set_threads(n: int) -> None:
    import numba

    numba.set_num_threads(n)


# ------------------------------------------------------------------- machine
def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def caches() -> str:
    """Data/unified cache sizes of cpu0 from sysfs, e.g. ``L1d 48K, L2 2048K, L3 491520K``."""
    found = []
    for index in sorted(Path("/sys/devices/system/cpu/cpu0/cache").glob("index*")):
        try:
            kind, level, size = ((index / f).read_text().strip() for f in ("type", "level", "size"))
        except OSError:
            continue
        if kind != "Instruction":
            found.append(f"L{level}{'d' if kind == 'Data' else ''} {size}")
    return ", ".join(found) or "unknown"


def begin(quick: bool) -> dict:
    """Start a benchmark: wait a while for other processes to calm down, then describe
    the machine (see :func:`machine_info`)."""
    others = wait_for_quiet(max_wait=5.0 if quick else 30.0)
    RETRY["allowed"] = not others >= QUIET
    busy = "" if RETRY["allowed"] else " (busy: no extra repeats)"
    return {**machine_info(), "other load at start [cores]": f"{others:.2f}{busy}"}


def machine_info() -> dict:
    """What the figures depend on: cores, CPU, library versions, load, date."""
    import numba
    import numpy

    return {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "nproc": os.cpu_count(),
        "CPU": cpu_model(),
        "caches (per cpu0)": caches(),
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "numba": numba.__version__,
        "numba threading layer": _threading_layer(),
        "shockmix sources (sha256 of core/, plugins/, schemas/ *.py, *.yaml)": source_digest(),
        "load average (1/5/15 min) at start": load_average(),
    }


def load_average() -> str:
    """The 1/5/15-minute load averages: other work on a shared machine skews every figure."""
    try:
        return " / ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def source_digest() -> str:
    """A short digest of the code measured (the working tree, committed or not)."""
    h = hashlib.sha256()
    for top in ("core", "plugins", "schemas"):
        for path in sorted((ROOT / top).rglob("*")):
            if path.suffix in (".py", ".yaml") and "__pycache__" not in path.parts:
                h.update(str(path.relative_to(ROOT)).encode() + b"\0" + path.read_bytes())
    return h.hexdigest()[:12]


def _threading_layer() -> str:
    import numba
    import numpy as np

    @numba.njit(parallel=True)
    def touch(a):
        for i in numba.prange(a.size):
            a[i] = i

    touch(np.zeros(4))
    return numba.threading_layer()


# ------------------------------------------------------------------- reports
def markdown_table(headers: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    """A GitHub markdown table; floats are written with 3 significant digits."""

    def cell(x):
        if isinstance(x, float):
            return f"{x:.3g}"
        return str(x)

    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    lines += ["| " + " | ".join(cell(x) for x in row) + " |" for row in rows]
    return "\n".join(lines)


def met(value: float, target: float, at_least: bool = True) -> str:
    ok = value >= target if at_least else value <= target
    return "met" if ok else "**missed**"


def write_report(out: Path, name: str, title: str, body: str, machine: dict, quick: bool = False) -> Path:
    """Write ``out/<name>.md``: title, how to rerun, the machine, then ``body``; and the index.
    A ``name`` ``<script>-<part>`` is a part of the report of ``benchmarks/<script>.py``
    (``--only <part>``)."""
    out.mkdir(parents=True, exist_ok=True)
    machine = {**machine, "load average (1/5/15 min) at end": load_average()}
    head = [f"# {title}", ""]
    if quick:
        head += ["> **Smoke run (`--quick`)**: small problems, not representative figures.", ""]
    head += [
        f"Rerun: `{_rerun(name)}` (or `python -m benchmarks` for all reports; `--quick` for a smoke run).",
        "",
        "Machine:",
        "",
        markdown_table(["", ""], machine.items()),
        "",
    ]
    path = out / f"{name}.md"
    path.write_text("\n".join(head) + "\n" + body.rstrip() + "\n")
    write_index(out)
    return path


def _rerun(name: str) -> str:
    """The command that writes the report ``name`` (see :func:`write_report`)."""
    script, _, part = name.partition("-")
    return f"python -m benchmarks.{script}" + (f" --only {part}" if part else "")


def write_index(out: Path) -> Path:
    """``out/README.md``: the list of reports and how to rerun them. Reports in ``out``
    written by other scripts are listed too, so that rewriting the index keeps them."""
    rows = [(f"[{name}]({name}.md)", what) for name, _, what in REPORTS]
    ours = {f"{name}.md" for name, _, _ in REPORTS} | {"README.md"}
    for other in sorted(p for p in out.glob("*.md") if p.name not in ours):
        script = ROOT / "benchmarks" / f"{other.stem.partition('-')[0]}.py"
        what = f"written by `{_rerun(other.stem)}`" if script.exists() else "other report"
        rows.append((f"[{other.stem}]({other.name})", what))
    lines = [
        "# Benchmarks",
        "",
        "Generated by the scripts in `benchmarks/` (figures measured on the machine named in each report).",
        "",
        markdown_table(["report", "what"], rows),
        "",
        "Rerun from the repository root with the project installed (`pip install -e \".[plot]\"`):",
        "",
        "```bash",
        "python -m benchmarks                   # all reports: 5-10 minutes on 2 cores, 15-20 with the peers below",
        "python -m benchmarks --quick           # smoke run of every benchmark, about a minute",
        *(f"python -m benchmarks.{name:<18s}# {title.lower()} only" for name, title, _ in REPORTS),
        "```",
        "",
        "The work-precision report compares shockmix with two peers when they are installed (the `bench` extra;",
        "without them it measures shockmix alone and names the missing peers). PyClaw (`clawpack`) is built from",
        "source and needs a Fortran compiler:",
        "",
        "```bash",
        "sudo apt-get install -y gfortran            # Debian/Ubuntu; clawpack builds with meson-python + gfortran",
        "pip install -e \".[bench]\"                   # pyro-hydro, clawpack (about a minute to build), matplotlib",
        "python -m benchmarks.work_precision         # about 11 minutes on 2 shared cores, most of it pyro2",
        "```",
        "",
        "Other scripts in `benchmarks/` (e.g. `python -m benchmarks.verification`, the accuracy report in",
        "`docs/validation.md`) write their own reports and are not run by `python -m benchmarks`.",
        "",
        "Each writes `docs/benchmarks/<name>.md` (`--out DIR` elsewhere); the work-precision run also",
        "writes `work_precision.png`. Timings are medians of repeated runs; ratios (thread speed-ups,",
        "fractions of the memory roofline) come from measurements taken side by side in one run.",
        "On a shared machine the spread between repeats is in each table, and *other load* [cores] is",
        "the CPU that other processes and hypervisor steal took meanwhile (`/proc/stat` busy time less",
        "the benchmark's own); each benchmark first waits up to 30 s for that to drop below 0.25, and",
        "repeats that saw more are replaced by further ones (up to twice as many runs).",
        "Compare figures only within one report, and look at the `shockmix sources` digest in the",
        "machine table: it identifies the code measured.",
    ]
    path = out / "README.md"
    path.write_text("\n".join(lines) + "\n")
    return path
