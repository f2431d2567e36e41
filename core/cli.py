"""The shockmix command line.

Exit codes: 0 success; 2 invalid input (the offending key named); 3 numerical
failure (after writing the last good state); 130 interrupted (after writing the
current state).

Checks that need no computation (the output path, the scene's schema and plugins,
``--resume`` compatibility) come before the simulation is built, so a refusal does not
wait for the kernels to compile; numba and the plugins are imported only where needed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import SceneError, ShockmixError
from .metadata import version

DEFAULT_SCENE = "dupont-cylinder"


def _run(args) -> int:
    import contextlib
    import gc
    import os

    # a run calls no BLAS: OpenBLAS's threads would only spin at start-up beside the main one
    # (about 0.1 s of a core each); a value in the environment is kept
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from rich.console import Console

    from .io.checks import check_output_path, check_resumable, check_resume_source

    early = _named_output_path(args)
    if early and not args.dry_run:  # before the plugins load
        check_resume_source(early) if args.resume else check_output_path(early, force=args.force)
    from .registry import default_registry
    from .scene import load_scene

    registry = default_registry()
    overrides = list(args.set)
    if args.output:
        overrides.append(f"output.path={args.output}")
    scene = load_scene(args.scene, overrides, registry)  # schema, plugin names
    path = scene.output.path
    if path and not args.dry_run:
        check_resumable(path, scene) if args.resume else check_output_path(path, force=args.force)
    say = (lambda *a: None) if args.quiet else print
    say(f"scene {args.scene}: {scene.ndim}D {scene.grid.geometry} grid {scene.grid.cells}, t_end = {scene.run.t_end:g} s")
    from .driver import execute
    from .progress import CompileNotice, RunProgress
    from .simulation import Simulation
    from .summary import lines as summary_lines

    console = Console(highlight=False, force_terminal=True if args.progress else None)
    with CompileNotice(console, show=not args.quiet) as notice:
        sim = Simulation(scene, registry)
        # the modules, plugins and kernels loaded so far live to the end: the collector that the
        # run's diagnostics trigger, and the one at exit, need not traverse them again
        gc.freeze()
        say("stages: " + " -> ".join(stage.name for stage in sim.stages))
        if args.dry_run:
            for stage in sim.stages:
                say(f"  {stage.name:10s} {stage.summary}")
            if sim.spare is not None:
                say("  (order 2: the stages run twice per step, averaged in conserved variables: Heun's SSP-RK2)")
            return 0
        show = args.progress if args.progress is not None else (not args.quiet and sys.stdout.isatty())
        progress = RunProgress(sim, console) if show else None
        args.state_path = path
        with progress or contextlib.nullcontext():
            result = execute(sim, path, force=args.force, resume=args.resume, observer=progress)
    for line in summary_lines(result.summary):
        print(line)
    for line in notice.lines():
        say(line)
    if result.time < scene.run.t_end:
        print(f"stopped at run.max_steps = {scene.run.max_steps} before t_end")
    if path:
        print(f"wrote {path}")
    return 0


def _named_output_path(args):
    """The output path the command line or the scene file names, read without loading the
    plugins or the schema (None where it takes the validated scene to know it)."""
    if args.output:
        return args.output
    import yaml

    for text in reversed(args.set):
        key, _, value = text.partition("=")
        if key.strip() == "output.path":
            return yaml.safe_load(value)
    path = Path(args.scene)
    if path.suffix not in (".yaml", ".yml", ".json") or not path.is_file():
        return None
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError:
        return None  # load_scene names the parse error
    output = data.get("output") if isinstance(data, dict) else None
    named = output.get("path") if isinstance(output, dict) else None
    return named if isinstance(named, str) else None


def _plugins(args) -> int:
    from .registry import default_registry

    rows = [("name", "kind", "package", "version"), *default_registry().rows()]
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    for row in rows:
        print("  ".join(col.ljust(w) for col, w in zip(row, widths)).rstrip())
    return 0


def _schema(args) -> int:
    from .registry import builtin_registry, default_registry
    from .scene import scene_json_schema

    registry = builtin_registry() if args.builtin else default_registry()
    print(scene_json_schema(registry), end="")
    return 0


def _plot(args) -> int:
    from .plot import plot_run

    for out in plot_run(args.file, args.output, times=args.times):
        print(f"wrote {out}")
    return 0


def _info(args) -> int:
    from .io.info import info_lines

    print("\n".join(info_lines(args.file)))
    return 0


def _scene_show(args) -> int:
    from .registry import default_registry
    from .scene_template import scene_yaml

    registry = default_registry()
    if args.name not in registry.scenes:
        raise SceneError(f"{args.name!r} is not a built-in scene; built-in scenes: {', '.join(registry.scenes)}")
    print(scene_yaml(args.name, registry), end="")
    return 0


def _scene_list(args) -> int:
    from .registry import default_registry

    scenes = default_registry().scenes
    width = max(map(len, scenes))
    for name, spec in scenes.items():
        print(f"{name.ljust(width)}  {spec.summary.split(': ')[0].split('. ')[0][:100]}")
    return 0


def _validate_coolprop(args) -> int:
    from .validation.coolprop import main as validate_coolprop

    return validate_coolprop(args)


def _new_plugin(args) -> int:
    from .plugin_template import main as new_plugin

    return new_plugin(args)


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="shockmix", description="shockmix: shock-driven heterogeneous hydrodynamics (modified large-particles method)")
    top.add_argument("--version", action="version", version=f"shockmix {version()}")
    sub = top.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scene file or a built-in scene")
    run.add_argument("scene", nargs="?", default=DEFAULT_SCENE, help=f"scene file (YAML/JSON) or built-in name (default {DEFAULT_SCENE})")
    run.add_argument("-o", "--output", help="HDF5 output file (sets output.path)")
    run.add_argument("--force", action="store_true", help="overwrite an existing output file")
    run.add_argument("--resume", action="store_true", help="continue the run stored in the output file from its checkpoint")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scene key (dotted path; value read as YAML)")
    run.add_argument("--dry-run", action="store_true", help="validate the scene and print the stage list")
    shown = run.add_mutually_exclusive_group()
    shown.add_argument("--progress", action="store_true", default=None, help="show the progress display even when stdout is not a terminal")
    shown.add_argument("--quiet", action="store_true", help="no progress display, header or compile notice: the summary only")
    run.set_defaults(func=_run)
    sub.add_parser("plugins", help="list installed plugins").set_defaults(func=_plugins)
    schema = sub.add_parser("schema", help="print the JSON Schema of the scene format with every installed plugin")
    schema.add_argument("--builtin", action="store_true", help="only the plugins shipped with shockmix")
    schema.set_defaults(func=_schema)
    scene = sub.add_parser("scene", help="built-in scenes: list them, print one as a YAML template")
    scenes = scene.add_subparsers(dest="action", required=True)
    show = scenes.add_parser("show", help="print a built-in scene as commented YAML that runs as a scene file")
    show.add_argument("name")
    show.set_defaults(func=_scene_show)
    scenes.add_parser("list", help="the built-in scenes").set_defaults(func=_scene_list)
    plot = sub.add_parser("plot", help="plot the snapshots of a run file (needs matplotlib: pip install \"shockmix[plot]\")")
    plot.add_argument("file")
    plot.add_argument("-o", "--output", help="PNG file (default: next to the run file)")
    plot.add_argument("--times", type=float, nargs="+", metavar="T", help="2D/3D: the snapshots nearest these times [s] (default: first, middle, last)")
    plot.set_defaults(func=_plot)
    info = sub.add_parser("info", help="what a run file holds: scene, snapshots, totals, summary")
    info.add_argument("file")
    info.set_defaults(func=_info)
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
        written = getattr(args, "state_path", None)
        print("shockmix: interrupted (state written)" if written else "shockmix: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
