"""Graphite -> diamond phase diagram (component ``graphite_diamond`` of the hook
``shockmix_phase_diagrams``), for use per inclusion inside an averaging stage.

Units: SI throughout. p [Pa], T [K], rho [kg/m^3], e [J/kg] (the carbon EOS's energy
zero, formation offsets included: see :mod:`shockmix.plugins.eos.carbon`), mass [kg],
dt [s], rate [1/s], x [-] the mass fraction of the parcel already transformed.

Scene configuration (tag ``type: graphite_diamond``)::

    type: graphite_diamond
    from: graphite          # parent material (name); default graphite
    to: diamond             # product material (name); default diamond
    boundary: berman_simon  # or kennedy
    overpressure: 0.0       # kinetic over-pressure beyond the line [Pa]
    rate: 1.0e7             # optional first-order rate [1/s]; absent: instantaneous
    kinetics:               # optional, instead of rate: an Arrhenius rate A exp(-Ea / (R T))
      prefactor: 1.0e25     #   A [1/s]
      activation_energy: 7.28e5   # Ea [J/mol]
    graphitization:         # optional back-conversion diamond -> graphite on release
      prefactor: 2.9e15     #   A_b [1/s]
      activation_energy: 7.28e5   # Ea_b [J/mol]
      activation_volume: 1.0e-5   # dV_b [m^3/mol]
      onset_temperature: 1800.0   # T_b [K]: none at or below it

Equilibrium lines, p_eq(T) = P0 + S T (T in K):

* ``berman_simon``: P[kbar] = 7.1 + 0.027 T[K] (Bundy, J. Chem. Phys. 35, 383, 1961,
  the Berman-Simon line): P0 = 0.71 GPa, S = 2.7 MPa/K; 1.5146 GPa at 298 K.
* ``kennedy``: P[kbar] = 19.4 + T[degC]/40 (Kennedy & Kennedy, JGR 81, 2467, 1976; T in
  degrees Celsius), i.e. P = 1.94 GPa + 2.5 MPa/K (T - 273.15 K); 2.0025 GPa at 298.15 K.

Neither line is meant above the graphite-diamond-liquid triple point (~12.5 GPa, 4100 K,
Bundy 1963); melting is not modelled.

Kinetics. A parcel at (p, T) is ``beyond`` when p > p_eq(T) + overpressure. Shock
transformation of graphite needs a large over-pressure: onset reported at ~18 GPa for
oriented HOPG (Erskine & Nellis, Nature 349, 317, 1991), ~30 GPa for the explosive shock
of DeCarli & Jamieson (Science 133, 1821, 1961), 50 GPa in in-situ XRD (Kraus et al., Nat.
Commun. 7, 10970, 2016). The default overpressure is 0 (the equilibrium line): a shock
scene should set it, e.g. 18e9 - p_eq(T) for the Erskine & Nellis onset. While beyond,
the transformed fraction obeys first-order kinetics dx/dt = k (1 - x); a step of constant
(p, T) is integrated exactly, x_new = 1 - (1 - x) exp(-k dt), with k = ``rate`` or, with
``kinetics``, the Arrhenius rate k(T) = A exp(-Ea / (R T)) (R = 8.314462618 J/(mol K)).
Shock synthesis of cubic diamond is a thermally activated nucleation and growth process,
the temperature supplied by hot spots (DeCarli, MRS Proc. 383, 21, 1995): hence a rate
that rises with T. Without either the conversion is instantaneous (x_new = 1).

Back-conversion (``graphitization``). Diamond outside its stability field, p < p_eq(T)
(the equilibrium line, no over-pressure), graphitizes when hot: Davies & Evans (Proc. R.
Soc. A 328, 413, 1972) measured it on natural diamond at 1850-2000 degC and zero pressure,
activation energies 253 kcal/mol = 1059 kJ/mol ({111}; the abstract prints 1159) and
174 kcal/mol = 728 kJ/mol ({110}), and at 4.8 GPa an activation volume of about 10 cm^3/mol for both; Howes (Proc.
Phys. Soc. 80, 648, 1962) saw it from 1700 degC in vacuum. The product fraction decays,
dx/dt = -k_b x with k_b(p, T) = A_b exp(-(Ea_b + p dV_b) / (R T)) while p < p_eq(T) and T >
``onset_temperature``, integrated exactly at constant (p, T): x_new = x exp(-k_b dt)
(``back_step_point``, at the product phase's p and T). Without ``graphitization`` diamond
is kept metastably outside the region (x frozen). The reverted mass becomes graphite by
the conversion below with the roles swapped (enthalpy conserved at its pressure).

Energy bookkeeping of a conversion (``transform``/``transform_point``): a parcel of
graphite at (rho_from, e_from), pressure p = p_G(rho_from, e_from), becomes diamond at the
same pressure, adiabatically: its specific enthalpy is conserved,

    e_to + p / rho_to = e_from + p / rho_from,   p_D(rho_to, e_to) = p,

solved for rho_to by a safeguarded Newton iteration on the diamond EOS (the derivative along
this path is exactly diamond's c^2). The parcel's volume shrinks from m/rho_from to
m/rho_to (-36 % at 1 bar, -28 % at 5 GPa/1000 K, -13 % at 20 GPa/1500 K, where
the soft graphite is already compressed); the surroundings at p do the work
W = p m (1/rho_from - 1/rho_to) on it, which is exactly m (e_to - e_from): total energy,
parcel plus surroundings, is conserved. The latent heat is carried by the EOS formation
offsets: e_to - e_from contains the jump of the offsets (graphite H0 = 0, diamond
H0 = 1890 J/mol = 1.5736e5 J/kg at 298.15 K, 1 bar), so the parcel's temperature changes
by the latent heat L(p, T) = h_D(p, T) - h_G(p, T) over its heat capacity (it heats at
shock pressures, where L < 0). In a cell of fixed volume and internal energy the other
components supply W as they expand into the freed volume; a pressure-equilibrium closure
re-solved at the cell's unchanged total internal energy does exactly that.

Interface of the built object (:class:`GraphiteDiamond`):

numba kernels (scalar, ``params`` last, callable from another kernel; pass them as
first-class function arguments; ``transform_point`` is built per bound EOS pair):

* ``equilibrium_pressure_point(T, params) -> p_eq``
* ``beyond_point(p, T, params) -> bool``
* ``transform_step_point(p, T, x, dt, params) -> x_new``
* ``back_step_point(p, T, x, dt, params) -> x_new`` (x_new <= x)
* ``transform_point(rho_from, e_from, params_from, params_to) -> (rho_to, e_to)``

and ``transform_factory(pressure_from, pressure_to, sound_speed2_to) -> transform_point``
(module-level), from which the engine builds the conversion for the scene's own slots (and,
bound with the product as ``from``, the back-conversion).

with ``diagram.params`` (:data:`PARAMS`; rate = inf when instantaneous, A_b = 0 without
graphitization), ``diagram.onset_pressure`` and ``diagram.back_onset_temperature`` (inf
without graphitization),
``diagram.params_from`` / ``diagram.params_to`` the parameter arrays of the bound carbon
EOS (``diagram.eos_from`` / ``diagram.eos_to``; their ``temperature_point`` gives T).

NumPy methods (broadcasting arrays or scalars): ``equilibrium_pressure(T)``,
``beyond(p, T)``, ``transform_step(p, T, x, dt)``, ``back_step(p, T, x, dt)``,
``rate(T)`` (the forward rate [1/s]), ``transform(mass, rho_from, e_from)
-> (rho_to, e_to)``, ``conversion(mass, rho_from, e_from) -> Conversion`` (the whole
budget), ``bind(eos_from, eos_to)`` (a copy bound to a scene's own carbon EOS objects).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Literal, Optional

import numpy as np
from numba import njit
from pydantic import ConfigDict, Field, model_validator

from shockmix.plugin import NJIT, ComponentSpec, StrictModel, hookimpl, make_eos, newton_step

SHOCKMIX_API = "1"

#: where the carbon EOS parameter arrays hold their density bounds [kg/m^3]
RHO_BOUNDS = (11, 12)

#: equilibrium lines as (P0 [Pa] at T = 0 K, slope [Pa/K])
LINES = {
    # Bundy 1961 (Berman-Simon): P[kbar] = 7.1 + 0.027 T[K]
    "berman_simon": (7.1e8, 2.7e6),
    # Kennedy & Kennedy 1976: P[kbar] = 19.4 + T[degC] / 40  ->  P0 at 0 K = 1.94 GPa - 2.5 MPa/K * 273.15 K
    "kennedy": (1.94e9 - 2.5e6 * 273.15, 2.5e6),
}

#: the molar gas constant [J/(mol K)] (CODATA 2018, exact)
R_GAS = 8.314462618

#: reported shock-transformation onsets [Pa] (reference table, status "verified")
SHOCK_ONSET = {
    "Erskine & Nellis 1991, oriented HOPG": 1.8e10,
    "DeCarli & Jamieson 1961, explosive shock": 3.04e10,
    "Kraus et al. 2016, in-situ XRD": 5.0e10,
}

#: the layout of ``params``: the line (P0 [Pa], slope [Pa/K]), the over-pressure [Pa], the
#: constant rate [1/s] (inf: instantaneous, 0 with an Arrhenius rate), the Arrhenius prefactor
#: [1/s] and Ea/R [K], graphitization's prefactor [1/s] (0: none), Ea_b/R [K], dV_b/R [K/Pa] and
#: onset temperature [K] (inf: none)
PARAMS = ("P0", "slope", "overpressure", "rate", "prefactor", "Ea_R", "back_prefactor", "back_Ea_R", "back_dV_R", "back_onset")


@njit(**NJIT)
def equilibrium_pressure_point(T, params):
    """Equilibrium pressure [Pa] of the graphite-diamond line at T [K]."""
    return params[0] + params[1] * T


@njit(**NJIT)
def beyond_point(p, T, params):
    """True where p [Pa] exceeds the line plus the kinetic over-pressure."""
    return p > params[0] + params[1] * T + params[2]


@njit(**NJIT)
def transform_step_point(p, T, x, dt, params):
    """Transformed fraction after a step dt [s] at constant (p, T): exact first-order kinetics."""
    if not p > params[0] + params[1] * T + params[2]:
        return x
    rate = params[3]
    if math.isinf(rate):
        return 1.0
    if params[4] > 0.0:
        rate += params[4] * math.exp(-params[5] / T)
    return x - (1.0 - x) * math.expm1(-rate * dt)


@njit(**NJIT)
def back_step_point(p, T, x, dt, params):
    """Product fraction after a step dt [s] at constant (p, T): exact first-order
    graphitization below the line and above the onset temperature (x kept elsewhere)."""
    if not (params[6] > 0.0 and T > params[9] and p < params[0] + params[1] * T):
        return x
    return x * math.exp(-params[6] * math.exp(-(params[7] + p * params[8]) / T) * dt)


@functools.lru_cache(maxsize=None)
def transform_kernel(pressure_from, pressure_to, sound_speed2_to):
    """``transform_point`` for the bound EOS kernels (pressure of the parent, pressure and c^2
    of the product; compiled once per process and kernels: numba caches no closure). The
    product's parameter array follows the carbon EOS layout: rho0, K0 at 0, 1 (the Newton
    guess) and the density bounds at :data:`RHO_BOUNDS` (the bracket)."""
    lo_at, hi_at = RHO_BOUNDS

    @njit(nogil=True, error_model="numpy")
    def transform_point(rho_from, e_from, params_from, params_to):
        """(rho_to, e_to) of a parcel converted at its pressure, enthalpy conserved; nan where
        the product's density bracket holds no solution."""
        p = pressure_from(rho_from, e_from, params_from)
        h = e_from + p / rho_from
        lo, hi = params_to[lo_at], params_to[hi_at]
        f_lo = pressure_to(lo, h - p / lo, params_to) - p
        f_hi = pressure_to(hi, h - p / hi, params_to) - p
        if not (f_lo <= 0.0 and f_hi >= 0.0):
            return math.nan, math.nan
        r = params_to[0] * (1.0 + p / params_to[1])
        if not (lo < r < hi):
            r = 0.5 * (lo + hi)
        for _ in range(100):
            e = h - p / r
            # d p_D(r, h - p/r) / dr = c_D^2
            r_new, lo, hi = newton_step(r, pressure_to(r, e, params_to) - p, sound_speed2_to(r, e, params_to), lo, hi, False)
            if abs(r_new - r) <= 1e-15 * r:
                r = r_new
                break
            r = r_new
        return r, e_from + p * (1.0 / rho_from - 1.0 / r)

    @njit(nogil=True, error_model="numpy")
    def transform_array(rho, e, params_from, params_to, rho_out, e_out):
        for i in range(rho.size):
            rho_out[i], e_out[i] = transform_point(rho[i], e[i], params_from, params_to)

    return transform_point, transform_array


@njit(**NJIT)
def _step_array(p, T, x, dt, params, out):
    for i in range(p.size):
        out[i] = transform_step_point(p[i], T[i], x[i], dt[i], params)


@njit(**NJIT)
def _back_array(p, T, x, dt, params, out):
    for i in range(p.size):
        out[i] = back_step_point(p[i], T[i], x[i], dt[i], params)


def _flat(*arrays):
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in arrays))
    return arrays[0].shape, [np.ascontiguousarray(a).ravel() for a in arrays]


@dataclass(frozen=True)
class Conversion:
    """Budget of converting parcels of mass ``mass`` [kg] (arrays broadcast together)."""

    mass: np.ndarray
    p: np.ndarray  #: common pressure [Pa]
    rho_from: np.ndarray
    e_from: np.ndarray
    T_from: np.ndarray
    rho_to: np.ndarray
    e_to: np.ndarray
    T_to: np.ndarray
    volume_from: np.ndarray  #: m / rho_from [m^3]
    volume_to: np.ndarray  #: m / rho_to [m^3]
    work: np.ndarray  #: p (volume_from - volume_to), done on the parcel by its surroundings [J]
    latent_heat: np.ndarray  #: h_D(p, T_from) - h_G(p, T_from) [J/kg]

    @property
    def energy_residual(self) -> np.ndarray:
        """m (e_to - e_from) - work [J]: zero to round-off."""
        return self.mass * (self.e_to - self.e_from) - self.work


class Arrhenius(StrictModel):
    """A thermally activated first-order rate A exp(-Ea / (R T))."""

    prefactor: float = Field(gt=0.0, description="A [1/s]")
    activation_energy: float = Field(gt=0.0, description="Ea [J/mol]")


class Graphitization(Arrhenius):
    """Back-conversion of diamond to graphite outside the diamond field: rate A exp(-(Ea + p dV)
    / (R T)) above an onset temperature (Davies & Evans 1972)."""

    activation_volume: float = Field(0.0, ge=0.0, description="dV [m^3/mol]; about 1e-5 (Davies & Evans 1972, 4.8 GPa)")
    onset_temperature: float = Field(1800.0, ge=0.0, description="no graphitization at or below this T [K] (Howes 1962: from 1700 degC)")


class GraphiteDiamondConfig(StrictModel):
    """Graphite -> diamond conversion: an equilibrium line, a kinetic over-pressure, an
    optional first-order rate (constant or Arrhenius) and an optional back-conversion."""

    model_config = ConfigDict(populate_by_name=True)

    type: Literal["graphite_diamond"]
    from_: str = Field("graphite", alias="from", description="parent material (a graphite EOS)")
    to: str = Field("diamond", description="product material (a diamond EOS)")
    boundary: Literal["berman_simon", "kennedy"] = Field(
        "berman_simon", description="equilibrium line: Berman-Simon (Bundy 1961) or Kennedy & Kennedy (1976)"
    )
    overpressure: float = Field(
        0.0, ge=0.0, description="kinetic over-pressure beyond the line [Pa]; shock onset ~18-30 GPa absolute (Erskine & Nellis 1991; DeCarli & Jamieson 1961)"
    )
    rate: Optional[float] = Field(None, gt=0.0, description="first-order rate dx/dt = rate (1 - x) [1/s]; absent: instantaneous")
    kinetics: Optional[Arrhenius] = Field(None, description="Arrhenius rate instead of rate: k(T) = prefactor exp(-activation_energy / (R T))")
    graphitization: Optional[Graphitization] = Field(None, description="back-conversion of diamond outside its stability field; absent: none")

    @model_validator(mode="after")
    def _one_rate(self):
        if self.rate is not None and self.kinetics is not None:
            raise ValueError(f"give rate ({self.rate}) or kinetics, not both")
        return self


def transform_factory(pressure_from, pressure_to, sound_speed2_to):
    """``transform_point`` for given EOS kernels of the parent and the product: the engine
    binds it with the kernels of the scene's graphite and diamond slots and caches the
    kernels it builds from it (:class:`shockmix.specialise.SlotFactory`)."""
    return transform_kernel(pressure_from, pressure_to, sound_speed2_to)[0]


class GraphiteDiamond:
    """The built phase diagram: see the module docstring for the interface."""

    equilibrium_pressure_point = staticmethod(equilibrium_pressure_point)
    transform_factory = staticmethod(transform_factory)
    beyond_point = staticmethod(beyond_point)
    transform_step_point = staticmethod(transform_step_point)
    back_step_point = staticmethod(back_step_point)

    def __init__(self, config: GraphiteDiamondConfig, eos_from=None, eos_to=None):
        self.config = config
        p0, slope = LINES[config.boundary]
        k, g = config.kinetics, config.graphitization
        rate = (math.inf if k is None else 0.0) if config.rate is None else config.rate
        forward = [0.0, 0.0] if k is None else [k.prefactor, k.activation_energy / R_GAS]
        back = [0.0, 0.0, 0.0, math.inf] if g is None else [g.prefactor, g.activation_energy / R_GAS, g.activation_volume / R_GAS, g.onset_temperature]
        self.params = np.array([p0, slope, config.overpressure, rate, *forward, *back], dtype=np.float64)
        self.eos_from = eos_from if eos_from is not None else make_eos({"eos": "graphite"})
        self.eos_to = eos_to if eos_to is not None else make_eos({"eos": "diamond"})
        for eos, tag in ((self.eos_from, "graphite"), (self.eos_to, "diamond")):
            # a porous wrapper (p_alpha) around the carbon EOS is carbon too
            if getattr(eos, "solid", eos).name != tag:
                raise TypeError(f"graphite_diamond needs a carbon {tag} EOS, got {eos!r}")
        kernels = type(self.eos_from).pressure_point, type(self.eos_to).pressure_point, type(self.eos_to).sound_speed2_point
        #: the numba kernel ``transform_point(rho_from, e_from, params_from, params_to)`` (see the module docstring)
        self.transform_point, self._transform_array = transform_kernel(*kernels)

    @property
    def onset_pressure(self) -> float:
        """No conversion at p <= P0 + overpressure [Pa]: the line rises with T > 0 (S >= 0)."""
        p0, slope, over = self.params[:3]
        return float(p0 + over) if slope >= 0.0 else -math.inf

    @property
    def back_onset_temperature(self) -> float:
        """No back-conversion at or below this T [K] (inf: none)."""
        return float(self.params[9])

    @property
    def params_from(self) -> np.ndarray:
        return self.eos_from.params

    @property
    def params_to(self) -> np.ndarray:
        return self.eos_to.params

    def bind(self, eos_from, eos_to) -> "GraphiteDiamond":
        """The same diagram on a scene's own graphite and diamond EOS objects."""
        return GraphiteDiamond(self.config, eos_from, eos_to)

    # -- NumPy front ends
    def equilibrium_pressure(self, T) -> np.ndarray:
        """Equilibrium pressure [Pa] at T [K]."""
        return self.params[0] + self.params[1] * np.asarray(T, dtype=np.float64)

    def equilibrium_temperature(self, p) -> np.ndarray:
        """The inverse of the line: T [K] at which p [Pa] is the equilibrium pressure."""
        return (np.asarray(p, dtype=np.float64) - self.params[0]) / self.params[1]

    def beyond(self, p, T) -> np.ndarray:
        """p > p_eq(T) + overpressure, elementwise."""
        return np.asarray(p, dtype=np.float64) > self.equilibrium_pressure(T) + self.params[2]

    def rate(self, T) -> np.ndarray:
        """The forward rate k [1/s] at T [K] beyond the line (inf: instantaneous)."""
        T = np.asarray(T, dtype=np.float64)
        return self.params[3] + self.params[4] * np.exp(-self.params[5] / T)

    def transform_step(self, p, T, x, dt) -> np.ndarray:
        """Transformed fraction after a step dt [s] at constant (p, T), elementwise."""
        return self._steps(_step_array, p, T, x, dt)

    def back_step(self, p, T, x, dt) -> np.ndarray:
        """Product fraction after a step dt [s] of graphitization at constant (p, T), elementwise."""
        return self._steps(_back_array, p, T, x, dt)

    def _steps(self, kernel, p, T, x, dt) -> np.ndarray:
        shape, (p, T, x, dt) = _flat(p, T, x, dt)
        out = np.empty(p.size)
        kernel(p, T, x, dt, self.params, out)
        return out.reshape(shape)

    def transform(self, mass, rho_from, e_from) -> tuple[np.ndarray, np.ndarray]:
        """(rho_to, e_to) of parcels of graphite (mass [kg], rho_from, e_from) fully converted
        to diamond at their pressure, enthalpy conserved (see the module docstring). The
        intensive result does not depend on the mass; :meth:`conversion` gives the budget."""
        shape, (_, rho, e) = _flat(mass, rho_from, e_from)
        rho_to, e_to = np.empty(rho.size), np.empty(rho.size)
        self._transform_array(rho, e, self.params_from, self.params_to, rho_to, e_to)
        return rho_to.reshape(shape), e_to.reshape(shape)

    def conversion(self, mass, rho_from, e_from) -> Conversion:
        """The full energy and volume budget of :meth:`transform`."""
        mass, rho_from, e_from = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in (mass, rho_from, e_from)))
        rho_to, e_to = self.transform(mass, rho_from, e_from)
        p = self.eos_from.pressure(rho_from, e_from)
        T_from = self.eos_from.temperature(rho_from, e_from)
        v_from, v_to = mass / rho_from, mass / rho_to
        latent = self.eos_to.enthalpy(p, T_from) - self.eos_from.enthalpy(p, T_from)
        return Conversion(
            mass, p, rho_from, e_from, T_from, rho_to, e_to, self.eos_to.temperature(rho_to, e_to),
            v_from, v_to, p * (v_from - v_to), latent,
        )

    def __repr__(self) -> str:
        return f"<GraphiteDiamond {self.config!r}>"


def build(config: GraphiteDiamondConfig) -> GraphiteDiamond:
    return GraphiteDiamond(config)


@hookimpl
def shockmix_phase_diagrams():
    yield ComponentSpec("graphite_diamond", GraphiteDiamondConfig, build, "graphite -> diamond: Berman-Simon/Kennedy line, over-pressure, first-order or Arrhenius rate, graphitization on release")
