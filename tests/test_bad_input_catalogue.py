"""The bad-input catalogue: every refusal, through the API (SceneError) and the CLI
(exit 2), names the key, shows the value given and, for a misspelt name or key, the
nearest known one.

Each case is (id, scene, args, key, words): ``scene`` is a list of ``dotted.key=value``
overrides of a small Sod scene (written to a scene file) or the text of a scene file;
``args`` are extra CLI arguments; ``{tmp}`` stands for the test's temporary folder.
"""

import json

import pytest

import shockmix
from shockmix.cli import main
from shockmix.scene import apply_override, parse_override

SOD = {
    "grid": {"cells": [8], "lower": [0.0], "upper": [1.0]},
    "materials": {"gas": {"eos": "ideal_gas", "gamma": 1.4}},
    "initial": [
        {"material": "gas", "rho": 1.0, "velocity": [0.0], "p": 1.0},
        {"material": "gas", "rho": 0.125, "velocity": [0.0], "p": 0.1, "region": {"box": {"lower": [0.5], "upper": [1.0]}}},
    ],
    "boundaries": {"x": ["transmissive", "transmissive"]},
    "run": {"t_end": 0.01},
}
WATER_TABLE = "{eos: coolprop, fluid: Water, table: {n_rho_vapour: 48, n_rho_dense: 24, n_e: 24, n_liquid_rows: 32, n_liquid_rho: 24, n_sat: 64, n_bot: 128}}"

CASES = [
    # malformed files
    ("yaml-syntax", "grid: {cells: [8], lower: [0.0]\nmaterials: {gas: {eos: ideal_gas}}\n", [], None, ["line 2, column 1: ", "expected ',' or '}'", "scene.yaml"]),
    ("yaml-not-a-mapping", "- 1\n- 2\n", [], None, ["does not hold a mapping", "list"]),
    ("json-syntax", '{"grid": {"cells": [8],}}', [], None, ["line 1, column 24", "scene.json"]),
    # misspelt names: the value given and the nearest known name
    ("boundary-kind", ["boundaries.x=[transmisive, transmissive]"], [], "boundaries.x.0", ["'transmisive' is not one of", "did you mean 'transmissive'?"]),
    ("eos-name", ["materials.gas.eos=idealgas"], [], "materials.gas.eos", ["'idealgas' is not one of", "'stiffened_gas'", "did you mean 'ideal_gas'?"]),
    ("eos-missing", ["materials.gas={gamma: 1.4}"], [], "materials.gas.eos", ["missing", "'ideal_gas'"]),
    ("eos-preset", ["materials.gas={eos: mie_gruneisen, preset: coper}"], [], "materials.gas.preset", ["'coper'", "did you mean 'copper'?"]),
    ("closure-name", ["closure={rule: presure_relaxation}"], [], "closure.rule", ["'presure_relaxation'", "did you mean 'pressure_relaxation'?"]),
    ("source-name", ["sources=[{type: programed_burn, material: gas}]"], [], "sources.0.type", ["'programed_burn'", "did you mean 'programmed_burn'?"]),
    ("phase-name", ["phase_diagrams=[{type: graphite_diamon}]"], [], "phase_diagrams.0.type", ["'graphite_diamon'", "did you mean 'graphite_diamond'?"]),
    ("geometry", ["grid.geometry=cartesain"], [], "grid.geometry", ["'cartesain'", "did you mean 'cartesian'?"]),
    ("limiter", ["numerics.limiter=minmd"], [], "numerics.limiter", ["'minmd'", "did you mean 'minmod'?"]),
    ("output-field", ["output.fields=[rho, rh]"], [], "output.fields.1", ["'rh' is not one of", "did you mean 'rho'?"]),
    ("material-reference", ["initial.1.material=gass"], [], "initial.1.material", ["unknown material 'gass'", "did you mean 'gas'?"]),
    ("material-empty", ["initial.1.material=''"], [], "initial.1.material", ["at least 1 character", "got ''"]),
    ("builtin-scene", "sodd", [], None, ["'sodd' is neither a scene file nor a built-in scene", "did you mean 'sod'?"]),
    # unknown keys, with the nearest known key
    ("top-key", ["numerix={order: 1}"], [], "numerix", ["unknown key 'numerix'", "did you mean 'numerics'?"]),
    ("grid-key", ["grid.cellz=[3]"], [], "grid.cellz", ["unknown key 'cellz' (value [3])", "did you mean 'cells'?"]),
    ("eos-parameter", ["materials.gas.gama=1.4"], [], "materials.gas.gama", ["unknown key 'gama' (value 1.4)", "did you mean 'gamma'?"]),
    ("eos-foreign-parameter", ["materials.gas.p_inf=1.0"], [], "materials.gas.p_inf", ["unknown key 'p_inf' (value 1.0)", "known keys: eos, spall_strength, gamma, cv"]),
    ("region-key", ["initial.1.region={bx: {lower: [0.5], upper: [1.0]}}"], [], "initial.1.region.bx", ["unknown key 'bx'", "did you mean 'box'?"]),
    ("closure-key", ["closure={rule: pressure_relaxation, tolerence: 1e-9}"], [], "closure.tolerence", ["(value 1e-09)", "did you mean 'tolerance'?"]),
    # wrong types
    ("cells-type", ["grid.cells=many"], [], "grid.cells", ["valid list", "got 'many'"]),
    ("t_end-type", ["run.t_end=fast"], [], "run.t_end", ["valid number", "got 'fast'"]),
    ("max_steps-fraction", ["run.max_steps=1.5"], [], "run.max_steps", ["valid integer", "got 1.5"]),
    ("material-type", ["materials.gas=5"], [], "materials.gas", ["valid dictionary", "got 5"]),
    # out-of-range parameters
    ("cfl", ["run.cfl=2"], [], "run.cfl", ["less than or equal to 1", "got 2"]),
    ("gamma", ["materials.gas.gamma=0.9"], [], "materials.gas.gamma", ["greater than 1", "got 0.9"]),
    ("cells-zero", ["grid.cells=[0]"], [], "grid.cells.0", ["greater than 0", "got 0"]),
    ("t_end-negative", ["run.t_end=-1e-3"], [], "run.t_end", ["greater than 0", "got -0.001"]),
    ("output-time", ["output.times=[0.5]"], [], "output.times.0", ["0.5 is not inside (0, t_end = 0.01]"]),
    ("velocity-nan", ["initial.0.velocity=[.nan]"], [], "initial.0.velocity.0", ["finite number", "got nan"]),
    ("t_end-infinite", ["run.t_end=.inf"], [], "run.t_end", ["finite number", "got inf"]),
    ("grid-inverted", ["grid.upper=[-1.0]"], [], "grid.upper.0", ["-1.0 must exceed lower[0] = 0.0"]),
    # negative densities and pressures, states outside an EOS table
    ("density-negative", ["initial.1.rho=-0.5"], [], "initial.1.rho", ["greater than 0", "got -0.5"]),
    ("pressure-negative", ["initial.1.p=-0.1"], [], "initial.1.p", ["greater than or equal to 0", "got -0.1"]),
    ("constituent-density", ["initial.1={constituents: [{material: gas, alpha: 0.5, rho: -1}, {material: gas, alpha: 0.5, rho: 1}], p: 1}"], [], "initial.1.constituents.0.rho", ["greater than 0", "got -1"]),
    ("outside-eos-table", ["materials.gas=" + WATER_TABLE, "initial.0.rho=5000.0", "initial.0.p=1.0e5", "initial.1.rho=1000.0", "initial.1.p=1.0e5"], [], "initial.0", ["rho = 5000.0 kg/m^3, p = 100000.0 Pa is not an admissible state of 'gas'", "eos coolprop: rho in ("]),
    # regions outside the domain, mismatched dimensions
    ("box-outside", ["initial.1.region.box={lower: [2.0], upper: [3.0]}"], [], "initial.1.region.box", ["outside the domain", "[2.0, 3.0] along axis x", "[0.0, 1.0]"]),
    ("sphere-outside", ["initial.1.region={sphere: {center: [-3.0], radius: 1.0}}"], [], "initial.1.region.sphere", ["outside the domain", "[-4.0, -2.0]"]),
    ("box-inverted", ["initial.1.region.box.lower=[1.5]"], [], "initial.1.region.box.upper.0", ["1.0 must exceed lower[0] = 1.5"]),
    ("velocity-length", ["initial.0.velocity=[0.0, 0.0]"], [], "initial.0.velocity", ["needs 1 entry", "got [0.0, 0.0]"]),
    ("lower-length", ["grid.lower=[0.0, 0.0]"], [], "grid.lower", ["needs 1 entry", "got [0.0, 0.0]"]),
    ("cells-vs-upper", ["grid.cells=[8, 8]"], [], "grid.lower", ["needs 2 entries", "cells = [8, 8]", "got [0.0]"]),
    ("region-length", ["initial.1.region.box.lower=[0.5, 0.2]"], [], "initial.1.region.box.lower", ["needs 1 entry", "got [0.5, 0.2]"]),
    ("boundary-axis", ["boundaries.y=[reflective, reflective]"], [], "boundaries.y", ["no axis y"]),
    ("probe-outside", ["output.probes=[{name: a, point: [2.0]}]"], [], "output.probes.0.point", ["2.0 lies outside the grid"]),
    # output paths
    ("output-missing-folder", ["output.path={tmp}/no/such/run.h5"], [], "output.path", ["/no/such/run.h5", "does not exist"]),
    ("output-directory", ["output.path={tmp}"], ["--force"], "output.path", ["is a directory"]),
    ("output-sidecar-name", ["output.path={tmp}/run.xdmf"], [], "output.path", ["run.xdmf", "sidecar"]),
    ("output-exists", ["output.path={tmp}/scene.json"], [], "output.path", ["scene.json' exists", "--force"]),
    # overrides on the command line
    ("override-form", [], ["--set", "run.t_end"], None, ["'run.t_end' is not of the form dotted.key=value"]),
    ("override-through-scalar", [], ["--set", "run.t_end.x=1"], "run.t_end.x", ["no such key to override", "0.01"]),
]


def scene_source(tmp_path, scene):
    """The scene argument of a case: a built-in name, or a scene file written to ``tmp_path``."""
    if isinstance(scene, list):
        data = json.loads(json.dumps(SOD))
        for text in scene:
            apply_override(data, *parse_override(text.replace("{tmp}", str(tmp_path))))
        path = tmp_path / "scene.json"
        path.write_text(json.dumps(data))
        return str(path)
    if "\n" in scene or scene.startswith("{"):
        path = tmp_path / ("scene.json" if scene.startswith("{") else "scene.yaml")
        path.write_text(scene)
        return str(path)
    return scene


def test_the_catalogue_is_complete():
    assert len(CASES) >= 25 and len({case[0] for case in CASES}) == len(CASES)


@pytest.mark.parametrize("scene, args, key, words", [case[1:] for case in CASES], ids=[case[0] for case in CASES])
def test_refusal_names_key_value_and_suggestion(tmp_path, capsys, scene, args, key, words):
    source = scene_source(tmp_path, scene)
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    if "--set" not in args:  # the API takes the same scene; command-line overrides are the CLI's
        with pytest.raises(shockmix.SceneError) as info:
            shockmix.run(source, force="--force" in args)
        assert info.value.key == key
        for word in words:
            assert word in str(info.value)
    code = main(["run", source, *args])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith("shockmix: error: ") and "Traceback" not in err
    if key is not None:
        assert f"{key}: " in err
    for word in words:
        assert word in err
