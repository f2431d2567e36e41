"""shockmix: the modified large-particles method for shock-driven heterogeneous
hydrodynamics (Belotserkovskii–Davydov large particles, Harlow PIC inclusions,
Bakhvalov homogenization), as a plugin framework.

Importing shockmix loads no plugin, reads no file and compiles nothing; the names below
are imported on first use (so ``shockmix --version`` and the refusals of the command line
do not wait for numba to load).
"""

import importlib

#: public name -> module that defines it
_EXPORTS = {
    "load_scene": ".api", "make_eos": ".api", "run": ".api",
    "NumericalFailure": ".errors", "SceneError": ".errors", "ShockmixError": ".errors",
    "hookimpl": ".hookspecs",
    "Registry": ".registry", "default_registry": ".registry", "make_plugin_manager": ".registry",
    "Result": ".simulation", "Simulation": ".simulation",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'shockmix' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name], __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
