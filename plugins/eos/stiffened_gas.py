"""Stiffened-gas EOS (Harlow & Amsden 1971; Le Metayer, Massoni & Saurel 2004):

    p   = (gamma - 1) rho (e - q) - gamma p_inf
    c^2 = gamma (p + p_inf) / rho
    T   = (e - q - p_inf / rho) / cv

with ratio of specific heats ``gamma`` [-], stiffening pressure ``p_inf`` [Pa],
heat of formation ``q`` [J/kg] and constant-volume heat capacity ``cv`` [J/(kg K)].
Admissible states: rho > 0 and p > -p_inf, i.e. e > q + p_inf / rho; Gruneisen
parameter gamma - 1. With p_inf = q = 0 it is the ideal gas.
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from numba import njit
from pydantic import Field

from shockmix.plugin import ComponentSpec, EOSConfig, EquationOfState, NJIT, hookimpl, store_state

SHOCKMIX_API = "1"

# params layout: [gamma, p_inf, q, cv]


@njit(**NJIT)
def pressure_point(rho, e, params):
    return (params[0] - 1.0) * rho * (e - params[2]) - params[0] * params[1]


@njit(**NJIT)
def sound_speed2_point(rho, e, params):
    return params[0] * (pressure_point(rho, e, params) + params[1]) / rho


@njit(**NJIT)
def temperature_point(rho, e, params):
    return (e - params[2] - params[1] / rho) / params[3]


@njit(**NJIT)
def energy_point(rho, p, params):
    return (p + params[0] * params[1]) / ((params[0] - 1.0) * rho) + params[2]


@njit(**NJIT)
def gruneisen_point(rho, e, params):
    return params[0] - 1.0


@njit(**NJIT)
def state_kernel(rho, e, params, p_out, c_out):
    gamma, p_inf, q = params[0], params[1], params[2]
    n_bad = 0
    for i in range(rho.size):
        p = (gamma - 1.0) * rho[i] * (e[i] - q) - gamma * p_inf
        n_bad += store_state(i, rho[i], p, gamma * (p + p_inf) / rho[i], p_out, c_out)
    return n_bad


class StiffenedGasEOS(EquationOfState, kernels=globals()):
    def state_from_pT(self, p, T):
        """rho = (p + p_inf) / ((gamma - 1) cv T), e = (p + gamma p_inf) / ((gamma - 1) rho) + q."""
        gamma, p_inf, q, cv = self.params
        p, T = np.asarray(p, dtype=float), np.asarray(T, dtype=float)
        rho = (p + p_inf) / ((gamma - 1.0) * cv * T)
        return rho, self.internal_energy(rho, p)


class StiffenedGasConfig(EOSConfig):
    """Stiffened gas; e.g. water with gamma = 4.4, p_inf = 6e8 Pa (Saurel & Abgrall, JCP 150, 1999)."""

    eos: Literal["stiffened_gas"]
    gamma: float = Field(gt=1.0, description="ratio of specific heats [-]")
    p_inf: float = Field(ge=0.0, description="stiffening pressure [Pa]")
    q: float = Field(0.0, description="heat of formation: energy offset [J/kg]")
    cv: Optional[float] = Field(None, gt=0.0, description="heat capacity at constant volume [J/(kg K)]; without it T is not defined")


def build(config: StiffenedGasConfig) -> StiffenedGasEOS:
    cv = math.nan if config.cv is None else config.cv
    return StiffenedGasEOS(config, np.array([config.gamma, config.p_inf, config.q, cv]))


@hookimpl
def shockmix_eos():
    yield ComponentSpec("stiffened_gas", StiffenedGasConfig, build, "stiffened gas: p = (gamma-1) rho (e-q) - gamma p_inf")
