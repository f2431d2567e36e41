"""Bad input is refused with exit code 2 and a message naming the offending key."""

import json

import pytest

from shockmix import SceneError, load_scene
from shockmix.cli import main

SOD = {
    "grid": {"cells": [50], "lower": [0.0], "upper": [1.0]},
    "materials": {"gas": {"eos": "ideal_gas", "gamma": 1.4}},
    "initial": [
        {"material": "gas", "rho": 1.0, "velocity": [0.0], "p": 1.0},
        {"material": "gas", "rho": 0.125, "velocity": [0.0], "p": 0.1, "region": {"box": {"lower": [0.5], "upper": [1.0]}}},
    ],
    "boundaries": {"x": ["transmissive", "transmissive"]},
    "run": {"t_end": 0.01},
}


def cli(tmp_path, capsys, *args, scene=SOD):
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    code = main(["run", str(path), *args])
    return code, capsys.readouterr().err


CASES = [
    ("materials.gas.eos=gass", "materials.gas.eos", ["ideal_gas", "stiffened_gas"]),
    ("grid.cellz=[3]", "grid.cellz", ["unknown key"]),
    ("initial.1.rho=-0.5", "initial.1.rho", ["greater than 0"]),
    ("initial.1.p=-0.1", "initial.1.p", ["greater than or equal to 0"]),
    ("grid.cells=[0]", "grid.cells.0", ["greater than 0"]),
    ("run.t_end=0", "run.t_end", ["greater than 0"]),
    ("materials.gas.gamma=0.9", "materials.gas.gamma", ["greater than 1"]),
    ("materials.gas.p_inf=1.0", "materials.gas.p_inf", ["unknown key"]),
    ("initial.1.material=air", "initial.1.material", ["unknown material 'air'"]),
    ("boundaries.y=[reflective,reflective]", "boundaries.y", ["no axis y"]),
    ("output.fields=[rho,v]", "output.fields", ["'v' is not a velocity component"]),
    ("output.fields=[T]", "materials.gas.cv", ["needs cv"]),
    ("output.times=[0.5]", "output.times.0", ["not inside"]),
    ("initial.1.region.box.lower=[0.5,0.0]", "initial.1.region.box.lower", ["needs 1 entry"]),
]


@pytest.mark.parametrize("override, key, words", CASES)
def test_refused_with_key(tmp_path, capsys, override, key, words):
    with pytest.raises(SceneError) as info:
        load_scene(SOD, [override])
    assert info.value.key == key
    for word in words:
        assert word in str(info.value)
    code, err = cli(tmp_path, capsys, "--set", override)
    assert code == 2
    assert key in err


def test_boundaries_missing_for_an_axis():
    scene = dict(SOD, boundaries={})
    with pytest.raises(SceneError) as info:
        load_scene(scene)
    assert info.value.key == "boundaries.x"


def test_unknown_scene_name_lists_builtins():
    with pytest.raises(SceneError, match="sod"):
        load_scene("no-such-scene")


def test_existing_output_is_left_untouched(tmp_path, capsys):
    out = tmp_path / "out.h5"
    out.write_bytes(b"precious")
    code, err = cli(tmp_path, capsys, "-o", str(out))
    assert code == 2 and "output.path" in err and "--force" in err
    assert out.read_bytes() == b"precious"
    code, _ = cli(tmp_path, capsys, "-o", str(out), "--force")
    assert code == 0 and out.read_bytes()[:8] == b"\x89HDF\r\n\x1a\n"


def test_malformed_override(tmp_path, capsys):
    code, err = cli(tmp_path, capsys, "--set", "run.t_end")
    assert code == 2 and "dotted.key=value" in err
