"""The ``shockmix`` command line.

Exit codes: 0 success; 2 invalid input (the offending key named); 3 numerical
failure (after writing the last good state); 130 interrupted (after writing the
current state).
"""

from __future__ import annotations

import argparse
import sys
import time

from .driver import execute
from .errors import ShockmixError
from .registry import builtin_registry, default_registry
from .scene import load_scene, scene_json_schema
from .simulation import Simulation

DEFAULT_SCENE = "dupont-cylinder"


def _run(args) -> int:
    registry = default_registry()
    overrides = list(args.set)
    if args.output:
        overrides.append(f"output.path={args.output}")
    scene = load_scene(args.scene, overrides, registry)
    sim = Simulation(scene, registry)
    print(f"scene {args.scene}: {scene.ndim}D {scene.grid.geometry} grid {scene.grid.cells}, t_end = {scene.run.t_end:g} s")
    print("stages: " + " -> ".join(stage.name for stage in sim.stages))
    if args.dry_run:
        for stage in sim.stages:
            print(f"  {stage.name:10s} {stage.summary}")
        if sim.spare is not None:
            print("  (order 2: the stages run twice per step, averaged in conserved variables: Heun's SSP-RK2)")
        return 0
    start = time.perf_counter()
    result = execute(sim, scene.output.path, force=args.force, resume=args.resume)
    wall = time.perf_counter() - start
    d = result.diagnostics
    drift = abs(d["mass"][-1] - d["initial"]["mass"]) / abs(d["initial"]["mass"]) if result.steps else 0.0
    print(f"t = {result.time:.6g} s after {result.steps} steps ({d['rejected']} rejected) in {wall:.2f} s; relative mass change {drift:.2e}")
    if result.time < scene.run.t_end:
        print(f"stopped at run.max_steps = {scene.run.max_steps} before t_end")
    if scene.output.path:
        print(f"wrote {scene.output.path}")
    return 0


def _plugins(args) -> int:
    rows = [("name", "kind", "package", "version"), *default_registry().rows()]
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    for row in rows:
        print("  ".join(col.ljust(w) for col, w in zip(row, widths)).rstrip())
    return 0


def _schema(args) -> int:
    registry = builtin_registry() if args.builtin else default_registry()
    print(scene_json_schema(registry), end="")
    return 0


def _plot(args) -> int:
    from .plot import plot_run

    for out in plot_run(args.file, args.output):
        print(f"wrote {out}")
    return 0


def _validate_coolprop(args) -> int:
    from .validation.coolprop import main as validate_coolprop

    return validate_coolprop(args)


def _new_plugin(args) -> int:
    from .plugin_template import main as new_plugin

    return new_plugin(args)


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="shockmix", description=__doc__.splitlines()[0])
    sub = top.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scene file or a built-in scene")
    run.add_argument("scene", nargs="?", default=DEFAULT_SCENE, help=f"scene file (YAML/JSON) or built-in name (default {DEFAULT_SCENE})")
    run.add_argument("-o", "--output", help="HDF5 output file (sets output.path)")
    run.add_argument("--force", action="store_true", help="overwrite an existing output file")
    run.add_argument("--resume", action="store_true", help="continue the run stored in the output file from its checkpoint")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scene key (dotted path; value read as YAML)")
    run.add_argument("--dry-run", action="store_true", help="validate the scene and print the stage list")
    run.set_defaults(func=_run)
    sub.add_parser("plugins", help="list installed plugins").set_defaults(func=_plugins)
    schema = sub.add_parser("schema", help="print the JSON Schema of the scene format with every installed plugin")
    schema.add_argument("--builtin", action="store_true", help="only the plugins shipped with shockmix")
    schema.set_defaults(func=_schema)
    plot = sub.add_parser("plot", help="plot the snapshots of a run file (needs matplotlib)")
    plot.add_argument("file")
    plot.add_argument("-o", "--output", help="PNG file (default: next to the run file)")
    plot.set_defaults(func=_plot)
    validate = sub.add_parser("validate", help="validation suites of the equations of state against reference libraries")
    suites = validate.add_subparsers(dest="suite", required=True)
    coolprop = suites.add_parser("coolprop", help="errors of p, c, T against CoolProp HEOS (needs CoolProp, thermo, matplotlib)")
    coolprop.add_argument("--fluid", action="append", help="CoolProp fluid of the table (repeatable; default Water)")
    coolprop.add_argument("--out", default="validation-coolprop", help="report folder: summary.md, summary.csv, errors.csv.gz, PNGs (default ./validation-coolprop)")
    coolprop.add_argument("--size", choices=["small", "default"], default="default", help="table and state-grid size (small: a quick check)")
    coolprop.set_defaults(func=_validate_coolprop)
    new = sub.add_parser("new-plugin", help="write a plugin package skeleton with its tests (see shockmix.plugin_template)")
    new.add_argument("kind", choices=["eos", "closure", "phase_diagram", "source"])
    new.add_argument("name", help="component name (lower case, digits, _)")
    new.add_argument("--dir", default=".", help="where to write shockmix-<name>/ (default .)")
    new.set_defaults(func=_new_plugin)
    return top


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except ShockmixError as err:
        print(f"shockmix: error: {err}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print("shockmix: interrupted (state written)" if getattr(args, "output", None) else "shockmix: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
