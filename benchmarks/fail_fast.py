"""Fail fast: wall time of the refusals of ``shockmix run`` that need no computation, each
in a fresh process (spawn to exit, the console script), with the exit code and the first
line of the message. Every one of them comes before the simulation is built, so none
waits for numba to load or a kernel to compile; the target is under a second each.

    python -m benchmarks.fail_fast [--quick]
"""

from __future__ import annotations

import subprocess
import tempfile
import time
from pathlib import Path

from .common import LoadMeter, begin, markdown_table, median, met, parse_args, quiet_repeats, spread, write_report
from .startup import cli

NAME, TITLE = "fail_fast", "Fail fast"
REPEATS = {False: 5, True: 1}
TARGET = 1.0  # wall [s], at most


def cases(tmp: Path) -> list[tuple[str, list[str]]]:
    """(what, arguments) of each refusal; the files they refuse are made here."""
    exists = tmp / "exists.h5"
    exists.write_bytes(b"not to be overwritten")
    scene = tmp / "scene.yaml"
    scene.write_text(
        "grid: {cells: [100], lower: [0.0], upper: [1.0]}\nmaterials: {gas: {eos: ideal_gas, gamma: 1.4}}\n"
        "initial: [{material: gas, rho: 1.0, p: 1.0}]\nboundaries: {x: [transmissive, transmissive]}\n"
        f"run: {{t_end: 0.1}}\noutput: {{path: {exists}}}\n"
    )
    stored = tmp / "stored.h5"
    subprocess.run([*cli(), "run", "sod", "-o", str(stored), "--quiet", "--set", "grid.cells=[50]", "--set", "run.max_steps=2"], check=True, capture_output=True)
    return [
        ("`-o` names an existing file (the default scene)", ["run", "-o", str(exists)]),
        ("the scene file's `output.path` exists", ["run", str(scene)]),
        ("`-o` into a missing folder", ["run", "sod", "-o", str(tmp / "missing" / "out.h5")]),
        ("unknown EOS (plugin availability)", ["run", "dupont-cylinder", "--set", "materials.copper.eos=mie_grueneisen"]),
        ("schema: a negative end time", ["run", "dupont-cylinder", "--set", "run.t_end=-1"]),
        ("`--resume` of a file holding another scene", ["run", "sod", "-o", str(stored), "--resume", "--set", "grid.cells=[60]"]),
        ("`--resume` of a missing file", ["run", "sod", "-o", str(tmp / "none.h5"), "--resume"]),
        ("(for scale) `shockmix --version`", ["--version"]),
    ]


def refusal(args: list[str]) -> tuple[tuple[float, int, str], float]:
    """(wall [s], exit code, first message line), and the other load meanwhile [cores]."""
    meter, start = LoadMeter(), time.perf_counter()
    out = subprocess.run([*cli(), *args], capture_output=True, text=True)
    wall = time.perf_counter() - start
    message = (out.stderr or out.stdout).strip().splitlines()[0] if (out.stderr or out.stdout).strip() else ""
    return (wall, out.returncode, message), meter.others()


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    machine = begin(args.quick)
    print("fail_fast: refusals in fresh processes ...", flush=True)
    rows, worst = [], 0.0
    with tempfile.TemporaryDirectory(prefix="shockmix-bench-") as tmp:
        for what, argv_ in cases(Path(tmp)):
            runs, loads, calls = quiet_repeats(lambda: refusal(argv_), REPEATS[args.quick])
            walls = [r[0] for r in runs]
            value = median(walls)
            codes = {r[1] for r in runs}
            message = runs[-1][2].replace(tmp, "$TMP").replace("|", "\\|")
            rows.append((what, f"{len(runs)} of {calls}", f"{value:.3f}", spread(walls), f"{max(loads):.2f}", "/".join(map(str, sorted(codes))),
                         message[:110], met(value, TARGET, at_least=False)))
            if "version" not in what:
                worst = max(worst, value)
    body = [
        "\n\n".join(__doc__.split("\n\n")[:1]).strip(),
        "",
        f"Measured on main before this report's change (the issue 'A newcomer's first hour'): `shockmix run -o dupont.h5`",
        "with dupont.h5 present took 12.4 s to refuse (the simulation was built, and its kernels compiled, first).",
        "",
        "The output-path refusals read only the command line and the scene file. The others need the validated",
        "scene, so they first import numba, the pydantic scene models and every plugin module (the schema is built",
        "from the installed plugins): about a second of imports on this machine, no compilation.",
        "",
        markdown_table(["refusal", "runs used of run", "wall (median) [s]", "spread", "other load, max of used [cores]", "exit",
                        "message", f"<= {TARGET:g} s"], rows),
    ]
    path = write_report(args.out, NAME, TITLE, "\n".join(body), machine, args.quick)
    return f"{path}: slowest refusal {worst:.2f} s (median)"


if __name__ == "__main__":
    print(main())
