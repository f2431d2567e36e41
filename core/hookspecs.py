"""Hook specifications of the ``shockmix`` plugin system (pluggy project name ``shockmix``).

Every hook is registry-like: it takes no arguments and yields specs. A plugin module
implements any subset, imports only from :mod:`shockmix.plugin`, declares the API version
it was written for (``SHOCKMIX_API = "1"``) and declares itself under the entry-point
group ``shockmix``::

    [project.entry-points.shockmix]
    my_eos = "my_package.my_eos_module"

Built-in plugins are registered through the same entry points.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable

import pluggy

if TYPE_CHECKING:
    from .specs import ComponentSpec, SceneSpec

PROJECT = "shockmix"
#: the version of the plugin API (:mod:`shockmix.plugin`); a plugin module declares the one it
#: was written for as ``SHOCKMIX_API`` (a string whose major part, before any ".", must match)
API_VERSION = "1"


def compatible(declared) -> bool:
    """True when a plugin's declared ``SHOCKMIX_API`` has the major version of :data:`API_VERSION`."""
    return str(declared).split(".")[0] == API_VERSION.split(".")[0]

hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def shockmix_eos() -> Iterable[ComponentSpec]:
    """Equations of state.

    Each spec's ``config_model`` subclasses :class:`shockmix.schemas.EOSConfig` with a
    ``eos: Literal["<name>"]`` tag, and ``build(config)`` returns an
    :class:`shockmix.eos.EquationOfState`.
    """


@hookspec
def shockmix_closures() -> Iterable[ComponentSpec]:
    """Closure rules of the averaging stage (pressure equilibrium of a mixed cell)."""


@hookspec
def shockmix_phase_diagrams() -> Iterable[ComponentSpec]:
    """Phase diagrams mapping an inclusion's (p, T) to its target phase."""


@hookspec
def shockmix_sources() -> Iterable[ComponentSpec]:
    """Energy and mass sources (e.g. a programmed detonation burn)."""


@hookspec
def shockmix_scenes() -> Iterable[SceneSpec]:
    """Built-in scenes, runnable by name (``shockmix run sod``)."""
