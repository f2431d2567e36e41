"""Graphite and diamond EOS and the graphite -> diamond phase diagram against the
reference data (numbers printed with ``pytest -s``).

Reference values below are copied from shockmix's reference material table with their
sources: Berman-Simon line P[kbar] = 7.1 + 0.027 T[K] (Bundy 1961); Kennedy & Kennedy
(1976) P[kbar] = 19.4 + T[degC]/40; Holland & Powell (2011) ds62 dH = 1890 J/mol,
dS = -3.40 J/(mol K), dV = -1.88 cm^3/mol, cp polynomials; porous graphite Hugoniot
Us = 790 + 1.30 up (m/s) from rho00 = 1000 kg/m^3 (Marsh, LASL Shock Hugoniot Data).
"""

import math

import numpy as np
import pytest
from numba import njit

import shockmix
from shockmix.plugins.eos import carbon
from shockmix.plugins.phase import graphite_diamond as gd
from shockmix.registry import builtin_registry

M = carbon.MOLAR_MASS
T0, P0 = 298.15, 1e5


@pytest.fixture(scope="module")
def graphite():
    return shockmix.make_eos({"eos": "graphite"})


@pytest.fixture(scope="module")
def diamond():
    return shockmix.make_eos({"eos": "diamond"})


def diagram(**keys):
    registry = builtin_registry()
    spec = registry["phase_diagram"]["graphite_diamond"]
    return spec.build(spec.config_model.model_validate({"type": "graphite_diamond", **keys}))


def bisect(f, lo, hi, n=80):
    f_lo = f(lo)
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        if (f(mid) > 0) == (f_lo > 0):
            lo, f_lo = mid, f(mid)
        else:
            hi = mid
    return 0.5 * (lo + hi)


def eos_line(graphite, diamond, T):
    """Pressure where the two EOS' Gibbs energies (formation offsets included) cross."""
    return bisect(lambda p: float(diamond.gibbs(p, T) - graphite.gibbs(p, T)), 5e8, 2e10)


# ------------------------------------------------------------------ the lines
def test_berman_simon_line_reproduces_the_formula():
    dg = diagram()
    T = np.array([0.0, 298.0, 298.15, 1000.0, 2500.0, 4000.0])
    formula = (7.1 + 0.027 * T) * 1e8  # kbar -> Pa
    got = dg.equilibrium_pressure(T)
    print(f"\nBerman-Simon: p(298 K) = {got[1] / 1e9:.6f} GPa (formula {formula[1] / 1e9:.6f}); slope {(got[3] - got[2]) / (1000 - 298.15) / 1e6:.6f} MPa/K")
    np.testing.assert_allclose(got, formula, rtol=1e-15, atol=0)
    assert got[1] == pytest.approx(1.5146e9, rel=1e-12)
    assert (got[3] - got[2]) / (1000.0 - 298.15) == pytest.approx(2.7e6, rel=1e-12)
    assert dg.equilibrium_temperature(got[3]) == pytest.approx(1000.0, rel=1e-14)


def test_kennedy_line_takes_celsius():
    dg = diagram(boundary="kennedy")
    T_C = np.array([0.0, 25.0, 726.85, 2000.0])
    formula = (19.4 + T_C / 40.0) * 1e8
    got = dg.equilibrium_pressure(T_C + 273.15)
    print(f"\nKennedy: p(25 degC) = {got[1] / 1e9:.6f} GPa (formula {formula[1] / 1e9:.6f}); p(0 K) = {dg.params[0] / 1e9:.6f} GPa")
    np.testing.assert_allclose(got, formula, rtol=1e-14, atol=0)
    assert dg.params[0] == pytest.approx(1.257125e9, rel=1e-14) and dg.params[1] == 2.5e6


# ------------------------------------------------------------------ EOS vs the data
def test_ambient_densities_and_heat_capacities(graphite, diamond):
    rows = []
    for eos, lo, hi, cp_ref in ((graphite, 2200.0, 2270.0, 683.3), (diamond, 3505.0, 3520.0, 504.6)):
        rho, e = eos.state_from_pT(P0, T0)
        cp = float(eos.heat_capacity_p(rho, e))
        rows.append((eos.name, float(rho), cp, cp_ref, float(eos.sound_speed(rho, e)), float(eos.temperature(rho, e))))
        assert lo <= rho <= hi
        assert cp == pytest.approx(cp_ref, rel=1e-4)
        assert float(eos.temperature(rho, e)) == pytest.approx(T0, rel=1e-12)
    print("\n" + "\n".join(f"{n}: rho = {r:.2f} kg/m^3, cp = {cp:.2f} (ds62 {ref}) J/(kg K), c = {c:.0f} m/s, T = {t:.4f} K" for n, r, cp, ref, c, t in rows))


@pytest.mark.parametrize("T", [500.0, 1000.0, 1500.0])
def test_heat_capacity_against_ds62_polynomial(graphite, diamond, T):
    """Einstein cp against ds62's cp = a + b T + c / T^2 + d / sqrt(T) at 1 bar."""
    coeffs = {"graphite": (34.3, 0.0, -240700.0, -403.8), "diamond": (40.0, 0.0, -28500.0, -580.5)}
    out = []
    for eos in (graphite, diamond):
        a, b, c, d = coeffs[eos.name]
        ref = (a + b * T + c / T**2 + d / math.sqrt(T)) / M
        rho, e = eos.state_from_pT(P0, T)
        cp = float(eos.heat_capacity_p(rho, e))
        out.append(f"{eos.name} {cp:.0f} vs {ref:.0f} ({cp / ref - 1:+.1%})")
        assert abs(cp / ref - 1) < 0.09
    print(f"\ncp at {T:.0f} K, 1 bar: " + "; ".join(out))


def test_formation_offsets_give_the_latent_heat(graphite, diamond):
    dH = float(diamond.enthalpy(P0, T0) - graphite.enthalpy(P0, T0)) * M
    dG = float(diamond.gibbs(P0, T0) - graphite.gibbs(P0, T0)) * M
    dV = float(1 / diamond.state_from_pT(P0, T0)[0] - 1 / graphite.state_from_pT(P0, T0)[0]) * M
    print(f"\nat 298.15 K, 1 bar: dH = {dH:.6f} J/mol, dG = {dG:.4f} J/mol, dV = {dV * 1e6:.4f} cm^3/mol")
    assert dH == pytest.approx(1890.0, rel=1e-12)
    assert dG == pytest.approx(1890.0 + 298.15 * 3.40, rel=1e-9)  # dG = dH - T dS = 2903.71
    assert dV == pytest.approx(-1.88e-6, rel=0.01)


def test_gibbs_energies_cross_near_the_line_at_298K(graphite, diamond):
    p_eos = eos_line(graphite, diamond, T0)
    bs, ken = diagram().equilibrium_pressure(T0), diagram(boundary="kennedy").equilibrium_pressure(T0)
    print(f"\nG_D = G_G at 298.15 K: p = {p_eos / 1e9:.4f} GPa; Berman-Simon {bs / 1e9:.4f} ({(p_eos - bs) / 1e9:+.4f}); Kennedy {ken / 1e9:.4f} ({(p_eos - ken) / 1e9:+.4f})")
    assert abs(p_eos - bs) < 0.2e9
    assert abs(p_eos - ken) < 0.4e9


def test_eos_line_at_high_temperature(graphite, diamond):
    """The EOS pair's own boundary, against the two lines (reported; within 20 % of Berman-Simon to 2000 K)."""
    dg = diagram()
    rows = []
    for T in (1000.0, 1500.0, 2000.0):
        p = eos_line(graphite, diamond, T)
        bs = float(dg.equilibrium_pressure(T))
        rows.append(f"{T:.0f} K: EOS {p / 1e9:.2f} GPa, Berman-Simon {bs / 1e9:.2f} ({p / bs - 1:+.1%})")
        assert abs(p / bs - 1) < 0.20
    print("\n" + "; ".join(rows))


def test_graphite_hugoniot_against_porous_lasl(graphite):
    """Porous graphite (rho00 = 1000 kg/m^3): Us at given p against Us = 790 + 1.30 up."""
    e_init = float(graphite.state_from_pT(P0, T0)[1])
    rho = np.linspace(2800.0, 3400.0, 601)
    p, e, up, us = graphite.hugoniot(rho, rho_init=1000.0, e_init=e_init, p_init=0.0)
    rows = []
    for target in (20e9, 25e9, 30e9):
        i = np.argmin(abs(p - target))
        u_fit = (-790.0 + math.sqrt(790.0**2 + 4 * 1.30 * target / 1000.0)) / (2 * 1.30)  # p = rho00 (790 + 1.3 up) up
        us_fit = 790.0 + 1.30 * u_fit
        us_model = float(np.interp(target, p, us))
        rows.append(f"{target / 1e9:.0f} GPa: Us {us_model:.0f} vs {us_fit:.0f} m/s ({us_model / us_fit - 1:+.1%}), rho {np.interp(target, p, rho):.0f}, T {float(graphite.temperature(rho[i], e[i])):.0f} K")
        assert abs(us_model / us_fit - 1) < 0.05
    print("\nporous graphite Hugoniot: " + "; ".join(rows))


def test_graphite_hugoniot_crystal(graphite):
    """Crystal graphite from ambient: reported against the reference table's linear stand-in
    Us = 3710 + 1.225 up, which is itself derived from K0, K' (not independent data)."""
    p, e, up, us = graphite.hugoniot(np.linspace(3000.0, 3600.0, 601))
    rows = []
    for target in (20e9, 25e9, 30e9):
        u = float(np.interp(target, p, up))
        rows.append(f"{target / 1e9:.0f} GPa: up {u:.0f}, Us {float(np.interp(target, p, us)):.0f} vs stand-in {3710 + 1.225 * u:.0f} m/s, T {float(np.interp(target, p, graphite.temperature(np.linspace(3000.0, 3600.0, 601), e))):.0f} K")
        assert abs(float(np.interp(target, p, us)) / (3710 + 1.225 * u) - 1) < 0.05
    print("\ncrystal graphite Hugoniot: " + "; ".join(rows))


def test_diamond_hugoniot_against_lasl_compact(diamond):
    """Compact diamond (rho00 = 3191 kg/m^3, Us = 7810 + 1.43 up, Marsh LASL via the
    reference table): Us at given p, within 6 %."""
    e_init = float(diamond.state_from_pT(P0, T0)[1])
    rho = np.linspace(3600.0, 5200.0, 801)
    p, e, up, us = diamond.hugoniot(rho, rho_init=3191.0, e_init=e_init, p_init=0.0)
    rows = []
    for target in (50e9, 100e9, 200e9):
        u_fit = (-7810.0 + math.sqrt(7810.0**2 + 4 * 1.43 * target / 3191.0)) / (2 * 1.43)
        us_fit, us_model = 7810.0 + 1.43 * u_fit, float(np.interp(target, p, us))
        rows.append(f"{target / 1e9:.0f} GPa: Us {us_model:.0f} vs {us_fit:.0f} m/s ({us_model / us_fit - 1:+.1%})")
        assert abs(us_model / us_fit - 1) < 0.06
    print("\ncompact diamond Hugoniot: " + "; ".join(rows))


def test_admissible_states_have_real_sound_speed(graphite, diamond):
    """Every state in the declared bounds above the cold energy: c^2 > 0, T > 0, n_bad = 0."""
    for eos in (graphite, diamond):
        rho, e = np.meshgrid(np.linspace(*eos.bounds.rho, 200), np.linspace(*eos.bounds.e, 200))
        ok = eos.admissible(rho, e)
        r, s = np.ascontiguousarray(rho[ok]), np.ascontiguousarray(e[ok])
        p, c = np.empty_like(r), np.empty_like(r)
        assert eos.update_state(r, s, p, c) == 0 and np.all(c > 0) and np.all(eos.temperature(r, s) > 0)
        print(f"\n{eos.name}: bounds rho {eos.bounds.rho[0]:.0f}-{eos.bounds.rho[1]:.0f} kg/m^3, e {eos.bounds.e[0]:.4g}-{eos.bounds.e[1]:.4g} J/kg; "
              f"{ok.mean():.0%} of the rectangle above the cold energy; min c {c.min():.0f} m/s")


@pytest.mark.parametrize("T", [4000.0, 6000.0, 8000.0, 10000.0])
def test_hot_diamond_released_at_fixed_energy_reaches_zero_pressure(diamond, T):
    """A hot diamond expanded at fixed energy (the void opening of spalled copper relaxes it so)
    loses pressure monotonically, with c^2 > 0, and crosses p = 0 once above 0.8 rho0. With the
    Al'tshuler Gamma extrapolated into expansion (x^10) the pressure rose again below ~0.85 rho0
    at 6000 K (c^2 < 0) and stayed above 15 GPa at 8000 K: no zero-pressure state."""
    rho0 = diamond.params[0]
    e0 = float(diamond.energy_rT(rho0, T))
    rho = np.linspace(rho0, 0.75 * rho0, 400)
    e = np.full_like(rho, e0)
    p, c2 = diamond.pressure(rho, e), diamond.sound_speed(rho, e) ** 2
    assert np.all(np.diff(p) < 0.0) and np.all(c2 > 0.0)
    crossings = np.flatnonzero(np.diff(np.sign(p)) != 0)
    assert crossings.size == 1 and rho[crossings[0]] > 0.8 * rho0
    print(f"\ndiamond at {T:.0f} K (e = {e0:.4g} J/kg) released at fixed energy: p = 0 at {rho[crossings[0]] / rho0:.3f} rho0, "
          f"T there {float(diamond.temperature(rho[crossings[0]], e0)):.0f} K; p at 0.75 rho0 {p[-1] / 1e9:.1f} GPa")


def test_gruneisen_is_continuous_at_the_reference_density(diamond):
    """p, Gamma and T agree on both sides of rho0 (the Al'tshuler branch above, Gamma rho = const below)."""
    rho0 = diamond.params[0]
    rho = np.array([rho0 * (1.0 + 1e-12), rho0 * (1.0 - 1e-12)])
    for e in (2e6, 1.2e7):
        ee = np.full(2, e)
        for f in (diamond.pressure, diamond.gruneisen, diamond.temperature):
            a, b = f(rho, ee)
            assert abs(a - b) <= 1e-9 * abs(a)


def test_pT_inverse_outside_the_bounds_is_nan(graphite):
    rho, e = graphite.state_from_pT([1e5, 1e12], [300.0, 300.0])
    assert np.isfinite(rho[0]) and np.isnan(rho[1]) and np.isnan(e[1])


# ------------------------------------------------------------------ the diagram
def test_config_keys():
    spec = builtin_registry()["phase_diagram"]["graphite_diamond"]
    cfg = spec.config_model.model_validate({"type": "graphite_diamond", "from": "graphite", "to": "diamond"})
    assert cfg.from_ == "graphite" and cfg.boundary == "berman_simon" and cfg.overpressure == 0.0 and cfg.rate is None
    assert cfg.model_dump(by_alias=True)["from"] == "graphite"
    for bad in ({"boundary": "bundy"}, {"rate": 0.0}, {"overpressure": -1.0}, {"form": "graphite"}):
        with pytest.raises(ValueError):
            spec.config_model.model_validate({"type": "graphite_diamond", **bad})


def test_beyond_honours_the_overpressure():
    op = 16.5e9
    dg = diagram(overpressure=op)
    T = np.array([300.0, 1000.0, 2000.0])
    line = dg.equilibrium_pressure(T)
    assert not dg.beyond(line + op, T).any() and dg.beyond(line + op * (1 + 1e-12), T).all()
    assert not dg.beyond(line + 0.5 * op, T).any()
    assert diagram().beyond(line * (1 + 1e-12), T).all()
    x = dg.transform_step(line + 0.5 * op, T, np.full(3, 0.25), 1.0)
    np.testing.assert_array_equal(x, 0.25)  # frozen below the onset: no back-transformation
    print(f"\nonset with overpressure {op / 1e9} GPa: {', '.join(f'{t:.0f} K -> {(l + op) / 1e9:.4f} GPa' for t, l in zip(T, line))}")


def test_rate_kinetics_integrate_exactly():
    rate, dt, n = 3.0e6, 1.0e-8, 200
    dg = diagram(rate=rate)
    x = np.zeros(1)
    for _ in range(n):
        x = dg.transform_step(20e9, 800.0, x, dt)
    exact = 1 - math.exp(-rate * n * dt)
    one_step = dg.transform_step(20e9, 800.0, 0.0, n * dt)
    print(f"\nx after {n} steps of {dt} s at rate {rate}/s: {x[0]:.15f}, exact {exact:.15f}, one step {float(one_step):.15f}")
    assert abs(x[0] - exact) <= 1e-14 and abs(one_step - exact) <= 1e-15
    assert diagram().transform_step(20e9, 800.0, 0.3, 1e-12) == 1.0  # no rate: instantaneous


@pytest.mark.parametrize("p, T", [(20e9, 1500.0), (30e9, 800.0), (5e9, 1000.0)])
def test_transforming_one_kilogram_conserves_energy(graphite, diamond, p, T):
    dg = diagram()
    rho, e = graphite.state_from_pT(p, T)
    c = dg.conversion(1.0, rho, e)
    h_from, h_to = c.e_from + c.p / c.rho_from, c.e_to + c.p / c.rho_to
    print(
        f"\n1 kg at {p / 1e9:.0f} GPa, {T:.0f} K: rho {float(c.rho_from):.1f} -> {float(c.rho_to):.1f} kg/m^3 "
        f"(dV/V {float(c.volume_to / c.volume_from - 1):+.2%}), T -> {float(c.T_to):.0f} K, W = {float(c.work):.1f} J, "
        f"m de - W = {float(c.energy_residual):.2e} J, latent heat {float(c.latent_heat):.0f} J/kg, h_to - h_from = {float(h_to - h_from):.1e} J/kg"
    )
    assert abs(c.energy_residual) <= 1e-14 * abs(c.work)
    assert abs(h_to - h_from) <= 1e-14 * abs(h_from)
    assert float(diamond.pressure(c.rho_to, c.e_to)) == pytest.approx(p, rel=1e-12)
    # the temperature change is the latent heat: h_D(p, T_to) = h_G(p, T) = h_D(p, T) - L
    assert float(diamond.enthalpy(p, c.T_to)) == pytest.approx(float(diamond.enthalpy(p, T) - c.latent_heat), rel=1e-10)
    assert c.volume_to < c.volume_from and c.T_to > T


def test_kernels_run_inside_an_averaging_kernel():
    """The interface as an averaging stage would use it: per inclusion, T from the parent
    EOS, then the kinetic step, then conversion of the newly transformed mass."""
    dg = diagram(overpressure=15e9, rate=1e7)

    @njit
    def advance(rho, e, x, dt, temperature, step, convert, prm, prm_from, prm_to, rho_new, e_new, x_new):
        for i in range(rho.size):
            T = temperature(rho[i], e[i], prm_from)
            p = carbon.pressure_point(rho[i], e[i], prm_from)
            x_new[i] = step(p, T, x[i], dt, prm)
            rho_new[i], e_new[i] = convert(rho[i], e[i], prm_from, prm_to)

    g = dg.eos_from
    rho, e = g.state_from_pT(np.array([10e9, 25e9]), np.array([600.0, 700.0]))
    x, out = np.zeros(2), [np.empty(2) for _ in range(3)]
    advance(rho, e, x, 1e-7, g.temperature_point, dg.transform_step_point, dg.transform_point, dg.params, dg.params_from, dg.params_to, *out)
    rho_ref, e_ref = dg.transform(1.0, rho, e)
    assert out[2][0] == 0.0 and out[2][1] == pytest.approx(1 - math.exp(-1.0), rel=1e-14)
    np.testing.assert_array_equal(out[0], rho_ref)
    np.testing.assert_array_equal(out[1], e_ref)


def test_registry_lists_the_components():
    registry = builtin_registry()
    assert {"graphite", "diamond"} <= set(registry.eos) and "graphite_diamond" in registry["phase_diagram"]
