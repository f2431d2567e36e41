"""CoolProp's Helmholtz-energy backend (HEOS) as the table builder needs it (Python, build time only)."""

from __future__ import annotations


import numpy as np

from shockmix.plugin import SceneError


def coolprop():
    try:
        import CoolProp.CoolProp as CP
    except ImportError:
        raise SceneError("the coolprop EOS needs the CoolProp package: pip install 'shockmix[coolprop]'", "fluid") from None
    return CP


class HEOS:
    """Helpers around one HEOS AbstractState (CoolProp's low-level interface)."""

    def __init__(self, CP, fluid: str):
        self.CP = CP
        self.AS = CP.AbstractState("HEOS", fluid)

    def phase(self, liquid: bool):
        self.AS.specify_phase(self.CP.iphase_liquid if liquid else self.CP.iphase_gas)

    def at(self, rho, T):
        """p, u, cv, (dp/dT)_rho, (dp/drho)_T at (rho, T) (DmassT: explicit in the Helmholtz energy)."""
        AS, CP = self.AS, self.CP
        AS.update(CP.DmassT_INPUTS, rho, T)
        return AS.p(), AS.umass(), AS.cvmass(), AS.first_partial_deriv(CP.iP, CP.iT, CP.iDmass), AS.first_partial_deriv(CP.iP, CP.iDmass, CP.iT)

    def u_cv(self, rho, T):
        AS = self.AS
        AS.update(self.CP.DmassT_INPUTS, rho, T)
        return AS.umass(), AS.cvmass()

    def temperature(self, rho, e, T):
        """T with u(rho, T) = e: damped Newton T <- T + (e - u) / cv from the guess T."""
        for _ in range(100):
            u, cv = self.u_cv(rho, T)
            dT = max(min((e - u) / cv, 0.2 * T), -0.2 * T)
            for _ in range(30):
                try:
                    self.u_cv(rho, T + dT)
                    break
                except ValueError:
                    dT *= 0.5
            T += dT
            if abs(dT) <= 1e-13 * T:
                break
        return T

    def sat(self, Q, T):
        """p, rho, u and their T-derivatives along the saturation curve (Q = 0 liquid, 1 vapour)."""
        AS, CP = self.AS, self.CP
        AS.unspecify_phase()
        AS.update(CP.QT_INPUTS, Q, T)
        d = [AS.first_saturation_deriv(k, CP.iT) for k in (CP.iP, CP.iDmass, CP.iUmass)]
        return AS.p(), AS.rhomass(), AS.umass(), *d

    def sat_at_density(self, rho, Q):
        """T, u and du/dx = (du/dT) / (d ln rho / dT) on the saturation curve at density rho."""
        AS, CP = self.AS, self.CP
        AS.unspecify_phase()
        AS.update(CP.DmassQ_INPUTS, rho, Q)
        T = AS.T()
        _, r, u, _, drho, du = self.sat(Q, T)
        return T, u, du * r / drho


def default_T_min(heos: HEOS) -> float:
    """The fluid's T_min, raised to the temperature of the saturated-liquid density maximum
    where that density is not monotone in T (water: 277.15 K)."""
    AS = heos.AS
    t0, tc = max(AS.Tmin(), AS.Ttriple()), AS.T_critical()
    Ts = t0 + (tc - t0) * np.linspace(0.0, 0.2, 201)
    rho = np.array([heos.sat(0.0, T)[1] for T in Ts])
    k = int(np.argmax(rho))
    if k == 0:
        return t0
    lo, hi = Ts[k - 1], Ts[min(k + 1, Ts.size - 1)]
    for _ in range(60):  # zero of d rho_l / dT by bisection
        mid = 0.5 * (lo + hi)
        if heos.sat(0.0, mid)[4] > 0.0:
            lo = mid
        else:
            hi = mid
    return hi


def density_at(heos: HEOS, p, T, guess, liquid=True):
    """rho with p(rho, T) = p by Newton on DmassT (phase imposed)."""
    heos.phase(liquid)
    rho = guess
    for _ in range(100):
        pp, _, _, _, dpdrho = heos.at(rho, T)
        step = (p - pp) / dpdrho
        rho += step
        if abs(step) < 1e-14 * rho:
            break
    return rho


def physical(heos: HEOS, rho, T):
    """p and T with their derivatives along x = ln rho at fixed e and along e at fixed x."""
    p, u, cv, dpdT, dpdrho = heos.at(rho, T)
    dedrho_T = (p - T * dpdT) / (rho * rho)  # (de/drho)_T = (p - T (dp/dT)_rho) / rho^2
    return p, rho * (dpdrho - dpdT * dedrho_T / cv), dpdT / cv, T, -rho * dedrho_T / cv, 1.0 / cv, u
