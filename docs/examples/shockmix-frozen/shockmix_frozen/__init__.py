"""shockmix-frozen: a shockmix closure rule (``closure: {rule: frozen}``).

No relaxation: each constituent of a mixed cell keeps the specific volume and energy the
transport gave it (its predictor state), so the phases keep their own pressures; the
cell's pressure is their volume-weighted mean, p = sum_a alpha_a p_a. A reference for how
much the pressure equilibrium of the built-in rules changes a flow (mass, momentum and
energy are conserved either way: the rule only splits the cell's volume and energy).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit

from shockmix.plugin import CONVERGED, FAILED, KERNEL, ClosureConfig, ClosureRule, ComponentSpec, SceneSpec, hookimpl

SHOCKMIX_API = "1"
__version__ = "0.1"


def make_solve(P, C2, EN, G, T):
    """The closure contract (see ``shockmix.plugin``): receives the material dispatchers
    (``P(m, rho, e, prms)`` the pressure of material slot m, ...) and returns the cell solver,
    which writes v_out, e_out and returns (p, iterations, status)."""

    @njit(**KERNEL)
    def solve(prms, n, mat, Y, v0, e0, v, e, settings, v_out, e_out):
        p = 0.0
        for a in range(n):
            v_out[a] = v0[a]
            e_out[a] = e0[a]
            p += Y[a] * v0[a] / v * P(mat[a], 1.0 / v0[a], e0[a], prms)
        return p, 0, CONVERGED if math.isfinite(p) else FAILED

    return solve


class FrozenConfig(ClosureConfig):
    """No relaxation: the constituents keep their transported volumes and energies."""

    rule: Literal["frozen"]


def build(config: FrozenConfig) -> ClosureRule:
    return ClosureRule("frozen", make_solve, config.settings(), "no relaxation: constituents keep their transported volumes and energies")


def _demo() -> dict:
    """Water and air in a shock tube with a mixed layer between them."""
    return {
        "description": "shockmix-frozen: a water-air shock tube with a mixed layer",
        "grid": {"cells": [100], "lower": [0.0], "upper": [1.0]},
        "materials": {
            "water": {"eos": "stiffened_gas", "gamma": 4.4, "p_inf": 6.0e8},
            "air": {"eos": "ideal_gas", "gamma": 1.4},
        },
        "initial": [
            {"material": "water", "rho": 1000.0, "p": 1.0e9},
            {"constituents": [{"material": "water", "alpha": 0.5, "rho": 1000.0}, {"material": "air", "alpha": 0.5, "rho": 50.0}],
             "p": 1.0e5, "region": {"box": {"lower": [0.4], "upper": [0.6]}}},
            {"material": "air", "rho": 50.0, "p": 1.0e5, "region": {"box": {"lower": [0.6], "upper": [1.0]}}},
        ],
        "closure": {"rule": "frozen"},
        "boundaries": {"x": ["reflective", "reflective"]},
        "run": {"t_end": 2.0e-4, "cfl": 0.4},
    }


@hookimpl
def shockmix_closures():
    yield ComponentSpec("frozen", FrozenConfig, build, "no relaxation: constituents keep their transported volumes and energies")


@hookimpl
def shockmix_scenes():
    yield SceneSpec("frozen-demo", _demo, "shockmix-frozen: a water-air shock tube with a mixed layer")
