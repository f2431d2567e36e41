"""The plugin API boundary: built-in plugins import only the public API (``shockmix.plugin``)
and their own modules, exactly as a third-party package must; the core imports no plugin;
the registry refuses a plugin written for another API version, naming its package."""

from __future__ import annotations

import ast
import types
from pathlib import Path

import pytest

try:
    import tomllib
except ImportError:  # Python 3.10
    tomllib = pytest.importorskip("tomli")

import shockmix
from shockmix.errors import IncompatiblePluginError
from shockmix.plugin import API_VERSION, ComponentSpec, hookimpl
from shockmix.registry import Registry, make_plugin_manager

ROOT = Path(__file__).resolve().parents[1]
#: import package -> source folder (pyproject's package-dir)
PACKAGE_DIRS = {"shockmix.plugins": ROOT / "plugins", "shockmix.schemas": ROOT / "schemas", "shockmix": ROOT / "core"}
#: the core modules a plugin may import: the plugin API and the public validation tools
PUBLIC = ("shockmix.plugin", "shockmix.validation")


def module_name(path: Path) -> str:
    for package, folder in PACKAGE_DIRS.items():
        if path.is_relative_to(folder):
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            return ".".join([package, *parts])
    raise ValueError(path)


def imports(path: Path, source: str | None = None) -> list[str]:
    """Every module an ``import`` statement of the file (or of ``source`` in its place)
    names, relative imports resolved; ``from a import b`` gives ``a.b``, so a submodule
    imported by name counts."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text() if source is None else source, str(path))):
        if isinstance(node, ast.Import):
            out += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            out += [f"{base}.{alias.name}" for alias in node.names]
    return out


def entry_point_units() -> list[str]:
    """The plugin units: the modules (or packages) that the distribution's entry points name."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return sorted(project["entry-points"]["shockmix"].values())


def unit_of(module: str, units: list[str]) -> str:
    """The plugin unit holding ``module``: its entry-point module or package, else itself."""
    return next((u for u in units if module == u or module.startswith(u + ".")), module)


def violations(path: Path, source: str | None = None) -> list[str]:
    units = entry_point_units()
    own = unit_of(module_name(path), units)
    bad = []
    for target in imports(path, source):
        if target.startswith("shockmix.plugins."):
            if unit_of(target, units) != own and not unit_of(target, units).startswith(own + "."):
                bad.append(f"{target} (another plugin)")
        elif target.startswith("shockmix.") or target == "shockmix":
            public = any(target == p or target.startswith(p + ".") for p in PUBLIC)
            if not public or any(part.startswith("_") for part in target.split(".")):
                bad.append(f"{target} (not the plugin API)")
    return bad


PLUGIN_FILES = sorted((ROOT / "plugins").rglob("*.py"))


@pytest.mark.parametrize("path", PLUGIN_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_plugin_imports_only_the_api_and_itself(path):
    assert violations(path) == []


def test_the_walk_sees_a_violation():
    """The checker itself: a core internal, a private name and another plugin are caught,
    the API and the plugin's own modules are not."""
    source = "from shockmix.eos import Bounds\nfrom .stiffened_gas import build\nfrom shockmix.plugin import _x, NJIT\nfrom .coolprop_fluid import kernels\n"
    assert violations(ROOT / "plugins" / "eos" / "ideal_gas.py", source) == [
        "shockmix.eos.Bounds (not the plugin API)", "shockmix.plugins.eos.stiffened_gas.build (another plugin)",
        "shockmix.plugin._x (not the plugin API)", "shockmix.plugins.eos.coolprop_fluid.kernels (another plugin)",
    ]
    assert violations(ROOT / "plugins" / "eos" / "coolprop_fluid" / "eos.py", "from .kernels import evaluate\nfrom shockmix.plugin import NJIT\n") == []


@pytest.mark.parametrize("path", sorted((ROOT / "core").rglob("*.py")) + sorted((ROOT / "schemas").rglob("*.py")), ids=lambda p: str(p.relative_to(ROOT)))
def test_core_imports_no_plugin(path):
    assert [t for t in imports(path) if t.startswith("shockmix.plugins")] == []


@pytest.mark.parametrize("unit", entry_point_units())
def test_every_builtin_plugin_declares_the_api_version(unit):
    import importlib

    assert getattr(importlib.import_module(unit), "SHOCKMIX_API", None) == API_VERSION


def _plugin(name: str, api: str | None) -> types.ModuleType:
    module = types.ModuleType(name)
    if api is not None:
        module.SHOCKMIX_API = api

    @hookimpl
    def shockmix_scenes():
        yield from ()

    module.shockmix_scenes = shockmix_scenes
    return module


def test_registry_refuses_an_incompatible_plugin_naming_its_package():
    with pytest.raises(IncompatiblePluginError) as info:
        Registry.from_plugin_manager(make_plugin_manager(entry_points=False, plugins=[_plugin("old_plugin", "0.3")]))
    message = str(info.value)
    assert "old_plugin" in message and "'0.3'" in message and repr(API_VERSION) in message
    assert info.value.exit_code == 2


def test_registry_accepts_a_compatible_minor_version():
    registry = Registry.from_plugin_manager(make_plugin_manager(entry_points=False, plugins=[_plugin("new_minor", API_VERSION + ".4")]))
    assert dict(registry.scenes) == {}


def test_plugin_api_exports_exist():
    import shockmix.plugin as api

    missing = [name for name in api.__all__ if not hasattr(api, name)]
    assert missing == [] and isinstance(api.ComponentSpec("x", object, lambda c: c), ComponentSpec)
    assert shockmix.plugin.make_eos is shockmix.make_eos
