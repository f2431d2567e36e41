"""JWL EOS of detonation products (Jones–Wilkins–Lee; Lee, Hornig & Kury UCRL-50422, 1968):

    p = A (1 - omega/(R1 V)) exp(-R1 V) + B (1 - omega/(R2 V)) exp(-R2 V) + omega rho e

with relative volume V = rho0/rho, ``A``, ``B`` [Pa], ``R1``, ``R2``, ``omega`` [-] and the
specific internal energy e [J/kg] of the products.

Energy convention: handbooks give the energy per unit *initial* volume, E = rho0 e
(their last term is omega E / V = omega rho e), and E0 [J/m^3] is its value in the
explosive before the reaction, the detonation energy. Here e is specific, so the
unreacted explosive at rho0 holds e0 = E0/rho0 (TNT: 7.0e9/1630 = 4.294e6 J/kg) and e
carries that offset from the start: no energy is added when it burns (see the
``programmed_burn`` source). At (rho0, e0) the products' pressure is the constant-volume
explosion pressure p_v0 = A (1 - omega/R1) exp(-R1) + B (1 - omega/R2) exp(-R2) + omega E0
(:func:`constant_volume_pressure`; TNT 8.38 GPa).

JWL is a Mie–Grüneisen form with Gamma = omega and reference (0 K) curve
p_c = A exp(-R1 V) + B exp(-R2 V), e_c = A exp(-R1 V)/(R1 rho0) + B exp(-R2 V)/(R2 rho0)
(p = p_c + omega rho (e - e_c), p_c = -de_c/dv). Hence, with a constant cv:

    T   = (e - e_c(V)) / cv
    c^2 = -(V/rho) (f1' + f2') + omega e + omega p / rho,
          f_i' = d/dV [A_i (1 - omega/(R_i V)) exp(-R_i V)]
              = A_i exp(-R_i V) (omega/(R_i V^2) - R_i + omega/V)

and e(rho, p) = (p - f1 - f2)/(omega rho) exactly (JWL is affine in e).
Admissible (``Bounds``): 0 < rho <= 5 rho0 (the fits cover V >~ 0.5; below
V = omega/R1 the first term turns the pressure negative) and e > 0.

Presets (Dobratz & Crawford, LLNL Explosives Handbook, UCRL-52997 Change 2, 1985, as
given in /work/shared/reference/materials.toml entries ``jwl.TNT`` and ``jwl.CompB``,
status verified, taken there from MFlowCode/MFC toolchain/mfc/jwl_products.py), each with
its Chapman–Jouguet detonation velocity ``D_CJ`` and pressure ``P_CJ``; both sets satisfy
the CJ condition (:func:`chapman_jouguet`, residuals below 1e-4; the TNT energy
E0 = 7.0e9 J/m^3 is the CJ-consistent one; 1.0089e10 gives a tangent P_CJ 9 % and D
3 % high, computed here). No cv is
given in those sources: set ``cv`` for a temperature.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Optional

import numpy as np
from numba import njit
from pydantic import ConfigDict, Field, model_validator

from shockmix.plugin import Bounds, ComponentSpec, EOSConfig, EquationOfState, INLINE, NJIT, hookimpl, state_loop

SHOCKMIX_API = "1"

# params layout: [rho0, A, B, R1, R2, omega, cv]


@njit(**INLINE)
def _volume_terms(rho, params):
    """(f1 + f2, d(f1 + f2)/dV) at V = rho0/rho."""
    rho0, A, B, R1, R2, w = params[0], params[1], params[2], params[3], params[4], params[5]
    V = rho0 / rho
    x1, x2 = A * math.exp(-R1 * V), B * math.exp(-R2 * V)
    f = x1 * (1.0 - w / (R1 * V)) + x2 * (1.0 - w / (R2 * V))
    df = x1 * (w / (R1 * V * V) - R1 + w / V) + x2 * (w / (R2 * V * V) - R2 + w / V)
    return f, df


@njit(**INLINE)
def _p_c2(rho, e, params):
    w = params[5]
    f, df = _volume_terms(rho, params)
    p = f + w * rho * e
    V = params[0] / rho
    return p, -(V / rho) * df + w * e + w * p / rho


@njit(**NJIT)
def pressure_point(rho, e, params):
    return _volume_terms(rho, params)[0] + params[5] * rho * e


@njit(**NJIT)
def sound_speed2_point(rho, e, params):
    return _p_c2(rho, e, params)[1]


@njit(**NJIT)
def energy_point(rho, p, params):
    return (p - _volume_terms(rho, params)[0]) / (params[5] * rho)


@njit(**NJIT)
def gruneisen_point(rho, e, params):
    return params[5]


@njit(**INLINE)
def _cold(V, params):
    """(p_c, e_c) of the reference curve at relative volume V."""
    rho0, A, B, R1, R2 = params[0], params[1], params[2], params[3], params[4]
    x1, x2 = A * math.exp(-R1 * V), B * math.exp(-R2 * V)
    return x1 + x2, x1 / (R1 * rho0) + x2 / (R2 * rho0)


@njit(**NJIT)
def temperature_point(rho, e, params):
    return (e - _cold(params[0] / rho, params)[1]) / params[6]


@njit(**NJIT)
def _pT_kernel(p, T, params, rho_out, e_out):
    """p = p_c(V) + omega rho0 cv T / V decreases with V: bisection on ln V in [ln 0.05, ln 1e4]."""
    rho0, w, cv = params[0], params[5], params[6]
    for i in range(p.size):
        lo, hi = math.log(0.05), math.log(1.0e4)
        g_lo = _cold(math.exp(lo), params)[0] + w * rho0 * cv * T[i] / math.exp(lo) - p[i]
        g_hi = _cold(math.exp(hi), params)[0] + w * rho0 * cv * T[i] / math.exp(hi) - p[i]
        if not (g_lo >= 0.0 >= g_hi):
            rho_out[i] = math.nan
            e_out[i] = math.nan
            continue
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if mid <= lo or mid >= hi:
                break
            V = math.exp(mid)
            if _cold(V, params)[0] + w * rho0 * cv * T[i] / V - p[i] > 0.0:
                lo = mid
            else:
                hi = mid
        V = math.exp(0.5 * (lo + hi))
        rho_out[i] = rho0 / V
        e_out[i] = _cold(V, params)[1] + cv * T[i]


@njit(**NJIT)
def state_kernel(rho, e, params, p_out, c_out):
    return state_loop(_p_c2, rho, e, params, p_out, c_out)


class JWLEOS(EquationOfState, kernels=globals()):
    holds_tension = False  # p > 0 over the bounds (e > 0, V >= 0.2 > omega / R1)
    def state_from_pT(self, p, T):
        """(rho, e) at (p, T): V from p = p_c(V) + omega rho0 cv T / V (bisection on ln V
        in [0.05, 1e4]), e = e_c(V) + cv T; nan where unbracketed."""
        p, T = np.broadcast_arrays(np.asarray(p, dtype=float), np.asarray(T, dtype=float))
        rho, e = np.empty(p.shape), np.empty(p.shape)
        _pT_kernel(np.ascontiguousarray(p).ravel(), np.ascontiguousarray(T).ravel(), self.params, rho.reshape(-1), e.reshape(-1))
        return rho, e

    @property
    def e0(self) -> float:
        """Specific detonation energy E0/rho0 [J/kg]: the internal energy of the unreacted explosive."""
        return self.config.E0 / self.config.rho0


#: preset name -> defaults; explicit keys override. Dobratz & Crawford, UCRL-52997 (1985),
#: via /work/shared/reference/materials.toml [jwl.TNT] and [jwl.CompB] (status verified).
PRESETS = {
    "tnt": {
        "rho0": 1630.0, "A": 3.712e11, "B": 3.231e9, "R1": 4.15, "R2": 0.95, "omega": 0.30, "E0": 7.0e9,
        "D_CJ": 6930.0, "P_CJ": 2.10e10,
    },
    "comp_b": {  # Composition B-3
        "rho0": 1717.0, "A": 5.242e11, "B": 7.678e9, "R1": 4.20, "R2": 1.10, "omega": 0.34, "E0": 8.5e9,
        "D_CJ": 7980.0, "P_CJ": 2.95e10,
    },
}  # fmt: skip
_PRESET_KEYS = ("rho0", "A", "B", "R1", "R2", "omega", "E0")


def _schema_extra(schema: dict, model) -> None:
    """Keys a preset can fill are not required in the JSON Schema."""
    schema["required"] = [k for k in schema.get("required", []) if k not in _PRESET_KEYS]
    for key in _PRESET_KEYS:
        schema["properties"][key]["description"] += "; required without a preset"


class JWLConfig(EOSConfig):
    """JWL detonation products; ``preset: tnt | comp_b`` fills Dobratz & Crawford's (1985)
    parameters and CJ state, explicit keys override them."""

    model_config = ConfigDict(json_schema_extra=_schema_extra)

    eos: Literal["jwl"]
    preset: Optional[Literal["tnt", "comp_b"]] = Field(None, description="fills the keys not given (Dobratz & Crawford 1985)")
    rho0: float = Field(gt=0.0, description="density of the unreacted explosive [kg/m^3]; V = rho0/rho")
    A: float = Field(description="coefficient of exp(-R1 V) [Pa]")
    B: float = Field(description="coefficient of exp(-R2 V) [Pa]")
    R1: float = Field(gt=0.0, description="first exponent [-]")
    R2: float = Field(gt=0.0, description="second exponent [-]")
    omega: float = Field(gt=0.0, description="Grüneisen coefficient of the products [-]")
    E0: float = Field(gt=0.0, description="detonation energy per unit initial volume [J/m^3]; the unreacted explosive holds e = E0/rho0")
    cv: Optional[float] = Field(None, gt=0.0, description="heat capacity at constant volume of the products [J/(kg K)]; without it T is not defined")
    D_CJ: Optional[float] = Field(None, gt=0.0, description="Chapman–Jouguet detonation velocity of the source [m/s] (default of programmed_burn)")
    P_CJ: Optional[float] = Field(None, gt=0.0, description="Chapman–Jouguet pressure of the source [Pa] (for checks)")

    @model_validator(mode="before")
    @classmethod
    def _fill_preset(cls, data):
        if isinstance(data, dict) and isinstance(data.get("preset"), str) and data["preset"] in PRESETS:
            data = {**PRESETS[data["preset"]], **data}
        return data


def build(config: JWLConfig) -> JWLEOS:
    cv = math.nan if config.cv is None else config.cv
    params = np.array([config.rho0, config.A, config.B, config.R1, config.R2, config.omega, cv])
    return JWLEOS(config, params, Bounds(rho=(0.0, 5.0 * config.rho0), e=(0.0, math.inf)))


def constant_volume_pressure(config: JWLConfig) -> float:
    """p_JWL(rho0, E0/rho0) [Pa]: the products' pressure in the explosive before it
    expands, i.e. the ``p`` to give an explosive region of the initial state so that
    it holds e = E0/rho0 (the ``programmed_burn`` source shows it as 0 until burnt)."""
    return float(pressure_point(config.rho0, config.E0 / config.rho0, build(config).params))


@dataclass(frozen=True)
class CJState:
    """Chapman–Jouguet state of the products from (rho0, p = 0, e0 = E0/rho0)."""

    D: float  # detonation velocity [m/s]
    p: float  # pressure [Pa]
    rho: float  # density [kg/m^3]
    e: float  # specific internal energy [J/kg]
    u: float  # particle velocity [m/s]
    c: float  # products' sound speed from the EOS [m/s]
    tangency: float  # rho c / (rho0 D) - 1: slope of the isentrope vs the Rayleigh line
    D_min: float  # min over the Hugoniot of the Rayleigh-line speed [m/s] (independent check)


def _hugoniot(eos: JWLEOS, V):
    """Products' Hugoniot from (v0, p = 0, e0): p = (f + omega E0/V) / (1 - omega (1/V - 1)/2)."""
    cfg = eos.config
    V = np.asarray(V, dtype=float)
    rho = cfg.rho0 / V
    f = eos.pressure(rho, 0.0)  # f1 + f2 (e = 0)
    p = (f + cfg.omega * cfg.E0 / V) / (1.0 - 0.5 * cfg.omega * (1.0 / V - 1.0))
    e = cfg.E0 / cfg.rho0 + 0.5 * p * (1.0 - V) / cfg.rho0
    return rho, p, e


def chapman_jouguet(config) -> CJState:
    """The CJ state from the EOS alone: the point of the products' Hugoniot (through
    (v0, 0) with energy e0) where the isentrope is tangent to the Rayleigh line of slope
    rho0^2 D^2, i.e. rho^2 c^2 = rho0^2 D^2 with D^2 = p / (rho0 (1 - V)); solved by
    bisection on V. ``D_min`` minimises D(V) along the Hugoniot instead (must agree)."""
    eos = config if isinstance(config, JWLEOS) else build(config)
    rho0 = eos.config.rho0

    def mismatch(V):
        rho, p, e = _hugoniot(eos, V)
        return rho**2 * eos.sound_speed(rho, e) ** 2 - rho0 * p / (1.0 - V)

    lo, hi = 0.5, 1.0 - 1e-9
    if not (mismatch(lo) > 0.0 > mismatch(hi)):
        raise ValueError("no CJ tangency point for V in (0.5, 1)")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        lo, hi = (mid, hi) if mismatch(mid) > 0.0 else (lo, mid)
    V = 0.5 * (lo + hi)
    rho, p, e = (float(a) for a in _hugoniot(eos, V))
    D = math.sqrt(p / (rho0 * (1.0 - V)))
    c = float(eos.sound_speed(rho, e))
    # independent check: golden-section minimum of D(V) along the Hugoniot
    a, b = 0.5, 1.0 - 1e-6
    g = (math.sqrt(5.0) - 1.0) / 2.0
    speed = lambda v: math.sqrt(float(_hugoniot(eos, v)[1]) / (rho0 * (1.0 - v)))  # noqa: E731
    for _ in range(200):
        c1, c2 = b - g * (b - a), a + g * (b - a)
        a, b = (a, c2) if speed(c1) < speed(c2) else (c1, b)
    return CJState(D, p, rho, e, D * (1.0 - V), c, rho * c / (rho0 * D) - 1.0, speed(0.5 * (a + b)))


def cj_residuals(config) -> dict:
    """Relative residuals of the CJ condition against the config's D_CJ and P_CJ:
    {"D": D_implied/D_CJ - 1, "P": p_implied/P_CJ - 1, "tangency": ..., "D_min": ...}."""
    cj = chapman_jouguet(config)
    cfg = config.config if isinstance(config, JWLEOS) else config
    if cfg.D_CJ is None or cfg.P_CJ is None:
        raise ValueError("the config records no D_CJ and P_CJ to check against")
    return {"D": cj.D / cfg.D_CJ - 1.0, "P": cj.p / cfg.P_CJ - 1.0, "tangency": cj.tangency, "D_min": cj.D_min / cj.D - 1.0}


@hookimpl
def shockmix_eos():
    yield ComponentSpec("jwl", JWLConfig, build, "JWL detonation products: p = A(1-w/R1V)e^-R1V + B(1-w/R2V)e^-R2V + w rho e")
