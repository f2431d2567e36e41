"""Tait liquid EOS for shockmix: Cole's modified Tait cold curve + a Mie–Grüneisen thermal part.

Model (SI units; x = rho / rho0)::

    p_c(rho) = K0/n [x^n - 1]                                   cold (reference) pressure
    e_c(rho) = K0/(n rho0) [(x^(n-1) - 1)/(n-1) + 1/x - 1]      energy on the reference isentrope
    p   = p_c(rho) + Gamma rho (e - e_c(rho))
    c^2 = (K0/rho0) x^(n-1) + (1 + Gamma) (p - p_c(rho)) / rho
    T   = T0 x^Gamma + (e - e_c(rho)) / cv
    e   = e_c(rho) + (p - p_c(rho)) / (Gamma rho)               inverse used for initial states

``p_c`` is the "modified Tait equation" p = B[(rho/rho0)^n - 1] with B = K0/n (Cole,
*Underwater Explosions*, Princeton University Press, 1948, p. 39; Thompson,
*Compressible-Fluid Dynamics*, McGraw-Hill, 1972). ``e_c`` solves de_c/drho = p_c/rho^2 with
e_c(rho0) = 0, so the cold curve is the isentrope through (rho0, p = 0, T0), and the
pressure is affine in e with a constant Grüneisen coefficient Gamma = (1/rho) dp/de|_rho.
With constant cv and Gamma this is the complete Mie–Grüneisen EOS (entropy
s = cv ln(T / (T0 x^Gamma))); see R. Menikoff, "Complete Mie–Grüneisen equation of
state", Los Alamos report LA-UR-12-22592 (2012). The c^2 above is
dp/drho|_e + (p/rho^2) dp/de|_rho of this p.

Water defaults: rho0 = 998.2 kg/m^3, K0 = 2.2e9 Pa (isentropic bulk modulus at 20 °C,
c0 = sqrt(K0/rho0) = 1485 m/s), n = 7.15 (Cole; B = K0/n = 3.08e8 Pa),
Gamma = 0.11 (alpha K_s/(rho c_p) at 20 °C), cv = 4150 J/(kg K), T0 = 293.15 K.

Validity: liquid states only, compressions up to a few GPa (the Tait fit to static
compression data of water reaches about 2.5 GPa) with a modest temperature rise, as
Gamma and cv are held constant. No vaporisation or cavitation: tension p < 0 is
allowed by the formulas but not physical below a few MPa of tension. Admissible states:
rho > 0 with finite p and c^2 > 0.

Installation registers it under the entry-point group ``shockmix``; it then appears in
``shockmix plugins`` and in scenes as ``{eos: tait, ...}``. The plugin also yields one
scene, ``tait-water-shock-tube``.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field

from shockmix.plugin import NJIT, ComponentSpec, EOSConfig, EquationOfState, SceneSpec, hookimpl

SHOCKMIX_API = "1"
__version__ = "0.1"

# params layout: [rho0, K0, n, Gamma, cv, T0]


@njit(**NJIT)
def cold_pressure(rho, params):
    """p_c(rho) [Pa]; expm1/log keep it accurate near rho0."""
    n = params[2]
    return params[1] / n * math.expm1(n * math.log(rho / params[0]))


@njit(**NJIT)
def cold_energy(rho, params):
    """e_c(rho) [J/kg], zero at rho0."""
    rho0, n = params[0], params[2]
    lx = math.log(rho / rho0)
    return params[1] / (n * rho0) * (math.expm1((n - 1.0) * lx) / (n - 1.0) + math.expm1(-lx))


@njit(**NJIT)
def pressure_point(rho, e, params):
    return cold_pressure(rho, params) + params[3] * rho * (e - cold_energy(rho, params))


@njit(**NJIT)
def sound_speed2_point(rho, e, params):
    rho0, K0, n, gamma = params[0], params[1], params[2], params[3]
    return K0 / rho0 * (rho / rho0) ** (n - 1.0) + (1.0 + gamma) * gamma * (e - cold_energy(rho, params))


@njit(**NJIT)
def temperature_point(rho, e, params):
    return params[5] * (rho / params[0]) ** params[3] + (e - cold_energy(rho, params)) / params[4]


@njit(**NJIT)
def gruneisen_point(rho, e, params):
    """Gamma = (1/rho) dp/de|_rho, constant here (the averaging stage of mixed cells uses it)."""
    return params[3]


@njit(**NJIT)
def energy_point(rho, p, params):
    return cold_energy(rho, params) + (p - cold_pressure(rho, params)) / (params[3] * rho)


@njit(**NJIT)
def state_kernel(rho, e, params, p_out, c_out):
    rho0, K0, n, gamma = params[0], params[1], params[2], params[3]
    n_bad = 0
    for i in range(rho.size):
        thermal = e[i] - cold_energy(rho[i], params)
        p = cold_pressure(rho[i], params) + gamma * rho[i] * thermal
        c2 = K0 / rho0 * (rho[i] / rho0) ** (n - 1.0) + (1.0 + gamma) * gamma * thermal
        p_out[i] = p
        if rho[i] > 0.0 and c2 > 0.0 and math.isfinite(p) and math.isfinite(c2):
            c_out[i] = math.sqrt(c2)
        else:
            c_out[i] = math.nan
            n_bad += 1
    return n_bad


class TaitEOS(EquationOfState):
    pressure_point = pressure_point
    sound_speed2_point = sound_speed2_point
    temperature_point = temperature_point
    energy_point = energy_point
    gruneisen_point = gruneisen_point
    state_kernel = state_kernel


class TaitConfig(EOSConfig):
    """Tait liquid (Cole's modified Tait cold curve + constant-Gamma Mie–Grüneisen thermal
    part); the defaults are water at 20 °C."""

    eos: Literal["tait"]
    rho0: float = Field(998.2, gt=0.0, description="reference density, where the cold pressure vanishes [kg/m^3]")
    K0: float = Field(2.2e9, gt=0.0, description="isentropic bulk modulus at rho0 [Pa]")
    n: float = Field(7.15, gt=1.0, description="Tait exponent (pressure derivative of the bulk modulus) [-]")
    Gamma: float = Field(0.11, gt=0.0, description="Grüneisen coefficient (1/rho) dp/de at constant rho [-]")
    cv: float = Field(4150.0, gt=0.0, description="heat capacity at constant volume [J/(kg K)]")
    T0: float = Field(293.15, gt=0.0, description="temperature at rho0 on the reference isentrope [K]")


def build(config: TaitConfig) -> TaitEOS:
    return TaitEOS(config, np.array([config.rho0, config.K0, config.n, config.Gamma, config.cv, config.T0]))


@hookimpl
def shockmix_eos():
    yield ComponentSpec("tait", TaitConfig, build, "Tait liquid: p = K0/n [(rho/rho0)^n - 1] + Gamma rho (e - e_c(rho))")


def _water_shock_tube() -> dict:
    return {
        "description": "Weak water shock tube with the Tait EOS (shockmix-tait): 1e7 | 1e5 Pa at rho0, x0 = 0.5 m, t = 200 us",
        "grid": {"geometry": "cartesian", "cells": [200], "lower": [0.0], "upper": [1.0]},
        "materials": {"water": {"eos": "tait"}},
        "initial": [
            {"material": "water", "rho": 998.2, "velocity": [0.0], "p": 1.0e7},
            {"material": "water", "rho": 998.2, "velocity": [0.0], "p": 1.0e5, "region": {"box": {"lower": [0.5], "upper": [1.0]}}},
        ],
        "boundaries": {"x": ["transmissive", "transmissive"]},
        "run": {"t_end": 2.0e-4, "cfl": 0.4},
    }


@hookimpl
def shockmix_scenes():
    yield SceneSpec("tait-water-shock-tube", _water_shock_tube, "weak water shock tube with the Tait EOS")
