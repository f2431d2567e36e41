"""Mie–Grüneisen EOS on a linear Us–up reference Hugoniot (Steinberg's form).

With compression mu = rho/rho0 - 1 and eta = 1 - rho0/rho = mu/(1 + mu):

    p   = p_r(rho) + rho0 G(mu) (e - e_r(rho))            G(mu) = rho Gamma / rho0
    compression (mu >= 0), the Hugoniot of Us = c0 + s up from (rho0, p = 0, e = 0):
        p_r = rho0 c0^2 eta / (1 - s eta)^2,   e_r = p_r eta / (2 rho0)
    tension (mu < 0), the linear expansion branch:
        p_r = rho0 c0^2 mu,                    e_r = 0

This is the pressure of Steinberg, UCRL-MA-106439 (1996), written as Mie–Grüneisen:
his ``rho0 C^2 mu [1 + (1 - gamma0/2) mu - (b/2) mu^2] / [1 - (s - 1) mu]^2 + (gamma0 + b mu) E``
(``E = rho0 e``, energy per initial volume; S2 = S3 = 0) is exactly the first line with
the compression branch, and his ``rho0 C^2 mu + (gamma0 + b mu) E`` the tension branch.

Grüneisen forms (``gamma_form``): Steinberg's coefficient of ``E`` is gamma0 + b mu, so

* ``steinberg``:    G = gamma0 + b mu,  i.e. Gamma = (1/rho) dp/de = (gamma0 + b mu) rho0 / rho;
* ``rho_constant``: G = gamma0,         i.e. Gamma rho = gamma0 rho0 (b = 0 in Steinberg's form).

Both give Gamma = gamma0 at rho0; they part under compression (at mu = 0.3 Gamma is
1.66 vs 1.55 for copper). ``gruneisen_point`` returns the thermodynamic Gamma = rho0 G / rho.

Tension treatment: the linear expansion branch above (as Steinberg's model and LS-DYNA's
``*EOS_GRUNEISEN`` do); there is no ``p_min`` floor or spall cutoff (pressures are never
clipped in shockmix; spall belongs to a strength/damage model). p_r, e_r and the sound
speed are continuous across mu = 0. A state whose c^2 turns negative under deep tension
is reported inadmissible by ``state_kernel``.

Sound speed, exact for this form: c^2 = dp/drho|_e + (p / rho^2) rho0 G with
dp/drho|_e = p_r' + b (e - e_r) - rho0 G e_r'.

Temperature (constant cv, the Dulong–Petit limit, and T = ``T0`` at the reference state
rho0, e = 0). With theta(rho) = exp(int_rho0^rho Gamma drho'/rho') = x^b exp((gamma0 - b) eta),
x = rho/rho0, the isentrope through (rho0, 0) is e_s = theta I(rho), where
I = int_0^eta (p_r - rho0 G e_r) / (rho0 theta) deta' (from de = p drho / rho^2), and

    T = T0 theta + (e - e_s) / cv

i.e. a cold/isentropic part T0 theta plus the thermal part (e - e_s)/cv; equivalently
T = (e - e_c)/cv with the 0 K curve e_c = e_s - cv T0 theta. This is the thermodynamically
consistent temperature of a Mie–Grüneisen EOS with constant cv (dT/T = Gamma drho/rho on
isentropes, (dp/dT)_rho = rho Gamma cv); cf. R. Menikoff, "Complete Mie–Grüneisen
equation of state", Los Alamos report (2012). I is evaluated by 24-point
Gauss–Legendre quadrature (relative error below 1e-12 for eta < 0.9/s).

Admissible states (``Bounds``): 0 < rho < rho0 s / (s - 1), i.e. mu < 1/(s - 1) where the
reference Hugoniot is singular (s <= 1: no limit); the kernels return nan beyond it.
Below the 0 K curve (e < e_c) T is negative.

Preset ``copper`` (Steinberg 1996, as given in /work/shared/reference/materials.toml entry
``copper.mie_gruneisen.steinberg1996``, status verified: Steinberg UCRL-MA-106439 Change 1
via Uintah SCG_CopperOFHC.xml): rho0 = 8930 kg/m^3, c0 = 3940 m/s, s = 1.489,
gamma0 = 2.02, b = 0.47, gamma_form steinberg; cv = 383 J/(kg K) (the same file's
'specific_heat', c_p taken as c_v). Other sources give gamma0 = 1.97–1.99 (Kinslow/LASL
1.99 with cv = 371.8).
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from numba import njit
from pydantic import ConfigDict, Field, field_validator, model_validator

from shockmix.plugin import Bounds, ComponentSpec, EOSConfig, EquationOfState, INLINE, NJIT, hookimpl, state_loop

SHOCKMIX_API = "1"

# params layout: [rho0, c0, s, gamma0, b, cv, T0]   (b = 0 for gamma_form rho_constant)

_XI, _WQ = np.polynomial.legendre.leggauss(24)


@njit(**INLINE)
def _reference(rho, params):
    """Reference curve at rho: (p_r, e_r, dp_r/drho, de_r/drho); nan past the Hugoniot's singularity."""
    rho0, c0, s = params[0], params[1], params[2]
    k = rho0 * c0 * c0
    x = rho / rho0
    mu = x - 1.0
    if mu < 0.0:
        return k * mu, 0.0, c0 * c0, 0.0
    eta = mu / x
    den = 1.0 - s * eta
    if den <= 0.0:
        return math.nan, math.nan, math.nan, math.nan
    pr = k * eta / (den * den)
    dpr_deta = k * (1.0 + s * eta) / (den * den * den)
    er = pr * eta / (2.0 * rho0)
    der_deta = (pr + eta * dpr_deta) / (2.0 * rho0)
    deta_drho = 1.0 / (rho0 * x * x)
    return pr, er, dpr_deta * deta_drho, der_deta * deta_drho


@njit(**INLINE)
def _p_c2(rho, e, params):
    rho0, b = params[0], params[4]
    G = params[3] + b * (rho / rho0 - 1.0)
    pr, er, dpr, der = _reference(rho, params)
    p = pr + rho0 * G * (e - er)
    dp_drho = dpr + b * (e - er) - rho0 * G * der
    return p, dp_drho + p * rho0 * G / (rho * rho)


@njit(**NJIT)
def pressure_point(rho, e, params):
    pr, er, _, _ = _reference(rho, params)
    return pr + params[0] * (params[3] + params[4] * (rho / params[0] - 1.0)) * (e - er)


@njit(**NJIT)
def sound_speed2_point(rho, e, params):
    return _p_c2(rho, e, params)[1]


@njit(**NJIT)
def energy_point(rho, p, params):
    rho0 = params[0]
    G = params[3] + params[4] * (rho / rho0 - 1.0)
    pr, er, dpr, der = _reference(rho, params)
    return er + (p - pr) / (rho0 * G)


@njit(**NJIT)
def gruneisen_point(rho, e, params):
    x = rho / params[0]
    return (params[3] + params[4] * (x - 1.0)) / x


@njit(**INLINE)
def _theta(eta, params):
    """exp(int Gamma dln rho) from rho0 to rho = rho0 / (1 - eta)."""
    b = params[4]
    return (1.0 / (1.0 - eta)) ** b * math.exp((params[3] - b) * eta)


@njit(**NJIT)
def _isentrope_integral(eta, params):
    """I(eta) = int_0^eta (p_r - rho0 G e_r) / (rho0 theta) deta', so that e_s = theta I."""
    c0, s, g0, b = params[1], params[2], params[3], params[4]
    half = 0.5 * eta
    total = 0.0
    for n in range(_XI.size):
        h = half * (_XI[n] + 1.0)
        mu = h / (1.0 - h)
        if h >= 0.0:
            den = 1.0 - s * h
            g = c0 * c0 * h * (1.0 - 0.5 * (g0 + b * mu) * h) / (den * den)
        else:
            g = c0 * c0 * mu
        total += _WQ[n] * g / _theta(h, params)
    return half * total


@njit(**INLINE)
def _cold_and_theta(rho, params):
    """(theta, e_s) at rho: the isentrope through (rho0, e = 0) is e_s = theta I."""
    rho0, s = params[0], params[2]
    eta = 1.0 - rho0 / rho
    if eta > 0.0 and 1.0 - s * eta <= 0.0:
        return math.nan, math.nan
    th = _theta(eta, params)
    return th, th * _isentrope_integral(eta, params)


@njit(**NJIT)
def temperature_point(rho, e, params):
    th, es = _cold_and_theta(rho, params)
    return params[6] * th + (e - es) / params[5]


@njit(**NJIT)
def _energy_at_T(rho, T, params):
    th, es = _cold_and_theta(rho, params)
    return es + params[5] * (T - params[6] * th)


@njit(**NJIT)
def _density_at_pT(p, T, params, x_lo, x_hi):
    """rho with p(rho, e(rho, T)) = p by bisection on x = rho/rho0 in [x_lo, x_hi]; nan unbracketed."""
    rho0 = params[0]
    lo, hi = x_lo, x_hi
    f_lo = pressure_point(rho0 * lo, _energy_at_T(rho0 * lo, T, params), params) - p
    f_hi = pressure_point(rho0 * hi, _energy_at_T(rho0 * hi, T, params), params) - p
    if not (f_lo <= 0.0 <= f_hi):
        return math.nan
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        f = pressure_point(rho0 * mid, _energy_at_T(rho0 * mid, T, params), params) - p
        if f < 0.0:
            lo = mid
        else:
            hi = mid
    return rho0 * 0.5 * (lo + hi)


@njit(**NJIT)
def _pT_kernel(p, T, params, x_lo, x_hi, rho_out, e_out):
    for i in range(p.size):
        rho = _density_at_pT(p[i], T[i], params, x_lo, x_hi)
        rho_out[i] = rho
        e_out[i] = _energy_at_T(rho, T[i], params)


@njit(**NJIT)
def state_kernel(rho, e, params, p_out, c_out):
    return state_loop(_p_c2, rho, e, params, p_out, c_out)


def compression_limit(params) -> float:
    """x = rho/rho0 at which the reference Hugoniot is singular: s/(s - 1), inf for s <= 1."""
    s = params[2]
    return s / (s - 1.0) if s > 1.0 else math.inf


class MieGruneisenEOS(EquationOfState, kernels=globals()):
    #: density range [rho0 x] searched by ``state_from_pT``
    PT_SEARCH = (0.75, 10.0)

    def state_from_pT(self, p, T):
        """(rho, e) at (p, T): bisection for rho on the isotherm e = e_s + cv (T - T0 theta),
        searched for rho/rho0 in [0.75, min(10, 0.9 x compression limit)]: below about 0.7
        the isotherms of the linear tension branch turn back, and near the singular
        compression the factor 1 - G eta / 2 of the pressure changes sign; nan where
        unbracketed."""
        p, T = np.broadcast_arrays(np.asarray(p, dtype=float), np.asarray(T, dtype=float))
        x_hi = min(self.PT_SEARCH[1], 0.9 * compression_limit(self.params))
        rho, e = np.empty(p.shape), np.empty(p.shape)
        _pT_kernel(np.ascontiguousarray(p).ravel(), np.ascontiguousarray(T).ravel(), self.params, self.PT_SEARCH[0], x_hi, rho.reshape(-1), e.reshape(-1))
        return rho, e

    def hugoniot(self, up):
        """Reference Hugoniot from (rho0, p = 0) at particle velocity ``up`` [m/s]:
        (Us [m/s], p [Pa], rho [kg/m^3]) with Us = c0 + s up, p = rho0 Us up."""
        rho0, c0, s = self.params[:3]
        up = np.asarray(up, dtype=float)
        us = c0 + s * up
        return us, rho0 * us * up, rho0 * us / (us - up)


#: preset name -> defaults; explicit keys override (see the module docstring for sources)
PRESETS = {
    # Steinberg UCRL-MA-106439 Change 1 (1996), via /work/shared/reference/materials.toml
    # [copper.mie_gruneisen.steinberg1996] (status verified); cv = its 'specific_heat'.
    "copper": {"rho0": 8930.0, "c0": 3940.0, "s": 1.489, "gamma0": 2.02, "gamma_form": "steinberg", "b": 0.47, "cv": 383.0},
}
_PRESET_KEYS = ("rho0", "c0", "s", "gamma0", "gamma_form")


def _schema_extra(schema: dict, model) -> None:
    """Keys a preset can fill are not required in the JSON Schema."""
    schema["required"] = [k for k in schema.get("required", []) if k not in _PRESET_KEYS]
    for key in _PRESET_KEYS:
        schema["properties"][key]["description"] += "; required without a preset"


class MieGruneisenConfig(EOSConfig):
    """Mie–Grüneisen with a linear Us–up reference Hugoniot; ``preset: copper`` fills
    Steinberg's (1996) copper parameters, explicit keys override them."""

    model_config = ConfigDict(json_schema_extra=_schema_extra)

    eos: Literal["mie_gruneisen"]
    preset: Optional[Literal["copper"]] = Field(None, description="fills the keys not given (copper: Steinberg 1996)")
    rho0: float = Field(gt=0.0, description="reference density [kg/m^3]")
    c0: float = Field(gt=0.0, description="intercept of the Hugoniot Us = c0 + s up (bulk sound speed) [m/s]")
    s: float = Field(gt=0.0, description="slope of Us = c0 + s up [-]; the Hugoniot is singular at rho = rho0 s/(s-1)")
    gamma0: float = Field(gt=0.0, description="Grüneisen parameter at rho0 [-]")
    gamma_form: Literal["steinberg", "rho_constant"] = Field(
        description="steinberg: rho Gamma = rho0 (gamma0 + b mu); rho_constant: rho Gamma = rho0 gamma0"
    )
    b: Optional[float] = Field(None, ge=0.0, description="Steinberg's volume correction of gamma0 (copper 0.47) [-]; only with gamma_form steinberg")
    cv: Optional[float] = Field(None, gt=0.0, description="heat capacity at constant volume [J/(kg K)]; without it T is not defined")
    T0: float = Field(298.15, gt=0.0, description="temperature of the reference state rho0, e = 0 [K]")

    @model_validator(mode="before")
    @classmethod
    def _fill_preset(cls, data):
        if isinstance(data, dict) and isinstance(data.get("preset"), str) and data["preset"] in PRESETS:
            data = dict(data)
            preset = PRESETS[data["preset"]]
            for key, value in preset.items():
                if key == "b" and data.get("gamma_form", preset["gamma_form"]) != "steinberg":
                    continue
                data.setdefault(key, value)
        return data

    @field_validator("b")
    @classmethod
    def _b_matches_form(cls, b, info):
        form = info.data.get("gamma_form")
        if form == "steinberg" and b is None:
            raise ValueError("gamma_form steinberg needs b (copper: 0.47)")
        if form == "rho_constant" and b is not None:
            raise ValueError("b applies only to gamma_form steinberg")
        return b


def build(config: MieGruneisenConfig) -> MieGruneisenEOS:
    cv = math.nan if config.cv is None else config.cv
    b = config.b if config.gamma_form == "steinberg" else 0.0
    params = np.array([config.rho0, config.c0, config.s, config.gamma0, b, cv, config.T0])
    x_max = compression_limit(params)
    rho_max = float(np.nextafter(config.rho0 * x_max, 0.0))  # the limit itself is singular
    return MieGruneisenEOS(config, params, Bounds(rho=(0.0, rho_max)))


@hookimpl
def shockmix_eos():
    yield ComponentSpec("mie_gruneisen", MieGruneisenConfig, build, "Mie–Grüneisen, linear Us-up Hugoniot: p = p_H + rho Gamma (e - e_H)")
