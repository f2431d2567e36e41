"""Fits of simple EOS to a real fluid from CoolProp (HEOS).

:func:`stiffened_gas_fit` matches the stiffened gas (the ``stiffened_gas`` EOS)

    rho = (p + p_inf) / ((gamma - 1) c_v T),  c^2 = gamma (p + p_inf) / rho,  c_p = gamma c_v,
    e = (p + gamma p_inf) / ((gamma - 1) rho) + q

to the density, sound speed, isobaric heat capacity and internal energy of the fluid at
one (p, T). Eliminating p + p_inf between the first two gives ``c^2 = (gamma - 1) c_p T``:

    gamma = 1 + c^2 / (c_p T),   p_inf = rho c^2 / gamma - p,   c_v = c_p / gamma,
    q = e - (p + gamma p_inf) / ((gamma - 1) rho)

(the relations of Le Metayer, Massoni & Saurel, Int. J. Therm. Sci. 43, 265, 2004, used
at a single state rather than along the saturation curve). The fitted gas reproduces
rho, c, c_p, e and T = (e - q - p_inf / rho) / c_v exactly at (p, T); CoolProp's energy
reference is kept through q.
"""

from __future__ import annotations


def stiffened_gas_fit(fluid: str, p: float, T: float) -> dict:
    """Stiffened-gas parameters of CoolProp ``fluid`` at pressure ``p`` [Pa] and temperature
    ``T`` [K]: a config mapping for :func:`shockmix.make_eos` (``eos``, ``gamma``, ``p_inf``
    [Pa], ``q`` [J/kg], ``cv`` [J/(kg K)]) plus the matched ``rho``, ``c``, ``cp``, ``e``."""
    import CoolProp.CoolProp as CP

    AS = CP.AbstractState("HEOS", fluid)
    AS.update(CP.PT_INPUTS, p, T)
    rho, c, cp, e = AS.rhomass(), AS.speed_sound(), AS.cpmass(), AS.umass()
    gamma = 1.0 + c * c / (cp * T)
    p_inf = rho * c * c / gamma - p
    q = e - (p + gamma * p_inf) / ((gamma - 1.0) * rho)
    return {"eos": "stiffened_gas", "gamma": gamma, "p_inf": p_inf, "q": q, "cv": cp / gamma, "rho": rho, "c": c, "cp": cp, "e": e}
