"""Ideal (polytropic) gas: p = (gamma - 1) rho e, c^2 = gamma p / rho, T = e / cv.

params layout: [gamma, cv] (cv = nan when not given: T is then nan).
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from numba import njit
from pydantic import Field

from shockmix.plugin import NJIT, ComponentSpec, EOSConfig, EquationOfState, hookimpl, store_state

SHOCKMIX_API = "1"


@njit(**NJIT)
def pressure_point(rho, e, params):
    return (params[0] - 1.0) * rho * e


@njit(**NJIT)
def sound_speed2_point(rho, e, params):
    return params[0] * pressure_point(rho, e, params) / rho


@njit(**NJIT)
def temperature_point(rho, e, params):
    return e / params[1]


@njit(**NJIT)
def energy_point(rho, p, params):
    return p / ((params[0] - 1.0) * rho)


@njit(**NJIT)
def gruneisen_point(rho, e, params):
    return params[0] - 1.0


@njit(**NJIT)
def state_kernel(rho, e, params, p_out, c_out):
    n_bad = 0
    for i in range(rho.size):
        p = (params[0] - 1.0) * rho[i] * e[i]
        n_bad += store_state(i, rho[i], p, params[0] * p / rho[i], p_out, c_out)
    return n_bad


class IdealGasEOS(EquationOfState, kernels=globals()):
    holds_tension = False  # p = (gamma - 1) rho e > 0
    def state_from_pT(self, p, T):
        """rho = p / ((gamma - 1) cv T), e = cv T."""
        gamma, cv = self.params
        p, T = np.asarray(p, dtype=float), np.asarray(T, dtype=float)
        rho = p / ((gamma - 1.0) * cv * T)
        return rho, self.internal_energy(rho, p)


class IdealGasConfig(EOSConfig):
    """Polytropic ideal gas; air: gamma = 1.4, cv = 717.6 J/(kg K) (R = 287.05 J/(kg K))."""

    eos: Literal["ideal_gas"]
    gamma: float = Field(gt=1.0, description="ratio of specific heats [-]")
    cv: Optional[float] = Field(None, gt=0.0, description="heat capacity at constant volume [J/(kg K)]; without it T is not defined")


def build(config: IdealGasConfig) -> IdealGasEOS:
    return IdealGasEOS(config, np.array([config.gamma, math.nan if config.cv is None else config.cv]))


@hookimpl
def shockmix_eos():
    yield ComponentSpec("ideal_gas", IdealGasConfig, build, "polytropic ideal gas: p = (gamma-1) rho e")
