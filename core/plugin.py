"""``shockmix.plugin``: the public plugin API, the one module a plugin imports from.

Everything a plugin package (built-in or third-party) may use is exported here; every other
module of ``shockmix`` is internal and may change without notice. A plugin module declares
the API version it was written against and implements any of the hooks
(:mod:`shockmix.hookspecs`)::

    from shockmix.plugin import ComponentSpec, EOSConfig, hookimpl

    SHOCKMIX_API = "1"          # checked by the registry: an incompatible plugin is refused

    @hookimpl
    def shockmix_eos():
        yield ComponentSpec("my_eos", MyEOSConfig, build, "one-line summary")

The registry refuses a plugin module whose ``SHOCKMIX_API`` has another major version than
:data:`API_VERSION`, naming its package (a module that declares none is loaded as written
for the current version).

Contracts, by kind of component (``ComponentSpec(name, config_model, build, summary)``):

* **EOS** (hook ``shockmix_eos``): ``config_model`` subclasses :class:`EOSConfig` with the tag
  ``eos: Literal["<name>"]``; ``build(config)`` returns an :class:`EquationOfState` whose
  class binds the numba kernels of :data:`EOS_KERNELS` (``class MyEOS(EquationOfState,
  kernels=globals())``; see :mod:`shockmix.eos` for their signatures and units).
  :func:`store_state` is the admissibility check of a ``state_kernel`` loop (and
  :func:`state_loop` the whole loop over a kernel returning ``(p, c^2)``), and
  :func:`newton_step` the safeguarded step of a bracketed scalar Newton solve. A class
  whose admissible states all have ``p > 0`` (a gas) sets ``holds_tension = False``; every
  EOS config inherits the key ``spall_strength`` (the tension model of mixtures).
* **Closure rule** (hook ``shockmix_closures``): ``config_model`` subclasses
  :class:`ClosureConfig` with the tag ``rule: Literal["<name>"]``; ``build(config)``
  returns a :class:`ClosureRule` whose ``make_solve(P, C2, EN, G, T)`` (a module-level
  function; it may name ``S`` too, the fused (p, c^2, Gamma) dispatcher) receives the
  material dispatchers and returns the cell solver, a numba
  function defined inside it with ``@njit(**KERNEL)`` (the signature is documented in
  :mod:`shockmix.mixture`), returning one of :data:`CONVERGED`, :data:`UNCONVERGED`,
  :data:`FAILED`; :func:`bisection_point` and :func:`safeguarded` are the core's bracket
  helpers, :func:`relaxation_kernels` the pressure-relaxation solver to start from, and
  :func:`closure_rule` the whole component of a rule with the common parameters only.
* **Phase diagram** (hook ``shockmix_phase_diagrams``): ``config_model`` subclasses
  :class:`StrictModel` with the tag ``type: Literal["<name>"]`` and the fields ``from_``
  (alias ``from``) and ``to`` (material names); ``build(config)`` returns an object
  following :class:`PhaseDiagram`.
* **Source** (hook ``shockmix_sources``): ``config_model`` subclasses :class:`SourceConfig`
  with the tag ``type: Literal["<name>"]``; ``build(config, ctx)`` receives a
  :class:`StageContext` and returns a stage (hooks ``run(ctx)``, optional ``refresh(ctx)``
  and ``limit_signal_speed(ctx)``, attributes ``name``, ``summary``, optional ``before``).
* **Scene** (hook ``shockmix_scenes``): :class:`SceneSpec(name, load, summary)` whose
  ``load()`` returns the raw scene mapping (:func:`read_yaml` parses YAML text by the rules
  of scene files).

Scene pieces: :class:`Region` (``box``, ``sphere``, ``cylinder``, ``annulus``: a
config field for the cells a component acts on; ``region.shape.contains(ctx.grid.mesh())``).

Public modules besides this one: :mod:`shockmix.validation` (the validation tools, e.g.
:func:`shockmix.validation.fits.stiffened_gas_fit`). Nothing else of ``shockmix`` is
public to plugins; a test walks the imports of the built-in plugins to keep it so.

Numba options: decorate kernels with ``@njit(**NJIT)`` (cached on disk), kernels called
with cell fields (a source's) with ``@cell_kernel(NJIT)`` (one compilation for 1D, 2D and 3D
grids: :class:`shockmix.kernels.options.CellKernel`), helpers called from kernels with
``@njit(**INLINE)``, and kernels defined inside a factory (a closure
rule's ``make_solve``) with ``@njit(**KERNEL)``: the engine compiles and caches them inside
the kernels it generates for a scene (:mod:`shockmix.specialise`); ``@njit(**INLINE_KERNEL)``
inlines such a kernel into the engine's kernel that calls it (a cell solver that is a thin
wrapper: its array arguments then cost no reference-count pair per cell).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .api import make_eos
from .eos import KERNELS as EOS_KERNELS
from .eos import Bounds, EquationOfState, admissible_sound_speed, state_loop, store_state
from .errors import NumericalFailure, SceneError, ShockmixError, StepRejected
from .hookspecs import API_VERSION, compatible, hookimpl
from .kernels.mixture import CONVERGED, FAILED, UNCONVERGED, bisection_point, safeguarded
from .kernels.options import INLINE, INLINE_KERNEL, KERNEL, NJIT, cell_kernel, chunked
from .kernels.relaxation import relaxation_kernels
from .kernels.roots import newton_step
from .mixture import ClosureRule, closure_rule
from .specs import ComponentSpec, SceneSpec
from .scene import read_yaml
from .stage_context import StageContext, StageState
from shockmix.schemas import ClosureConfig, EOSConfig, SourceConfig, StrictModel
from shockmix.schemas.regions import Region

class PhaseDiagram(Protocol):
    """What a phase-diagram plugin's ``build(config)`` returns. Kernels (numba, scalar,
    ``params`` last; the core passes them to its own kernels as first-class functions):

    * ``transform_step_point(p, T, x, dt, params) -> x_new``: the product's mass fraction
      [-] after ``dt`` [s] at pressure ``p`` [Pa] and temperature ``T`` [K];
    * ``transform_point(rho_from, e_from, params_from, params_to) -> (rho_to, e_to)``: the
      state [kg/m^3, J/kg] of converted mass (nan where there is none);
    * optional, a back-conversion (product -> parent): ``back_step_point(p, T, x, dt, params)
      -> x_new <= x`` at the product phase's (p, T), the reverted mass taking the state of
      ``transform_factory`` bound with the product as ``from`` (or ``back_transform_point``).
    """

    #: float64 parameters of ``transform_step_point``
    params: np.ndarray
    #: optional: the pressure [Pa] at or below which ``transform_step_point`` converts nothing at
    #: any temperature (the kernels then skip the parent's temperature there); -inf without
    onset_pressure: float
    #: optional: the temperature [K] at or below which ``back_step_point`` reverts nothing (inf,
    #: the default: no back-conversion, the kernel skips the product's state)
    back_onset_temperature: float

    def bind(self, eos_from: EquationOfState, eos_to: EquationOfState) -> "PhaseDiagram":
        """A copy bound to the scene's EOS objects of the parent and product materials
        (their ``params`` are the ``params_from``, ``params_to`` of ``transform_point``)."""


__all__ = [
    "API_VERSION",
    "Bounds",
    "CONVERGED",
    "ClosureConfig",
    "ClosureRule",
    "ComponentSpec",
    "EOSConfig",
    "EOS_KERNELS",
    "EquationOfState",
    "FAILED",
    "INLINE",
    "INLINE_KERNEL",
    "KERNEL",
    "NJIT",
    "NumericalFailure",
    "PhaseDiagram",
    "Region",
    "SceneError",
    "SceneSpec",
    "ShockmixError",
    "SourceConfig",
    "StageContext",
    "StageState",
    "StepRejected",
    "StrictModel",
    "UNCONVERGED",
    "admissible_sound_speed",
    "bisection_point",
    "cell_kernel",
    "chunked",
    "closure_rule",
    "compatible",
    "hookimpl",
    "make_eos",
    "newton_step",
    "read_yaml",
    "relaxation_kernels",
    "safeguarded",
    "state_loop",
    "store_state",
]
