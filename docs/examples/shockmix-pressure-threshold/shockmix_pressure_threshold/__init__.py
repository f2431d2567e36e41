"""shockmix-pressure-threshold: a shockmix phase diagram (``phase_diagrams: [{type: pressure_threshold, from: A, to: B}]``).

Inclusions of material ``from`` convert to material ``to`` where their pressure exceeds
``threshold`` [Pa]: at once, or with a first-order rate dx/dt = rate (1 - x) [1/s]
(x_new = 1 - (1 - x) exp(-rate dt) over a step at constant pressure). Converted mass keeps
its density and specific internal energy (an isochoric change of material, so mass,
volume and energy are conserved; the averaging stage then equilibrates the cell).
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from numba import njit
from pydantic import ConfigDict, Field

from shockmix.plugin import NJIT, ComponentSpec, SceneSpec, StrictModel, hookimpl

SHOCKMIX_API = "1"
__version__ = "0.1"

# params layout: [threshold, rate (inf: instantaneous)]


@njit(**NJIT)
def transform_step_point(p, T, x, dt, params):
    """The converted mass fraction after dt [s] at pressure p [Pa] (T unused)."""
    if not p > params[0]:
        return x
    if math.isinf(params[1]):
        return 1.0
    return x - (1.0 - x) * math.expm1(-params[1] * dt)


@njit(**NJIT)
def transform_point(rho_from, e_from, params_from, params_to):
    """(rho_to, e_to) of converted mass: density and specific energy kept."""
    return rho_from, e_from


class PressureThresholdConfig(StrictModel):
    """Conversion of inclusions above a pressure threshold."""

    model_config = ConfigDict(populate_by_name=True)

    type: Literal["pressure_threshold"]
    from_: str = Field(alias="from", description="parent material (of the inclusions)")
    to: str = Field(description="product material")
    threshold: float = Field(gt=0.0, description="pressure above which the parent converts [Pa]")
    rate: Optional[float] = Field(None, gt=0.0, description="first-order rate [1/s]; absent: instantaneous")


class PressureThresholdDiagram:
    """The built diagram (the ``shockmix.plugin.PhaseDiagram`` contract)."""

    transform_step_point = staticmethod(transform_step_point)
    transform_point = staticmethod(transform_point)

    def __init__(self, config: PressureThresholdConfig):
        self.config = config
        self.params = np.array([config.threshold, math.inf if config.rate is None else config.rate])

    def bind(self, eos_from, eos_to) -> "PressureThresholdDiagram":
        return self  # the conversion needs neither EOS


def build(config: PressureThresholdConfig) -> PressureThresholdDiagram:
    return PressureThresholdDiagram(config)


def _demo() -> dict:
    """A pressure pulse in water runs over soft inclusions, which convert above 0.5 GPa."""
    return {
        "description": "shockmix-pressure-threshold: inclusions convert where a water shock exceeds 0.5 GPa",
        "grid": {"cells": [100], "lower": [0.0], "upper": [0.1]},
        "materials": {
            "water": {"eos": "stiffened_gas", "gamma": 4.4, "p_inf": 6.0e8},
            "soft": {"eos": "stiffened_gas", "gamma": 3.0, "p_inf": 1.0e9},
            "hard": {"eos": "stiffened_gas", "gamma": 3.0, "p_inf": 3.0e9},
        },
        "initial": [
            {"material": "water", "rho": 1000.0, "p": 1.0e5},
            {"material": "water", "rho": 1000.0, "p": 2.0e9, "region": {"box": {"lower": [0.0], "upper": [0.02]}}},
        ],
        "inclusions": [{"material": "soft", "volume_fraction": 0.05, "per_cell": 2, "rho": 2000.0, "region": {"box": {"lower": [0.03], "upper": [0.1]}}}],
        "phase_diagrams": [{"type": "pressure_threshold", "from": "soft", "to": "hard", "threshold": 5.0e8}],
        "boundaries": {"x": ["reflective", "reflective"]},
        "run": {"t_end": 2.0e-5, "cfl": 0.4},
    }


@hookimpl
def shockmix_phase_diagrams():
    yield ComponentSpec("pressure_threshold", PressureThresholdConfig, build, "conversion of inclusions above a pressure threshold")


@hookimpl
def shockmix_scenes():
    yield SceneSpec("pressure-threshold-demo", _demo, "shockmix-pressure-threshold: inclusions convert where a water shock exceeds 0.5 GPa")
