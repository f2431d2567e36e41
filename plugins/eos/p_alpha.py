"""P–alpha porous compaction around any solid EOS (EOS tag ``p_alpha``).

A porous material of bulk density rho holds its matrix (the solid, EOS ``solid``) at the
distension alpha = rho_s / rho >= 1 (W. Herrmann, "Constitutive equation for the dynamic
compaction of ductile porous materials", J. Appl. Phys. 40, 2490, 1969). The pores are
empty: the matrix holds all the mass and all the specific internal energy e, and carries
the stress on its area fraction 1/alpha (the form of Carroll & Holt, J. Appl. Phys. 43,
759, 1972, that keeps p = 0 wherever the matrix is unstressed):

    p(rho, e) = p_s(alpha rho, e) / alpha

The distension follows the crush curve (Herrmann's quadratic, with elastic pore closure
neglected: alpha stays put below pe and on unloading)

    alpha_c(p) = alpha0                                        p <= pe
               = 1 + (alpha0 - 1) ((ps - p) / (ps - pe))^2      pe < p < ps
               = 1                                             p >= ps

and compaction is irreversible: with h the distension reached so far (the *history*,
``params[0]``), alpha = min(h, alpha_c(p)). At a given (rho, e) this is one scalar root in
alpha on [1, h]: g(alpha) = alpha - min(h, alpha_c(p_s(alpha rho, e) / alpha)) increases
with alpha wherever the matrix is stiffer than its pressure (rho_s dp_s/drho_s > p_s), so
the root is unique and bracketed (Illinois regula falsi, |d alpha| <= 1e-14). T = T_s and
e(rho, p) = e_s(alpha rho, alpha p) with alpha = min(h, alpha_c(p)) explicit. c^2 and Gamma
are the derivatives of this p(rho, e): where alpha stays put (elastic, alpha = h, or fully
dense) the matrix's, c^2 = c_s^2(alpha rho, e) and Gamma = Gamma_s exactly; on the crush
curve (alpha = alpha_c(p) < h) both divided by D = 1 - F_alpha alpha_c'(p) > 1, F_alpha =
dp/dalpha at fixed (rho, e): the slower compaction wave (the closure solvers' Newton steps
need this slope; the elastic unloading wave is faster, c_s). ``history_point`` returns that alpha: the engine
carries h per inclusion particle (inclusion materials only), writes it into ``params[0]``
before every evaluation of the particle's state or its cell's phase, and after every
averaging takes h <- min(h, history_point(...)) (``shockmix.eos``, "history"). With h = 1
(or alpha0 = 1) every kernel is the solid's, bit for bit.

The porous Hugoniot from (rho00 = rho_s0 / alpha0, e0) to a fully compacted state (p >= ps)
is the solid's state on e - e0 = p (1/rho00 - 1/rho) / 2 (tests/test_porosity.py checks it
against the stiffened gas's closed form): the extra p dV of the pores heats the matrix.

params layout: [h, alpha0, pe, ps, solid params...]; the solid's kernels are bound per solid
EOS class (one porous class per solid class, built on first use).
"""

from __future__ import annotations

import math
import sys
from typing import Literal

import numpy as np
from numba import njit
from pydantic import Field, field_validator, model_validator

from shockmix.plugin import Bounds, ComponentSpec, EOSConfig, EquationOfState, INLINE, KERNEL, hookimpl, make_eos, store_state

SHOCKMIX_API = "1"

#: entries of ``params`` before the solid's
N_OWN = 4
#: Illinois iterations of the distension solve (it converges in ~8; the bound is a safeguard)
MAX_ITER = 80


@njit(**INLINE)
def crush_alpha(p, alpha0, pe, ps):
    """alpha_c(p) of the quadratic crush curve (1 where p is not below ps, or not finite)."""
    if not p < ps:
        return 1.0
    if p <= pe:
        return alpha0
    x = (ps - p) / (ps - pe)
    return 1.0 + (alpha0 - 1.0) * x * x


def _kernels(solid_cls) -> dict:
    """The porous kernels around the solid class's point kernels (module-level names are
    given by :func:`_porous_class`)."""
    p_s, c2_s, e_s, g_s, t_s = (solid_cls.pressure_point, solid_cls.sound_speed2_point, solid_cls.energy_point, solid_cls.gruneisen_point, solid_cls.temperature_point)

    @njit(**KERNEL)
    def distension(rho, e, params):
        h = params[0]
        if not h > 1.0:
            return 1.0
        a0, pe, ps, sp = params[1], params[2], params[3], params[N_OWN:]
        lo, hi = 1.0, h
        g_lo = 1.0 - min(h, crush_alpha(p_s(rho, e, sp), a0, pe, ps))
        if g_lo >= 0.0:
            return 1.0
        g_hi = h - min(h, crush_alpha(p_s(h * rho, e, sp) / h, a0, pe, ps))
        if g_hi <= 0.0:
            return h
        side = 0
        x = 0.5 * (lo + hi)
        for _ in range(MAX_ITER):
            x = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
            if not lo < x < hi:
                x = 0.5 * (lo + hi)
            g = x - min(h, crush_alpha(p_s(x * rho, e, sp) / x, a0, pe, ps))
            if g > 0.0:
                hi, g_hi = x, g
                if side == 1:
                    g_lo *= 0.5
                side = 1
            else:
                lo, g_lo = x, g
                if side == -1:
                    g_hi *= 0.5
                side = -1
            if hi - lo <= 1e-14 or g == 0.0:
                break
        return x

    @njit(**KERNEL)
    def state_point(rho, e, params):
        a = distension(rho, e, params)
        sp = params[N_OWN:]
        rs = a * rho
        ps_, c2, g = p_s(rs, e, sp), c2_s(rs, e, sp), g_s(rs, e, sp)
        p = ps_ / a
        a0, pe, ps = params[1], params[2], params[3]
        if pe < p < ps and crush_alpha(p, a0, pe, ps) < params[0]:
            # on the crush curve alpha = alpha_c(p): dp (1 - F_alpha alpha_c'(p)) = F_rho drho + F_e de,
            # F_alpha = (rho_s dp_s/drho_s - p_s) / alpha^2 (dp_s/drho_s = c_s^2 - p_s Gamma_s / rho_s)
            x = (ps - p) / (ps - pe)
            slope = -2.0 * (a0 - 1.0) * x / (ps - pe)
            f_alpha = (rs * (c2 - ps_ * g / rs) - ps_) / (a * a)
            d = 1.0 - f_alpha * slope
            return p, c2 / d, g / d
        return p, c2, g

    @njit(**KERNEL)
    def pressure_point(rho, e, params):
        a = distension(rho, e, params)
        return p_s(a * rho, e, params[N_OWN:]) / a

    @njit(**KERNEL)
    def sound_speed2_point(rho, e, params):
        return state_point(rho, e, params)[1]

    @njit(**KERNEL)
    def gruneisen_point(rho, e, params):
        return state_point(rho, e, params)[2]

    @njit(**KERNEL)
    def temperature_point(rho, e, params):
        return t_s(distension(rho, e, params) * rho, e, params[N_OWN:])

    @njit(**KERNEL)
    def energy_point(rho, p, params):
        a = min(params[0], crush_alpha(p, params[1], params[2], params[3])) if params[0] > 1.0 else 1.0
        return e_s(a * rho, a * p, params[N_OWN:])

    @njit(**KERNEL)
    def state_kernel(rho, e, params, p_out, c_out):
        n_bad = 0
        for i in range(rho.size):
            p, c2, _ = state_point(rho[i], e[i], params)
            n_bad += store_state(i, rho[i], p, c2, p_out, c_out)
        return n_bad

    return {
        "pressure_point": pressure_point, "sound_speed2_point": sound_speed2_point, "temperature_point": temperature_point,
        "energy_point": energy_point, "gruneisen_point": gruneisen_point, "state_kernel": state_kernel,
        "state_point": state_point, "history_point": distension,
    }


_CLASSES: dict = {}


def _porous_class(solid_cls) -> type:
    """The porous EOS class around ``solid_cls``: its kernels are published as attributes
    ``_<solid>__<kernel>`` of this module, so that the engine's generated modules import them
    like any plugin's module-level kernels."""
    cls = _CLASSES.get(solid_cls)
    if cls is None:
        tag = f"{solid_cls.__module__}.{solid_cls.__qualname__}".replace(".", "_")
        module = sys.modules[__name__]
        kernels = _kernels(solid_cls)
        for op, fn in kernels.items():
            name = f"_{tag}__{op}"
            fn.py_func.__name__ = fn.py_func.__qualname__ = name
            setattr(module, name, fn)
        cls = _CLASSES[solid_cls] = type(f"PAlpha_{solid_cls.__name__}", (PorousEOS,), {"__module__": __name__}, kernels=kernels)
    return cls


class PorousEOS(EquationOfState):
    """Base of the porous classes (one per solid class, :func:`_porous_class`)."""

    #: the history value h is params[0] (:mod:`shockmix.eos`, "history")
    history_column = 0

    def __init__(self, config, solid: EquationOfState):
        self.solid = solid
        params = np.concatenate([[config.alpha0, config.alpha0, config.pe, config.ps], solid.params])
        lo, hi = solid.bounds.rho
        super().__init__(config, params, Bounds(rho=(lo / config.alpha0, hi), e=solid.bounds.e))
        self.holds_tension = solid.holds_tension

    def crush(self, p) -> np.ndarray:
        """alpha_c(p) [-] of the crush curve at pressures ``p`` [Pa]."""
        a0, pe, ps = self.params[1:N_OWN]
        return np.array([crush_alpha(float(x), a0, pe, ps) for x in np.ravel(p)]).reshape(np.shape(p))

    def distension(self, rho, e, history=None) -> np.ndarray:
        """alpha [-] at (rho [kg/m^3], e [J/kg]) after the history ``history`` (the distension
        reached before; alpha0 without): ``history_point``."""
        return self.with_history(history)._map(type(self).history_point, rho, e)

    def with_history(self, history=None) -> "PorousEOS":
        """A copy whose history value is ``history`` (alpha0 without)."""
        other = object.__new__(type(self))
        other.__dict__.update(self.__dict__)
        other.params = self.params.copy()
        other.params[0] = self.params[1] if history is None else float(history)
        return other

    def state_from_pT(self, p, T):
        """(rho, e) at (p [Pa], T [K]): the matrix's at (alpha p, T), alpha = min(h, alpha_c(p))."""
        p = np.asarray(p, dtype=float)
        a = np.minimum(self.params[0], self.crush(p)) if self.params[0] > 1.0 else np.ones_like(p)
        rho_s, e = self.solid.state_from_pT(a * p, T)
        return rho_s / a, e

    def anomaly_counts(self) -> dict[str, int]:
        return self.solid.anomaly_counts()


class PAlphaConfig(EOSConfig):
    """P–alpha porous compaction (Herrmann 1969, Carroll & Holt 1972) of any solid EOS."""

    eos: Literal["p_alpha"]
    solid: dict = Field(description="the matrix: an EOS config (e.g. {eos: graphite}) without porosity of its own")
    alpha0: float = Field(gt=1.0, le=10.0, description="initial distension rho_s / rho of the compact [-]")
    pe: float = Field(ge=0.0, description="pressure at which the pores start to crush (elastic limit of the compact) [Pa]")
    ps: float = Field(gt=0.0, description="pressure at which the compact is fully dense [Pa]")

    @field_validator("solid")
    @classmethod
    def _solid_eos(cls, value):
        if value.get("eos") == "p_alpha":
            raise ValueError("the solid of a p_alpha EOS must not be porous itself")
        return value

    @model_validator(mode="after")
    def _crush_range(self):
        if not self.ps > self.pe:
            raise ValueError(f"ps = {self.ps} must exceed pe = {self.pe}")
        return self


def build(config: PAlphaConfig) -> PorousEOS:
    solid = make_eos(config.solid)
    return _porous_class(type(solid))(config, solid)


@hookimpl
def shockmix_eos():
    yield ComponentSpec("p_alpha", PAlphaConfig, build, "P-alpha porous compaction around a solid EOS: p = p_s(alpha rho, e)/alpha, alpha irreversible")
