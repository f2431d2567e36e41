"""The stress suite: standard hard problems run at the default numerics (no ``numerics``
key), each with its error against the exact (or a reference) solution.

``PROBLEMS`` maps a name to a :class:`Problem`; :func:`run_problem` runs one and returns an
:class:`Outcome`: ``finished`` (positive density and admissible pressure at ``t_end``, with
the error) or ``stopped`` (a :class:`~shockmix.errors.NumericalFailure`, with its message).
The report is ``python -m benchmarks.stress`` (docs/validation/stress.md); the slow tests
are ``tests/test_stress.py``. SI units where a material is physical, else dimensionless.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from ..api import load_scene
from ..errors import NumericalFailure
from ..exact import ExactRiemannSolver, RiemannState, cell_averaged, sedov_shock_radius
from ..simulation import Simulation

#: Hugoniot of the ``copper`` preset of ``mie_gruneisen``: rho0 [kg/m^3], c0 [m/s], s [-]
COPPER = (8930.0, 3940.0, 1.489)


@dataclass(frozen=True)
class Problem:
    """``scene`` (a mapping) and ``error(sim) -> (value, what)``."""

    scene: dict
    error: Callable
    what: str


@dataclass
class Outcome:
    name: str
    finished: bool
    steps: int
    time: float
    error: float = math.nan
    what: str = ""
    reason: str = ""


# ------------------------------------------------------------------ scenes
def gas(gamma: float) -> dict:
    return {"gas": {"eos": "ideal_gas", "gamma": gamma}}


def tube(left, right, x0, t_end, *, cells=400, lower=0.0, upper=1.0, gamma=1.4, cfl=0.4, sides=("transmissive", "transmissive")) -> dict:
    """A 1D two-state problem: ``left``/``right`` are (rho, u, p), interface at ``x0``."""
    entry = lambda s: {"material": "gas", "rho": s[0], "velocity": [s[1]], "p": s[2]}  # noqa: E731
    return {
        "grid": {"cells": [cells], "lower": [lower], "upper": [upper]},
        "materials": gas(gamma),
        "initial": [entry(left), {**entry(right), "region": {"box": {"lower": [x0], "upper": [upper]}}}],
        "boundaries": {"x": list(sides)},
        "run": {"t_end": t_end, "cfl": cfl},
    }


def builtin(name: str, *overrides: str) -> dict:
    """A built-in scene with its ``numerics`` key removed (the defaults apply)."""
    scene = load_scene(name, list(overrides)).model_dump(exclude_unset=True)
    scene.pop("numerics", None)
    return scene


#: Noh's implosion (J. Comput. Phys. 72, 78, 1987): gamma, inflow speed, shock speed
NOH_GAMMA, NOH_SHOCK_SPEED = 5.0 / 3.0, 1.0 / 3.0
#: geometry of Noh's planar, cylindrical and spherical problems -> nu (post-shock density 4^nu)
NOH_GEOMETRIES = {"cartesian": 1, "cylindrical": 2, "spherical": 3}
#: the numerics that bring Noh's three problems within 5 % of 4^nu from the 3rd cell at 200 cells
#: (docs/numerics.md, "Converging shocks: the axis and the centre"): order 2 (MC), the
#: artificial heat flux h = 0.5 and a linear viscosity a = 0.05; not a default (a copper
#: cylinder imploding on its axis goes below 0 K with it)
CONVERGING_SHOCK_NUMERICS = {"order": 2, "artificial_heat_flux": 0.5, "artificial_viscosity": {"a": 0.05, "b": 0.0}}


def noh_scene(geometry: str, cells=200, p0=1e-6, t_end=0.6) -> dict:
    """Noh's implosion: gamma 5/3, rho 1, u_r = -1, p0, reflective axis or wall at r = 0."""
    return {
        "grid": {"geometry": geometry, "cells": [cells], "lower": [0.0], "upper": [1.0]},
        "materials": gas(NOH_GAMMA),
        "initial": [{"material": "gas", "rho": 1.0, "velocity": [-1.0], "p": p0}],
        "boundaries": {"x": ["reflective", "transmissive"]},
        "run": {"t_end": t_end},
    }


def sedov_3d_scene(cells=32, energy=1.0, t_end=1.0) -> dict:
    """Sedov blast in one octant of a 3D Cartesian grid (reflective symmetry planes): the
    octant holds energy/8 [J] as internal energy in its 2 x 2 x 2 corner cells."""
    h = 1.2 / cells
    volume = (2 * h) ** 3
    return {
        "grid": {"cells": [cells] * 3, "lower": [0.0] * 3, "upper": [1.2] * 3},
        "materials": gas(1.4),
        "initial": [
            {"material": "gas", "rho": 1.0, "p": 1e-6},
            {"material": "gas", "rho": 1.0, "p": 0.4 * energy / 8 / volume, "region": {"box": {"lower": [0.0] * 3, "upper": [2 * h] * 3}}},
        ],
        "boundaries": {axis: ["reflective", "transmissive"] for axis in "xyz"},
        "run": {"t_end": t_end},
    }


def copper_impact(speed: float, cells=400, t_end=1.0e-6) -> dict:
    """Symmetric copper-copper impact at ``speed`` [m/s]: two slabs of [-10, 10] mm meet at
    x = 0 with +-speed/2."""
    half = 0.5 * speed
    slab = lambda u: {"material": "copper", "rho": COPPER[0], "velocity": [u], "p": 0.0}  # noqa: E731
    return {
        "grid": {"cells": [cells], "lower": [-0.01], "upper": [0.01]},
        "materials": {"copper": {"eos": "mie_gruneisen", "preset": "copper"}},
        "initial": [slab(half), {**slab(-half), "region": {"box": {"lower": [0.0], "upper": [0.01]}}}],
        "boundaries": {"x": ["transmissive", "transmissive"]},
        "run": {"t_end": t_end},
    }


def cavitation_scene(speed=100.0, cells=200, t_end=2.0e-4) -> dict:
    """Bubbly water (1 % air by volume, 1 bar) pulled apart at +-speed [m/s] about x = 0.5 m."""
    water = {"material": "water", "alpha": 0.99, "rho": 1000.0}
    air = {"material": "air", "alpha": 0.01, "rho": 1.2}
    mixed = lambda u: {"constituents": [water, air], "velocity": [u], "p": 1.0e5}  # noqa: E731
    return {
        "grid": {"cells": [cells], "lower": [0.0], "upper": [1.0]},
        "materials": {"water": {"eos": "stiffened_gas", "gamma": 4.4, "p_inf": 6.0e8}, "air": {"eos": "ideal_gas", "gamma": 1.4}},
        "initial": [mixed(-speed), {**mixed(speed), "region": {"box": {"lower": [0.5], "upper": [1.0]}}}],
        "boundaries": {"x": ["transmissive", "transmissive"]},
        "run": {"t_end": t_end},
    }


# ------------------------------------------------------------------ errors
def riemann_l1(sim) -> tuple[float, str]:
    """L1(rho) per unit length against the cell-averaged exact Riemann solution of a 1D
    two-state scene (ideal or stiffened gases, one material per side)."""
    scene = sim.scene
    sides = []
    for entry in scene.initial[:2]:
        m = scene.materials[entry.material]
        sides.append(RiemannState(entry.rho, (entry.velocity or [0.0])[0], entry.p, m.gamma, getattr(m, "p_inf", 0.0)))
    lo, hi = scene.grid.lower[0], scene.grid.upper[0]
    edges = np.linspace(lo, hi, scene.grid.cells[0] + 1)
    exact = cell_averaged(ExactRiemannSolver(*sides), edges, scene.initial[1].region.box.lower[0], sim.t)
    return float(np.sum(np.abs(sim.field("rho") - exact["rho"]) * np.diff(edges)) / (hi - lo)), "L1(rho)"


def noh_band(sim, centre: int = 3, shock: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Cell centres r and relative density errors rho / 4^nu - 1 of a 1D Noh run (planar,
    cylindrical or spherical) from the ``centre``-th cell off the wall, axis or centre to
    ``shock`` cells behind the exact shock r_s = t / 3 (the shocked region short of the
    shock's smeared front)."""
    nu = NOH_GEOMETRIES[sim.grid.geometry]
    r, dr = sim.grid.centers[0], sim.grid.spacing[0]
    band = (np.arange(r.size) >= centre) & (r < NOH_SHOCK_SPEED * sim.t - shock * dr)
    return r[band], sim.field("rho")[band] / 4.0**nu - 1.0


def noh_error(sim) -> tuple[float, str]:
    """The worst relative density error of :func:`noh_band` (signed), against 4^nu."""
    _, err = noh_band(sim)
    return float(err[np.argmax(np.abs(err))]), f"worst post-shock rho / {4 ** NOH_GEOMETRIES[sim.grid.geometry]} - 1"


def sedov_radius_error(nu: int, energy: float):
    """Relative error of the shock radius (outermost half-height crossing of the density
    binned in the distance from the origin) against the similarity solution."""
    def error(sim):
        centres = np.meshgrid(*sim.grid.centers, indexing="ij")
        radius = np.sqrt(sum(x**2 for x in centres)).ravel()
        h = sim.grid.spacing[0]
        bins = np.arange(0.0, radius.max() + h, h)
        which = np.digitize(radius, bins)
        rho = sim.field("rho").ravel()
        profile = np.array([rho[which == k].mean() if np.any(which == k) else np.nan for k in range(1, len(bins))])
        mid = 0.5 * (bins[1:] + bins[:-1])
        peak = int(np.nanargmax(profile))
        half = 0.5 * (profile[peak] + 1.0)
        k = peak + int(np.argmax(profile[peak:] < half))
        measured = mid[k - 1] + (profile[k - 1] - half) / (profile[k - 1] - profile[k]) * (mid[k] - mid[k - 1])
        return float(measured / sedov_shock_radius(energy, 1.0, sim.t, 1.4, nu) - 1.0), "shock radius / exact - 1"
    return error


def hugoniot_error(speed: float):
    """Relative error of the mean pressure within 1 mm of the impact plane against the
    Hugoniot p = rho0 (c0 + s u_p) u_p, u_p = speed / 2."""
    rho0, c0, s = COPPER
    up = 0.5 * speed
    def error(sim):
        x = sim.grid.centers[0]
        p = sim.field("p")[np.abs(x) < 1e-3]
        return float(p.mean() / (rho0 * (c0 + s * up) * up) - 1.0), "p / Hugoniot - 1"
    return error


def cavitation_state(sim) -> tuple[float, str]:
    """No exact solution: the largest air volume fraction (the cavity's growth from 0.01)."""
    return float(sim.field("alpha/air").max()), "max alpha(air) (from 0.01)"


def woodward_colella_reference(sim) -> tuple[float, str]:
    """No exact solution: the peak density (about 6 in the converged solution)."""
    return float(sim.field("rho").max()), "max rho (converged ~6)"


# ------------------------------------------------------------------ catalogue
def _catalogue() -> dict[str, Problem]:
    p = {}
    for k in range(1, 6):
        p[f"toro-{k}"] = Problem(builtin(f"toro-{k}"), riemann_l1, "L1(rho), N = 400")
    p["leblanc"] = Problem(
        tube((1.0, 0.0, 2.0 / 3.0 * 1e-1), (1e-3, 0.0, 2.0 / 3.0 * 1e-10), 3.0, 6.0, cells=900, upper=9.0, gamma=5.0 / 3.0),
        riemann_l1, "L1(rho), N = 900")
    p["woodward-colella"] = Problem(
        {**tube((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), 0.1, 0.038, sides=("reflective", "reflective")),
         "initial": [{"material": "gas", "rho": 1.0, "velocity": [0.0], "p": 1000.0},
                     {"material": "gas", "rho": 1.0, "velocity": [0.0], "p": 0.01, "region": {"box": {"lower": [0.1], "upper": [0.9]}}},
                     {"material": "gas", "rho": 1.0, "velocity": [0.0], "p": 100.0, "region": {"box": {"lower": [0.9], "upper": [1.0]}}}]},
        woodward_colella_reference, "max rho, N = 400")
    for name, geometry in (("planar", "cartesian"), ("cylindrical", "cylindrical"), ("spherical", "spherical")):
        p[f"noh-{name}"] = Problem(noh_scene(geometry), noh_error, "worst post-shock rho, N = 200")
    p["sedov-3d"] = Problem(sedov_3d_scene(), sedov_radius_error(3, 1.0), "shock radius, 32^3 octant")
    p["water-air"] = Problem(builtin("water-air-shock-tube"), riemann_l1, "L1(rho), N = 1000")
    p["water-air-cavitation"] = Problem(cavitation_scene(), cavitation_state, "max alpha(air), N = 200")
    for speed in (500.0, 1000.0, 2000.0, 5000.0):
        p[f"copper-{speed / 1000:g}km/s"] = Problem(copper_impact(speed), hugoniot_error(speed), "p at the impact plane, N = 400")
    p["near-vacuum"] = Problem(tube((1.0, -5.0, 1.0), (1.0, 5.0, 1.0), 0.5, 0.1), riemann_l1, "L1(rho), N = 400")
    p["vacuum-expansion"] = Problem(tube((1.0, 0.0, 1.0), (1e-5, 0.0, 1e-8), 0.5, 0.15), riemann_l1, "L1(rho), N = 400")
    p["sod-cfl-0.9"] = Problem(builtin("sod", "run.cfl=0.9"), riemann_l1, "L1(rho), N = 400")
    p["toro-3-cfl-0.9"] = Problem(builtin("toro-3", "run.cfl=0.9"), riemann_l1, "L1(rho), N = 400")
    return p


PROBLEMS = _catalogue()


def admissible(sim) -> str:
    """'' when every cell has finite positive density and finite pressure (for a stiffened
    gas above -p_inf: ``update_state`` checked c^2 >= 0), else what is wrong."""
    rho, p = sim.field("rho"), sim.field("p")
    if not (np.all(np.isfinite(rho)) and rho.min() > 0.0):
        return f"density not positive: min {np.nanmin(rho):.3g}"
    if not np.all(np.isfinite(p)):
        return "pressure not finite"
    return ""


def run_problem(name: str, numerics: Optional[dict] = None, problem: Optional[Problem] = None) -> Outcome:
    """Run the problem ``name`` of the catalogue, or ``problem`` under that name (``numerics``
    replaces the scene's: ``{"artificial_viscosity": None}`` is the inviscid paper's method)."""
    problem = problem or PROBLEMS[name]
    scene = dict(problem.scene)
    if numerics is not None:
        scene["numerics"] = numerics
    sim = Simulation(load_scene(scene))
    try:
        sim.run()
    except NumericalFailure as err:
        return Outcome(name, False, sim.n, sim.t, reason=str(err))
    wrong = admissible(sim)
    if wrong:
        return Outcome(name, False, sim.n, sim.t, reason=wrong)
    value, what = problem.error(sim)
    return Outcome(name, True, sim.n, sim.t, value, what)


# ------------------------------------------------------------------ grid-scale modes
def rest_state_growth(numerics: Optional[dict], cfl: float, cells=64, steps=400, gamma=1.4) -> float:
    """Mean growth per step of max|u| of a gas at rest (rho = p = 1, periodic) seeded with
    1e-8 c of white noise in u: > 0 where the step amplifies the rest state's modes."""
    scene = {
        "grid": {"cells": [cells], "lower": [0.0], "upper": [1.0]},
        "materials": gas(gamma),
        "initial": [{"material": "gas", "rho": 1.0, "p": 1.0}],
        "boundaries": {"x": ["periodic", "periodic"]},
        "run": {"t_end": 1e9, "cfl": cfl},
    }
    if numerics is not None:
        scene["numerics"] = numerics
    sim = Simulation(load_scene(scene))
    s, inner = sim.state, sim.grid.interior
    noise = 1e-8 * math.sqrt(gamma) * np.random.default_rng(1).standard_normal(cells)
    s.W[(*inner, 0)] = noise[:, None, None]
    s.E[inner] += 0.5 * noise[:, None, None] ** 2
    sim._refresh(s)
    start = np.abs(sim.field("u")).max()
    for _ in range(steps):
        sim.step()
    return float((np.abs(sim.field("u")).max() / start) ** (1.0 / steps) - 1.0)


def odd_even(sim, radius=0.2) -> float:
    """Grid-scale (odd-even) content of the velocity of a 2D run inside ``radius`` of the
    origin: the RMS of the 3-point high-pass (2 f_i - f_{i-1} - f_{i+1}) / 4 of u and v along
    both axes, relative to the largest |u|, |v| of the grid (a smooth field gives O(dx^2))."""
    x, y = np.meshgrid(*sim.grid.centers, indexing="ij")
    inside = (np.hypot(x, y) < radius)[1:-1, 1:-1]
    u, v = sim.field("u"), sim.field("v")
    scale = max(np.abs(u).max(), np.abs(v).max())
    worst = 0.0
    for f in (u, v):
        hx = (2 * f[1:-1, 1:-1] - f[2:, 1:-1] - f[:-2, 1:-1]) / 4
        hy = (2 * f[1:-1, 1:-1] - f[1:-1, 2:] - f[1:-1, :-2]) / 4
        worst = max(worst, float(np.sqrt(np.mean(hx[inside] ** 2 + hy[inside] ** 2)) / scale))
    return worst
