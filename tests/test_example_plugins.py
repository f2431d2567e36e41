"""The example plugin packages of docs/examples (one per kind: EOS, closure rule, phase
diagram, source) and a package written by ``shockmix new-plugin``, each installed by a
real ``pip install`` (into a temporary target folder put on ``sys.path``, so the test
environment is left as it was), discovered through its entry point, validated by the
schema and run in its demo scene by its own tests."""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import shockmix
from shockmix.cli import main as cli
from shockmix.registry import Registry, make_plugin_manager
from shockmix.scene import scene_json_schema

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "docs" / "examples"
#: example package -> (kind, component name)
PACKAGES = {
    "shockmix-tait": ("eos", "tait"),
    "shockmix-frozen": ("closure", "frozen"),
    "shockmix-pressure-threshold": ("phase_diagram", "pressure_threshold"),
    "shockmix-heater": ("source", "heater"),
}
GENERATED = ("eos", "covolume_gas")


def pip_install(target: Path, *packages: Path) -> None:
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--no-index", "--target", str(target), *map(str, packages)],
        check=True,
    )


def forget(module_prefix: str) -> None:
    for name in [m for m in sys.modules if m.split(".")[0].startswith(module_prefix)]:
        del sys.modules[name]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(target folder, registry) with the four examples and a new-plugin package installed."""
    work = tmp_path_factory.mktemp("plugins")
    assert cli(["new-plugin", *GENERATED, "--dir", str(work)]) == 0
    target = work / "site"
    pip_install(target, *(EXAMPLES / name for name in PACKAGES), work / "shockmix-covolume-gas")
    with pytest.MonkeyPatch.context() as mp:
        forget("shockmix_")
        mp.syspath_prepend(str(target))  # also invalidates importlib's (metadata) caches
        yield target, Registry.from_plugin_manager(make_plugin_manager())
    forget("shockmix_")
    importlib.invalidate_caches()


@pytest.mark.parametrize("package", [*PACKAGES, "shockmix-covolume-gas"])
def test_discovered_through_its_entry_point_with_its_distribution(installed, package):
    _, registry = installed
    kind, name = PACKAGES.get(package, GENERATED)
    assert name in registry[kind] and f"{name.replace('_', '-')}-demo" in registry.scenes or package == "shockmix-tait"
    provider = registry.providers[kind, name]
    assert (provider.package, provider.version) == (package, "0.1")


def test_schema_documents_every_example(installed):
    _, registry = installed
    schema = scene_json_schema(registry)
    for kind, name in [*PACKAGES.values(), GENERATED]:
        assert f'"const": "{name}"' in schema, name
    model = json.loads(schema)
    assert model["$defs"]["HeaterConfig"]["properties"]["power"]["description"] == "deposited power per unit volume [W/m^3]"


def test_example_scenes_validate(installed):
    _, registry = installed
    for name in ("frozen-demo", "pressure-threshold-demo", "heater-demo", "covolume-gas-demo", "tait-water-shock-tube"):
        scene = shockmix.load_scene(name, registry=registry)
        assert scene.run.t_end > 0.0


def test_heater_scene_runs_in_process(installed):
    """The source example in its demo scene: the closed box gains exactly the deposited energy."""
    _, registry = installed
    scene = shockmix.load_scene("heater-demo", registry=registry)
    result = shockmix.run(scene, registry=registry)
    d, source = result.diagnostics, scene.sources[0]
    assert "heater" in result.stages
    assert d["energy"][-1] - d["initial"]["energy"] == pytest.approx(source.power * 0.1 * min(source.stop, result.time), rel=1e-12)


@pytest.mark.slow
def test_the_packages_own_tests_pass_installed(installed):
    """Each example's tests and the generated package's tests, run by pytest in a process
    that sees the installed packages (its default registry discovers them; some 40 s of
    numba compilation in the fresh process)."""
    target, _ = installed
    folders = [EXAMPLES / name / "tests" for name in PACKAGES if (EXAMPLES / name / "tests").is_dir()]
    folders.append(target.parent / "shockmix-covolume-gas" / "tests")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(target), os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *map(str, folders)], env=env, capture_output=True, text=True, cwd=target.parent)
    print(done.stdout[-2000:])
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    assert " passed" in done.stdout and "failed" not in done.stdout


def test_new_plugin_refuses_bad_input(tmp_path, capsys):
    assert cli(["new-plugin", "eos", "Bad-Name", "--dir", str(tmp_path)]) == 2
    assert "NAME" in capsys.readouterr().err
    assert cli(["new-plugin", "source", "ok", "--dir", str(tmp_path)]) == 0
    assert cli(["new-plugin", "source", "ok", "--dir", str(tmp_path)]) == 2  # never overwritten
    assert "--dir" in capsys.readouterr().err
