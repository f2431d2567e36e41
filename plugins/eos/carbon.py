"""Graphite and diamond: Vinet isotherm + quasi-harmonic Einstein thermal part (EOS tags
``graphite`` and ``diamond``).

One Helmholtz free energy per phase, per unit mass (v = 1/rho), so every kernel below is
an exact derivative of it and the two phases share one energy zero:

    F(v, T) = e_f - T s_f + Phi(v) + F_E(theta(v), T) - F_E(theta(v), T0)

* ``Phi``: the Vinet (1987) energy of the reference isotherm T0 = 298.15 K, with
  X = (rho0/rho)^(1/3), eta = 3/2 (K0' - 1):
  P_V = 3 K0 (1 - X) / X^2 exp(eta (1 - X)),
  Phi = 9 K0 / (rho0 eta^2) [1 - (1 - eta (1 - X)) exp(eta (1 - X))]   (-dPhi/dv = P_V).
  rho0, K0, K0' are therefore the 298.15 K, zero-pressure density and isothermal bulk
  modulus and its pressure derivative, exactly as the sources tabulate them.
* ``F_E``: one Einstein oscillator per degree of freedom, classical limit
  cv_inf = 3 R / M = 2076.8 J/(kg K), y = theta / T:
  E_E = cv_inf theta / (e^y - 1), S_E = cv_inf [y / (e^y - 1) - ln(1 - e^-y)],
  F_E = cv_inf T ln(1 - e^-y), C_E = cv_inf y^2 e^y / (e^y - 1)^2.
  (The zero-point energy is volume dependent like theta but cancels from
  F_E(T) - F_E(T0), so it is left out.)
* Gruneisen parameter, Al'tshuler form (x = rho0 / rho) in compression (x <= 1):
  Gamma = g_inf + (g0 - g_inf) x^beta,
  theta = theta0 x^-g_inf exp((g0 - g_inf)(1 - x^beta) / beta), i.e. dln(theta)/dln(rho) = Gamma.
  beta = 1, g_inf = 0 is the ``Gamma rho = const`` convention. In expansion (x > 1) that
  convention holds for every parameter set: Gamma = g0 x, theta = theta0 exp(g0 (1 - x))
  (Gamma and theta continuous at rho0; d(Gamma rho)/drho, and with it c^2 of a hot state,
  jumps there). The Al'tshuler form is a fit to compressed states (diamond's beta = 10 is from
  Dorogokupets & Oganov's pressure calibrant); extrapolated into tension it makes Gamma grow
  as x^10 (1.6 at 0.86 rho0, 37 at 0.6 rho0), so that a hot diamond's pressure at fixed energy
  rises as it expands (below ~0.85 rho0 at 6000 K, with c^2 < 0) and has a second, spurious
  zero-pressure branch near 0.6 rho0: released into tension next to spalled copper, such a
  diamond had no admissible state (docs/numerics.md, "Tension, spall and the void"). Graphite
  (g_inf = 0, beta = 1) is the same in both branches, bit for bit.
* ``e_f``, ``s_f``: the formation offsets. They are fixed at build time so that the
  specific enthalpy and entropy at (T0, p0 = 1e5 Pa) are the tabulated standard values
  H0 and S0 (Holland & Powell 2011: graphite H0 = 0, S0 = 5.76 J/(mol K); diamond
  H0 = 1890 J/mol, S0 = 2.36 J/(mol K)). The latent heat of graphite -> diamond at
  (T0, p0) is then exactly 1890 J/mol = 1.5736e5 J/kg and dG = 2903.7 J/mol.

Consequences (all analytic; e_ref(rho) = E(rho, T0) = e_f + Phi + T0 S_E(theta, T0)):

    p     = P_V(rho) + Gamma rho (e - e_ref(rho))                      (Mie-Gruneisen)
    c^2   = P_V' + (Gamma rho)' (e - e_ref) - Gamma rho e_ref' + Gamma p / rho,
            e_ref' = P_V / rho^2 - T0 Gamma C_E(theta, T0) / rho
    T     = theta / ln(1 + cv_inf theta / eps),  eps = e - e_f - Phi + F_E(theta, T0) = E_E(T)
    e     = e_ref + (p - P_V) / (Gamma rho)                             (energy_point)
    Gamma = (1/rho) dp/de|_rho  (the Al'tshuler Gamma above)

``state_from_pT`` is the only inverse that needs a solve: p(rho, T) = p for rho by Newton
inside numba, with the exact dp/drho|_T, kept inside the bracket [rho_min, rho_max] (the
declared density bounds) by bisection whenever a step leaves it; nan where p is not in
[p(rho_min, T), p(rho_max, T)].

Bounds: rho in [f_lo, f_hi] * rho0: graphite 0.85-1.8 (isotherm -3.7 ... 53 GPa), diamond
0.9-1.5 (-38 ... 373 GPa), well short of the Vinet spinodal in tension; e from the lowest
T = 0 energy in that density range to E(rho_max, 5000 K). The ds62 graphite parameters are
not fitted to shock data: graphite above the ~20 GPa shock onset is an extrapolation of
metastable graphite (compared with the porous LASL Hugoniot in tests/test_carbon.py).
The rectangle is a necessary condition: T > 0 needs e > ``cold_energy(rho)`` as well
(the T = 0 energy at rho), which :meth:`CarbonEOS.admissible` checks. The model is a
solid model: no melting (graphite-diamond-liquid triple point ~12.5 GPa, 4100 K, Bundy
1963), no anisotropy, no porosity (start a porous compact from its own initial density
with :meth:`CarbonEOS.hugoniot`).

Parameter sources (copied from shockmix's reference table, cited there as below):

* graphite: V0 = 5.30e-6 m^3/mol (rho0 = 2266.2 kg/m^3), K0 = 31.2 GPa, K0' = 3.9,
  S0 = 5.76 J/(mol K), H0 = 0, cp(298 K) = 683.3 J/(kg K): Holland & Powell (2011) ds62
  via BurnMan ``HP_2011_ds62.gph``; Gamma0 = 0.33 = alpha0 K0 V0 / cp from the same ds62
  entry (alpha0 = 1.65e-5 1/K), "rough"; Gamma rho = const (g_inf = 0, beta = 1).
* diamond: V0 = 3.417e-6 m^3/mol (rho0 = 3515.0), K0 = 443.16 GPa, K0' = 3.777, Gamma0 = 0.820,
  g_inf = 0.615, beta = 10.121: Dorogokupets & Oganov, PRB 75, 024115 (2007) via BurnMan;
  H0 = 1890 J/mol, S0 = 2.36 J/(mol K), cp(298 K) = 504.6 J/(kg K): Holland & Powell ds62.
* theta0: fitted here so that the model's cp(T0, p0) equals the ds62 cp(298 K) above
  (graphite 1149.24 K, diamond 1313.70 K; cp - cv = T Gamma^2 rho cv^2 / K_T is 1.1 and 0.4
  J/(kg K) of it). M = 0.0120107 kg/mol.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, create_model

from shockmix.plugin import INLINE, Bounds, ComponentSpec, EOSConfig, EquationOfState, NJIT, hookimpl, newton_step, store_state

SHOCKMIX_API = "1"

#: molar mass of carbon [kg/mol] (BurnMan, via the reference table)
MOLAR_MASS = 0.0120107
#: gas constant [J/(mol K)] (CODATA 2018, exact)
R_GAS = 8.314462618
#: classical (Dulong-Petit) heat capacity 3R/M [J/(kg K)]
CV_INF = 3.0 * R_GAS / MOLAR_MASS
#: reference temperature [K] and pressure [Pa] of the isotherm and of H0, S0
T_REF = 298.15
P_REF = 1.0e5
#: upper temperature of the declared energy bound [K]
T_MAX_BOUND = 5000.0

# params layout:
#  0 rho0, 1 K0, 2 K0', 3 gamma0, 4 gamma_inf, 5 beta, 6 theta0, 7 T0, 8 cv_inf,
#  9 e_f, 10 s_f, 11 rho_min, 12 rho_max
N_PARAMS = 13


# ------------------------------------------------------------------ pieces of F(v, T)
@njit(**INLINE)
def _density_terms(rho, prm):
    """The terms that depend on density alone, from one logarithm of x = rho0/rho (X = x^(1/3),
    x^beta, x^-g_inf as exponentials of it: 4 exp and 1 log where powers cost twice as much):
    (P_V, dP_V/drho, Phi) of the Vinet isotherm T0 and (Gamma, d(Gamma rho)/drho, theta): the
    Al'tshuler form in compression (rho >= rho0), ``Gamma rho = Gamma0 rho0`` in expansion."""
    rho0, k0, kp, g0, ginf, beta = prm[0], prm[1], prm[2], prm[3], prm[4], prm[5]
    lx = math.log(rho0 / rho)
    eta = 1.5 * (kp - 1.0)
    x3 = math.exp(lx / 3.0)
    u = eta * (1.0 - x3)
    eu = math.exp(u)
    p = 3.0 * k0 * (1.0 - x3) / (x3 * x3) * eu
    dp = k0 * eu / (rho * x3 * x3) * (2.0 - x3 + eta * x3 * (1.0 - x3))
    phi = 9.0 * k0 / (rho0 * eta * eta) * (1.0 - (1.0 - u) * eu)
    if lx > 0.0:  # expansion (rho < rho0): Gamma rho = Gamma0 rho0 (see the module docstring)
        x = rho0 / rho
        return p, dp, phi, g0 * x, 0.0, prm[6] * math.exp(g0 * (1.0 - x))
    xb = math.exp(beta * lx)
    gamma = ginf + (g0 - ginf) * xb
    dgr = gamma - beta * (g0 - ginf) * xb
    theta = prm[6] * math.exp((g0 - ginf) * (1.0 - xb) / beta - ginf * lx)
    return p, dp, phi, gamma, dgr, theta


@njit(**INLINE)
def _einstein(theta, T, cvinf):
    """Einstein (E, S, F, C_v) per unit mass at temperature T (no zero-point term), from
    e^y - 1 and one logarithm (1 - e^-y = (e^y - 1)/e^y; 1 where e^y overflows)."""
    y = theta / T
    em1 = math.expm1(y)
    one_minus = em1 / (1.0 + em1) if em1 < 1e300 else 1.0
    log_one_minus = math.log(one_minus)
    e = cvinf * theta / em1
    s = cvinf * (y / em1 - log_one_minus)
    f = cvinf * T * log_one_minus
    c = cvinf * y * y / (em1 * one_minus)  # y^2 e^y / (e^y - 1)^2
    return e, s, f, c


# ------------------------------------------------------------------ the contract kernels
@njit(**NJIT)
def pressure_point(rho, e, prm):
    pv, dpv, phi, gamma, dgr, theta = _density_terms(rho, prm)
    e0, s0, f0, c0 = _einstein(theta, prm[7], prm[8])
    e_ref = prm[9] + phi + prm[7] * s0
    return pv + gamma * rho * (e - e_ref)


@njit(**NJIT)
def state_point(rho, e, prm):
    """(p, c^2, Gamma) with the density terms evaluated once (p and Gamma by the expressions of their kernels)."""
    pv, dpv, phi, gamma, dgr, theta = _density_terms(rho, prm)
    T0 = prm[7]
    e0, s0, f0, c0 = _einstein(theta, T0, prm[8])
    e_ref = prm[9] + phi + T0 * s0
    de_ref = pv / (rho * rho) - T0 * gamma * c0 / rho
    p = pv + gamma * rho * (e - e_ref)
    return p, dpv + dgr * (e - e_ref) - gamma * rho * de_ref + gamma * p / rho, gamma


@njit(**NJIT)
def sound_speed2_point(rho, e, prm):
    return state_point(rho, e, prm)[1]


@njit(**NJIT)
def temperature_point(rho, e, prm):
    pv, dpv, phi, gamma, dgr, theta = _density_terms(rho, prm)
    e0, s0, f0, c0 = _einstein(theta, prm[7], prm[8])
    eps = e - prm[9] - phi + f0
    if not eps > 0.0:
        return math.nan
    return theta / math.log1p(prm[8] * theta / eps)


@njit(**NJIT)
def energy_point(rho, p, prm):
    pv, dpv, phi, gamma, dgr, theta = _density_terms(rho, prm)
    e0, s0, f0, c0 = _einstein(theta, prm[7], prm[8])
    return prm[9] + phi + prm[7] * s0 + (p - pv) / (gamma * rho)


@njit(**NJIT)
def gruneisen_point(rho, e, prm):
    lx = math.log(prm[0] / rho)  # the bits of _density_terms' Gamma
    return prm[3] * (prm[0] / rho) if lx > 0.0 else prm[4] + (prm[3] - prm[4]) * math.exp(prm[5] * lx)


@njit(**NJIT)
def state_kernel(rho, e, prm, p_out, c_out):
    n_bad = 0
    for i in range(rho.size):
        r = rho[i]
        if not r > 0.0:  # the Vinet isotherm is undefined there
            n_bad += store_state(i, r, math.nan, math.nan, p_out, c_out)
        else:
            n_bad += store_state(i, r, pressure_point(r, e[i], prm), sound_speed2_point(r, e[i], prm), p_out, c_out)
    return n_bad


# ------------------------------------------------------------------ (rho, T) functions
@njit(**INLINE)
def _rT_terms(rho, T, prm):
    """The cold (Vinet) and Gruneisen terms at rho and the Einstein terms at T and T_ref:
    ((pv, dpv, phi), (gamma, dgr, theta), (e, s, f, c) at T, (e, s, f, c) at T_ref)."""
    pv, dpv, phi, gamma, dgr, theta = _density_terms(rho, prm)
    return (pv, dpv, phi), (gamma, dgr, theta), _einstein(theta, T, prm[8]), _einstein(theta, prm[7], prm[8])


@njit(**NJIT)
def pressure_rT_point(rho, T, prm):
    """Pressure [Pa] at density and temperature, and dp/drho|_T."""
    (pv, dpv, phi), (gamma, dgr, theta), (e1, s1, f1, c1), (e0, s0, f0, c0) = _rT_terms(rho, T, prm)
    de = e1 - e0
    # dE_E/drho|_T = Gamma (E_E - T C_E) / rho
    dde = gamma * ((e1 - T * c1) - (e0 - prm[7] * c0)) / rho
    return pv + gamma * rho * de, dpv + dgr * de + gamma * rho * dde


@njit(**NJIT)
def energy_rT_point(rho, T, prm):
    """Specific internal energy [J/kg] at density and temperature."""
    (pv, dpv, phi), _, (e1, s1, f1, c1), (e0, s0, f0, c0) = _rT_terms(rho, T, prm)
    return prm[9] + phi - f0 + e1


@njit(**NJIT)
def density_pT_point(p, T, prm):
    """Density [kg/m^3] at (p, T): safeguarded Newton in [rho_min, rho_max]; nan outside."""
    lo, hi = prm[11], prm[12]
    f_lo = pressure_rT_point(lo, T, prm)[0] - p
    f_hi = pressure_rT_point(hi, T, prm)[0] - p
    if not (f_lo <= 0.0 and f_hi >= 0.0):
        return math.nan
    # first guess: the isotherm's linear response about rho0, clipped into the bracket
    r = prm[0] * (1.0 + p / prm[1])
    if not (lo < r < hi):
        r = 0.5 * (lo + hi)
    for _ in range(100):
        f, df = pressure_rT_point(r, T, prm)
        r_new, lo, hi = newton_step(r, f - p, df, lo, hi, False)
        if abs(r_new - r) <= 1e-15 * r:
            return r_new
        r = r_new
    return r


@njit(**NJIT)
def entropy_point(rho, e, prm):
    """Specific entropy [J/(kg K)] (with the formation offset s_f)."""
    T = temperature_point(rho, e, prm)
    gamma, dgr, theta = _density_terms(rho, prm)[3:]
    return prm[10] + _einstein(theta, T, prm[8])[1]


@njit(**NJIT)
def helmholtz_rT_point(rho, T, prm):
    """Specific Helmholtz free energy [J/kg] at density and temperature."""
    pv, dpv, phi, gamma, dgr, theta = _density_terms(rho, prm)
    f1 = _einstein(theta, T, prm[8])[2]
    f0 = _einstein(theta, prm[7], prm[8])[2]
    return prm[9] - T * prm[10] + phi + f1 - f0


@njit(**NJIT)
def cold_energy_point(rho, prm):
    """The T = 0 specific internal energy [J/kg] at density rho."""
    pv, dpv, phi, gamma, dgr, theta = _density_terms(rho, prm)
    return prm[9] + phi - _einstein(theta, prm[7], prm[8])[2]


@njit(**NJIT)
def heat_capacity_v_point(rho, e, prm):
    """c_v [J/(kg K)] at (rho, e)."""
    T = temperature_point(rho, e, prm)
    gamma, dgr, theta = _density_terms(rho, prm)[3:]
    return _einstein(theta, T, prm[8])[3]


@njit(nogil=True, error_model="numpy", cache=True)
def _map_one(fn, a, prm, out):
    for i in range(a.size):
        out[i] = fn(a[i], prm)


@njit(nogil=True, error_model="numpy", cache=True)
def _map_pressure_rT(a, b, prm, out):
    for i in range(a.size):
        out[i] = pressure_rT_point(a[i], b[i], prm)[0]


# ------------------------------------------------------------------ the EOS class
class CarbonEOS(EquationOfState, kernels=globals()):
    """Graphite or diamond (see the module docstring); params per ``N_PARAMS`` layout."""


    def state_from_pT(self, p, T):
        """Density [kg/m^3] and specific internal energy [J/kg] at (p [Pa], T [K]); nan
        where the density would leave the declared bounds."""
        rho = self._map(density_pT_point, p, T)
        return rho, self._map(energy_rT_point, rho, T)

    # -- thermodynamic functions beyond the contract (NumPy in, NumPy out)
    def pressure_rT(self, rho, T) -> np.ndarray:
        """Pressure [Pa] at density [kg/m^3] and temperature [K]."""
        a, b = np.broadcast_arrays(np.asarray(rho, dtype=float), np.asarray(T, dtype=float))
        out = np.empty(a.shape)
        _map_pressure_rT(np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel(), self.params, out.reshape(-1))
        return out

    def energy_rT(self, rho, T) -> np.ndarray:
        """Specific internal energy [J/kg] at density and temperature."""
        return self._map(energy_rT_point, rho, T)

    def entropy(self, rho, e) -> np.ndarray:
        """Specific entropy [J/(kg K)], formation offset included."""
        return self._map(entropy_point, rho, e)

    def heat_capacity_v(self, rho, e) -> np.ndarray:
        """Isochoric heat capacity [J/(kg K)]."""
        return self._map(heat_capacity_v_point, rho, e)

    def heat_capacity_p(self, rho, e) -> np.ndarray:
        """Isobaric heat capacity [J/(kg K)]: cv + T Gamma^2 rho cv^2 / K_T."""
        rho = np.asarray(rho, dtype=float)
        T = self.temperature(rho, e)
        cv = self.heat_capacity_v(rho, e)
        gamma = self.gruneisen(rho, e)
        kt = rho * self._map(_dpdrho_T, rho, T)
        return cv + T * gamma**2 * rho * cv**2 / kt

    def helmholtz(self, rho, T) -> np.ndarray:
        """Specific Helmholtz free energy [J/kg] at density and temperature."""
        return self._map(helmholtz_rT_point, rho, T)

    def gibbs(self, p, T) -> np.ndarray:
        """Specific Gibbs free energy [J/kg] at (p, T), formation offsets included: the
        function whose equality between graphite and diamond is the phase boundary."""
        rho, _ = self.state_from_pT(p, T)
        return self.helmholtz(rho, T) + np.asarray(p, dtype=float) / rho

    def enthalpy(self, p, T) -> np.ndarray:
        """Specific enthalpy [J/kg] at (p, T)."""
        rho, e = self.state_from_pT(p, T)
        return e + np.asarray(p, dtype=float) / rho

    def cold_energy(self, rho) -> np.ndarray:
        """The T = 0 specific internal energy [J/kg]: T > 0 needs e above it."""
        a = np.ascontiguousarray(np.asarray(rho, dtype=float))
        out = np.empty(a.shape)
        _map_one(cold_energy_point, a.reshape(-1), self.params, out.reshape(-1))
        return out

    def admissible(self, rho, e) -> np.ndarray:
        """Inside the declared bounds and above the cold energy (T > 0)."""
        rho, e = np.broadcast_arrays(np.asarray(rho, dtype=float), np.asarray(e, dtype=float))
        return self.bounds.contains(rho, e) & (e > self.cold_energy(rho))

    def hugoniot(self, rho, rho_init=None, e_init=None, p_init=P_REF):
        """Principal Hugoniot through (rho_init, e_init, p_init) at final densities ``rho``:
        returns (p, e, up, us). Analytic, since p is linear in e: with dv = 1/rho_init - 1/rho,
        p = (A + B (e_init + p_init dv / 2)) / (1 - B dv / 2), A + B e the pressure at rho.
        ``rho_init`` below rho0 starts a porous compact (snow-plough: the solid EOS at
        the final state only). Defaults: the ambient state (T0, p0) of this EOS."""
        rho = np.asarray(rho, dtype=float)
        ambient = self.state_from_pT(p_init, T_REF)
        rho_init = float(ambient[0]) if rho_init is None else rho_init
        e_init = float(ambient[1]) if e_init is None else e_init
        a = self.pressure(rho, 0.0)
        b = self.gruneisen(rho, 0.0) * rho  # dp/de at constant rho
        dv = 1.0 / rho_init - 1.0 / rho
        p = (a + b * (e_init + 0.5 * p_init * dv)) / (1.0 - 0.5 * b * dv)
        e = e_init + 0.5 * (p + p_init) * dv
        with np.errstate(invalid="ignore"):  # nan where the state is not compressive
            up = np.sqrt((p - p_init) * dv)
            us = np.sqrt((p - p_init) / dv) / rho_init
        return p, e, up, us


@njit(**NJIT)
def _dpdrho_T(rho, T, prm):
    return pressure_rT_point(rho, T, prm)[1]


# ------------------------------------------------------------------ configs and defaults
J_PER_MOL = 1.0 / MOLAR_MASS  # (J/mol) -> (J/kg)

#: per tag: reference values (see the module docstring for the sources) and the bounds
DEFAULTS = {
    "graphite": dict(
        rho0=MOLAR_MASS / 5.30e-6, K0=31.2e9, K_prime=3.9, gamma0=0.33, gamma_inf=0.0, beta=1.0,
        theta0=1149.24, H0=0.0, S0=5.76 * J_PER_MOL, rho_range=(0.85, 1.8),
    ),
    "diamond": dict(
        rho0=MOLAR_MASS / 3.417e-6, K0=443.16e9, K_prime=3.777, gamma0=0.820, gamma_inf=0.615, beta=10.121,
        theta0=1313.70, H0=1890.0 * J_PER_MOL, S0=2.36 * J_PER_MOL, rho_range=(0.9, 1.5),
    ),
}
#: ds62 heat capacities at 298 K [J/(kg K)] that theta0 was fitted to (reference table)
CP_298 = {"graphite": 683.3, "diamond": 504.6}


#: the parameters of a carbon config: name -> (constraint, description); defaults per tag in DEFAULTS
PARAMETERS = {
    "rho0": (dict(gt=0.0), "density at 298.15 K, zero pressure [kg/m^3]"),
    "K0": (dict(gt=0.0), "isothermal bulk modulus at 298.15 K [Pa]"),
    "K_prime": (dict(gt=1.0), "pressure derivative of K0 (Vinet) [-]"),
    "gamma0": (dict(gt=0.0), "Gruneisen parameter at rho0 [-]"),
    "gamma_inf": (dict(ge=0.0), "Gruneisen parameter at infinite compression [-]"),
    "beta": (dict(gt=0.0), "exponent of the Al'tshuler Gruneisen form (compression; Gamma rho = Gamma0 rho0 in expansion) [-]"),
    "theta0": (dict(gt=0.0), "Einstein temperature at rho0 [K]"),
    "H0": ({}, "specific enthalpy at 298.15 K, 1e5 Pa (formation offset) [J/kg]"),
    "S0": ({}, "specific entropy at 298.15 K, 1e5 Pa [J/(kg K)]"),
}


def _config_model(tag: str, doc: str) -> type:
    """The config model of tag ``graphite`` or ``diamond``: the PARAMETERS with the tag's defaults."""
    fields = {k: (float, Field(DEFAULTS[tag][k], description=d, **c)) for k, (c, d) in PARAMETERS.items()}
    return create_model(f"{tag.capitalize()}Config", __base__=EOSConfig, __doc__=doc, __module__=__name__, eos=(Literal[tag], ...), **fields)


GraphiteConfig = _config_model("graphite", "Graphite (crystal density 2266.2 kg/m^3; Holland & Powell 2011 ds62 via BurnMan).")
DiamondConfig = _config_model("diamond", "Diamond (Dorogokupets & Oganov 2007 isotherm and Gruneisen; ds62 H0, S0, cp).")


def make_params(config) -> np.ndarray:
    """The parameter array of a graphite or diamond config, formation offsets solved for:
    rho_a with P_V(rho_a) = p0 (Newton on the isotherm), then
    e_f = H0 - p0/rho_a - Phi(rho_a) - T0 S_E(theta(rho_a), T0) and s_f = S0 - S_E(...)."""
    lo, hi = DEFAULTS[config.eos]["rho_range"]
    prm = np.array(
        [config.rho0, config.K0, config.K_prime, config.gamma0, config.gamma_inf, config.beta, config.theta0,
         T_REF, CV_INF, 0.0, 0.0, lo * config.rho0, hi * config.rho0]
    )
    rho_a = config.rho0
    for _ in range(50):
        pv, dpv = _density_terms(rho_a, prm)[:2]
        step = (pv - P_REF) / dpv
        rho_a -= step
        if abs(step) <= 1e-15 * rho_a:
            break
    pv, dpv, phi, gamma, dgr, theta = _density_terms(rho_a, prm)
    s_e = _einstein(theta, T_REF, CV_INF)[1]
    prm[9] = config.H0 - P_REF / rho_a - phi - T_REF * s_e
    prm[10] = config.S0 - s_e
    return prm


def make_bounds(params: np.ndarray) -> Bounds:
    """rho in [rho_min, rho_max]; e from the lowest cold energy there to E(rho_max, T_MAX_BOUND)."""
    rho = np.linspace(params[11], params[12], 401)
    cold = np.array([cold_energy_point(r, params) for r in rho])
    hot = max(energy_rT_point(r, T_MAX_BOUND, params) for r in (params[11], params[12]))
    return Bounds(rho=(float(params[11]), float(params[12])), e=(float(cold.min()), float(hot)))


def build(config) -> CarbonEOS:
    params = make_params(config)
    return CarbonEOS(config, params, make_bounds(params))


@hookimpl
def shockmix_eos():
    yield ComponentSpec("graphite", GraphiteConfig, build, "graphite: Vinet isotherm + Einstein thermal part, ds62 formation offsets")
    yield ComponentSpec("diamond", DiamondConfig, build, "diamond: Vinet isotherm + Einstein thermal part, ds62 formation offsets")
