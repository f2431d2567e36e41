"""shockmix: the modified large-particles method for shock-driven heterogeneous
hydrodynamics (Belotserkovskii–Davydov large particles, Harlow PIC inclusions,
Bakhvalov homogenization), as a plugin framework.

Importing shockmix loads no plugin and compiles nothing; it puts its numba cache locator
(:mod:`shockmix.jitcache`) first.
"""

from . import jitcache

jitcache.install()  # before any kernel module is imported

from .api import load_scene, make_eos, run  # noqa: E402
from .errors import NumericalFailure, SceneError, ShockmixError
from .hookspecs import hookimpl
from .registry import Registry, default_registry, make_plugin_manager
from .simulation import Result, Simulation

__all__ = [
    "NumericalFailure",
    "Registry",
    "Result",
    "SceneError",
    "ShockmixError",
    "Simulation",
    "default_registry",
    "hookimpl",
    "load_scene",
    "make_eos",
    "make_plugin_manager",
    "run",
]
