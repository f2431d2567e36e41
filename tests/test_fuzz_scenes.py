"""Fuzzing (hypothesis): mutations of the built-in scenes (wrong types, random keys,
misspellings, extreme numbers, resized lists, deleted keys) on tiny grids are either
refused cleanly (SceneError / exit 2), stop cleanly (NumericalFailure / exit 3) or run;
never a traceback. Validation alone for 1000 scenes of every built-in; the CLI's main
function, in process, for 1-3 steps of the single-material built-ins on at most 16 cells."""

import contextlib
import copy
import io
import json
import math

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import shockmix  # noqa: E402
from shockmix.cli import main  # noqa: E402
from shockmix.registry import default_registry  # noqa: E402

pytestmark = pytest.mark.fuzz

REGISTRY = default_registry()
#: cells of the tiny grids per dimension (at most 16 cells)
TINY = {1: [16], 2: [4, 4], 3: [2, 2, 2]}
VALIDATED = 1000
STEPPED = 300
#: built-ins whose kernels compile in seconds (one material): the stepped ones
SINGLE_MATERIAL = ["sod", "lax", "sedov-2d", "sedov-cylindrical", "toro-1", "toro-2", "toro-3", "toro-4", "toro-5", "water-shock-tube"]


def tiny(name: str) -> dict:
    """The raw built-in scene ``name`` on a tiny grid, without output file, at most 3 steps."""
    scene = copy.deepcopy(REGISTRY.scenes[name].load())
    scene["grid"]["cells"] = list(TINY[len(scene["grid"]["cells"])])
    scene.setdefault("output", {}).pop("path", None)
    scene["run"]["max_steps"] = 3
    return scene


BASES = {name: tiny(name) for name in REGISTRY.scenes}
NAMES = sorted({word for scene in BASES.values() for word in json.dumps(scene).replace('"', " ").split() if word.isidentifier()} | set(REGISTRY.eos))

extreme = st.sampled_from([0, -1, 1e-300, -1e-300, 1e300, -1e300, 1e20, 2**63, -(2**63), math.inf, -math.inf, math.nan, -0.0, 0.5])
numbers = st.one_of(extreme, st.floats(allow_nan=True, allow_infinity=True), st.integers(-(10**6), 10**6))
leaves = st.one_of(st.none(), st.booleans(), numbers, st.text(max_size=10), st.sampled_from(NAMES))
values = st.recursive(leaves, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.sampled_from(NAMES) | st.text(max_size=6), inner, max_size=3), max_leaves=6)
#: grid sizes: small or of the wrong type, never big enough to be slow
cell_values = st.one_of(st.integers(-2, 6), st.lists(st.integers(-2, 6), min_size=0, max_size=4), leaves.filter(lambda v: not isinstance(v, int) or abs(v) < 8))


def paths(node, prefix=()):
    """Every key path of a nested mapping/list (the root included)."""
    yield prefix
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, child in items:
        yield from paths(child, (*prefix, key))


def get(node, path):
    for key in path:
        node = node[key]
    return node


def misspelt(draw, word: str) -> str:
    """``word`` with one character dropped, doubled or swapped for another."""
    if not word:
        return "x"
    i = draw(st.integers(0, len(word) - 1))
    kind = draw(st.sampled_from(["drop", "double", "swap"]))
    char = draw(st.sampled_from("abcdefghijklmnopqrstuvwxyz_"))
    return word[:i] + {"drop": "", "double": word[i] * 2, "swap": char}[kind] + word[i + 1 :]


@st.composite
def mutate(draw, scene: dict) -> dict:
    """``scene`` after 0-3 random mutations."""
    scene = copy.deepcopy(scene)
    for _ in range(draw(st.integers(0, 3))):
        path = draw(st.sampled_from(list(paths(scene))))
        node = get(scene, path)
        parent, key = (get(scene, path[:-1]), path[-1]) if path else (None, None)
        op = draw(st.sampled_from(["replace", "delete", "add_key", "misspell_key", "misspell_value", "scale", "resize"]))
        in_cells = path[:2] == ("grid", "cells")
        if op == "replace" and parent is not None:
            parent[key] = draw(cell_values if in_cells else values)
        elif op == "delete" and parent is not None:
            del parent[key]
        elif op == "add_key" and isinstance(node, dict):
            node[draw(st.sampled_from(NAMES) | st.text(min_size=1, max_size=8))] = draw(values)
        elif op == "misspell_key" and isinstance(parent, dict):
            parent[misspelt(draw, str(key))] = parent.pop(key)
        elif op == "misspell_value" and isinstance(node, str) and parent is not None:
            parent[key] = misspelt(draw, node)
        elif op == "scale" and isinstance(node, (int, float)) and not isinstance(node, bool) and parent is not None and not in_cells:
            parent[key] = node * draw(st.sampled_from([-1.0, 0.0, 1e-12, 1e-300, 1e12, 1e300]))
        elif op == "resize" and isinstance(node, list) and node and not in_cells:
            node.append(copy.deepcopy(node[-1])) if draw(st.booleans()) else node.pop()
    return scene


@settings(max_examples=VALIDATED, deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
@given(st.sampled_from(sorted(BASES)).flatmap(lambda name: mutate(BASES[name])))
def test_generated_scenes_validate_or_are_refused_cleanly(scene):
    try:
        shockmix.load_scene(scene)
    except shockmix.SceneError as err:
        assert str(err)


def stepped_run(scene: dict, tmp: str) -> tuple[int, str]:
    """Exit code and stderr of ``shockmix run`` on ``scene`` (a JSON file), in process."""
    path = f"{tmp}/scene.json"
    with open(path, "w") as f:
        json.dump(scene, f)
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["run", path])
    return code, err.getvalue()


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    return str(tmp_path_factory.mktemp("fuzz"))


@st.composite
def stepped_scenes(draw):
    scene = draw(st.sampled_from(SINGLE_MATERIAL).flatmap(lambda name: mutate(BASES[name])))
    if isinstance(scene.get("run"), dict):
        scene["run"]["max_steps"] = draw(st.integers(1, 3))
    if isinstance(scene.get("output"), dict):
        scene["output"].pop("path", None)  # no files written in places a mutation chose
    return scene


def test_unmutated_tiny_scenes_run(scratch):
    """The unmutated tiny scenes run (exit 0): the fuzzer starts from scenes that work."""
    for name in SINGLE_MATERIAL:
        assert stepped_run(BASES[name], scratch)[0] == 0, name


@settings(max_examples=STEPPED, deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
@given(scene=stepped_scenes())
def test_generated_scenes_run_or_stop_cleanly(scratch, scene):
    code, err = stepped_run(scene, scratch)
    assert code in (0, 2, 3), err
    assert "Traceback" not in err
    if code:
        assert err.startswith("shockmix: error: ")
