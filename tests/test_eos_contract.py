"""The EOS contract, for every registered EOS with a representative parameter set."""

import numpy as np
import pytest

import shockmix

CONFIGS = {
    "ideal_gas": ({"eos": "ideal_gas", "gamma": 1.4, "cv": 717.6}, (0.1, 10.0), (1e4, 1e6)),
    "stiffened_gas": ({"eos": "stiffened_gas", "gamma": 4.4, "p_inf": 6e8, "cv": 1816.0}, (900.0, 1200.0), (7e5, 3e6)),
    # copper (Steinberg 1996): mu -0.10..0.23, p -3.9..69 GPa, T 920-4200 K
    "mie_gruneisen": ({"eos": "mie_gruneisen", "preset": "copper"}, (8000.0, 11000.0), (6e5, 1.5e6)),
    "mie_gruneisen:rho_constant": ({"eos": "mie_gruneisen", "preset": "copper", "gamma_form": "rho_constant"}, (8000.0, 11000.0), (6e5, 1.5e6)),
    # TNT products (Dobratz & Crawford 1985): V 0.8-1.6, p 1.9-17 GPa; cv = 1000 J/(kg K) only to define T here
    "jwl": ({"eos": "jwl", "preset": "tnt", "cv": 1000.0}, (1000.0, 2000.0), (3e6, 8e6)),
    "graphite": ({"eos": "graphite"}, (2300.0, 3200.0), (1e6, 5e6)),  # T 314-2972 K, p 1.2-23.5 GPa
    "diamond": ({"eos": "diamond"}, (3550.0, 4500.0), (5e6, 9e6)),  # T 742-4904 K, p 18-185 GPa
    # in expansion, where Gamma rho = Gamma0 rho0: 0.91-0.99 rho0, T 430-6600 K, p -36...+20 GPa
    "diamond:expanded": ({"eos": "diamond"}, (3200.0, 3480.0), (1e6, 1.2e7)),
    # CoolProp water table: compressed liquid (T 299-380 K, p 9.9-433 MPa) and superheated steam (T 510-807 K, p 0.13-1.7 MPa)
    "coolprop": ({"eos": "coolprop", "fluid": "Water"}, (1000.0, 1100.0), (1e5, 4e5)),
    "coolprop:steam": ({"eos": "coolprop", "fluid": "Water"}, (0.5, 5.0), (2.7e6, 3.2e6)),
    "peng_robinson": ({"eos": "peng_robinson", "chemical": "methane"}, (1.0, 100.0), (5e4, 3e5)),  # supercritical: T 332-481 K, p 0.29-24 MPa
    # porous copper, fully compacted here (p > ps: the solid's states; the crush branch in tests/test_porosity.py)
    "p_alpha": ({"eos": "p_alpha", "solid": {"eos": "mie_gruneisen", "preset": "copper"}, "alpha0": 1.3, "pe": 1e8, "ps": 2e9}, (9500.0, 11000.0), (6e5, 1.5e6)),
}


def states(rho_range, e_range, n=64):
    rng = np.random.default_rng(7)
    return rng.uniform(*rho_range, n), rng.uniform(*e_range, n)


def test_every_registered_eos_is_covered():
    assert set(shockmix.default_registry().eos) <= set(CONFIGS)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_energy_pressure_round_trip(name):
    config, rho_range, e_range = CONFIGS[name]
    eos = shockmix.make_eos(config)
    rho, e = states(rho_range, e_range)
    p = eos.pressure(rho, e)
    assert np.max(np.abs(eos.internal_energy(rho, p) - e) / np.abs(e)) <= 1e-12


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_sound_speed_is_the_isentropic_derivative(name):
    """c^2 = dp/drho|_e + (p / rho^2) dp/de|_rho, by central differences."""
    config, rho_range, e_range = CONFIGS[name]
    eos = shockmix.make_eos(config)
    rho, e = states(rho_range, e_range)
    h_rho, h_e = 1e-6 * rho, 1e-6 * e
    dp_drho = (eos.pressure(rho + h_rho, e) - eos.pressure(rho - h_rho, e)) / (2 * h_rho)
    dp_de = (eos.pressure(rho, e + h_e) - eos.pressure(rho, e - h_e)) / (2 * h_e)
    c2 = dp_drho + eos.pressure(rho, e) / rho**2 * dp_de
    assert np.max(np.abs(eos.sound_speed(rho, e) ** 2 / c2 - 1.0)) <= 1e-6


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_positive_and_finite_inside_bounds(name):
    config, rho_range, e_range = CONFIGS[name]
    eos = shockmix.make_eos(config)
    rho, e = states(rho_range, e_range)
    assert np.all(eos.sound_speed(rho, e) > 0) and np.all(eos.temperature(rho, e) > 0)
    p, c = np.empty_like(rho), np.empty_like(rho)
    assert eos.update_state(rho, e, p, c) == 0
    np.testing.assert_array_equal(p, eos.pressure(rho, e))


def test_inadmissible_states_are_counted_not_hidden():
    eos = shockmix.make_eos({"eos": "ideal_gas", "gamma": 1.4})
    rho, e = np.array([1.0, 1.0, -1.0]), np.array([1.0, -1.0, 1.0])
    p, c = np.empty(3), np.empty(3)
    assert eos.update_state(rho, e, p, c) == 2
    assert np.isnan(c[1:]).all() and p[1] < 0  # the pressure is reported as it is, never abs()


def test_stiffened_gas_values():
    """Water at rho = 1000 kg/m^3, p = 1e5 Pa (gamma 4.4, p_inf 6e8): c = sqrt(gamma (p + p_inf) / rho)."""
    eos = shockmix.make_eos({"eos": "stiffened_gas", "gamma": 4.4, "p_inf": 6e8})
    e = eos.internal_energy(1000.0, 1e5)
    assert np.isclose(eos.sound_speed(1000.0, e), np.sqrt(4.4 * (1e5 + 6e8) / 1000.0), rtol=1e-14)
    assert np.isnan(eos.temperature(1000.0, e))  # no cv given: T is not defined


def test_make_eos_errors_name_the_key():
    with pytest.raises(shockmix.SceneError) as info:
        shockmix.make_eos({"eos": "stiffened_gas", "gamma": 4.4})
    assert info.value.key == "p_inf"


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_gruneisen_is_the_energy_derivative(name):
    config, rho_range, e_range = CONFIGS[name]
    eos = shockmix.make_eos(config)
    rho, e = states(rho_range, e_range)
    h = 1e-6 * e
    fd = (eos.pressure(rho, e + h) - eos.pressure(rho, e - h)) / (2 * h * rho)
    assert np.max(np.abs(eos.gruneisen(rho, e) / fd - 1.0)) <= 1e-7


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_pressure_temperature_inverse(name):
    config, rho_range, e_range = CONFIGS[name]
    eos = shockmix.make_eos(config)
    rho, e = states(rho_range, e_range)
    rho2, e2 = eos.state_from_pT(eos.pressure(rho, e), eos.temperature(rho, e))
    assert np.max(np.abs(rho2 / rho - 1)) <= 1e-10 and np.max(np.abs(e2 / e - 1)) <= 1e-10


@pytest.mark.parametrize("name", sorted(n for n in CONFIGS if type(shockmix.make_eos(CONFIGS[n][0])).state_point is not None))
def test_fused_state_equals_the_three_kernels(name):
    """An EOS's optional ``state_point`` (p, c^2, Gamma at once, which the mixture kernels call)
    is bit for bit its pressure, c^2 and Grueneisen kernels."""
    config, rho_range, e_range = CONFIGS[name]
    eos = shockmix.make_eos(config)
    cls = type(eos)
    rho, e = states(rho_range, e_range)
    fused = np.array([cls.state_point(r, x, eos.params) for r, x in zip(rho, e)])
    separate = np.column_stack([eos._map(kernel, rho, e) for kernel in (cls.pressure_point, cls.sound_speed2_point, cls.gruneisen_point)])
    assert np.array_equal(fused, separate)
