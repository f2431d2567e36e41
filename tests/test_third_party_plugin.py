"""The worked example docs/examples/shockmix-tait, seen as an installed third-party plugin.

Installing it with pip would be slow and would leave it in the test environment, so a
module fixture fakes the install instead: a temporary directory holding a copy of the
package and a ``shockmix_tait-0.1.dist-info`` (METADATA and entry_points.txt generated
from the example's pyproject.toml) goes on ``sys.path``. The registry is then built by the
ordinary entry-point discovery, exactly as for an installed distribution.
"""

from __future__ import annotations

import importlib
import shutil
import sys
import typing
from pathlib import Path

import numpy as np
import pytest

import shockmix
from shockmix.registry import Provider, Registry, make_plugin_manager
from shockmix.schemas import EOSConfig

try:
    import tomllib
except ImportError:  # Python 3.10
    tomllib = pytest.importorskip("tomli")

EXAMPLE = Path(__file__).resolve().parents[1] / "docs" / "examples" / "shockmix-tait"
PACKAGE = "shockmix_tait"


def _pyproject() -> dict:
    return tomllib.loads((EXAMPLE / "pyproject.toml").read_text())["project"]


def _write_fake_distribution(site: Path) -> tuple[str, str]:
    """A copy of the package and its dist-info under ``site``, as pip would leave them."""
    project = _pyproject()
    name, version = project["name"], str(project["version"])
    shutil.copytree(EXAMPLE / PACKAGE, site / PACKAGE, ignore=shutil.ignore_patterns("__pycache__"))
    info = site / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir()
    requires = "".join(f"Requires-Dist: {req}\n" for req in project.get("dependencies", ()))
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n{requires}")
    groups = project["entry-points"]
    (info / "entry_points.txt").write_text(
        "".join(f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in eps.items()) for group, eps in groups.items())
    )
    (info / "top_level.txt").write_text(PACKAGE + "\n")
    return name, version


def _forget_package() -> None:
    for mod in [m for m in sys.modules if m == PACKAGE or m.startswith(PACKAGE + ".")]:
        del sys.modules[mod]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(registry, distribution name, version) with the fake distribution on sys.path."""
    site = tmp_path_factory.mktemp("site-packages")
    name, version = _write_fake_distribution(site)
    with pytest.MonkeyPatch.context() as mp:
        _forget_package()
        mp.syspath_prepend(str(site))  # also invalidates importlib's (metadata) caches
        registry = Registry.from_plugin_manager(make_plugin_manager())
        yield registry, name, version
    _forget_package()
    importlib.invalidate_caches()


@pytest.fixture(scope="module")
def registry(installed):
    return installed[0]


@pytest.fixture(scope="module")
def water(registry):
    return shockmix.make_eos({"eos": "tait"}, registry=registry)


def test_fake_distribution_mirrors_the_example_pyproject():
    project = _pyproject()
    assert project["entry-points"] == {"shockmix": {"tait": PACKAGE}}
    assert any(req.startswith("shockmix") for req in project["dependencies"])


def test_discovered_through_entry_points_with_its_provider(installed):
    registry, name, version = installed
    assert (name, version) == ("shockmix-tait", "0.1")
    spec = registry.eos["tait"]
    assert spec.name == "tait"
    assert spec.build.__module__ == PACKAGE
    assert Path(sys.modules[PACKAGE].__file__).parent.parent != EXAMPLE  # the installed copy, not the source tree
    assert registry.providers["eos", "tait"] == Provider(name, version)
    assert registry.providers["scene", "tait-water-shock-tube"] == Provider(name, version)
    assert ("tait", "eos", name, version) in registry.rows()
    # the built-ins come through the same discovery, untouched
    assert {"ideal_gas", "stiffened_gas"} <= set(registry.eos)
    assert registry.providers["eos", "stiffened_gas"].package == "shockmix"


def test_config_model_follows_the_contract(registry):
    model = registry.eos["tait"].config_model
    assert issubclass(model, EOSConfig)
    assert typing.get_args(model.model_fields["eos"].annotation) == ("tait",)
    for key, field in model.model_fields.items():
        if key != "eos":
            assert field.description and field.description.rstrip().endswith("]"), f"{key} lacks a [unit]"


def test_scene_with_tait_validates(registry):
    scene = shockmix.load_scene(_scene(cells=20, boundaries="periodic"), registry=registry)
    water = scene.materials["water"]
    assert type(water) is registry.eos["tait"].config_model
    assert (water.rho0, water.K0, water.n) == (998.2, 2.2e9, 7.15)

    bad = _scene(cells=20, boundaries="periodic")
    bad["materials"]["water"]["K_0"] = 2.2e9
    with pytest.raises(shockmix.SceneError) as err:
        shockmix.load_scene(bad, registry=registry)
    assert err.value.key == "materials.water.K_0"

    bad["materials"]["water"] = {"eos": "tait", "n": 1.0}
    with pytest.raises(shockmix.SceneError) as err:
        shockmix.load_scene(bad, registry=registry)
    assert err.value.key == "materials.water.n"


def test_make_eos_reference_state(water, registry):
    rho0, K0 = 998.2, 2.2e9
    assert water.name == "tait"
    assert isinstance(water.config, registry.eos["tait"].config_model)
    # at rho0 the cold curve vanishes: p = 0 at e = 0, c^2 = K0/rho0, T = T0
    assert water.pressure(rho0, 0.0) == pytest.approx(0.0, abs=1e-6)
    np.testing.assert_allclose(water.sound_speed(rho0, 0.0), np.sqrt(K0 / rho0), rtol=1e-13)
    np.testing.assert_allclose(water.temperature(rho0, 0.0), 293.15, rtol=1e-14)
    # affine in e with slope Gamma rho
    np.testing.assert_allclose(water.pressure(1100.0, 2e4) - water.pressure(1100.0, 1e4), 0.11 * 1100.0 * 1e4, rtol=1e-10)
    # the modified Tait cold curve B [(rho/rho0)^n - 1] along e = e_c(rho), i.e. T = T0 x^Gamma
    rho = np.linspace(950.0, 1300.0, 8)
    e_c = water.internal_energy(rho, 2.2e9 / 7.15 * ((rho / rho0) ** 7.15 - 1.0))
    np.testing.assert_allclose(water.temperature(rho, e_c), 293.15 * (rho / rho0) ** 0.11, rtol=1e-12)
    # heating 1 K at constant volume from the reference state raises p by Gamma rho cv (~4.6 bar/K)
    dp = water.pressure(rho0, 4150.0) - water.pressure(rho0, 0.0)
    np.testing.assert_allclose(dp, 0.11 * rho0 * 4150.0, rtol=1e-12)
    assert 4.0e5 < float(dp) < 5.0e5


def test_round_trip(water):
    rho, e = np.meshgrid(np.linspace(900.0, 1400.0, 41), np.linspace(1.0e4, 3.0e5, 37))
    p = water.pressure(rho, e)
    assert np.isfinite(p).all()
    np.testing.assert_allclose(water.internal_energy(rho, p), e, rtol=1e-12, atol=0.0)
    rho, p = np.meshgrid(np.linspace(950.0, 1300.0, 21), np.geomspace(1.0e5, 2.0e9, 21))
    np.testing.assert_allclose(water.pressure(rho, water.internal_energy(rho, p)), p, rtol=1e-9, atol=0.0)


def test_sound_speed_is_the_isentropic_derivative(water):
    rho, e = np.meshgrid(np.linspace(950.0, 1300.0, 15), np.linspace(1.0e3, 3.0e5, 11))
    h_rho, h_e = 1e-4 * rho, 1e-3 * e
    dp_drho = (water.pressure(rho + h_rho, e) - water.pressure(rho - h_rho, e)) / (2 * h_rho)
    dp_de = (water.pressure(rho, e + h_e) - water.pressure(rho, e - h_e)) / (2 * h_e)
    c2_fd = dp_drho + water.pressure(rho, e) / rho**2 * dp_de
    np.testing.assert_allclose(water.sound_speed(rho, e) ** 2, c2_fd, rtol=1e-6)


def test_temperature_is_consistent_with_pressure(water):
    """ds = (de - p/rho^2 drho)/T is exact: d(1/T)/drho|_e = d(-p/(rho^2 T))/de|_rho."""
    rho, e = np.meshgrid(np.linspace(950.0, 1300.0, 15), np.linspace(1.0e4, 3.0e5, 11))
    h_rho, h_e = 1e-4 * rho, 1e-3 * e

    def inv_t(r, x):
        return 1.0 / water.temperature(r, x)

    def g(r, x):
        return -water.pressure(r, x) / (r**2 * water.temperature(r, x))

    lhs = (inv_t(rho + h_rho, e) - inv_t(rho - h_rho, e)) / (2 * h_rho)
    rhs = (g(rho, e + h_e) - g(rho, e - h_e)) / (2 * h_e)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-6, atol=1e-6 * np.abs(rhs).max())


def test_inadmissible_states_are_counted(water):
    rho = np.array([998.2, -1.0, 998.2, 0.0])
    e = np.array([1.0e3, 1.0e3, -1.0e9, 1.0e3])  # e far below the cold curve: c^2 < 0
    p, c = np.empty(4), np.empty(4)
    assert water.update_state(rho, e, p, c) == 3
    assert np.isfinite(c[0]) and np.isnan(c[1:]).all()


def _scene(cells: int, boundaries: str, p_high: float = 1.0e7, t_end: float = 1.0, max_steps: int = 1_000_000) -> dict:
    return {
        "grid": {"cells": [cells], "lower": [0.0], "upper": [1.0]},
        "materials": {"water": {"eos": "tait"}},
        "initial": [
            {"material": "water", "rho": 998.2, "velocity": [0.0], "p": 1.0e5},
            {"material": "water", "rho": 998.2, "velocity": [0.0], "p": p_high, "region": {"box": {"lower": [0.0], "upper": [0.5]}}},
        ],
        "boundaries": {"x": [boundaries, boundaries]},
        "run": {"t_end": t_end, "cfl": 0.4, "max_steps": max_steps},
    }


def test_periodic_run_conserves_mass(registry):
    scene = shockmix.load_scene(_scene(100, "periodic", max_steps=300), registry=registry)
    result = shockmix.Simulation(scene, registry).run()
    assert result.steps == 300
    d = result.diagnostics
    mass0 = d["initial"]["mass"]
    np.testing.assert_allclose(mass0, 998.2 * 1.0, rtol=1e-14)
    assert np.max(np.abs(d["mass"] - mass0)) <= 1e-12 * mass0
    assert np.max(np.abs(d["energy"] - d["initial"]["energy"])) <= 1e-10 * abs(d["initial"]["energy"])
    rho, p = result.fields["rho"], result.fields["p"]
    assert np.isfinite(rho).all() and (rho > 0.0).all()
    assert np.isfinite(p).all() and np.isfinite(result.fields["c"]).all()
    # a weak pulse: the density stays within the acoustic range around rho0
    assert 990.0 < rho.min() and rho.max() < 1005.0


def test_weak_shock_tube_matches_acoustics(registry):
    """1e7 | 1e5 Pa at rho0: the plateau has p* ~ (pL + pR)/2 and u* ~ dp/(2 rho0 c0), and
    the shock sits at x0 + c0 t (a weak shock moves at c0 (1 + (n+1)/4 dp/K0) = 1.005 c0)."""
    data = _scene(200, "transmissive", t_end=2.0e-4)
    data["numerics"] = {"artificial_viscosity": {}}
    scene = shockmix.load_scene(data, registry=registry)
    result = shockmix.Simulation(scene, registry).run()
    assert result.time == pytest.approx(2.0e-4, rel=1e-12)
    assert 100 <= result.steps <= 400
    rho, u, p = (result.fields[k] for k in ("rho", "u", "p"))
    assert np.isfinite(rho).all() and (rho > 0.0).all()
    x = result.centers[0]
    c0 = np.sqrt(2.2e9 / 998.2)
    plateau = np.abs(x - 0.5) < 0.1  # the waves have moved c0 t = 0.3 m each way
    np.testing.assert_allclose(p[plateau], 0.5 * (1.0e7 + 1.0e5), rtol=0.03)
    np.testing.assert_allclose(u[plateau], (1.0e7 - 1.0e5) / (2 * 998.2 * c0), rtol=0.01)
    assert p[x < 0.12].min() > 0.995e7 and p[x > 0.92].max() < 2.0e5  # undisturbed ahead of the waves
    front = x[np.argmax(p < 0.5 * (p[plateau].mean() + 1.0e5))]
    assert abs(front - (0.5 + c0 * 2.0e-4)) < 0.01


def test_scene_from_the_plugin(registry):
    scene = shockmix.load_scene("tait-water-shock-tube", ["run.t_end=2e-5"], registry=registry)
    assert scene.materials["water"].eos == "tait"
    result = shockmix.run(scene, registry=registry)
    assert result.time == pytest.approx(2e-5, rel=1e-12)
    assert np.isfinite(result.fields["p"]).all()


def test_tait_takes_part_in_mixed_cells(registry):
    """The third-party EOS beside a built-in one in mixed cells: a Tait-water column with an
    air bubble region mixed 50/50, periodic, 200 steps. The generated kernels dispatch to the
    plugin's kernels like to any built-in's: the closure converges in every mixed cell and
    mass, energy and each constituent's mass are conserved to round-off."""
    scene = {
        "grid": {"cells": [64], "lower": [0.0], "upper": [1.0]},
        "materials": {"water": {"eos": "tait"}, "air": {"eos": "ideal_gas", "gamma": 1.4}},
        "initial": [
            {"material": "water", "rho": 998.2, "p": 1e5},
            {"constituents": [{"material": "water", "alpha": 0.5, "rho": 998.5}, {"material": "air", "alpha": 0.5, "rho": 1.5}],
             "p": 2e5, "region": {"box": {"lower": [0.4], "upper": [0.6]}}},
        ],
        "boundaries": {"x": ["periodic", "periodic"]},
        "numerics": {"artificial_viscosity": {"a": 0.9, "b": 0.5}},
        "run": {"t_end": 1.0, "max_steps": 200},
    }
    sim = shockmix.Simulation(shockmix.load_scene(scene, registry=registry), registry)
    assert [type(e).__name__ for e in sim.mixture.eos][0] == "TaitEOS"
    result = sim.run()
    d = result.diagnostics
    c = d["closure"]
    mass_drift = abs(d["mass"][-1] - d["initial"]["mass"]) / d["initial"]["mass"]
    energy_drift = abs(d["energy"][-1] - d["initial"]["energy"]) / abs(d["initial"]["energy"])
    constituents = np.abs(d["constituent_mass"][-1] - d["initial"]["constituent_mass"]).max() / d["initial"]["mass"]
    print(f"\ntait + air: {result.steps} steps, mixed cells {c['mixed_cells'].min()}-{c['mixed_cells'].max()}, worst mismatch {c['mismatch'].max():.1e}, "
          f"mass drift {mass_drift:.1e}, energy drift {energy_drift:.1e}, constituents {constituents:.1e}")
    assert result.steps == 200 and c["mixed_cells"].min() >= 12
    assert c["unconverged"].sum() == 0 and c["failed"].sum() == 0 and c["mismatch"].max() <= 1e-8
    assert mass_drift <= 1e-13 and energy_drift <= 1e-12 and constituents <= 1e-13
