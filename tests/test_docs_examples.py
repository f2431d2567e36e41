"""Every example of the README and of docs/ runs: the code blocks are read from the files,
so an edit of a document is checked here. The commands that run the flagship or the 2D
Sedov blast for a minute or more run here with ``--set run.max_steps=3`` (and the Sedov
blast on 40 x 40 cells) appended; the
benchmark commands of docs/benchmarks/README.md (minutes each) and the worked plugin of
docs/plugins.md (tests/test_third_party_plugin.py) are not repeated here."""

import re
import shlex
from pathlib import Path

import numpy as np
import pytest
import yaml

import shockmix
from shockmix.cli import main
from shockmix.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
#: commands that run for a minute or more: shortened here
LONG = {
    "shockmix run": ["--set", "run.max_steps=3"],
    "shockmix run -o dupont.h5 --force": ["--set", "run.max_steps=3"],
    "shockmix run sedov-2d -o sedov.h5": ["--set", "run.max_steps=3", "--set", "grid.cells=[40,40]"],
}


def blocks(path, language):
    """The fenced code blocks of ``language`` in a Markdown file."""
    return re.findall(rf"```{language}\n(.*?)```", (ROOT / path).read_text(), flags=re.S)


def commands(block):
    """The ``shockmix ...`` commands of a bash block (parts of ``&&`` chains), comments removed."""
    parts = [part.strip() for line in block.splitlines() for part in line.split(" #")[0].split("&&")]
    return [part for part in parts if part.startswith("shockmix")]


def shell(line, capsys):
    """Run one command line through ``main`` (a ``> FILE`` redirect writes stdout there); its exit code."""
    target = None
    if " > " in line:
        line, target = (part.strip() for part in line.split(" > "))
    argv = shlex.split(line)[1:]
    argv += LONG.get(line, [])
    try:
        code = main(argv)
    except SystemExit as stop:  # --version
        code = stop.code
    out = capsys.readouterr().out
    if target:
        Path(target).write_text(out)
    return code


def test_readme_use_commands_run_in_order(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    use = next(b for b in blocks("README.md", "bash") if "scene show" in b)
    lines = commands(use)
    assert len(lines) >= 12
    for line in lines:
        assert shell(line, capsys) == 0, line
    for written in ("sedov.h5", "sedov.xdmf", "my_scene.yaml", "out.h5", "out.png"):
        assert (tmp_path / written).is_file(), written


def test_readme_quick_start_and_dupont_commands(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    first = commands(blocks("README.md", "bash")[0])
    assert first == ["shockmix run -o dupont.h5 --force"]
    for line in first + commands(blocks("docs/dupont.md", "bash")[0]):
        assert shell(line, capsys) == 0, line
    assert (tmp_path / "dupont.png").is_file() and (tmp_path / "dupont-histories.png").is_file()


def test_readme_python_example():
    (code,) = [b for b in blocks("README.md", "python")]
    namespace = {}
    exec(code, namespace)
    result = namespace["result"]
    assert result.fields["rho"].shape == (800,) and result.summary["conservation"]["mass"]["residual"] <= 1e-12


def test_scene_format_example_with_the_readme_overrides(tmp_path, monkeypatch, capsys):
    """The scene of docs/scene_format.md with the README's --set grid.cells=[800] --set run.t_end=0.1."""
    monkeypatch.chdir(tmp_path)
    (example,) = blocks("docs/scene_format.md", "yaml")
    Path("my_scene.yaml").write_text(example)
    assert main(["run", "my_scene.yaml", "--set", "grid.cells=[800]", "--set", "run.t_end=0.1"]) == 0
    assert "wrote out.h5" in capsys.readouterr().out
    import h5py

    with h5py.File("out.h5") as h5:
        times = [h5["snapshots"][n].attrs["time"] for n in sorted(h5["snapshots"])]
    assert times == [0.0, 0.1]  # output.times = [0.1] = t_end: the final snapshot, written once
    assert main(["run", "my_scene.yaml", "--force", "--set", "output.times=[0.3]"]) == 2
    assert "output.times.0: 0.3 is not inside (0, t_end = 0.2]" in capsys.readouterr().err


def test_phase_diagram_example_of_carbon_md():
    (fragment,) = blocks("docs/carbon.md", "yaml")
    scene = shockmix.registry.default_registry().scenes["dupont-cylinder"].load()
    scene["phase_diagrams"] = [yaml.safe_load(fragment)]
    scene["run"]["max_steps"] = 3
    scene["output"]["times"] = []
    result = shockmix.run(scene)
    assert result.steps == 3 and load_scene(scene).phase_diagrams[0].rate == 1.0e7


def test_programmed_burn_example_of_materials_md():
    (fragment,) = blocks("docs/materials.md", "yaml")
    scene = yaml.safe_load(fragment)
    scene.update(grid={"cells": [100], "lower": [0.0], "upper": [0.05]}, boundaries={"x": ["reflective", "transmissive"]},
                 numerics={"artificial_viscosity": {}}, run={"t_end": 2.0e-6})
    result = shockmix.run(scene)
    assert result.time == pytest.approx(2.0e-6) and np.max(result.fields["p"]) > 1e10
