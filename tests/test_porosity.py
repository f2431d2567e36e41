"""The P-alpha porous EOS (``p_alpha``, Herrmann 1969) and the engine's history of inclusion
particles: the solid at alpha = 1, the crush curve on the porous Hugoniot of a stiffened gas
(closed form), irreversibility over a load-unload cycle, conservation in a mixed scene."""

import numpy as np
import pytest

import shockmix
from shockmix import SceneError

#: water-like stiffened gas (Saurel & Abgrall 1999) as the matrix
SG = {"eos": "stiffened_gas", "gamma": 4.4, "p_inf": 6e8, "cv": 1816.0}
GAMMA, P_INF = 4.4, 6e8
POROUS_SG = {"eos": "p_alpha", "solid": SG, "alpha0": 1.3, "pe": 1e8, "ps": 2e9}
COPPER = {"eos": "mie_gruneisen", "preset": "copper"}


def crush(p, alpha0=1.3, pe=1e8, ps=2e9):
    return np.where(p >= ps, 1.0, np.where(p <= pe, alpha0, 1.0 + (alpha0 - 1.0) * ((ps - p) / (ps - pe)) ** 2))


@pytest.mark.parametrize("solid", [SG, COPPER])
def test_the_solid_at_alpha_one_bit_for_bit(solid):
    """History 1 (fully dense): every kernel is the solid's, bit for bit."""
    dense = shockmix.make_eos({"eos": "p_alpha", "solid": solid, "alpha0": 1.3, "pe": 1e8, "ps": 2e9}).with_history(1.0)
    ref = shockmix.make_eos(solid)
    rng = np.random.default_rng(3)
    rho = rng.uniform(0.95, 1.2, 32) * (1000.0 if solid is SG else 8930.0)
    e = rng.uniform(7e5, 2e6, 32)  # admissible (c^2 > 0) for both
    for method in ("pressure", "sound_speed", "temperature", "gruneisen"):
        assert np.array_equal(getattr(dense, method)(rho, e), getattr(ref, method)(rho, e)), method
    p = ref.pressure(rho, e)
    assert np.array_equal(dense.internal_energy(rho, p), ref.internal_energy(rho, p))


def test_porous_hugoniot_of_a_stiffened_gas_on_the_crush_curve():
    """From (rho00 = rho_s0 / alpha0, e0, p0): e - e0 = (p + p0)(1/rho00 - 1/rho) / 2 with
    v = alpha_c(p) v_s and alpha p = (gamma - 1)(e - q)/v_s - gamma p_inf, solved for v_s in
    closed form, at pressures across the crush curve and beyond ps: the EOS (history alpha0,
    the unshocked compact) returns p and alpha_c(p)."""
    eos = shockmix.make_eos(POROUS_SG)
    rho_s0, p0 = 1000.0, 1e5
    rho00 = rho_s0 / 1.3
    e0 = float(eos.internal_energy(rho00, p0))
    assert float(eos.distension(rho00, e0)) == 1.3
    p = np.array([2e8, 5e8, 1e9, 1.5e9, 1.9e9, 3e9, 1e10])
    a = crush(p)
    v_s = (0.5 * (p + p0) / rho00 + e0) / ((a * p + GAMMA * P_INF) / (GAMMA - 1.0) + 0.5 * (p + p0) * a)
    rho, e = 1.0 / (a * v_s), e0 + 0.5 * (p + p0) * (1.0 / rho00 - a * v_s)
    np.testing.assert_allclose(eos.pressure(rho, e), p, rtol=1e-12)
    np.testing.assert_allclose(eos.distension(rho, e), a, rtol=0, atol=1e-13)
    # the pores' p dV heats the matrix: hotter than the solid's Hugoniot at the same pressure
    solid = shockmix.make_eos(SG)
    es0 = float(solid.internal_energy(rho_s0, p0))
    v_h = (0.5 * (p + p0) / rho_s0 + es0) / ((p + GAMMA * P_INF) / (GAMMA - 1.0) + 0.5 * (p + p0))
    T_solid = solid.temperature(1.0 / v_h, es0 + 0.5 * (p + p0) * (1.0 / rho_s0 - v_h))
    excess = eos.temperature(rho, e) - T_solid
    assert np.all(excess > 0.0) and np.all(np.diff(excess) > 0.0) and excess[-1] > 200.0


def test_compaction_is_irreversible_over_a_load_unload_cycle():
    """Along a load to 1.2 GPa (inside the crush range) and back to the initial density, the
    history h <- min(h, alpha) never rises; on unloading the compact keeps the distension of
    the peak (a reversible alpha_c(p) would re-expand it to alpha0)."""
    eos = shockmix.make_eos(POROUS_SG)
    rho00 = 1000.0 / 1.3
    e = float(eos.internal_energy(rho00, 1e5))  # at rest at 1 bar; the path runs at this e
    rho_path = np.concatenate([np.linspace(rho00, 1.35 * rho00, 40), np.linspace(1.35 * rho00, rho00, 40)])
    h, hs, ps = 1.3, [], []
    for r in rho_path:
        alpha = float(eos.distension(r, e, history=h))
        assert alpha <= h
        h = alpha
        hs.append(h)
        ps.append(float(eos.with_history(h).pressure(r, e)))
    hs, ps = np.array(hs), np.array(ps)
    peak = int(np.argmax(ps))
    assert 1e8 < ps[peak] < 2e9 and 1.0 < hs[peak] < 1.25
    assert np.all(np.diff(hs) <= 0.0)
    assert np.max(np.abs(hs[peak:] - hs[peak])) <= 1e-13  # unloading: no compaction, no re-expansion
    np.testing.assert_allclose(hs[peak], crush(ps[peak]), atol=1e-12)
    assert float(eos.distension(rho_path[-1], e)) == 1.3  # what a reversible model would give back
    assert ps[-1] < 0.0 < ps[0]  # the compacted matrix at the initial bulk density: in tension


def porous_box(alpha0):
    """A high-pressure gas drives a copper slab holding porous graphite inclusions into a
    reflective wall: compaction behind the shock, release from the gas side (closed box)."""
    graphite = {"eos": "p_alpha", "solid": {"eos": "graphite"}, "alpha0": alpha0, "pe": 1e8, "ps": 2e9}
    return {
        "grid": {"cells": [60], "lower": [0.0], "upper": [0.012]},
        "materials": {"copper": COPPER, "gas": {"eos": "ideal_gas", "gamma": 3.0}, "graphite": graphite},
        "initial": [{"material": "copper", "rho": 8930.0, "p": 1e5}, {"material": "gas", "rho": 400.0, "p": 6e9, "region": {"box": {"lower": [0.0], "upper": [0.003]}}}],
        "inclusions": [{"material": "graphite", "volume_fraction": 0.1, "per_cell": 3, "rho": 2266.0 / alpha0, "region": {"box": {"lower": [0.004], "upper": [0.012]}}}],
        "boundaries": {"x": ["reflective", "reflective"]},
        "numerics": {"artificial_viscosity": {}},
        "run": {"t_end": 2.5e-6, "cfl": 0.4},
    }


def test_porous_inclusions_conserve_and_compact_irreversibly():
    sim = shockmix.Simulation(shockmix.load_scene(porous_box(1.2)))
    P = sim.inclusions.particles
    assert np.all(P.hist == 1.2)
    lowest = [P.hist.copy()]

    def observe(sim):
        h = sim.inclusions.particles.hist
        assert np.all(h <= lowest[0])  # per particle, never rises
        lowest[0] = h.copy()

    result = sim.run(observe)
    d, steps, lowest = result.diagnostics, result.steps, lowest[0]
    m0, e0 = d["initial"]["mass"], d["initial"]["energy"]
    mass = float(np.max(np.abs(d["mass"] / m0 - 1.0)))
    energy = float(np.max(np.abs(d["energy"] / e0 - 1.0)))
    compacted = float(np.mean(lowest < 1.2 - 1e-6))
    print(f"\nporous box, {steps} steps: drift mass {mass:.1e}, energy {energy:.1e}; compacted particles {compacted:.0%}, h {lowest.min():.4f}-{lowest.max():.4f}")
    assert mass <= 1e-12 and energy <= 1e-12
    assert compacted > 0.5 and lowest.min() == 1.0
    assert d["closure"]["failed"].sum() == 0


@pytest.mark.parametrize(
    "change, key, words",
    [
        ({"alpha0": 0.9}, "alpha0", ["greater than 1"]),
        ({"pe": 3e9}, "pe", ["must exceed"]),
        ({"solid": POROUS_SG}, "solid", ["porous"]),
    ],
)
def test_bad_porous_input_names_the_key(change, key, words):
    with pytest.raises(SceneError) as info:
        shockmix.make_eos(dict(POROUS_SG, **change))
    message = str(info.value)
    assert key in message and all(w in message for w in words), message


def test_a_history_eos_is_refused_for_a_carrier_material():
    scene = porous_box(1.2)
    scene["initial"][0] = {"material": "graphite", "rho": 2000.0, "p": 1e5}
    scene["inclusions"][0]["material"] = "copper"
    scene["inclusions"][0]["rho"] = 8930.0
    with pytest.raises(SceneError) as info:
        shockmix.Simulation(shockmix.load_scene(scene))
    assert "materials.graphite.eos" in str(info.value) and "carrier" in str(info.value)
