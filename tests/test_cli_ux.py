"""The command line a newcomer meets: --version, --help, scene show/list, info, refusals
before the simulation is built, plot errors (exit 2, no traceback), plots, the progress
display and the compile notice, the interrupt message."""

import builtins
import importlib.metadata
import importlib.util
import json
import sys

import h5py
import numpy as np
import pytest
import yaml
from numba import njit
from rich.console import Console

import shockmix
from shockmix import simulation
from shockmix.cli import main, parser
from shockmix.exact import ExactRiemannSolver, RiemannState
from shockmix.plot import chosen_snapshots, riemann_of_scene
from shockmix.progress import CompileNotice
from shockmix.registry import default_registry
from shockmix.scene import load_scene


@pytest.fixture
def no_simulation(monkeypatch):
    """Fail the test if a Simulation is built (a refusal must come before any compile)."""

    def refuse(self, *args, **kwargs):
        raise AssertionError("the Simulation was built before the refusal")

    monkeypatch.setattr(simulation.Simulation, "__init__", refuse)


def sod_file(tmp_path, **changes):
    data = default_registry().scenes["sod"].load()
    data["grid"]["cells"] = [50]
    data.update(changes)
    path = tmp_path / "sod.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_version(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"shockmix {importlib.metadata.version('shockmix')}"


def test_help_has_no_rest_markup():
    top = parser()
    texts = [top.format_help()]
    for action in top._subparsers._group_actions:
        texts += [p.format_help() for p in action.choices.values()]
    assert all("``" not in text and ":mod:" not in text for text in texts)
    assert "--quiet" in "".join(texts) and "--progress" in "".join(texts)


@pytest.mark.parametrize("name", sorted(default_registry().scenes))
def test_scene_show_round_trips_into_the_same_scene(name, tmp_path, capsys):
    assert main(["scene", "show", name]) == 0
    text = capsys.readouterr().out
    assert text.startswith("# shockmix scene") and "\n# " in text.split("\n", 3)[3]  # commented keys
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    assert load_scene(path).model_dump() == load_scene(name).model_dump()


def test_scene_show_unknown_and_list(capsys):
    assert main(["scene", "show", "sodd"]) == 2
    assert "'sodd' is not a built-in scene" in capsys.readouterr().err
    assert main(["scene", "list"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in default_registry().scenes)


def test_existing_output_refused_before_anything_is_built(tmp_path, capsys, no_simulation):
    out = tmp_path / "run.h5"
    out.write_bytes(b"keep")
    assert main(["run", "-o", str(out)]) == 2
    assert "exists; pass --force" in capsys.readouterr().err and out.read_bytes() == b"keep"
    # the output path given in the scene file: refused after the schema check, still before the build
    scene = sod_file(tmp_path, output={"path": str(out)})
    assert main(["run", str(scene)]) == 2
    assert "output.path" in capsys.readouterr().err and out.read_bytes() == b"keep"


def test_other_refusals_before_the_build(tmp_path, capsys, no_simulation):
    assert main(["run", "sod", "-o", str(tmp_path / "missing" / "run.h5")]) == 2
    assert "folder" in capsys.readouterr().err
    assert main(["run", "sod", "--set", "materials.gas.eos=ideal_gaz"]) == 2  # plugin availability
    assert "materials.gas" in capsys.readouterr().err
    assert main(["run", "sod", "-o", str(tmp_path / "none.h5"), "--resume"]) == 2
    assert "nothing to resume" in capsys.readouterr().err


def test_resume_of_another_scene_refused_before_the_build(tmp_path, capsys, monkeypatch):
    out = tmp_path / "run.h5"
    assert main(["run", "sod", "-o", str(out), "--quiet", "--set", "grid.cells=[50]", "--set", "run.max_steps=5"]) == 0
    monkeypatch.setattr(simulation.Simulation, "__init__", lambda *a, **k: (_ for _ in ()).throw(AssertionError("built")))
    assert main(["run", "sod", "-o", str(out), "--resume", "--set", "grid.cells=[60]"]) == 2
    assert "differs" in capsys.readouterr().err


def test_plot_errors_exit_2_with_the_fix_named(tmp_path, capsys, monkeypatch):
    run = tmp_path / "run.h5"
    assert main(["run", "sod", "-o", str(run), "--quiet", "--set", "grid.cells=[50]"]) == 0
    capsys.readouterr()
    cases = [
        (["plot", str(tmp_path / "absent.h5")], "does not exist"),
        (["plot", str(sod_file(tmp_path))], "is a scene file"),
        (["plot", str(run), "-o", str(tmp_path / "nowhere" / "x.png")], "folder"),
        (["plot", str(run.with_suffix(".xdmf"))], "not an HDF5 file"),
    ]
    for argv, words in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert words in err and "Traceback" not in err
    real_import = builtins.__import__
    monkeypatch.delitem(sys.modules, "matplotlib", raising=False)
    monkeypatch.setattr(builtins, "__import__", lambda name, *a, **k: (_ for _ in ()).throw(ImportError(name)) if name.startswith("matplotlib") else real_import(name, *a, **k))
    assert main(["plot", str(run)]) == 2
    assert 'pip install "shockmix[plot]"' in capsys.readouterr().err


def test_plots_of_1d_and_2d_runs(tmp_path, capsys):
    one = tmp_path / "wa.h5"
    assert main(["run", "water-air-shock-tube", "-o", str(one), "--quiet", "--set", "grid.cells=[60]", "--set", "output.fields=[rho,u,p,alpha,Y]"]) == 0
    assert main(["plot", str(one)]) == 0
    two = tmp_path / "sedov.h5"
    assert main(["run", "sedov-2d", "-o", str(two), "--quiet", "--set", "grid.cells=[16,16]", "--set", "run.t_end=0.2", "--set", "output.times=[0.05,0.1]"]) == 0
    assert main(["plot", str(two), "--times", "0.1", "0.2"]) == 0
    out = capsys.readouterr().out
    for png in (one.with_suffix(".png"), two.with_suffix(".png")):
        assert f"wrote {png}" in out and png.read_bytes()[:4] == b"\x89PNG"
    with h5py.File(two) as h5:
        times = np.array([h5["snapshots"][n].attrs["time"] for n in sorted(h5["snapshots"])])
    assert list(times[chosen_snapshots(times, [0.1, 0.2])]) == [0.1, 0.2]
    assert chosen_snapshots(times) == [0, 2, 3]


def test_exact_solution_where_the_scene_is_a_riemann_problem():
    sod = json.loads(load_scene("sod").model_dump_json())
    exact = riemann_of_scene(sod)
    x = np.linspace(0.0, 1.0, 11)
    rho, u, p = exact(x, 0.2)
    want = ExactRiemannSolver(RiemannState(1.0, 0.0, 1.0, 1.4), RiemannState(0.125, 0.0, 0.1, 1.4)).sample((x - 0.5) / 0.2)
    assert np.array_equal(rho, want[0]) and np.array_equal(p, want[2])
    assert riemann_of_scene(json.loads(load_scene("water-shock-tube").model_dump_json())) is not None
    for name in ("water-air-shock-tube", "sedov-2d", "dupont-cylinder"):
        assert riemann_of_scene(json.loads(load_scene(name).model_dump_json())) is None


def test_info(tmp_path, capsys):
    out = tmp_path / "run.h5"
    assert main(["run", "sod", "-o", str(out), "--quiet", "--set", "grid.cells=[50]"]) == 0
    capsys.readouterr()
    assert main(["info", str(out)]) == 0
    text = capsys.readouterr().out
    assert "snapshots: 3" in text and "0002  t = 2.000000e-01 s" in text and "conservation residual" in text
    assert main(["info", str(tmp_path / "absent.h5")]) == 2


def test_progress_forced_and_off_when_not_a_terminal(tmp_path, capsys):
    scene = sod_file(tmp_path)
    assert main(["run", str(scene), "--progress"]) == 0
    shown = capsys.readouterr().out
    assert "step" in shown and "rejected 0" in shown and "anomalies 0" in shown and "ETA" in shown
    assert main(["run", str(scene)]) == 0
    plain = capsys.readouterr().out
    assert "ETA" not in plain and "conservation residual" in plain
    assert main(["run", str(scene), "--quiet"]) == 0
    quiet = capsys.readouterr().out
    assert "stages:" not in quiet and "conservation residual" in quiet


def load_kernel_module(path):
    """A fresh module object from ``path`` (the same module name each time, so numba's cache
    index of its kernels is the same file)."""
    spec = importlib.util.spec_from_file_location("shockmix_test_kernels", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_compile_notice_only_on_a_cache_miss(tmp_path):
    console = Console(record=True, width=200)
    source = tmp_path / "kernels.py"
    source.write_text("from numba import njit\n\n\n@njit(cache=True)\ndef add(x):\n    return x + 2.0\n")
    with CompileNotice(console) as first:
        kernels = load_kernel_module(source)
        assert kernels.add(1.0) == 3.0 and kernels.add(2.0) == 4.0
    assert first.kernels == 1 and first.seconds > 0.0 and first.per_run == 0
    assert console.export_text(clear=False).count("compiling kernels") == 1
    with CompileNotice(console) as second:
        assert load_kernel_module(source).add(1.0) == 3.0  # a new dispatcher, loaded from the cache
    assert second.kernels == 0 and second.seconds == 0.0
    assert console.export_text(clear=False).count("compiling kernels") == 1

    @njit
    def uncached(x):
        return x + 1.0

    with CompileNotice(console) as third:
        uncached(1.0)
    assert third.per_run == 1 and third.kernels == 0 and "per-run" in third.lines()[0]
    text = console.export_text(clear=False)
    assert text.count("compiling kernels") == 1 and text.count("per-run kernels") == 1


def test_interrupt_with_the_output_path_in_the_scene_says_state_written(tmp_path, capsys, monkeypatch):
    out = tmp_path / "run.h5"
    scene = sod_file(tmp_path, output={"path": str(out), "fields": ["rho", "p"], "times": [0.02, 0.05]})
    advance = simulation.Simulation.advance  # the driver's call between output times (a march of steps in 1D)
    stopped_at = []

    def interrupted(self):
        if self.n >= 7:
            stopped_at.append(self.n)
            raise KeyboardInterrupt
        return advance(self)

    monkeypatch.setattr(simulation.Simulation, "advance", interrupted)
    assert main(["run", str(scene)]) == 130
    assert "interrupted (state written)" in capsys.readouterr().err
    with h5py.File(out) as h5:
        last = h5["snapshots"][sorted(h5["snapshots"])[-1]]
        assert last.attrs["step"] == stopped_at[0] >= 7 and "summary" in h5
