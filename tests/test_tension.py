"""Tension: spall opens a void constituent instead of stopping, the void closes again under
compression, gas traces are held out of a tension equilibrium, mass and energy stay at
round-off (figures printed with -s). The materials are those of tests/test_inclusions.py
(same compiled kernels)."""

import numpy as np
import pytest

import shockmix
from shockmix import NumericalFailure, SceneError

COPPER = {"eos": "mie_gruneisen", "preset": "copper"}
#: Escobedo et al., J. Appl. Phys. 110, 033513 (2011): polycrystalline copper
SPALL = 1.35e9
DIAGRAM = {"type": "graphite_diamond", "from": "graphite", "to": "diamond", "overpressure": 1.2e10}


def box(lo, hi):
    return {"box": {"lower": lo, "upper": hi}}


def separating(spall=True, U=300.0, gas_alpha=None):
    """A closed box of copper whose halves move apart at U [m/s]: the centre goes into
    tension at once (about -rho c U = -10 GPa, beyond graphite's spinodal) and spalls; the
    halves rebound off the walls and close the gap. Graphite inclusions in the left half
    only (so the right half spalls as pure copper); ``gas_alpha``: a trace of gas by volume
    in the copper of the central 2 mm."""
    copper = dict(COPPER, spall_strength=SPALL) if spall else COPPER
    initial = [
        {"material": "copper", "rho": 8930.0, "p": 1e5, "velocity": [-U]},
        {"material": "copper", "rho": 8930.0, "p": 1e5, "velocity": [U], "region": box([0.005], [0.01])},
    ]
    if gas_alpha is not None:
        laden = [{"material": "copper", "alpha": 1.0 - gas_alpha, "rho": 8930.0}, {"material": "gas", "alpha": gas_alpha, "rho": 1.0}]
        initial += [
            {"constituents": laden, "p": 1e5, "velocity": [-U], "region": box([0.004], [0.005])},
            {"constituents": laden, "p": 1e5, "velocity": [U], "region": box([0.005], [0.006])},
        ]
    return {
        "grid": {"cells": [100], "lower": [0.0], "upper": [0.01]},
        "materials": {"copper": copper, **({"gas": {"eos": "ideal_gas", "gamma": 3.0}} if gas_alpha is not None else {}), "graphite": {"eos": "graphite"}, "diamond": {"eos": "diamond"}},
        "initial": initial,
        "inclusions": [{"material": "graphite", "volume_fraction": 0.17178, "per_cell": 2, "rho": 2266.0, "region": box([0.0], [0.005])}],
        "phase_diagrams": [dict(DIAGRAM)],  # a copy: a test edits its scene
        "boundaries": {"x": ["reflective", "reflective"]},
        "numerics": {"artificial_viscosity": {}},
        "run": {"t_end": 4e-6, "cfl": 0.4},
    }


def drifts(d):
    return float(np.max(np.abs(d["mass"] / d["initial"]["mass"] - 1.0))), float(np.max(np.abs(d["energy"] / d["initial"]["energy"] - 1.0)))


def test_without_a_spall_strength_the_tension_stops_the_run():
    with pytest.raises(NumericalFailure, match="no admissible equilibrium"):
        shockmix.run(shockmix.load_scene(separating(spall=False)))


def test_spall_opens_a_void_that_closes_again_and_conserves():
    sim = shockmix.Simulation(shockmix.load_scene(separating()))
    p_min, void_max = np.inf, 0.0
    while sim.proceed:
        sim.step()
        p_min = min(p_min, float(sim.field("p").min()))
        void_max = max(void_max, float(sim.field("alpha/void").max()))
    result = sim.result()
    d = result.diagnostics
    mass, energy = drifts(d)
    c, spall = d["closure"], result.summary["spall"]
    print(
        f"\nseparating halves, 300 m/s, {result.steps} steps: drift mass {mass:.1e}, energy {energy:.1e}; p >= {p_min / 1e9:.3f} GPa; "
        f"void opened {spall['opened']}, closed {spall['closed']}, <= {spall['cells']} cells, fraction <= {spall['fraction']:.3f}"
    )
    assert result.time == 4e-6 and d["rejected"] == 0
    assert mass <= 1e-13 and energy <= 1e-13
    assert p_min >= -SPALL * (1.0 + 1e-9)  # the copper holds at most its spall strength
    assert spall["opened"] == c["void_opened"].sum() > 0 and spall["closed"] > 0
    assert void_max > 0.5  # the gap between the halves is void
    assert result.fields["alpha/void"].max() < void_max  # the rebound closed it (partly)
    assert set(result.diagnostics["closure"]["void_cells"]) != {0}
    assert c["failed"].sum() == 0 and c["energy_residual"].max() <= 1e-12


def test_gas_trace_is_held_out_of_tension():
    """Copper holding 1e-4 of a gas by volume (mass fraction 1e-8) where it spalls: without the
    hold the gas would take the tension (it cannot follow into it) and expand without bound.
    0.8 us: before the compression off the walls reaches the gas (a compressed gas trace is
    fast: its sound speed would set the step)."""
    sim = shockmix.Simulation(shockmix.load_scene(separating(gas_alpha=1e-4), ["run.t_end=8e-7"]))
    gas = sim.mixture.index["gas"]
    alpha_max = 0.0
    while sim.proceed:
        sim.step()
        alpha_max = max(alpha_max, float(sim.field("alpha/gas").max()))
    result = sim.result()
    mass, energy = drifts(result.diagnostics)
    held = result.summary["spall"]["gas_held"]
    print(f"\ngas trace in separating copper: held out of tension in {held} cell-steps, alpha_gas <= {alpha_max:.2e}, drift {mass:.1e}, {energy:.1e}")
    assert gas == 1 and held > 0 and result.summary["spall"]["opened"] > 0
    assert alpha_max < 2e-4
    assert mass <= 1e-13 and energy <= 1e-13


def test_void_is_a_reserved_name_and_spall_strength_is_positive():
    scene = separating()
    scene["materials"]["void"] = scene["materials"].pop("diamond")
    scene["phase_diagrams"][0]["to"] = "void"
    with pytest.raises(SceneError, match="void"):
        shockmix.Simulation(shockmix.load_scene(scene))
    with pytest.raises(SceneError, match="spall_strength"):
        shockmix.load_scene(separating(), ["materials.copper.spall_strength=-1"])


def test_closed_box_release_on_a_small_grid():
    """The built-in ``copper-box-release`` (100 GPa core released in copper holding graphite)
    on half its grid to 1.5 us: the release waves meet at the core's centre beyond the spall
    strength, the composite's graphite converts, the box stays closed."""
    scene = shockmix.load_scene("copper-box-release", ["grid.cells=[100]", "run.t_end=1.5e-6", "output.times=[]"])
    result = shockmix.run(scene)
    d = result.diagnostics
    mass, energy = drifts(d)
    spall = result.summary["spall"]
    print(f"\ncopper-box-release, 100 cells, 1.5 us, {result.steps} steps: drift mass {mass:.1e}, energy {energy:.1e}; {spall}; yield {result.summary['yield']}")
    assert mass <= 1e-13 and energy <= 1e-13
    assert spall["opened"] > 0 and d["converted"].sum() > 0
    assert d["closure"]["failed"].sum() == 0


def crafted_cell(copper, diamond, spall=True, void=0.0, rho=None):
    """The separating box's simulation with every interior cell set to copper and diamond at
    (Y, phi [m^3/kg], q [J/kg]) each, and the void at ``phi = void``, of density ``rho``
    (default: the constituents fill the cell), averaged once; returns (sim, the statistics,
    n_bad)."""
    sim = shockmix.Simulation(shockmix.load_scene(separating(spall=spall)))
    s, mix, inner = sim.state, sim.mixture, sim.grid.interior
    nm = len(mix.names)
    X = s.X[inner[0], 0, 0, :]
    X[:] = 0.0
    for slot, (y, phi, q) in ((mix.names.index("copper"), copper), (mix.names.index("diamond"), diamond)):
        X[:, [slot, nm + slot, 2 * nm + slot]] = [y, phi, q]
    if void:
        X[:, nm + mix.names.index("void")] = void
    s.rho[inner[0], 0, 0] = 1.0 / (copper[1] + diamond[1]) if rho is None else rho
    s.e[inner[0], 0, 0] = copper[2] + diamond[2]
    mix.reset_stats()
    n_bad = mix.average(sim, s)
    return sim, mix.step_stats, n_bad


def phase_state(sim, name):
    """(rho_m, e_m, p_m, c_m^2) of constituent ``name`` in the first interior cell."""
    mix, X = sim.mixture, sim.state.X[sim.grid.interior[0], 0, 0, :][0]
    m, nm = mix.names.index(name), len(mix.names)
    rho, e = X[m] / X[nm + m], X[2 * nm + m] / X[m]
    return rho, e, mix.kernels.pressure(m, rho, e, mix.prms), mix.kernels.sound_speed2(m, rho, e, mix.prms)


def test_hot_diamond_beside_expanding_copper_has_an_equilibrium():
    """The axis cell of ``dupont-cylinder`` at 1200 cells, 4.0 us, as the averaging stage
    received it in the step at which that run once stopped: copper and 6.2 % by mass of diamond
    at 7550 K expanded to 0.862 rho0, near 18 GPa. With the Al'tshuler Grueneisen ratio
    extrapolated into expansion that diamond was at its spinodal (no state below ~18 GPa) and
    had to be held out; with Gamma rho = const below rho0 (the carbon EOS) the two phases reach
    one pressure, both admissible, with nothing held out."""
    copper, diamond = (0.9376726431401435, 0.00012443364188931082, 2138546.1557020796), (0.06232735685985564, 2.056301218832484e-05, 994209.1816839316)
    sim, stats, n_bad = crafted_cell(copper, diamond)
    _, _, p_cu, c2_cu = phase_state(sim, "copper")
    rho_d, _, p_d, c2_d = phase_state(sim, "diamond")
    p = sim.state.p[sim.grid.interior].ravel()
    print(f"\ncopper + hot diamond: p {p[0] / 1e9:.4f} GPa, copper {p_cu / 1e9:.4f}, diamond {p_d / 1e9:.4f} at {rho_d / 3515.0:.3f} rho0")
    assert n_bad == 0 and stats.held_out == 0 and stats.failed == 0 and stats.unconverged == 0 and stats.void_opened == 0
    assert c2_cu > 0.0 and c2_d > 0.0 and abs(p_cu - p_d) <= 1e-8 * abs(p_d)
    np.testing.assert_allclose(p, p_d, rtol=1e-8)


def test_constituent_without_an_admissible_state_is_held_out():
    """Cold diamond stretched to 0.8 rho0 (-64 GPa) holding 10 % by volume of copper at +1 GPa,
    without a spall strength: the equilibrium, near -58 GPa, lies beyond the copper's tension
    limit (Steinberg's tension branch reaches c^2 = 0 near -37 GPa). The cell is solved again
    with the copper held at its transported state, counted (held_out_constituents), volume and
    energy closed exactly, the pressure the volume-weighted sum with the copper's own."""
    cu_eos, dia_eos = shockmix.make_eos(COPPER), shockmix.make_eos({"eos": "diamond"})
    rho_cu, rho_d = 8930.0, 0.8 * 3515.0
    e_cu, e_d = float(cu_eos.internal_energy(rho_cu, 1e9)), float(dia_eos.energy_rT(rho_d, 300.0))
    m_cu, m_d = 0.1 * rho_cu, 0.9 * rho_d
    y_cu, y_d = m_cu / (m_cu + m_d), m_d / (m_cu + m_d)
    copper, diamond = (y_cu, y_cu / rho_cu, y_cu * e_cu), (y_d, y_d / rho_d, y_d * e_d)
    sim, stats, n_bad = crafted_cell(copper, diamond, spall=False)
    s, mix, inner = sim.state, sim.mixture, sim.grid.interior
    cu, nm = mix.names.index("copper"), len(mix.names)
    X, cells = s.X[inner[0], 0, 0, :], s.X[inner[0], 0, 0, :].shape[0]
    rho, e = 1.0 / (copper[1] + diamond[1]), copper[2] + diamond[2]
    p = s.p[inner].ravel()
    rho_dd, _, p_d, c2_d = phase_state(sim, "diamond")
    alpha_cu = rho * copper[1]
    print(f"\ncold diamond + copper: held out in {stats.held_out} of {cells} cells; p {p[0] / 1e9:.4f} GPa, diamond {p_d / 1e9:.4f}, copper held at 1 GPa")
    assert n_bad == 0 and stats.held_out == cells and stats.failed == 0 and stats.unconverged == 0
    assert np.all(X[:, nm + cu] == copper[1]) and np.all(X[:, 2 * nm + cu] == copper[2])
    np.testing.assert_allclose(rho * X[:, nm:2 * nm].sum(axis=1), 1.0, rtol=1e-15)
    np.testing.assert_allclose(X[:, 2 * nm:].sum(axis=1), e, rtol=1e-15)
    np.testing.assert_allclose(p, alpha_cu * 1e9 + (1.0 - alpha_cu) * p_d, rtol=1e-9)
    assert c2_d > 0.0 and np.all(p < 0.0) and np.all(np.isfinite(s.c[inner]))


def test_void_that_overfills_its_cell_is_strained_with_the_copper():
    """Hot copper expanding from the axis of ``dupont-cylinder`` at 4800 cells (8 us: 5941
    kg/m^3, 2.79 MJ/kg, a cell of 16.2 kg/m^3): the transport can leave a nearly empty cell a
    void volume larger than the cell. The void is strained with the copper, which takes its
    zero-pressure state: the volumes fill the cell exactly and the void keeps the rest. (The
    void once counted twice there: void fractions up to 87 and, when it closed, a failed
    cell.)"""
    rho, rho_cu, e_cu = 16.2, 5941.0, 2.789e6
    copper, diamond = (1.0, 1.0 / rho_cu, e_cu), (0.0, 0.0, 0.0)
    sim, stats, n_bad = crafted_cell(copper, diamond, void=1.2 / rho, rho=rho)
    mix, X = sim.mixture, sim.state.X[sim.grid.interior[0], 0, 0, :]
    nm, void = len(mix.names), mix.names.index("void")
    rho_out, e_out, p_cu, _ = phase_state(sim, "copper")
    print(f"\noverfull void: void fraction {rho * X[0, nm + void]:.6f}, copper {rho_out:.1f} kg/m^3 at {p_cu:.3g} Pa")
    assert n_bad == 0 and stats.failed == 0 and stats.volume_repaired == 0
    np.testing.assert_allclose(rho * X[:, nm:2 * nm].sum(axis=1), 1.0, rtol=1e-14)
    assert np.all((0.0 < rho * X[:, nm + void]) & (rho * X[:, nm + void] < 1.0))
    assert e_out == e_cu and abs(p_cu) <= 1e-6 * 1e9
