"""Real fluids from CoolProp: ``{eos: coolprop, fluid: Water}`` (any pure CoolProp fluid).

CoolProp's tabular backends refuse (rho, e) inputs and its full Helmholtz backend (HEOS)
needs an iterative flash of some 30-70 us per (rho, e) state, so this plugin builds, once
per fluid and table setting, a table from HEOS and interpolates it inside numba kernels.
``mode: direct`` calls HEOS per state instead: a reference for validation through
:func:`shockmix.make_eos`; a :class:`~shockmix.Simulation` refuses it (``update_state``
raises), except through the validation registry
:func:`shockmix.validation.coolprop.reference_registry` (a Python loop, small grids).

Table (``mode: table``)
-----------------------
The pair is ``(x, e)`` with ``x = ln rho``, mapped per block onto boundary-fitted unit
coordinates. It is invertible: e increases with T at fixed density (c_v > 0), so every
(rho, e) is one state, found without iteration in single phase. With
``x_v0 = ln rho_v(T_min)``, ``x_c = ln rho_c``, ``x_l0 = ln rho_l(T_min)``:

* two vapour blocks of *columns* (x_min..x_v0, x_v0..x_c) and a dense supercritical block
  (x_c..x_max): per node x, ``xi = (e - e_lo(x)) / (e_hi(x) - e_lo(x))`` sampled as
  ``xi = sigma (a + (1 - a) sigma)``, uniform sigma (``a = table.stretch``: nodes
  ``(2 - a) / a`` times closer at the lower boundary). ``e_hi`` is the isotherm T_max;
  ``e_lo`` the isotherm T_min (below x_v0), the saturated-vapour curve (x_v0..x_c), or the
  liquid block's top row (x > x_c). Block edges sit on the kinks of ``e_lo``.
* a liquid block of *rows* (x > x_c, below the top row): ``r = e - e_bot(x)`` in
  [0, r_c] with ``e_bot`` the T_min isotherm above x_l0 and, below, a C2 continuation
  flatter than the saturated-liquid curve (every row crosses that curve once: checked at
  build), and along each row ``eta = (x - x_s(r)) / (x_max - x_s(r))`` from the
  saturated liquid ``x_s(r)`` to x_max. In (x, e) the saturated-liquid curve is nearly
  vertical (exactly so at water's density maximum), which columns cannot follow; and p of
  a liquid is a small difference, so an error dx of the boundary shows as rho c^2 dx in
  p: ``x_s(r)`` is tabulated ``table.boundary_refine`` times finer than the rows.

No cell straddles the phase boundary. Each node holds p and T with their exact first
derivatives (HEOS: c_v, (dp/dT)_rho, (dp/drho)_T, through the chain rule of the block's
map) and the cross derivative (central differences of an exact first derivative); the
kernels evaluate the cell's bicubic Hermite patch. The sound speed is the isentropic
derivative of the interpolated pressure, ``c^2 = (dp/drho)_e + p / rho^2 (dp/de)_rho``,
and the Grueneisen parameter ``(1/rho) (dp/de)_rho``, both from the patch's analytic
derivative: the table is one thermodynamically consistent surface. Node values come from
HEOS with DmassT inputs (explicit in the Helmholtz energy; phase imposed, so states on
the saturation curve are the single-phase limit) and a damped Newton
``T <- T + (e - u(rho, T)) / c_v`` per node, continued along each column or row.

Two-phase dome: homogeneous equilibrium mixture (mechanical, thermal and chemical
equilibrium). A 1D table of the saturation curve over ``T = T_c - (T_c - T_min)(1 - s)^2``
(uniform s, nodes crowding towards T_c) holds p_sat, v_l, v_v, u_l, u_v and their
s-derivatives (HEOS saturation derivatives); a state (v, e) below the phase boundary
solves ``u_l(T) + x (u_v - u_l) = e``, ``x = (v - v_l) / (v_v - v_l)`` for T (bisection
over the nodes, then Newton), and ``p = p_sat(T)``. Sound speed: the HEM *equilibrium*
value, ``c^2 = v^2 T (dp_sat/dT)^2 / c_v,mix`` with ``c_v,mix = (de/dT)_v`` of the
mixture (Brennen, *Fundamentals of Multiphase Flow*, 2005, sect. 9.3: the
``(dp/dv)_T = 0`` limit of ``c^2 = v^2 [T (dp/dT)_v^2 / c_v - (dp/dv)_T]``), computed as
``p_s v^2 (Delta u / Delta v + p) / e_s``, the exact derivative of the interpolated p
(Clapeyron turns one form into the other). It is below Wood's frozen-mixture speed and
jumps at the phase boundary.

Bounds: ``rho_min <= rho <= rho_max`` and ``T_min <= T <= T_max`` (the dome included;
rho_max is the liquid density at p_max and T_min). Outside, ``out_of_table: error``
(default) makes the kernels return nan and the EOS raise :class:`OutOfTableError` naming
the first such state (in a time step that rejects the step, retried with a smaller dt,
then the run fails with the message); ``out_of_table: clamp`` evaluates the nearest state
of the table instead and counts each clamped evaluation (``eos.clamped``,
``eos.reset_counters()``; the counters live in ``eos.counters``, apart from the read-only
parameter array; the point kernels that the multi-material kernels call do not count, so
the mixture passes the phase states of the fluid to ``eos.count_states`` after each
averaging; the scheduler reports the counts per step as the anomalies ``clamped/<material>``
and ``out_of_table/<material>``).

Sizes (``table``): ``n_rho_vapour`` columns from rho_min to rho_c, ``n_rho_dense``
columns above, ``n_e`` nodes per column, ``n_liquid_rows`` x ``n_liquid_rho`` liquid
nodes, ``n_sat`` saturation nodes. The defaults (124 800 nodes, 7.7 MiB) give relative
errors of p and c below 1e-4 (measured: <= 2.1e-5) in liquid and vapour with
|T - T_c| > 0.02 T_c for water, CO2, nitrogen and methane: docs/validation/coolprop.md.

Modules: :mod:`.layout` (the parameter array's named fields), :mod:`.interpolation`,
:mod:`.dome` and :mod:`.kernels` (numba), :mod:`.heos` and :mod:`.tables` (construction
from HEOS), :mod:`.cache` (disk), :mod:`.eos` (EOS classes), :mod:`.config` (scene keys).

Cache: HDF5 (h5py), one file per fluid, CoolProp version and table settings (and
``TABLE_FORMAT``), in ``$SHOCKMIX_CACHE_DIR``, else ``$XDG_CACHE_HOME/shockmix``, else
``~/.cache/shockmix``; never inside the package; written atomically (concurrent builds
are harmless).

Energy reference: CoolProp's, the reference state of the fluid's HEOS file (water,
IAPWS-95: u = 0, s = 0 for the saturated liquid at the triple point). Water's saturated
liquid is densest at 277.15 K, below which its density is not monotone in T; T_min
defaults to that temperature for such fluids (else the fluid's minimum). Compressed
liquid colder than the melting line is the Helmholtz EOS continued (metastable liquid;
HEOS' own (p, T) flash refuses such states). Pseudo-pure fluids (Air, R404A...) have no
single saturation curve and are refused by the table.
"""

from __future__ import annotations


import numpy as np

from shockmix.plugin import Bounds, ComponentSpec, hookimpl

from .cache import CACHE_ENV, cache_dir, coolprop_version, read_or_build, table_key
from .config import SIZES, CoolPropConfig, TableSettings, canonical_fluid
from .eos import CoolPropDirectEOS, CoolPropTableEOS, OutOfTableError
from .heos import coolprop
from .kernels import energy_range
from .layout import H_OUT_MODE, OUT_CLAMP, OUT_ERROR

SHOCKMIX_API = "1"

_TABLES: dict = {}  # key -> (read-only params, info): tables already loaded in this process


def load_table(fluid: str, settings) -> tuple[np.ndarray, dict]:
    """The table parameters of ``fluid`` (canonical CoolProp name) for ``settings``: from
    this process, else the HDF5 cache, else built from HEOS and written to the cache."""
    key, meta = table_key(fluid, settings, coolprop_version(coolprop()))
    if key not in _TABLES:
        _TABLES[key] = read_or_build(fluid, settings, key, meta)
    return _TABLES[key]


def build(config: CoolPropConfig):
    fluid = canonical_fluid(config.fluid)
    if config.mode == "direct":
        return CoolPropDirectEOS(config, fluid)
    table, info = load_table(fluid, config.table)
    params = table.copy()
    params[H_OUT_MODE] = OUT_CLAMP if config.out_of_table == "clamp" else OUT_ERROR
    ranges = np.array([energy_range(r, params) for r in np.geomspace(info["rho_min"], info["rho_max"], 256)])
    bounds = Bounds(rho=(info["rho_min"], info["rho_max"]), e=(float(ranges[:, 0].min()), float(ranges[:, 1].max())))
    return CoolPropTableEOS(config, params, bounds, info, fluid)


@hookimpl
def shockmix_eos():
    yield ComponentSpec("coolprop", CoolPropConfig, build, "real fluid from CoolProp (HEOS), tabulated on (ln rho, e), HEM two-phase dome")


__all__ = [
    "CACHE_ENV", "SIZES", "CoolPropConfig", "CoolPropDirectEOS", "CoolPropTableEOS", "OutOfTableError", "TableSettings",
    "build", "cache_dir", "canonical_fluid", "coolprop_version", "load_table", "table_key",
]
