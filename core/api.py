"""The Python API: ``run``, ``load_scene``, ``make_eos``."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

from .driver import execute
from .registry import Registry, default_registry
from .scene import build_eos, eos_config, load_scene as _load_scene
from .simulation import Result, Simulation


def load_scene(source: str | Path | Mapping, overrides=(), *, registry: Registry | None = None):
    """The validated scene model of a scene file, a built-in scene name or a mapping;
    ``overrides`` are ``"dotted.key=value"`` strings."""
    return _load_scene(source, overrides, registry)


def run(scene, *, registry: Registry | None = None, force: bool = False, **overrides) -> Result:
    """Run a scene (file, built-in name, mapping or validated model) to ``run.t_end``.

    Keyword ``overrides`` set scene keys, with ``__`` or ``.`` between levels:
    ``shockmix.run("sod", grid__cells=[800])``. When ``output.path`` is set the run is
    written there (an existing file only with ``force=True``).
    """
    registry = registry or default_registry()
    if not hasattr(scene, "model_dump") or overrides:
        source = scene.model_dump(exclude_unset=True) if hasattr(scene, "model_dump") else scene  # defaults follow the overrides
        scene = _load_scene(source, (), registry, **{key.replace(".", "__"): value for key, value in overrides.items()})
    sim = Simulation(scene, registry)
    return execute(sim, scene.output.path, force=force)


def make_eos(config: Mapping, *, registry: Registry | None = None):
    """An EOS object from a config mapping (``{"eos": "ideal_gas", "gamma": 1.4}``) whose
    methods take and return numpy arrays: ``pressure(rho, e)``, ``sound_speed(rho, e)``,
    ``temperature(rho, e)``, ``internal_energy(rho, p)``."""
    registry = registry or default_registry()
    return build_eos(eos_config(config, registry), registry)
