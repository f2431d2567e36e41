"""Cylindrical (1D, r), axisymmetric (2D, r-z) and spherical (1D, r) geometry: metrics, the
hoop term, conservation, agreement with Cartesian and exact solutions, and the scene checks.

Metrics are per radian of azimuth (per steradian in spherical grids; ``core/geometry.py``),
so totals are those of a 1-radian wedge: ``2 pi`` times them is the whole cylinder.
"""

import math

import numpy as np
import pytest

import shockmix
from shockmix import SceneError, load_scene
from shockmix.exact import sedov_shock_radius
from shockmix.grid import Grid
from shockmix.simulation import Simulation
from shockmix.validation.stress import CONVERGING_SHOCK_NUMERICS

GAS = {"gas": {"eos": "ideal_gas", "gamma": 1.4}}
#: Toro's cylindrical explosion (Toro, "Riemann Solvers and Numerical Methods", 3rd ed., Sect. 17.1.1)
INNER, OUTER, R0 = {"rho": 1.0, "p": 1.0}, {"rho": 0.125, "p": 0.1}, 0.4
AV = {"artificial_viscosity": {"a": 0.9, "b": 0.5}}


def cylindrical(n, upper, initial, outer="transmissive", numerics=None, run=None, geometry="cylindrical"):
    return {
        "grid": {"geometry": geometry, "cells": [n], "lower": [0.0], "upper": [upper]},
        "materials": GAS,
        "initial": initial,
        "boundaries": {"x": ["reflective", outer]},
        "numerics": numerics or {},
        "run": run or {"t_end": 0.25},
    }


def axisymmetric(cells, upper, initial, outer="transmissive", z=("periodic", "periodic"), numerics=None, run=None):
    return {
        "grid": {"geometry": "axisymmetric", "cells": list(cells), "lower": [0.0, 0.0], "upper": list(upper)},
        "materials": GAS,
        "initial": initial,
        "boundaries": {"x": ["reflective", outer], "y": list(z)},
        "numerics": numerics or {},
        "run": run or {"t_end": 0.25},
    }


def explosion(ndim):
    """Toro's explosion: the high state in r < 0.4 (a z-independent column in r-z)."""
    region = {"box": {"lower": [0.0] * ndim, "upper": [R0] + [1.0e3] * (ndim - 1)}}
    return [{"material": "gas", **OUTER}, {"material": "gas", **INNER, "region": region}]


def shock_radius(r, q, ambient, window=0.1):
    """Radius of the outermost shock of the profile ``q(r)``: where ``q`` crosses halfway
    between the ambient value and the largest value within ``window`` [m] behind the
    outermost cell that is above ambient by 5 % of the profile's range (linear
    interpolation between the two cells that straddle the level)."""
    k_out = np.nonzero(q > ambient + 0.05 * (q.max() - ambient))[0][-1]
    behind = (r >= r[k_out] - window) & (r <= r[k_out])
    level = 0.5 * (q[behind].max() + ambient)
    k = np.nonzero(q > level)[0][-1]
    return r[k] + (q[k] - level) / (q[k] - q[k + 1]) * (r[k + 1] - r[k])


def azimuthal_average(result, name):
    """Profile of ``name`` of a 2D Cartesian (x, y) result averaged over rings of width dx."""
    x, y = np.meshgrid(*result.centers, indexing="ij")
    r = np.hypot(x, y).ravel()
    dx = result.centers[0][1] - result.centers[0][0]
    edges = np.arange(0.0, result.centers[0][-1] + dx, dx)
    which = np.digitize(r, edges)
    q = result.fields[name].ravel()
    profile = np.array([q[which == k].mean() for k in range(1, len(edges))])
    return 0.5 * (edges[1:] + edges[:-1]), profile


def fixed_steps(t_end, n):
    """Output times every ``t_end / n``: shorter than the CFL step, they fix the step
    sequence, so runs on grids of different CFL limits take bitwise the same dt."""
    return {"times": [t_end * k / n for k in range(1, n)]}


# ----------------------------------------------------------------- metrics
@pytest.mark.parametrize("geometry, cells, upper", [("cylindrical", [8], [2.0]), ("axisymmetric", [8, 4], [2.0, 1.0])])
def test_metrics_are_exact_rings_and_mirrored_in_ghosts(geometry, cells, upper):
    grid = Grid(tuple(cells), (0.0,) * len(cells), tuple(upper), geometry)
    dr, dz = grid.spacing3[0], grid.spacing3[1]
    g = grid.n_ghost
    r = (np.arange(grid.shape[0] + 1) - g) * dr  # face radii, padded axis 0
    ring = 0.5 * (r[1:] ** 2 - r[:-1] ** 2)
    inner = slice(g, g + cells[0])
    np.testing.assert_allclose(grid.volume[inner], ring[inner] * dz, rtol=1e-15)
    np.testing.assert_array_equal(grid.area[0], np.abs(r) * dz)
    if geometry == "axisymmetric":
        np.testing.assert_allclose(grid.area[1][inner], ring[inner], rtol=1e-15)
    assert grid.area[0][g] == 0.0  # the axis
    # ghost cells: finite, positive, the mirror images of the first interior cells
    assert np.all(np.isfinite(grid.volume)) and np.all(grid.volume > 0.0)
    assert np.all(np.delete(grid.area[0], g) > 0.0)
    np.testing.assert_array_equal(grid.volume[:g], grid.volume[g : 2 * g][::-1])
    np.testing.assert_array_equal(grid.area[0][:g], grid.area[0][g + 1 : 2 * g + 1][::-1])
    # the hoop term's area difference is the integral of 1/r over the cell: dr (dz)
    np.testing.assert_allclose(np.diff(grid.area[0])[inner], dr * dz, rtol=1e-14)
    assert math.isclose(grid.cell_volumes.sum(), 0.5 * upper[0] ** 2 * (upper[1] if len(upper) > 1 else 1.0), rel_tol=1e-14)


def test_the_centre_of_one_cell_is_the_centres_array_entry_bit_for_bit():
    """``Grid.center(index)`` (the peak tracker's, the probes' and describe_cell's) and
    ``Grid.centers`` compute the same numbers, on spacings that are not binary fractions."""
    grid = Grid((7, 5), (-0.3, 0.1), (0.4, 1.3), "cartesian")
    for i in range(7):
        for j in range(5):
            assert grid.center((i, j)) == [float(grid.centers[0][i]), float(grid.centers[1][j])]


def test_spherical_metrics_are_exact_shells_and_mirrored_in_ghosts():
    grid = Grid((8,), (0.0,), (2.0,), "spherical")
    dr, g = grid.spacing3[0], grid.n_ghost
    r = (np.arange(grid.shape[0] + 1) - g) * dr
    inner = slice(g, g + 8)
    np.testing.assert_allclose(grid.volume[inner], (r[1:] ** 3 - r[:-1] ** 3)[inner] / 3.0, rtol=1e-15)
    np.testing.assert_array_equal(grid.area[0], r * r)
    assert grid.area[0][g] == 0.0  # the centre
    assert np.all(grid.volume > 0.0)
    np.testing.assert_array_equal(grid.volume[:g], grid.volume[g : 2 * g][::-1])
    # the hoop term's area difference is the integral of 2 r over the cell: the source 2 p / r per steradian
    np.testing.assert_allclose(np.diff(grid.area[0])[inner], (r[1:] ** 2 - r[:-1] ** 2)[inner], rtol=1e-14)
    assert math.isclose(grid.cell_volumes.sum(), 2.0**3 / 3.0, rel_tol=1e-14)


# ------------------------------------------------------- (d) rest state
REST = [{"material": "gas", "rho": 1.3, "p": 2.7e5}]


@pytest.mark.parametrize(
    "scene",
    [
        cylindrical(100, 1.0, REST, "reflective", run={"t_end": 1.0, "max_steps": 100}),
        cylindrical(100, 1.0, REST, "reflective", {"order": 2}, {"t_end": 1.0, "max_steps": 100}),
        axisymmetric((40, 16), (1.0, 0.4), REST, "reflective", run={"t_end": 1.0, "max_steps": 100}),
        axisymmetric((40, 16), (1.0, 0.4), REST, "reflective", ("reflective", "reflective"), {"order": 2}, {"t_end": 1.0, "max_steps": 100}),
        # 1000 steps: with the artificial viscosity the round-off of the hoop term is not amplified
        cylindrical(100, 1.0, REST, "reflective", AV, {"t_end": 1.0, "max_steps": 1000}),
        cylindrical(100, 1.0, REST, "reflective", run={"t_end": 1.0, "max_steps": 100}, geometry="spherical"),
        cylindrical(100, 1.0, REST, "reflective", {"order": 2}, {"t_end": 1.0, "max_steps": 100}, geometry="spherical"),
    ],
    ids=["cyl-1", "cyl-2", "axi-1", "axi-2", "cyl-1-av-1000", "sph-1", "sph-2"],
)
def test_uniform_rest_state_stays_at_rest(scene):
    result = shockmix.run(scene)
    c = math.sqrt(1.4 * 2.7e5 / 1.3)
    speed = max(np.abs(result.fields[k]).max() for k in "uv" if k in result.fields) / c
    drho = np.abs(result.fields["rho"] / 1.3 - 1.0).max()
    dp = np.abs(result.fields["p"] / 2.7e5 - 1.0).max()
    print(f"{scene['grid']['geometry']} order {scene['numerics'].get('order', 1)}, {result.steps} steps: max|W|/c = {speed:.2e}, max|drho/rho| = {drho:.2e}, max|dp/p| = {dp:.2e}")
    assert result.steps == scene["run"]["max_steps"]
    assert speed <= 1e-13 and drho <= 1e-13 and dp <= 1e-13


# ------------------------------------------------------ (e) conservation
def closed_cylinder_1d(order, geometry="cylindrical", numerics=AV):
    initial = [{"material": "gas", **OUTER}, {"material": "gas", **INNER, "region": {"box": {"lower": [0.3], "upper": [0.5]}}}]
    return cylindrical(100, 1.0, initial, "reflective", {"order": order, **numerics}, {"t_end": 10.0, "max_steps": 600}, geometry)


def closed_cylinder_2d(order, z=("reflective", "reflective")):
    initial = [
        {"material": "gas", **OUTER},
        {"material": "gas", **INNER, "velocity": [0.0, 0.5], "region": {"sphere": {"center": [0.0, 0.3], "radius": 0.25}}},
        {"material": "gas", **INNER, "region": {"annulus": {"center": [0.6, 0.7], "inner": 0.05, "outer": 0.15}}},
    ]
    return axisymmetric((40, 40), (1.0, 1.0), initial, "reflective", z, {"order": order, **AV}, {"t_end": 10.0, "max_steps": 500})


@pytest.mark.parametrize(
    "scene",
    [
        closed_cylinder_1d(1), closed_cylinder_1d(2), closed_cylinder_2d(1), closed_cylinder_2d(2, ("periodic", "periodic")),
        # default numerics: viscosity and the artificial heat flux (curvilinear grids)
        closed_cylinder_1d(1, numerics={}), closed_cylinder_1d(1, "spherical", {}), closed_cylinder_1d(2, "spherical"),
        # order 2 with the heat flux and a = 0.05 ("Converging shocks")
        closed_cylinder_1d(2, "spherical", CONVERGING_SHOCK_NUMERICS),
    ],
    ids=["cyl-1", "cyl-2", "axi-1-closed", "axi-2-z-periodic", "cyl-1-default", "sph-1-default", "sph-2", "sph-2-converging"],
)
def test_mass_and_energy_are_conserved_in_a_closed_cylinder(scene):
    result = shockmix.run(scene)
    d = result.diagnostics
    mass = np.abs(d["mass"] / d["initial"]["mass"] - 1.0).max()
    energy = np.abs(d["energy"] / d["initial"]["energy"] - 1.0).max()
    # radial momentum is not conserved (hoop source and outer wall); with periodic z the axial momentum is
    scale = np.sqrt(2.0 * d["initial"]["mass"] * d["initial"]["energy"])
    radial = np.abs(d["momentum"][:, 0]).max() / scale
    line = f"{scene['grid']['geometry']} order {scene['numerics']['order']}, {result.steps} steps: mass drift {mass:.1e}, energy drift {energy:.1e}, max |radial momentum| / sqrt(2 M E) = {radial:.2f}"
    if scene["boundaries"].get("y") == ["periodic", "periodic"]:
        axial = np.abs(d["momentum"][:, 1] - d["initial"]["momentum"][1]).max() / scale
        line += f", axial momentum drift {axial:.1e}"
        assert axial <= 1e-12
    print(line)
    assert result.steps >= 500
    assert mass <= 1e-12 and energy <= 1e-12
    assert radial > 1e-3  # the flow did something


# ------------------------------------- (b) axisymmetric = 1D cylindrical
@pytest.mark.parametrize("order, z", [(1, "periodic"), (2, "periodic"), (1, "transmissive"), (2, "reflective")])
def test_z_independent_axisymmetric_run_is_the_cylindrical_one(order, z):
    """With the step sequence fixed, every z-row of the r-z run is the 1D profile: the
    z fluxes of a z-independent state are exactly zero and dz = 1/4 scales the metrics exactly."""
    numerics, output = {"order": order, **AV}, fixed_steps(0.25, 200)
    one = cylindrical(100, 1.2, explosion(1), numerics=numerics) | {"output": output}
    two = axisymmetric((100, 4), (1.2, 1.0), explosion(2), z=(z, z), numerics=numerics) | {"output": output}
    a, b = shockmix.run(one), shockmix.run(two)
    assert a.steps == b.steps == 200
    worst = {}
    for name in ("rho", "u", "p", "E"):
        scale = np.abs(a.fields[name]).max()
        worst[name] = np.abs(b.fields[name] - a.fields[name][:, None]).max() / scale
    worst["v"] = np.abs(b.fields["v"]).max()
    print(f"order {order}, z {z}: max |axisymmetric - cylindrical| / max|q|: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    assert max(worst.values()) <= 1e-12


# --------------------------------------- (a) cylindrical vs 2D Cartesian
@pytest.mark.slow
def test_cylindrical_explosion_matches_a_2d_cartesian_one():
    n, upper = 200, 1.2
    one = cylindrical(n, upper, explosion(1), numerics=AV)
    two = {
        "grid": {"cells": [n, n], "lower": [0.0, 0.0], "upper": [upper, upper]},
        "materials": GAS,
        "initial": [{"material": "gas", **OUTER}, {"material": "gas", **INNER, "region": {"sphere": {"center": [0.0, 0.0], "radius": R0}}}],
        "boundaries": {"x": ["reflective", "transmissive"], "y": ["reflective", "transmissive"]},  # a quarter of the plane
        "numerics": AV,
        "run": {"t_end": 0.25},
    }
    a, b = shockmix.run(one), shockmix.run(two)
    for name, ambient in (("p", OUTER["p"]), ("rho", OUTER["rho"])):
        r1 = shock_radius(a.centers[0], a.fields[name], ambient)
        r2 = shock_radius(*azimuthal_average(b, name), ambient)
        print(f"explosion at t = 0.25 s, dr = {upper / n}: shock radius from {name}: cylindrical {r1:.4f} m, 2D Cartesian {r2:.4f} m, difference {r2 / r1 - 1:+.2%}")
        assert abs(r2 / r1 - 1.0) <= 0.02


# ------------------------------------------------- (c) cylindrical Sedov
def shock_radius_from_peak(r, rho, ambient=1.0):
    """Where the density, outside its peak, falls halfway from the peak to ambient."""
    peak = int(np.argmax(rho))
    half = 0.5 * (rho[peak] + ambient)
    k = peak + int(np.argmax(rho[peak:] < half))
    return r[k - 1] + (rho[k - 1] - half) / (rho[k - 1] - rho[k]) * (r[k] - r[k - 1])


@pytest.mark.parametrize(
    "overrides",
    [
        [],
        # order 2 with the viscosity and E in 4 cells (docs/numerics.md; it also runs without them)
        ["grid.cells=[200]", "numerics.order=2", "numerics.artificial_viscosity={a: 0.9, b: 0.5}", "initial.1.region.box.upper=[0.024]", "initial.1.p=221.04853207207688"],
    ],
    ids=["order-1-n400", "order-2-av-n200"],
)
def test_sedov_cylindrical_shock_radius(overrides):
    """The built-in scene: E = 1 J/m (per unit length of the axis, all 2 pi of azimuth, the
    measure of ``sedov_shock_radius``) in the first cells; the per-radian diagnostics hold E / 2 pi."""
    scene = load_scene("sedov-cylindrical", overrides)
    result = shockmix.run(scene)
    ambient, deposit = scene.initial[0].p, scene.initial[1]
    gamma, radius, upper = scene.materials["gas"].gamma, deposit.region.box.upper[0], scene.grid.upper[0]
    energy = math.pi * radius**2 * deposit.p / (gamma - 1.0)
    total = energy + math.pi * (upper**2 - radius**2) * ambient / (gamma - 1.0)
    per_radian = result.diagnostics["initial"]["energy"]
    measured = shock_radius_from_peak(result.centers[0], result.fields["rho"])
    exact = sedov_shock_radius(energy, 1.0, result.time, gamma, 2)
    print(
        f"Sedov cylindrical, {scene.grid.cells[0]} cells, order {scene.numerics.order}: E = {energy:.6f} J/m "
        f"(diagnostics per radian: {per_radian:.6f} J/m), {result.steps} steps, "
        f"shock radius {measured:.4f} m, exact {exact:.4f} m, error {measured / exact - 1:+.2%}"
    )
    assert math.isclose(per_radian * 2.0 * math.pi, total, rel_tol=1e-12)
    assert abs(measured / exact - 1.0) <= 0.03


def test_sedov_spherical_shock_radius():
    """E = 1 J (the whole sphere, the measure of ``sedov_shock_radius``; the per-steradian
    diagnostics hold E / 4 pi) in r < 0.012 m, the first 2 of 200 cells, default numerics."""
    gamma, radius, energy = 1.4, 0.012, 1.0
    deposit = (gamma - 1.0) * energy / (4.0 / 3.0 * math.pi * radius**3)
    initial = [{"material": "gas", "rho": 1.0, "p": 1e-6}, {"material": "gas", "rho": 1.0, "p": deposit, "region": {"box": {"lower": [0.0], "upper": [radius]}}}]
    result = shockmix.run(cylindrical(200, 1.2, initial, run={"t_end": 0.5}, geometry="spherical"))
    per_steradian = result.diagnostics["initial"]["energy"]
    measured = shock_radius_from_peak(result.centers[0], result.fields["rho"])
    exact = sedov_shock_radius(energy, 1.0, result.time, gamma, 3)
    print(f"Sedov spherical, 200 cells: {result.steps} steps, shock radius {measured:.4f} m, exact {exact:.4f} m, error {measured / exact - 1:+.2%}")
    assert math.isclose(per_steradian * 4.0 * math.pi, energy + 4.0 / 3.0 * math.pi * (1.2**3 - radius**3) * 1e-6 / (gamma - 1.0), rel_tol=1e-12)
    assert abs(measured / exact - 1.0) <= 0.03


# ------------------------------------------------------ (f) scene checks
BASE = cylindrical(10, 1.0, REST, "reflective", run={"t_end": 0.1})


@pytest.mark.parametrize(
    "overrides, key, words",
    [
        (["grid.cells=[10, 10]", "grid.lower=[0.0, 0.0]", "grid.upper=[1.0, 1.0]", "boundaries.y=[reflective, reflective]"], "grid.cells", "1 axis"),
        (["grid.geometry=axisymmetric"], "grid.cells", "2 axes"),
        (["grid.geometry=axisymmetric", "grid.cells=[4, 4, 4]", "grid.lower=[0, 0, 0]", "grid.upper=[1, 1, 1]"], "grid.cells", "2 axes"),
        (["grid.lower=[-0.5]"], "grid.lower", "must be >= 0"),
        (["boundaries.x=[transmissive, reflective]"], "boundaries.x", "must be reflective"),
        (["boundaries.x=[periodic, periodic]"], "boundaries.x", "cannot be periodic"),
        (["grid.geometry=polar"], "grid.geometry", "spherical"),
        (["grid.geometry=spherical", "grid.cells=[4, 4]", "grid.lower=[0, 0]", "grid.upper=[1, 1]", "boundaries.y=[reflective, reflective]"], "grid.cells", "1 axis"),
        (["grid.geometry=spherical", "boundaries.x=[transmissive, transmissive]"], "boundaries.x", "must be reflective"),
    ],
)
def test_curvilinear_scene_checks(overrides, key, words):
    with pytest.raises(SceneError) as err:
        load_scene(BASE, overrides)
    print(err.value)
    assert err.value.key == key and words in str(err.value)


def test_an_annulus_off_the_axis_may_have_any_inner_side():
    scene = load_scene(BASE, ["grid.lower=[0.5]", "grid.upper=[1.5]", "boundaries.x=[transmissive, reflective]"])
    sim = Simulation(scene)
    assert sim.grid.area[0][sim.grid.n_ghost] == 0.5
    assert np.all(sim.grid.volume > 0.0)
