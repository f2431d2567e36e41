"""Real fluids: the CoolProp table (accuracy, bounds, two-phase dome, cache, a shock tube
against HEOS itself), Peng-Robinson, the stiffened-gas fit and ``shockmix validate coolprop``."""

import csv
import gzip
import math

import numpy as np
import pytest

CP = pytest.importorskip("CoolProp.CoolProp")
pytest.importorskip("chemicals")

import shockmix  # noqa: E402
from shockmix.cli import main as cli  # noqa: E402
from shockmix.plugins.eos import coolprop_fluid as cpf  # noqa: E402
from shockmix.plugins.eos.fits import stiffened_gas_fit  # noqa: E402
from shockmix.validation.coolprop import TARGET, reference_registry, state_grid  # noqa: E402

SMALL = {"eos": "coolprop", "fluid": "Water", "table": cpf.SIZES["small"]}


def table_errors(eos, fluid, n=12):
    """max relative errors of p, c per region of the validation grid."""
    out = {}
    for region, s in state_grid(fluid, n, eos.info["T_min"]).items():
        p, c = eos.pressure(s.rho, s.e), eos.sound_speed(s.rho, s.e)
        out[region] = (np.max(np.abs(p / s.p - 1)), np.max(np.abs(c / s.c - 1)), s.p.size)
    return out


@pytest.mark.parametrize("fluid", ["Water", "CarbonDioxide"])
def test_default_table_meets_the_accuracy_target(fluid):
    """max |p/p_HEOS - 1|, |c/c_HEOS - 1| <= 1e-4 in liquid and vapour, |T - T_c| > 0.02 T_c."""
    eos = shockmix.make_eos({"eos": "coolprop", "fluid": fluid})
    errors = table_errors(eos, fluid)
    for region, (ep, ec, n) in errors.items():
        print(f"{fluid} {region}: {n} states, max err p {ep:.2e}, c {ec:.2e}")
    for region in ("liquid", "vapour"):
        assert errors[region][0] <= TARGET and errors[region][1] <= TARGET
    assert errors["supercritical"][0] <= 1e-4 and errors["supercritical"][1] <= 1e-3
    assert errors["two-phase"][0] <= 1e-4 and errors["two-phase"][1] <= 1e-3


def test_small_table_is_fast_and_close():
    eos = shockmix.make_eos(SMALL)
    errors = table_errors(eos, "Water", n=8)
    assert all(errors[r][0] <= 1e-4 and errors[r][1] <= 1e-3 for r in ("liquid", "vapour"))


def test_table_is_cached_on_disk_keyed_by_fluid_version_and_settings(tmp_path, monkeypatch):
    monkeypatch.setenv(cpf.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(cpf, "_TABLES", {})
    settings = cpf.TableSettings(**cpf.SIZES["small"])
    params, info = cpf.load_table("Water", settings)
    assert info.get("built") and info["build_seconds"] < 30
    files = list((tmp_path / "coolprop").glob("Water-*.h5"))
    assert len(files) == 1
    import h5py

    with h5py.File(files[0]) as f:
        meta = __import__("json").loads(f.attrs["meta"])
    assert meta["coolprop"] == cpf.coolprop_version(CP) and meta["settings"] == settings.model_dump()
    monkeypatch.setattr(cpf, "_TABLES", {})
    again, info2 = cpf.load_table("Water", settings)  # read back, not rebuilt
    assert not info2.get("built") and np.array_equal(again, params)
    other = cpf.TableSettings(**dict(cpf.SIZES["small"], n_e=41))
    assert cpf.table_key("Water", other, "v")[0] != cpf.table_key("Water", settings, "v")[0]


def test_out_of_table_error_names_the_state():
    eos = shockmix.make_eos(SMALL)
    with pytest.raises(cpf.OutOfTableError) as info:
        eos.pressure([1000.0, 5e4], [1e5, 1e5])
    assert "rho = 50000 kg/m^3, e = 100000 J/kg" in str(info.value) and "Water" in str(info.value)
    p, c = np.empty(2), np.empty(2)
    with pytest.raises(shockmix.NumericalFailure):  # an OutOfTableError also rejects a time step
        eos.update_state(np.array([1000.0, 1000.0]), np.array([1e5, 1e9]), p, c)
    assert eos.out_of_table == 0  # nothing left over for the next call
    assert np.isfinite(eos.pressure(1000.0, 1e5))


def test_clamp_counts_clamped_evaluations():
    eos = shockmix.make_eos(dict(SMALL, out_of_table="clamp"))
    rho = np.array([1000.0, 5e4, 1000.0, 1e-9])
    e = np.array([1e5, 1e5, 1e12, 2.5e6])
    p = eos.pressure(rho, e)
    assert eos.clamped == 3 and np.all(np.isfinite(p))
    assert p[1] == pytest.approx(eos.pressure(eos.info["rho_max"], 1e5)[()], rel=1e-12)  # the nearest density of the table
    pp, c = np.empty(4), np.empty(4)
    assert eos.update_state(rho, e, pp, c) == 0 and eos.clamped == 6
    eos.reset_counters()
    assert eos.clamped == 0


def test_hem_two_phase_sound_speed():
    """Equilibrium mixture: positive, finite, and the isentropic derivative of HEOS' flash."""
    eos = shockmix.make_eos({"eos": "coolprop", "fluid": "Water"})
    AS = CP.AbstractState("HEOS", "Water")
    from shockmix.validation.coolprop import hem_sound_speed

    rho, e, ref = [], [], []
    for T in np.linspace(eos.info["T_min"] + 0.01, 0.999 * eos.info["T_c"], 15):
        for Q in (1e-4, 0.01, 0.3, 0.7, 0.999):
            AS.update(CP.QT_INPUTS, Q, T)
            rho.append(AS.rhomass())
            e.append(AS.umass())
            ref.append(hem_sound_speed(AS, CP, rho[-1], e[-1], AS.p()))
    rho, e, ref = map(np.array, (rho, e, ref))
    c = eos.sound_speed(rho, e)
    assert np.all(eos.phase(rho, e) == 1)
    assert np.all(np.isfinite(c)) and np.all(c > 0)
    far = np.arange(c.size) < 13 * 5  # T <= 0.96 T_c
    assert np.max(np.abs(c[far] / ref[far] - 1)) < 1e-3
    # the frozen (Wood) speed of the same mixtures is higher: HEM lets the phases exchange mass
    assert np.all(c < 1500.0)


def water_shock_tube(cells=200, **eos):
    """1e8 | 1e5 Pa liquid water at 300 K, x0 = 0.5 m, t = 100 us."""
    AS = CP.AbstractState("HEOS", "Water")
    rho = []
    for p in (1e8, 1e5):
        AS.update(CP.PT_INPUTS, p, 300.0)
        rho.append(AS.rhomass())
    return shockmix.load_scene({
        "grid": {"cells": [cells], "lower": [0.0], "upper": [1.0]},
        "materials": {"water": {"eos": "coolprop", "fluid": "Water", **eos}},
        "initial": [
            {"material": "water", "rho": rho[0], "p": 1e8},
            {"material": "water", "rho": rho[1], "p": 1e5, "region": {"box": {"lower": [0.5], "upper": [1.0]}}},
        ],
        "boundaries": {"x": ["transmissive", "transmissive"]},
        "run": {"t_end": 1e-4, "cfl": 0.4},
    })


def test_water_shock_tube_agrees_with_heos_itself():
    """200 cells: the table run against the same scene with HEOS per cell and step (the
    validation registry: a Python loop over CoolProp, never inside a kernel)."""
    scene = water_shock_tube()
    table = shockmix.run(scene)
    sim = shockmix.Simulation(scene, reference_registry())
    ref = sim.run()
    assert isinstance(sim.eos, cpf.CoolPropDirectEOS) and sim.eos.evaluations >= 200 * ref.steps
    p, p_ref = table.fields["p"], ref.fields["p"]
    l1 = np.sum(np.abs(p - p_ref)) / np.sum(np.abs(p_ref))
    print(f"water shock tube, {ref.steps} steps: L1(p) relative to the HEOS run {l1:.2e}")
    assert table.steps == ref.steps and l1 <= 1e-4
    # a right-going shock: a star plateau at x = 0.55 m whose half-way level to the right
    # state is crossed right of it (the largest jump of p is the rarefaction head once the
    # default viscosity has removed the post-shock oscillations)
    star = p[110]
    front = np.flatnonzero(p > 0.5 * (star + 1e5)).max() / 200
    assert 1e6 < star < 1e8 and 0.55 < front < 1.0


def test_direct_mode_is_refused_in_a_simulation():
    with pytest.raises(shockmix.SceneError) as info:
        shockmix.Simulation(water_shock_tube(20, mode="direct"))
    assert info.value.key == "mode" and "table" in str(info.value)
    direct = shockmix.make_eos({"eos": "coolprop", "fluid": "Nitrogen", "mode": "direct"})
    assert direct.pressure(1.2, direct.internal_energy(1.2, 1e5)) == pytest.approx(1e5, rel=1e-8)


def test_unknown_fluid_is_a_validation_error_with_close_matches():
    with pytest.raises(shockmix.SceneError) as info:
        shockmix.load_scene("sod", ["materials.gas={eos: coolprop, fluid: Nitrogn}"])
    assert info.value.key == "materials.gas.fluid" and "Nitrogen" in str(info.value)
    with pytest.raises(shockmix.SceneError) as info:
        shockmix.make_eos({"eos": "coolprop", "fluid": "Air"})  # pseudo-pure: no single saturation curve
    assert info.value.key == "fluid"


def test_table_state_from_pT_matches_heos():
    eos = shockmix.make_eos({"eos": "coolprop", "fluid": "Water"})
    AS = CP.AbstractState("HEOS", "Water")
    for p, T in [(1e5, 300.0), (1e7, 500.0), (1e5, 500.0), (3e7, 900.0)]:
        rho, e = eos.state_from_pT(p, T)
        AS.update(CP.PT_INPUTS, p, T)
        assert rho == pytest.approx(AS.rhomass(), rel=1e-6) and e == pytest.approx(AS.umass(), rel=1e-6, abs=1.0)


def test_peng_robinson_critical_point_and_gas():
    eos = shockmix.make_eos({"eos": "peng_robinson", "chemical": "methane"})
    Tc, Pc = eos.params[4], 4599200.0
    # the PR critical point: Z_c = 0.30740, (dp/drho)_T = 0 there
    rho_c = Pc / (0.307401308698 * eos.params[0] * Tc)
    e_c = eos.internal_energy(rho_c, Pc)
    assert eos.temperature(rho_c, e_c) == pytest.approx(Tc, rel=1e-8)
    from shockmix.plugins.eos.peng_robinson import _state

    assert abs(_state(rho_c, Tc, eos.params)[4]) < 1e-6 * Pc / rho_c
    # dilute gas at 300 K, 1 bar: within 0.1 % of HEOS in density and sound speed
    AS = CP.AbstractState("HEOS", "Methane")
    AS.update(CP.PT_INPUTS, 1e5, 300.0)
    rho, e = eos.state_from_pT(1e5, 300.0)
    assert rho == pytest.approx(AS.rhomass(), rel=1e-3) and eos.sound_speed(rho, e) == pytest.approx(AS.speed_sound(), rel=1e-3)
    assert abs(eos.state_from_pT(1e-2, 298.15)[1]) < 1e-3  # e = 0 for the ideal gas at 298.15 K (u_res -> 0 with p)


def test_stiffened_gas_fit_matches_rho_c_cp():
    fit = stiffened_gas_fit("Water", 1e5, 300.0)
    eos = shockmix.make_eos({k: fit[k] for k in ("eos", "gamma", "p_inf", "q", "cv")})
    rho, e = eos.state_from_pT(1e5, 300.0)
    assert rho == pytest.approx(fit["rho"], rel=1e-12) and e == pytest.approx(fit["e"], rel=1e-12)
    assert eos.sound_speed(rho, e) == pytest.approx(fit["c"], rel=1e-12)
    assert fit["gamma"] * fit["cv"] == pytest.approx(fit["cp"], rel=1e-12)
    assert eos.temperature(rho, e) == pytest.approx(300.0, rel=1e-12)


def test_validate_coolprop_small(tmp_path):
    """``shockmix validate coolprop --size small``: files written, errors as measured."""
    assert cli(["validate", "coolprop", "--size", "small", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "summary.md").is_file() and len(list(tmp_path.glob("*.png"))) == 6
    worst = {}
    with gzip.open(tmp_path / "errors.csv.gz", "rt") as f:
        for row in csv.DictReader(f):
            key = (row["model"], row["fluid"], row["region"])
            errs = [float(row[k]) for k in ("err_p", "err_c", "err_T")]
            worst[key] = [max(a, b) if math.isfinite(b) else math.inf for a, b in zip(worst.get(key, [0.0] * 3), errs)]
    table = {r: v for (m, f, r), v in worst.items() if m == "coolprop table"}
    assert all(table[r][0] <= 1e-4 and table[r][1] <= 1e-3 and table[r][2] <= 1e-4 for r in ("liquid", "vapour", "two-phase"))
    # the simple models, as measured (see docs/validation/coolprop.md)
    assert worst["ideal_gas", "Air", "supercritical"][1] < 0.3  # c of air within 30 % up to 10 MPa
    assert worst["stiffened_gas", "Water", "liquid"][1] < 10.0  # one (p, T) fit across the liquid
    assert worst["peng_robinson", "Methane", "vapour"][0] < 0.3


def test_clamped_phase_states_of_mixed_cells_are_counted():
    """Mixed water (small CoolProp table, ``out_of_table: clamp``) and air cells whose water
    phase is colder than the table (e = -5e5 J/kg at 998 kg/m^3; T_min 277.15 K is about
    17 kJ/kg): the point
    kernels of the averaging stage do not count, the phase states passed to the EOS after it
    do: one clamped state per cell, reported as the anomaly ``clamped/water``."""
    n = 4
    water = dict(SMALL, out_of_table="clamp")
    scene = {
        "grid": {"cells": [n], "lower": [0.0], "upper": [1.0]},
        "materials": {"water": water, "air": {"eos": "ideal_gas", "gamma": 1.4}},
        "initial": [{"constituents": [{"material": "water", "alpha": 0.5, "rho": 998.0}, {"material": "air", "alpha": 0.5, "rho": 1.2}], "p": 1e5}],
        "boundaries": {"x": ["periodic", "periodic"]},
        "run": {"t_end": 1.0},
    }
    sim = shockmix.Simulation(shockmix.load_scene(scene))
    s, mix, inner = sim.state, sim.mixture, sim.grid.interior
    eos = mix.eos[mix.index["water"]]
    assert sim.anomalies.names[-2:] == ("clamped/water", "out_of_table/water")
    sim.anomalies.start()
    before = eos.clamped
    X = s.X[inner[0], 0, 0, :]
    X[:, 4] = X[:, 0] * -5e5  # q_water = Y_water e_water
    s.e[inner[0], 0, 0] = X[:, 4:6].sum(axis=1)
    mix.reset_stats()
    mix.average(sim, s)
    counts = dict(zip(sim.anomalies.names, sim.anomalies.attempt(sim)))
    assert eos.clamped - before >= n and counts["clamped/water"] == eos.clamped - before
