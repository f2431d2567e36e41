"""Plugin manager factory and the immutable registry of installed components.

No module-level manager exists: :func:`make_plugin_manager` builds a fresh one and
:func:`default_registry` caches the registry of everything installed, so tests can
build a registry with exactly the plugins they want.
"""

from __future__ import annotations

import functools
import os
import typing
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Iterable, Mapping

import pluggy

from . import hookspecs
from .errors import IncompatiblePluginError, PluginConflictError
from .specs import ComponentSpec, SceneSpec

#: kind of component -> hook that yields it
HOOKS: Mapping[str, str] = MappingProxyType(
    {
        "eos": "shockmix_eos",
        "closure": "shockmix_closures",
        "phase_diagram": "shockmix_phase_diagrams",
        "source": "shockmix_sources",
        "scene": "shockmix_scenes",
    }
)


def make_plugin_manager(
    *, entry_points: bool = True, plugins: Iterable[object] = (), blocked: Iterable[str] = ()
) -> pluggy.PluginManager:
    """A fresh plugin manager: hook specs added, ``plugins`` registered, then (optionally)
    every entry point of group ``shockmix`` loaded (built-ins included) except the
    entry-point names in ``blocked``."""
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    for name in blocked:
        pm.set_blocked(name)
    for plugin in plugins:
        pm.register(plugin)
    if entry_points:
        pm.load_setuptools_entrypoints(hookspecs.PROJECT)
    pm.check_pending()
    return pm


#: environment variable: comma-separated entry-point names that the default registry skips
BLOCK_ENV = "SHOCKMIX_BLOCK_PLUGINS"


def _check_api(plugin, provider: "Provider") -> None:
    """Refuse a plugin module whose declared ``SHOCKMIX_API`` is not :data:`~shockmix.hookspecs.API_VERSION`."""
    declared = getattr(plugin, "SHOCKMIX_API", None)
    if declared is not None and not hookspecs.compatible(declared):
        raise IncompatiblePluginError(
            f"plugin package {provider} ({getattr(plugin, '__name__', plugin)!s}) is written for shockmix plugin API "
            f"{declared!r}, this shockmix provides {hookspecs.API_VERSION!r}; upgrade or uninstall {provider.package}, "
            f"or block its entry point with {BLOCK_ENV}=<name>"
        )


def _check_tag(kind: str, spec, provider: "Provider") -> None:
    """An EOS spec's name must be the ``eos`` literal of its config model."""
    if kind != "eos":
        return
    tags = typing.get_args(spec.config_model.model_fields["eos"].annotation)
    if tags != (spec.name,):
        raise PluginConflictError(f"{provider} declares EOS {spec.name!r} with a config model tagged eos: {tags}; they must agree")


@dataclass(frozen=True)
class Provider:
    """Where a component comes from: the distribution (or plugin name) and its version."""

    package: str
    version: str

    def __str__(self) -> str:
        return f"{self.package} {self.version}"


@dataclass(frozen=True, eq=False)
class Registry:
    """Read-only mapping of every component by kind and name, with its provider."""

    components: Mapping[str, Mapping[str, ComponentSpec | SceneSpec]]
    providers: Mapping[tuple[str, str], Provider] = field(default_factory=dict)

    @classmethod
    def from_plugin_manager(cls, pm: pluggy.PluginManager) -> "Registry":
        dists = {id(plugin): Provider(dist.project_name, dist.version) for plugin, dist in pm.list_plugin_distinfo()}
        for plugin in pm.get_plugins():
            _check_api(plugin, dists.get(id(plugin), Provider(pm.get_name(plugin) or str(plugin), "unversioned")))
        components: dict[str, dict] = {}
        providers: dict[tuple[str, str], Provider] = {}
        for kind, hook_name in HOOKS.items():
            found: dict[str, ComponentSpec | SceneSpec] = {}
            for impl in getattr(pm.hook, hook_name).get_hookimpls():
                provider = dists.get(id(impl.plugin), Provider(impl.plugin_name, "unversioned"))
                for spec in impl.function() or ():
                    _check_tag(kind, spec, provider)
                    if spec.name in found:
                        raise PluginConflictError(
                            f"{kind} {spec.name!r} is provided twice: by {providers[kind, spec.name]} "
                            f"and by {provider}; uninstall one, or block its entry point with {BLOCK_ENV}=<name>"
                        )
                    found[spec.name] = spec
                    providers[kind, spec.name] = provider
            components[kind] = MappingProxyType(dict(sorted(found.items())))
        return cls(MappingProxyType(components), MappingProxyType(providers))

    def __getitem__(self, kind: str) -> Mapping[str, ComponentSpec | SceneSpec]:
        return self.components[kind]

    @property
    def eos(self) -> Mapping[str, ComponentSpec]:
        return self.components["eos"]

    @property
    def scenes(self) -> Mapping[str, SceneSpec]:
        return self.components["scene"]

    def rows(self) -> list[tuple[str, str, str, str]]:
        """(name, kind, package, version) of every component, sorted by kind and name."""
        return [
            (name, kind, self.providers[kind, name].package, self.providers[kind, name].version)
            for kind, specs in self.components.items()
            for name in specs
        ]


def builtin_registry() -> Registry:
    """The registry of the plugins that the shockmix distribution itself declares."""
    from importlib.metadata import distribution

    modules = [ep.load() for ep in distribution("shockmix").entry_points if ep.group == hookspecs.PROJECT]
    return Registry.from_plugin_manager(make_plugin_manager(entry_points=False, plugins=modules))


@functools.cache
def default_registry() -> Registry:
    """The registry of every installed plugin but those blocked by ``SHOCKMIX_BLOCK_PLUGINS``
    (built once per process)."""
    blocked = [name for name in os.environ.get(BLOCK_ENV, "").split(",") if name]
    return Registry.from_plugin_manager(make_plugin_manager(blocked=blocked))
