"""Multi-material carrier cells: transport of the constituents, the averaging stage and its
closure rules, against exact solutions and conservation (figures printed with -s)."""

import math

import h5py
import numpy as np
import pytest

import shockmix
from shockmix import SceneError
from shockmix.cli import main
from shockmix.exact import ExactRiemannSolver, RiemannState

WATER = {"eos": "stiffened_gas", "gamma": 4.4, "p_inf": 6.0e8, "cv": 588.0}
AIR = {"eos": "ideal_gas", "gamma": 1.4, "cv": 717.6}
RULES = ["pressure_relaxation", "energy_redistribution", "pressure_temperature"]
MISMATCH = 1e-8


# ---------------------------------------------------------------------- water-air shock tube
def shock_tube_figures(result):
    """Star pressure, shock position and interface pressure oscillation against the exact
    two-material solution (Saurel & Abgrall's water-air tube, x0 = 0.7, t = 229 us)."""
    ex = ExactRiemannSolver(RiemannState(1000.0, 0.0, 1e9, 4.4, 6e8), RiemannState(50.0, 0.0, 1e5, 1.4, 0.0))
    t, x0 = result.time, 0.7
    x, p, a = result.centers[0], result.fields["p"], result.fields["alpha/water"]
    c_star = math.sqrt(4.4 * (ex.p_star + 6e8) / ex.rho_star_left)
    x_tail, x_contact = x0 + (ex.u_star - c_star) * t, x0 + ex.u_star * t
    x_shock = x0 + ex.u_star * ex.rho_star_right / (ex.rho_star_right - 50.0) * t
    # the half of the star region next to the contact: the first-order method smears the
    # rarefaction tail (weak discontinuity) over tens of cells, with start-up waves behind it
    plateau = (x > 0.5 * (x_tail + x_contact)) & (x < x_contact - 0.04)
    p_star = float(np.mean(p[plateau]))
    half = 0.5 * (ex.p_star + 1e5)
    crossing = np.where((p[:-1] > half) & (p[1:] <= half))[0][-1]
    x_num = x[crossing] + (p[crossing] - half) / (p[crossing] - p[crossing + 1]) * (x[crossing + 1] - x[crossing])
    # the mixed cells of the interface, short of the shock's own smeared profile
    interface = (a > 1e-6) & (a < 1.0 - 1e-6) & (x < x_shock - 0.015)
    osc = float(np.max(np.abs(p[interface] - ex.p_star)) / ex.p_star)
    return ex, p_star, x_num, x_shock, osc, int(interface.sum())


@pytest.mark.parametrize("rule", ["pressure_relaxation", "energy_redistribution"])
def test_water_air_shock_tube(rule):
    scene = shockmix.load_scene("water-air-shock-tube", [f"closure.rule={rule}"])
    result = shockmix.run(scene)
    ex, p_star, x_num, x_shock, osc, n_iface = shock_tube_figures(result)
    c = result.diagnostics["closure"]
    print(
        f"\nwater-air N=1000 {rule}: p* {p_star:.6e} (exact {ex.p_star:.6e}, {p_star / ex.p_star - 1:+.2%}), "
        f"shock {x_num:.4f} m (exact {x_shock:.4f}, {x_num - x_shock:+.4f} m), interface |p - p*|/p* <= {osc:.2%} over {n_iface} mixed cells; "
        f"mixed cells <= {c['mixed_cells'].max()}, unconverged {c['unconverged'].sum()}, mismatch <= {c['mismatch'].max():.1e}, "
        f"energy residual <= {c['energy_residual'].max():.1e}"
    )
    assert result.time == scene.run.t_end
    assert abs(p_star / ex.p_star - 1.0) <= 0.01
    assert abs(x_num - x_shock) <= 0.01  # 1 % of the domain length
    assert n_iface >= 10 and osc <= 0.01
    assert c["unconverged"].sum() == 0 and c["failed"].sum() == 0
    assert c["mismatch"].max() <= MISMATCH


@pytest.mark.slow
def test_water_air_shock_tube_second_order():
    """Order 2 sharpens the interface (about 20 mixed cells instead of 85). Measured: p*
    +0.05 %, shock +0.0010 m, interface oscillation 0.62 % of p* (the first-order method:
    0.09 %; order 2 with the reconstructed upwind state as donor and E reconstructed on its
    own: 4.7 %, p* 1.3 % low). Bounded here at 1.5 %, and p* at 1 % as at order 1."""
    scene = shockmix.load_scene("water-air-shock-tube", ["numerics.order=2"])
    result = shockmix.run(scene)
    ex, p_star, x_num, x_shock, osc, n_iface = shock_tube_figures(result)
    print(f"\nwater-air N=1000 order 2: p* {p_star / ex.p_star - 1:+.2%}, shock {x_num - x_shock:+.4f} m, interface oscillation {osc:.2%} over {n_iface} mixed cells")
    assert abs(p_star / ex.p_star - 1.0) <= 0.01
    assert abs(x_num - x_shock) <= 0.01
    assert osc <= 0.015
    assert result.diagnostics["closure"]["mismatch"].max() <= MISMATCH


def test_water_air_shock_tube_pressure_temperature():
    """Thermal equilibrium heats the 7 K air of this set-up (rho 50, p 1e5) from the 800 K water
    in the mixed cells: a different physical model, not the exact solution's (p* comes out
    about 8 % higher). Checked: it runs, converges and equilibrates."""
    scene = shockmix.load_scene("water-air-shock-tube", ["closure.rule=pressure_temperature", "materials.water.cv=588.0", "materials.air.cv=717.6"])
    result = shockmix.run(scene)
    ex, p_star, x_num, x_shock, osc, n_iface = shock_tube_figures(result)
    c = result.diagnostics["closure"]
    T = shockmix.Simulation(scene).field("T")
    print(
        f"\nwater-air pressure_temperature: plateau p {p_star / ex.p_star - 1:+.2%} of the no-heat-exchange p*, unconverged {c['unconverged'].sum()}, "
        f"mismatch <= {c['mismatch'].max():.1e}; initial T water {T[0]:.0f} K, air {T[-1]:.1f} K"
    )
    assert c["unconverged"].sum() == 0 and c["mismatch"].max() <= MISMATCH
    assert np.all(np.isfinite(result.fields["p"]))


# ---------------------------------------------------------------------- mixture acoustics
def test_mixture_pulse_travels_at_woods_speed():
    """A Gaussian pressure pulse (1e-3 relative) in bubbly water (1 % air by volume, 1 bar) splits
    into two acoustic pulses; the right one's centroid moves at Wood's speed
    c^-2 = rho sum alpha_m / (rho_m c_m^2) (118.6 m/s; the water's own is 1625 m/s)."""
    n, aa, p0, amp, sig = 100, 0.01, 1e5, 1e-3, 0.04
    mix = [{"material": "water", "alpha": 1 - aa, "rho": 1000.0}, {"material": "air", "alpha": aa, "rho": 1.2}]
    entries = [{"constituents": mix, "p": p0}]
    for i in range(n):
        g = math.exp(-0.5 * (((i + 0.5) / n - 0.5) / sig) ** 2)
        if g > 1e-6:
            entries.append({"constituents": mix, "p": p0 * (1 + amp * g), "region": {"box": {"lower": [i / n], "upper": [(i + 1) / n]}}})
    scene = {
        "grid": {"cells": [n], "lower": [0.0], "upper": [1.0]},
        "materials": {"water": WATER, "air": AIR},
        "initial": entries,
        "boundaries": {"x": ["periodic", "periodic"]},
        # inviscid: the default viscosity's compression-only linear term damps the pulse's
        # compression half and moves its centroid 2.2 % ahead (docs/numerics.md, "Default numerics")
        "numerics": {"artificial_viscosity": None},
        "run": {"t_end": 1.0, "cfl": 0.4},
    }
    sim = shockmix.Simulation(shockmix.load_scene(scene))
    rho = (1 - aa) * 1000.0 + aa * 1.2
    c_wood = math.sqrt(1.0 / (rho * ((1 - aa) / (4.4 * (p0 + 6e8)) + aa / (1.4 * p0))))
    x = sim.grid.centers[0]

    def centroid():
        d, right = sim.field("p") - p0, x > 0.5
        return np.sum(x[right] * d[right]) / np.sum(d[right])

    marks = []
    for distance in (0.15, 0.35):
        while sim.t < distance / c_wood:
            sim.step()
        marks.append((sim.t, centroid()))
    c = (marks[1][1] - marks[0][1]) / (marks[1][0] - marks[0][0])
    c_field = float(np.mean(sim.field("c")))
    print(f"\nbubbly water (1 % air): pulse speed {c:.3f} m/s, Wood {c_wood:.3f} m/s ({c / c_wood - 1:+.3%}); c field {c_field:.3f} m/s; {sim.n} steps")
    assert abs(c / c_wood - 1.0) <= 0.02
    assert abs(c_field / c_wood - 1.0) <= 1e-3


# ---------------------------------------------------------------------- conservation
def closed_box(ndim, kind, cells, steps, rule, materials):
    """Pure regions of two materials (``materials``: (heavy EOS, its density, light EOS)) at
    1e6 | 1e5 Pa and a mixed region at 5e5 Pa, moving (periodic) or at rest (walls)."""
    velocity = [30.0, 15.0, 5.0][:ndim] if kind == "periodic" else [0.0] * ndim
    heavy, rho_heavy, light = materials
    return {
        "grid": {"cells": [cells] * ndim, "lower": [0.0] * ndim, "upper": [1.0] * ndim},
        "materials": {"heavy": heavy, "light": light},
        "initial": [
            {"material": "light", "rho": 1.2, "velocity": velocity, "p": 1e5},
            {"material": "heavy", "rho": rho_heavy, "velocity": velocity, "p": 1e6, "region": {"sphere": {"center": [0.4] * ndim, "radius": 0.2}}},
            {
                "constituents": [{"material": "heavy", "alpha": 0.3, "rho": rho_heavy}, {"material": "light", "alpha": 0.7, "rho": 5.0}],
                "velocity": velocity, "p": 5e5, "region": {"box": {"lower": [0.65] * ndim, "upper": [0.9] * ndim}},
            },
        ],
        "boundaries": {axis: [kind, kind] for axis in "xyz"[:ndim]},
        "closure": {"rule": rule},
        "numerics": {"artificial_viscosity": {"a": 0.9, "b": 0.5}},
        "run": {"t_end": 1e3, "cfl": 0.4, "max_steps": steps},
    }


def drift(series, initial):
    return float(np.max(np.abs(np.asarray(series) - initial) / np.abs(initial)))


HELIUM = {"eos": "ideal_gas", "gamma": 1.667, "cv": 3116.0}
WATER_AIR = (WATER, 1000.0, AIR)
#: energy_redistribution keeps the transported volumes: with a liquid as stiff as water a
#: 1e-4 volume error is a 3e5 Pa pressure error, and near 1 bar the equilibrium falls below
#: p = 0 where air is inadmissible (docs/numerics.md); its box uses two gases
GAS_GAS = (HELIUM, 0.5, AIR)
BOXES = [
    (1, 200, "periodic", "pressure_relaxation", WATER_AIR),
    (1, 200, "reflective", "pressure_relaxation", WATER_AIR),
    (1, 200, "periodic", "pressure_temperature", WATER_AIR),
    (1, 200, "reflective", "energy_redistribution", GAS_GAS),
    (1, 200, "periodic", "energy_redistribution", GAS_GAS),
    pytest.param(2, 32, "periodic", "pressure_relaxation", WATER_AIR, marks=pytest.mark.slow),
    pytest.param(2, 32, "reflective", "pressure_temperature", WATER_AIR, marks=pytest.mark.slow),
]


@pytest.mark.parametrize("ndim, cells, kind, rule, materials", BOXES)
def test_conservation_in_a_closed_box(ndim, cells, kind, rule, materials):
    heavy = materials[0]
    result = shockmix.run(closed_box(ndim, kind, cells, 300, rule, materials))
    d, c = result.diagnostics, result.diagnostics["closure"]
    mass, energy = drift(d["mass"], d["initial"]["mass"]), drift(d["energy"], d["initial"]["energy"])
    parts = drift(d["constituent_mass"], d["initial"]["constituent_mass"])
    momentum = drift(d["momentum"], d["initial"]["momentum"]) if kind == "periodic" else math.nan
    print(
        f"\n{ndim}D {kind} {rule} ({heavy['eos']}/air): mass {mass:.1e}, energy {energy:.1e}, momentum {momentum:.1e}, constituents {parts:.1e}; "
        f"mixed cells <= {c['mixed_cells'].max()}, unconverged {c['unconverged'].sum()}, mismatch <= {c['mismatch'].max():.1e}, "
        f"rule energy residual <= {c['energy_residual'].max():.1e}, volume residual <= {c['volume_residual'].max():.1e}"
    )
    assert result.steps == 300
    assert c["mixed_cells"].min() > 0
    assert mass <= 1e-12 and energy <= 1e-12 and parts <= 1e-12
    if kind == "periodic":
        assert momentum <= 1e-12
    assert c["mismatch"].max() <= MISMATCH
    assert c["unconverged"].sum() == 0 and c["failed"].sum() == 0
    assert c["energy_residual"].max() <= 1e-12


# ---------------------------------------------------------------------- each rule, cell by cell
OIL = {"eos": "stiffened_gas", "gamma": 2.0, "p_inf": 1.0e8, "cv": 1500.0}


def three_materials(n: int, rule: str):
    """A periodic row of ``n`` mixed cells of water, oil and air at 1 MPa, closed by ``rule``."""
    scene = {
        "grid": {"cells": [n], "lower": [0.0], "upper": [1.0]},
        "materials": {"water": WATER, "oil": OIL, "air": AIR},
        "initial": [
            {"constituents": [{"material": "water", "alpha": 0.5, "rho": 1000.0}, {"material": "oil", "alpha": 0.3, "rho": 900.0}, {"material": "air", "alpha": 0.2, "rho": 10.0}], "p": 1e6}
        ],
        "boundaries": {"x": ["periodic", "periodic"]},
        "closure": {"rule": rule},
        "run": {"t_end": 1.0},
    }
    return shockmix.Simulation(shockmix.load_scene(scene))


@pytest.mark.parametrize("rule", RULES)
def test_closure_rule_conserves_energy_and_equilibrates(rule):
    """Mixed cells of three materials knocked out of equilibrium (phase volumes by +-3 %, phase
    energies redistributed at fixed total), then one averaging stage: the cell's e equals
    sum Y_m e_m to round-off, the volume fractions sum to 1, the phase pressures agree, and
    the rule's own residuals are reported. energy_redistribution keeps the volumes, so its
    cells get volumes off by only 1e-5 (3 % of water's volume at fixed volume is 8e7 Pa:
    no admissible equilibrium at 1e6 Pa)."""
    n = 64
    rng = np.random.default_rng(7)
    sim = three_materials(n, rule)
    s, mix, inner = sim.state, sim.mixture, sim.grid.interior
    nm = mix.nm
    X = s.X[inner[0], 0, 0, :]
    Y = X[:, :nm]
    off = 1e-5 if rule == "energy_redistribution" else 0.03
    X[:, nm : 2 * nm] *= 1.0 + off * rng.uniform(-1, 1, (n, nm))  # volumes off (sum alpha != 1)
    shift = rng.uniform(-1, 1, (n, nm)) * np.array([2e3, 2e3, 2e4])
    shift -= (np.sum(Y * shift, axis=1) / np.sum(Y, axis=1))[:, None]  # sum Y shift = 0: e unchanged
    X[:, 2 * nm :] += Y * shift
    rho0, E0, e0 = s.rho.copy(), s.E.copy(), s.e.copy()
    mix.reset_stats()
    n_bad = mix.average(sim, s)
    stats = mix.step_stats
    e, rho = s.e[inner].ravel(), s.rho[inner].ravel()
    alpha_sum = np.sum(rho[:, None] * X[:, nm : 2 * nm], axis=1)
    energy_error = np.max(np.abs(np.sum(X[:, 2 * nm :], axis=1) - e) / np.abs(e))
    pp = mix.phase_pressures(s)[inner[0], 0, 0, :]
    mismatch = np.max((pp.max(axis=1) - pp.min(axis=1)) / np.abs(s.p[inner].ravel()))
    print(
        f"\n{rule}: 3 materials, {stats.mixed_cells} cells: |sum Y e_m - e|/e <= {energy_error:.1e}, |sum alpha - 1| <= {np.max(np.abs(alpha_sum - 1)):.1e}, "
        f"mismatch {mismatch:.1e}; rule residuals: energy {stats.energy_residual:.1e}, volume {stats.volume_residual:.1e}; "
        f"{stats.iterations / stats.mixed_cells:.1f} iterations per cell, unconverged {stats.unconverged}"
    )
    assert n_bad == 0 and stats.mixed_cells == n and stats.unconverged == 0 and stats.failed == 0
    assert np.array_equal(s.rho, rho0) and np.array_equal(s.E, E0) and np.array_equal(s.e, e0)  # mass and energy untouched
    assert energy_error <= 1e-14
    assert np.max(np.abs(alpha_sum - 1.0)) <= 1e-14
    assert mismatch <= MISMATCH and stats.mismatch <= MISMATCH
    assert stats.energy_residual <= 1e-12 and stats.volume_residual <= 1e-12
    if rule == "pressure_temperature":
        T = np.array([[sim.mixture.kernels.temperature(m, Y[i, m] / X[i, nm + m], X[i, 2 * nm + m] / Y[i, m], sim.mixture.prms) for m in range(nm)] for i in range(n)])
        t_mismatch = np.max((T.max(axis=1) - T.min(axis=1)) / T.mean(axis=1))
        print(f"  temperature mismatch {t_mismatch:.1e}")
        assert t_mismatch <= 1e-10


def test_traces_holding_more_than_the_cell_are_repaired_and_counted():
    """Air as a 5e-11 trace whose transported volume is twice the cell's (phi_air = 2 / rho):
    the active water and oil are given the whole cell and each such cell is counted
    (:mod:`shockmix.anomalies`: volume_repaired); the equilibrium is still found."""
    n = 8
    sim = three_materials(n, RULES[0])
    s, mix, inner = sim.state, sim.mixture, sim.grid.interior
    X = s.X[inner[0], 0, 0, :]
    y = 5e-11
    X[:, 2] = y
    X[:, :2] *= (1.0 - y) / X[:, :2].sum(axis=1, keepdims=True)
    X[:, 5] = 2.0 / s.rho[inner].ravel()
    X[:, 8] = y * 2.5e5
    s.e[inner[0], 0, 0] = X[:, 6:9].sum(axis=1)
    mix.reset_stats()
    n_bad = mix.average(sim, s)
    stats = mix.step_stats
    assert n_bad == 0 and stats.volume_repaired == n and stats.failed == 0 and stats.mismatch <= MISMATCH
    alpha_active = s.rho[inner].ravel() * X[:, 3:5].sum(axis=1)  # their mass share 1 - y at the cell's specific volume
    np.testing.assert_allclose(alpha_active, 1.0 - y, rtol=1e-14)


def copper_with_products(y: float, copper: tuple, products: tuple):
    """Four mixed cells of copper (mass fraction 1 - y) and TNT products (y), each phase at
    its (rho [kg/m^3], e [J/kg]), after one averaging stage: (sim, inadmissible count, stats)."""
    scene = {
        "grid": {"cells": [4], "lower": [0.0], "upper": [1.0]},
        "materials": {"copper": {"eos": "mie_gruneisen", "preset": "copper"}, "products": {"eos": "jwl", "preset": "tnt"}},
        "initial": [{"constituents": [{"material": "copper", "alpha": 0.5, "rho": 8930.0}, {"material": "products", "alpha": 0.5, "rho": 1630.0}], "p": 1e9}],
        "boundaries": {"x": ["periodic", "periodic"]},
        "run": {"t_end": 1.0},
    }
    sim = shockmix.Simulation(shockmix.load_scene(scene))
    s, mix, inner = sim.state, sim.mixture, sim.grid.interior
    X = s.X[inner[0], 0, 0, :]
    X[:, :2] = [1.0 - y, y]
    X[:, 2:4] = [(1.0 - y) / copper[0], y / products[0]]
    X[:, 4:6] = [(1.0 - y) * copper[1], y * products[1]]
    s.rho[inner[0], 0, 0] = 1.0 / X[:, 2:4].sum(axis=1)
    s.e[inner[0], 0, 0] = X[:, 4:6].sum(axis=1)
    mix.reset_stats()
    n_bad = mix.average(sim, s)
    return sim, n_bad, mix.step_stats


def test_small_inadmissible_constituent_restarts_from_the_cell_state():
    """A 2e-10 share of JWL products at near-vacuum density (c^2 < 0 there) in a copper cell,
    as numerical diffusion leaves it behind an expanding detonation: the averaging stage
    starts that constituent from the cell's mean state and finds the equilibrium (without the
    restart: mismatch 6e-2 here, and in tension no admissible state at all)."""
    # copper compressed to 9000 kg/m^3, products at 0.0026 kg/m^3 and e = -257 J/kg
    sim, n_bad, stats = copper_with_products(2e-10, (9000.0, 1e4), (0.0026, -257.0))
    s, mix, inner = sim.state, sim.mixture, sim.grid.interior
    assert mix.kernels.sound_speed2(1, 0.0026, -257.0, mix.prms) < 0.0
    p_copper = float(mix.kernels.pressure(0, 9000.0, 1e4, mix.prms))
    print(f"\ncopper with a 2e-10 trace of expanded products: p {s.p[inner].ravel()[0]:.6g} Pa (copper alone {p_copper:.6g}), mismatch {stats.mismatch:.1e}, unconverged {stats.unconverged}")
    assert n_bad == 0 and stats.failed == 0 and stats.unconverged == 0 and stats.mismatch <= MISMATCH
    assert stats.restarted == 4 and stats.fallback == 0  # counted (shockmix.anomalies: restarted_constituents)
    # the trace's relaxation from the cell's state takes ~0.06 % of the volume: copper's pressure
    # drops by 7.7 % (a known cost of the restart, reported in docs/numerics.md)
    np.testing.assert_allclose(s.p[inner], p_copper, rtol=0.1)
    assert np.all(np.isfinite(s.c[inner]))


def test_cells_without_an_equilibrium_are_solved_again_without_their_small_constituents():
    """Copper in tension (8800 kg/m^3: -2.0 GPa) with a 5e-5 share of products at an
    inadmissible state (0.01 kg/m^3, e = -1e3 J/kg: c^2 < 0), above the restart's 1e-6: no
    admissible equilibrium with the products active; solved again with them as a trace,
    copper keeps its pressure, and each such cell is counted (closure_fallback)."""
    sim, n_bad, stats = copper_with_products(5e-5, (8800.0, 0.0), (0.01, -1e3))
    p_copper = float(sim.mixture.kernels.pressure(0, 8800.0, 0.0, sim.mixture.prms))
    assert n_bad == 0 and stats.fallback == 4 and stats.restarted == 0 and stats.failed == 0
    np.testing.assert_allclose(sim.state.p[sim.grid.interior], p_copper, rtol=1e-12)


def test_pressure_relaxation_work_sums_to_zero():
    """e_m - e_m0 = -p (v_m - v_m0) with sum Y v = sum Y v0 = v: the p dV work sums to zero, so
    the predictor energies (which sum to e) stay summed to e."""
    from shockmix.plugins.closures.pressure_relaxation import relaxation_kernels

    sim = shockmix.Simulation(shockmix.load_scene(dict(closed_box(1, "periodic", 8, 1, "pressure_relaxation", WATER_AIR))))
    k, prms = sim.mixture.kernels, sim.mixture.prms
    mat, Y = np.array([0, 1, 0, 0]), np.array([0.7, 0.3, 0.0, 0.0])
    v0, e0 = np.array([1e-3, 0.5, 0.0, 0.0]), np.array([8.0e5, 3.0e5, 0.0, 0.0])  # water at 3.5e8 Pa, air at 2.4e5 Pa
    v, e = float(Y @ v0), float(Y @ e0)
    v_out, e_out = np.zeros(4), np.zeros(4)
    relax = relaxation_kernels(k.pressure, k.sound_speed2, k.gruneisen)
    p, its, status = relax(prms, 2, mat, Y, v0, e0, v, e, 1e-13, 60, v_out, e_out)
    work = Y @ (e_out - e0)
    pm = [k.pressure(m, 1.0 / v_out[m], e_out[m], prms) for m in range(2)]
    print(f"\nrelaxation of water 3.5e8 Pa | air 2.4e5 Pa: p = {p:.6e} Pa after {its} iterations; sum Y (e - e0) = {work:.1e} J/kg (p dV ~ {p * abs(v_out[1] - v0[1]) * Y[1]:.1e}), phase p {pm}")
    assert status == 0
    assert abs(work) <= 1e-15 * abs(e) * 10
    assert abs(pm[0] - pm[1]) <= 1e-9 * abs(p)


# ---------------------------------------------------------------------- set-up and plumbing
def two_materials(**extra):
    scene = {
        "grid": {"cells": [40], "lower": [0.0], "upper": [1.0]},
        "materials": {"water": WATER, "air": AIR},
        "initial": [
            {"material": "water", "rho": 1000.0, "p": 1e5},
            {"material": "air", "rho": 1.2, "p": 1e5, "region": {"box": {"lower": [0.5], "upper": [1.0]}}},
            {"constituents": [{"material": "water", "alpha": 0.25, "rho": 1000.0}, {"material": "air", "alpha": 0.75, "rho": 1.2}], "p": 1e5,
             "region": {"box": {"lower": [0.45], "upper": [0.55]}}},
        ],
        "boundaries": {"x": ["reflective", "reflective"]},
        "run": {"t_end": 1e-3, "max_steps": 20},
    }
    scene.update(extra)
    return scene


def test_stage_lists():
    single = shockmix.Simulation(shockmix.load_scene("sod"))
    double = shockmix.Simulation(shockmix.load_scene(two_materials()))
    names1, names2 = [s.name for s in single.stages], [s.name for s in double.stages]
    print(f"\nsingle material: {names1}\ntwo materials:   {names2}")
    assert names1 == ["euler", "lagrange", "final", "boundary", "eos"]
    assert names2 == ["euler", "lagrange", "final", "fractions", "boundary", "eos", "averaging"]
    assert single.mixture is None and single.state.X is None
    assert double.mixture.rule.name == "pressure_relaxation"  # the default rule


def test_closure_key_is_unused_with_one_material():
    plain = shockmix.run("sod", grid__cells=[100])
    keyed = shockmix.run("sod", grid__cells=[100], closure={"rule": "energy_redistribution"})
    assert keyed.stages == plain.stages
    for name in ("rho", "u", "p", "E"):
        assert np.array_equal(keyed.fields[name], plain.fields[name])


def test_initial_state_from_constituents():
    sim = shockmix.Simulation(shockmix.load_scene(two_materials()))
    x = sim.grid.centers[0]
    a_w, a_a = sim.field("alpha/water"), sim.field("alpha/air")
    Y_w = sim.field("Y/water")
    mixed = (x > 0.45) & (x < 0.55)
    rho_mix = 0.25 * 1000.0 + 0.75 * 1.2
    np.testing.assert_allclose(sim.field("rho")[mixed], rho_mix, rtol=1e-15)
    np.testing.assert_allclose(a_w[mixed], 0.25, rtol=1e-13)
    np.testing.assert_allclose(Y_w[mixed], 250.0 / rho_mix, rtol=1e-15)
    np.testing.assert_allclose(a_w + a_a, 1.0, rtol=0, atol=1e-15)
    assert np.all(Y_w[x < 0.45] == 1.0) and np.all(Y_w[x > 0.55] == 0.0)
    np.testing.assert_allclose(sim.field("p"), 1e5, rtol=1e-9)  # in equilibrium from the start
    water = shockmix.make_eos(WATER)
    e_mix = float(Y_w[mixed][0] * water.internal_energy(1000.0, 1e5) + (1 - Y_w[mixed][0]) * 1e5 / (0.4 * 1.2))
    np.testing.assert_allclose(sim.field("e")[mixed], e_mix, rtol=1e-14)


def test_alpha_output_and_bit_for_bit_resume(tmp_path):
    scene = two_materials(output={"fields": ["rho", "p", "alpha"], "times": [2e-4]})
    scene["initial"][1]["p"] = 1e6  # a wave through the mixed cells
    sets = ["--set", "run.max_steps=40"]
    path = tmp_path / "scene.json"
    path.write_text(__import__("json").dumps(scene))
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    assert main(["run", str(path), "-o", str(whole), *sets]) == 0
    assert main(["run", str(path), "-o", str(part), "--set", "run.max_steps=17"]) == 0
    assert main(["run", str(path), "-o", str(part), "--resume", *sets]) == 0
    with h5py.File(whole) as a, h5py.File(part) as b:
        last_a, last_b = (f["snapshots"][sorted(f["snapshots"])[-1]] for f in (a, b))
        assert sorted(last_a) == ["alpha", "p", "rho"] and sorted(last_a["alpha"]) == ["air", "water"]
        total = last_a["alpha"]["water"][...] + last_a["alpha"]["air"][...]
        assert np.max(np.abs(total - 1.0)) <= 1e-14
        assert last_a.attrs["step"] == last_b.attrs["step"] == 40
        for name in ("rho", "p", "alpha/water"):
            assert np.array_equal(last_a[name][...], last_b[name][...])
        assert np.array_equal(a["diagnostics"]["constituent_mass"][...], b["diagnostics"]["constituent_mass"][...])
    assert "/alpha/water" in whole.with_suffix(".xdmf").read_text()


@pytest.mark.parametrize(
    "change, key, words",
    [
        ({"closure": {"rule": "no_such_rule"}}, "closure", ["no_such_rule"]),
        ({"closure": {"rule": "pressure_temperature"}, "materials": {"water": WATER, "air": {"eos": "ideal_gas", "gamma": 1.4}}}, "materials.air.cv", ["needs the temperature"]),
    ],
)
def test_refused_with_key(change, key, words):
    with pytest.raises(SceneError) as info:
        shockmix.Simulation(shockmix.load_scene(two_materials(**change)))
    assert info.value.key.startswith(key)
    for word in words:
        assert word in str(info.value)


def test_seven_materials_build_and_repeated_constituents_are_refused():
    """No material cap (the engine's dispatch has one branch per material; 8 materials run in
    tests/test_engine.py); a material named twice in one entry is refused."""
    gases = {f"g{i}": {"eos": "ideal_gas", "gamma": 1.3 + 0.05 * i} for i in range(7)}
    initial = [{"material": "g0", "rho": 1.0, "p": 1.0}] + [
        {"material": f"g{i}", "rho": 1.0, "p": 1.0, "region": {"box": {"lower": [i / 7], "upper": [(i + 1) / 7]}}} for i in range(1, 7)
    ]
    scene = {"grid": {"cells": [10], "lower": [0.0], "upper": [1.0]}, "materials": gases, "initial": initial, "boundaries": {"x": ["reflective", "reflective"]}, "run": {"t_end": 1.0}}
    assert shockmix.Simulation(shockmix.load_scene(scene)).mixture.nm == 7
    twice = two_materials()
    twice["initial"][2]["constituents"][1]["material"] = "water"
    with pytest.raises(SceneError, match="once among the constituents"):
        shockmix.load_scene(twice)


def test_builtin_scene_is_listed():
    registry = shockmix.default_registry()
    assert "water-air-shock-tube" in registry.scenes
    assert "Saurel & Abgrall" in registry.scenes["water-air-shock-tube"].summary
    assert {"energy_redistribution", "pressure_relaxation", "pressure_temperature"} <= set(registry["closure"])


def test_the_closure_statistics_of_a_step_attempt_fold_chunks_and_averagings():
    """Counts add over the chunks and the averagings; cells and residuals take the largest
    over the averagings (they equilibrate the same cells again); the first failed cell is the
    least index of the first averaging that has one."""
    from shockmix.kernels import mixture as K
    from shockmix.mixture import STAT_KEYS, ClosureStats

    def averaging(mixed, iterations, mismatch, first):
        rows = np.zeros((len(mixed), K.N_STATS))
        rows[:, K.STAT_MIXED] = mixed
        rows[:, K.STAT_ITERATIONS] = iterations
        rows[:, K.STAT_MISMATCH] = mismatch
        rows[:, K.STAT_FIRST_FAILURE] = first
        return rows

    stats = ClosureStats()
    assert stats.first_failure == -1 and stats.mixed_cells == 0
    stats.add(averaging([3, 4], [7, 9], [1e-10, 4e-9], [-1, -1]))
    stats.add(averaging([2, 1], [5, 1], [2e-9, 3e-9], [130, 65]))
    stats.add(averaging([6, 2], [1, 1], [1e-12, 0.0], [-1, 12]))
    assert stats.mixed_cells == 8 and isinstance(stats.mixed_cells, int)
    assert stats.iterations == 24
    assert stats.mismatch == 4e-9 and isinstance(stats.mismatch, float)
    assert stats.first_failure == 65
    row = dict(zip(STAT_KEYS, stats.row()))
    assert row["mixed_cells"] == 8 and row["iterations"] == 24 and row["mismatch"] == 4e-9


def test_the_cfl_speed_of_a_mixed_cell_is_the_mass_weighted_frozen_speed():
    """``cf`` of an air-helium cell is ``sqrt(sum Y_m c_m^2)`` of its phase states (Saurel,
    Petitpas & Berry 2009), between Wood's speed and the faster phase's (helium is 12 % of the
    mass there: the largest phase speed, the earlier rule, is 2.1 times it)."""
    gases = {"air": {"eos": "ideal_gas", "gamma": 1.4}, "helium": {"eos": "ideal_gas", "gamma": 1.667}}
    scene = shockmix.load_scene({
        "grid": {"cells": [50], "lower": [0.0], "upper": [1.0]},
        "materials": gases,
        "initial": [
            {"material": "air", "rho": 1.0, "p": 1.0},
            {"constituents": [{"material": "air", "alpha": 0.5, "rho": 1.0}, {"material": "helium", "alpha": 0.5, "rho": 0.14}],
             "p": 1.0, "region": {"box": {"lower": [0.3], "upper": [0.5]}}},
        ],
        "boundaries": {"x": ["transmissive", "transmissive"]},
        "run": {"t_end": 0.1},
    })
    sim = shockmix.Simulation(scene)
    for _ in range(3):
        sim.step()
    s, mixture = sim.state, sim.mixture
    inner = sim.grid.interior
    X, p_phase = s.X[inner], mixture.phase_pressures(s)[inner]
    nm = mixture.nm
    mixed = (X[..., 0] > 0.01) & (X[..., 1] > 0.01)
    assert mixed.sum() >= 8
    y = X[mixed][:, :nm]
    rho_phase = y / X[mixed][:, nm:2 * nm]
    gamma = np.array([gases[name]["gamma"] for name in mixture.names])
    c2 = gamma * p_phase[mixed] / rho_phase
    frozen = np.sqrt((y * c2).sum(axis=1) / y.sum(axis=1))
    cf, wood = s.cf[inner][mixed], s.c[inner][mixed]
    assert np.max(np.abs(cf / frozen - 1.0)) <= 1e-12
    assert np.all(wood < cf) and np.all(cf < 0.6 * np.sqrt(c2.max(axis=1)))
