"""Peng-Robinson cubic EOS (Peng & Robinson, Ind. Eng. Chem. Fundam. 15, 59, 1976) with an
ideal-gas heat capacity: ``{eos: peng_robinson, chemical: methane}``.

Per unit mass (specific volume ``v = 1 / rho``, ``R_s = R / M``)::

    p = R_s T / (v - b) - a(T) / (v^2 + 2 b v - b^2)
    a(T) = 0.45723553 (R T_c)^2 / (p_c M^2) * [1 + kappa (1 - sqrt(T / T_c))]^2
    b    = 0.07779607 R T_c / (p_c M),    kappa = 0.37464 + 1.54226 omega - 0.26992 omega^2

(the two constants are the exact roots behind the paper's 0.45724 and 0.07780).
Internal energy: ``e(rho, T) = integral_{T_ref}^T c_v0 dT' + u_res(rho, T)`` with
``u_res = (T a' - a) / (2 sqrt(2) b) ln[(v + (1 + sqrt 2) b) / (v + (1 - sqrt 2) b)]``
(the departure function of the PR Helmholtz energy). **Reference state for e:** e = 0
for the ideal gas at ``T_ref = 298.15 K`` (any density: its energy does not depend on
it). ``c_v0 = c_p0 - R_s`` with ``c_p0 / R = a0 + a1 T + ... + a4 T^4`` (Poling, Prausnitz
& O'Connell, *The Properties of Gases and Liquids*, 5th ed., 2001, app. A), held
constant outside the fit's range (methane and CO2: 50-1000 K).

Kernels (numba): T(rho, e) by safeguarded Newton on ``e(rho, T) = e`` (unique: c_v > 0,
since a'' > 0); p from T; ``c^2 = (dp/drho)_T + T (dp/dT)_rho^2 / (rho^2 c_v)`` with the
analytic derivatives; Grueneisen ``(dp/dT)_rho / (rho c_v)``; e(rho, p) by Newton on
``p(rho, T) = p`` (p increases with T). T_c, p_c, omega, the molar mass and the
c_p0 coefficients come from the ``chemicals`` database of the thermo project
(``pip install 'shockmix[thermo]'``), read by ``build``.

No phase equilibrium: this is the single PR surface. Inside the spinodal c^2 < 0 and
such states are counted inadmissible; metastable states are evaluated as they are.
Admissible: 0 < rho < 1 / b and T below T_c (1 + 1/kappa)^2 (where alpha has its
minimum; about 12 T_c for methane).
"""

from __future__ import annotations

import functools
import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, field_validator

from shockmix.plugin import Bounds, ComponentSpec, EOSConfig, EquationOfState, INLINE, NJIT, hookimpl, newton_step, store_state

SHOCKMIX_API = "1"

R_GAS = 8.314462618  # J/(mol K), CODATA 2018 (exact since the 2019 SI)
OMEGA_A = 0.45723552892138218  # Peng & Robinson's 0.45724, the exact root
OMEGA_B = 0.07779607390388846  # their 0.07780
T_REF = 298.15
SQ2 = math.sqrt(2.0)

# params: [R_s, a_c, b, kappa, T_c, T_ref, a0, a1, a2, a3, a4, T_lo, T_hi, M]


@njit(**INLINE)
def _alpha(T, params):
    """a(T), a'(T), a''(T) per unit mass."""
    ac, kappa, tc = params[1], params[3], params[4]
    sq = math.sqrt(T / tc)
    m = 1.0 + kappa * (1.0 - sq)
    dm = -kappa * sq / (2.0 * T)  # dm/dT
    d2m = kappa * sq / (4.0 * T * T)
    return ac * m * m, 2.0 * ac * m * dm, 2.0 * ac * (dm * dm + m * d2m)


@njit(**INLINE)
def _cp0(T, params):
    """Ideal-gas c_p [J/(kg K)] (the polynomial, constant outside [T_lo, T_hi])."""
    t = min(max(T, params[11]), params[12])
    return params[0] * (params[6] + t * (params[7] + t * (params[8] + t * (params[9] + t * params[10]))))


@njit(**INLINE)
def _cp0_integral(T, params):
    """integral of c_p0 from T_ref to T [J/kg]."""
    lo, hi = params[11], params[12]

    def P(t):
        return t * (params[6] + t * (params[7] / 2.0 + t * (params[8] / 3.0 + t * (params[9] / 4.0 + t * params[10] / 5.0))))

    t = min(max(T, lo), hi)
    out = params[0] * (P(t) - P(params[5]))
    if T < lo:
        out += _cp0(lo, params) * (T - lo)
    elif T > hi:
        out += _cp0(hi, params) * (T - hi)
    return out


@njit(**INLINE)
def _state(rho, T, params):
    """p, e, c_v, (dp/dT)_rho, (dp/drho)_T at (rho, T)."""
    rs, b = params[0], params[2]
    v = 1.0 / rho
    a, da, d2a = _alpha(T, params)
    den = v * v + 2.0 * b * v - b * b
    L = math.log((v + (1.0 + SQ2) * b) / (v + (1.0 - SQ2) * b))
    p = rs * T / (v - b) - a / den
    e = _cp0_integral(T, params) - rs * (T - params[5]) + (T * da - a) / (2.0 * SQ2 * b) * L
    cv = _cp0(T, params) - rs + T * d2a / (2.0 * SQ2 * b) * L
    dpdT = rs / (v - b) - da / den
    dpdv = -rs * T / ((v - b) * (v - b)) + a * (2.0 * v + 2.0 * b) / (den * den)
    return p, e, cv, dpdT, -v * v * dpdv


@njit(**INLINE)
def _solve_T(rho, target, k, dk, T, tol, params):
    """T with _state(rho, T)[k] = target (e: k = 1, or p: k = 0, both increasing with T, their
    T-derivative at index dk): Newton from T, bracketed in (1e-3 K, inf), to the relative tolerance tol."""
    lo, hi = 1e-3, math.inf
    for _ in range(200):
        q = _state(rho, T, params)
        T_new, lo, hi = newton_step(T, q[k] - target, q[dk], lo, hi, False)
        if abs(T_new - T) <= tol * T:
            return T_new
        T = T_new
    return T


@njit(**INLINE)
def _temperature(rho, e, params):
    """T with e(rho, T) = e (e increases with T: c_v > 0)."""
    if not (0.0 < rho < 1.0 / params[2]) or not math.isfinite(e):
        return math.nan
    return _solve_T(rho, e, 1, 2, params[5], 1e-14, params)


@njit(**NJIT)
def temperature_point(rho, e, params):
    return _temperature(rho, e, params)


@njit(**NJIT)
def pressure_point(rho, e, params):
    return _state(rho, _temperature(rho, e, params), params)[0]


@njit(**NJIT)
def sound_speed2_point(rho, e, params):
    T = _temperature(rho, e, params)
    p, _, cv, dpdT, dpdrho = _state(rho, T, params)
    return dpdrho + T * dpdT * dpdT / (rho * rho * cv)


@njit(**NJIT)
def gruneisen_point(rho, e, params):
    T = _temperature(rho, e, params)
    q = _state(rho, T, params)
    return q[3] / (rho * q[2])


@njit(**INLINE)
def _t_of_p(rho, p, params):
    """T with p(rho, T) = p (p increases with T at fixed density)."""
    return _solve_T(rho, p, 0, 3, params[4], 1e-15, params)


@njit(**NJIT)
def energy_point(rho, p, params):
    if not (0.0 < rho < 1.0 / params[2]) or not math.isfinite(p):
        return math.nan
    return _state(rho, _t_of_p(rho, p, params), params)[1]


@njit(**NJIT)
def state_kernel(rho, e, params, p_out, c_out):
    n_bad = 0
    for i in range(rho.size):
        r = rho[i]
        T = _temperature(r, e[i], params)
        p, _, cv, dpdT, dpdrho = _state(r, T, params)
        n_bad += store_state(i, r, p, dpdrho + T * dpdT * dpdT / (r * r * cv), p_out, c_out)
    return n_bad


@njit(**NJIT)
def _polish_density(p, T, rho, params):
    """Newton on p(rho, T) = p at fixed T, in place."""
    for i in range(rho.size):
        r = rho[i]
        for _ in range(50):
            q = _state(r, T[i], params)
            step = (q[0] - p[i]) / q[4]
            r -= step
            if abs(step) <= 1e-15 * r:
                break
        rho[i] = r


@njit(**NJIT)
def _energy_at(rho, T, params, out):
    for i in range(rho.size):
        out[i] = _state(rho[i], T[i], params)[1]


class PengRobinsonEOS(EquationOfState, kernels=globals()):
    def state_from_pT(self, p, T):
        """The stable root: of the real roots Z > B of the PR cubic
        Z^3 - (1 - B) Z^2 + (A - 3 B^2 - 2 B) Z - (A B - B^2 - B^3) = 0 the one of least
        fugacity coefficient (Gibbs energy), polished by Newton on p(rho, T)."""
        rs, b = self.params[0], self.params[2]
        p, T = np.broadcast_arrays(np.asarray(p, dtype=float), np.asarray(T, dtype=float))
        shape = p.shape
        p, T = p.ravel().copy(), T.ravel().copy()
        rho = np.empty(p.size)
        for i in range(p.size):
            a = _alpha(T[i], self.params)[0]
            A, B = a * p[i] / (rs * T[i]) ** 2, b * p[i] / (rs * T[i])
            roots = np.roots([1.0, -(1.0 - B), A - 3 * B * B - 2 * B, -(A * B - B * B - B**3)])
            Z = np.real(roots[(np.abs(np.imag(roots)) < 1e-10) & (np.real(roots) > B)])
            lnphi = Z - 1 - np.log(Z - B) - A / (2 * SQ2 * B) * np.log((Z + (1 + SQ2) * B) / (Z + (1 - SQ2) * B))
            rho[i] = p[i] / (Z[np.argmin(lnphi)] * rs * T[i]) if Z.size else np.nan
        _polish_density(p, T, rho, self.params)
        e = np.empty(p.size)
        _energy_at(rho, T, self.params, e)
        return rho.reshape(shape), e.reshape(shape)


class PengRobinsonConfig(EOSConfig):
    """Peng-Robinson cubic EOS with the critical constants, acentric factor, molar mass and
    ideal-gas c_p of ``chemical`` from the chemicals/thermo database; e = 0 for the ideal gas at 298.15 K."""

    eos: Literal["peng_robinson"]
    chemical: str = Field(description="name, formula or CAS number known to the chemicals database (methane, CO2, 124-38-9, ...)")

    @field_validator("chemical")
    @classmethod
    def _known(cls, value):
        # imports chemicals: runs only where a scene or make_eos uses eos: peng_robinson
        chemical_data(value)
        return value


@functools.lru_cache(maxsize=None)
def chemical_data(name: str) -> dict:
    """T_c [K], p_c [Pa], omega, molar mass [kg/mol] and the Poling c_p0 / R coefficients of ``name``."""
    try:
        from chemicals import acentric, critical, heat_capacity, identifiers
    except ImportError:
        raise ValueError("the peng_robinson EOS needs the thermo package (chemicals): pip install 'shockmix[thermo]'") from None
    try:
        cas = identifiers.CAS_from_any(name)
    except ValueError:
        raise ValueError(f"unknown chemical {name!r} (the chemicals database knows names, formulas and CAS numbers)") from None
    data = dict(cas=cas, Tc=critical.Tc(cas), Pc=critical.Pc(cas), omega=acentric.omega(cas), M=identifiers.search_chemical(cas).MW / 1000.0)
    poling = heat_capacity.Cp_data_Poling
    missing = [k for k, v in data.items() if v is None or (isinstance(v, float) and math.isnan(v))]
    if missing or cas not in poling.index or np.isnan(poling.loc[cas, "a0"]):
        raise ValueError(f"the chemicals database lacks {', '.join(missing) or 'the Poling ideal-gas heat capacity'} for {name!r} ({cas})")
    row = poling.loc[cas]
    data.update(cp=[float(row[f"a{k}"]) for k in range(5)], T_lo=float(row["Tmin"]), T_hi=float(row["Tmax"]))
    return data


def make_params(d: dict) -> np.ndarray:
    M = d["M"]
    rs = R_GAS / M
    ac = OMEGA_A * (R_GAS * d["Tc"]) ** 2 / d["Pc"] / M**2
    b = OMEGA_B * R_GAS * d["Tc"] / d["Pc"] / M
    w = d["omega"]
    kappa = 0.37464 + 1.54226 * w - 0.26992 * w * w
    return np.array([rs, ac, b, kappa, d["Tc"], T_REF, *d["cp"], d["T_lo"], d["T_hi"], M])


def build(config: PengRobinsonConfig) -> PengRobinsonEOS:
    params = make_params(chemical_data(config.chemical))
    return PengRobinsonEOS(config, params, Bounds(rho=(0.0, 1.0 / params[2])))


@hookimpl
def shockmix_eos():
    yield ComponentSpec("peng_robinson", PengRobinsonConfig, build, "Peng-Robinson cubic EOS, constants and ideal-gas c_p from the chemicals database")
