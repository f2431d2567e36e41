"""The flagship scene ``dupont-cylinder`` and the burn of one constituent of a
multi-material scene (figures printed with -s)."""

import numpy as np
import pytest

import shockmix
from shockmix.cli import DEFAULT_SCENE, main

TNT_UNREACTED = {"eos": "stiffened_gas", "gamma": 3.0, "p_inf": 3.1035743e9, "q": 1.4383979e6}


def burn_slab(boundary):
    """20 mm of TNT (unreacted -> JWL products) detonated at x = 0 against 20 mm of copper."""
    return {
        "grid": {"cells": [400], "lower": [0.0], "upper": [0.04]},
        "materials": {"copper": {"eos": "mie_gruneisen", "preset": "copper"}, "tnt": TNT_UNREACTED, "products": {"eos": "jwl", "preset": "tnt"}},
        "initial": [{"material": "copper", "rho": 8930.0, "p": 1e5}, {"material": "tnt", "rho": 1630.0, "p": 1e5, "region": {"box": {"lower": [0.0], "upper": [0.02]}}}],
        "sources": [{"type": "programmed_burn", "material": "tnt", "products": "products", "origin": [[0.0]]}],
        "boundaries": {"x": [boundary, boundary]},
        "numerics": {"artificial_viscosity": {}},
        "run": {"t_end": 3.2e-6, "cfl": 0.4},
    }


def test_burn_of_one_constituent_conserves_and_detonates():
    sim = shockmix.Simulation(shockmix.load_scene(burn_slab("reflective")))
    assert [s.name for s in sim.stages][-2:] == ["programmed_burn", "averaging"]
    x = sim.grid.centers[0]
    n = len(x)
    p_peak, t_products = np.zeros(n), np.full(n, np.nan)
    while sim.proceed:
        sim.step()
        if sim.t < 0.0195 / 6930.0:  # the detonation, before it reflects off the copper
            p_peak = np.maximum(p_peak, sim.field("p"))
        t_products[np.isnan(t_products) & (sim.field("Y/products") > 0.5)] = sim.t
    d = sim.result().diagnostics
    m0, e0 = d["initial"]["mass"], d["initial"]["energy"]
    drift = max(np.max(np.abs(d["mass"] / m0 - 1)), np.max(np.abs(d["energy"] / e0 - 1)))
    explosive = (x > 0.005) & (x < 0.019)
    front = np.polyfit(x[explosive], t_products[explosive], 1)[0]
    ratio = p_peak[explosive].max() / 2.1e10
    print(f"\nTNT slab burnt into products beside copper, N = 400: drift {drift:.1e}, front speed {1 / front:.1f} m/s (D 6930), peak p / P_CJ {ratio:.3f}")
    assert drift <= 1e-12
    assert abs(1.0 / front / 6930.0 - 1.0) <= 0.01
    assert 0.8 <= ratio <= 1.05
    assert d["constituent_mass"][-1, 1] <= 1e-9 * d["constituent_mass"][0, 1]  # all unreacted TNT burnt


def test_default_scene_is_the_flagship(capsys):
    assert DEFAULT_SCENE == "dupont-cylinder"
    assert main(["run", "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "inclusions -> boundary -> eos -> programmed_burn -> averaging -> phase_transition" in out


def flagship_figures(result):
    d = result.diagnostics
    names = list(d["materials"])
    mass = d["constituent_mass"]
    carbon = mass[:, names.index("graphite")] + mass[:, names.index("diamond")]
    yield_ = mass[-1, names.index("diamond")] / carbon[0]
    probes = d["probes"]
    return carbon, yield_, probes


def test_flagship_first_microsecond():
    scene = shockmix.load_scene("dupont-cylinder", ["run.t_end=1.0e-6", "output.times=[]"])
    result = shockmix.run(scene)
    carbon, yield_, probes = flagship_figures(result)
    assert abs(carbon[-1] / carbon[0] - 1.0) <= 1e-12
    assert set(result.diagnostics["inclusions"]) == {200 * 4}  # 200 core cells x 4
    assert yield_ == 0.0 and probes[:, :, 0].max() < 1e6  # the detonation has not reached the core yet


@pytest.mark.slow
def test_flagship_scene():
    result = shockmix.run(shockmix.load_scene("dupont-cylinder"))
    carbon, yield_, probes = flagship_figures(result)
    d = result.diagnostics
    t = d["time"]
    axis, mid = probes[:, 0, 0], probes[:, 1, 0]
    print(
        f"\ndupont-cylinder: {result.steps} steps, rejected {d['rejected']}; peak p axis {axis.max() / 1e9:.1f} GPa at {t[axis.argmax()] * 1e6:.2f} us, "
        f"mid-radius {mid.max() / 1e9:.1f} GPa at {t[mid.argmax()] * 1e6:.2f} us; peak T mid-radius {np.nanmax(probes[:, 1, 2]):.0f} K; "
        f"diamond yield {yield_:.4f}, first diamond at {t[np.argmax(d['converted'] > 0)] * 1e6:.2f} us; "
        f"axis T in [{probes[:, 0, 2].min():.1f}, {probes[:, 0, 2].max():.0f}] K"
    )
    assert result.time == 5e-6
    assert probes[:, 0, 2].min() > 0.0  # the axis cell at every step, focus included (measured >= 298.5 K)
    assert abs(carbon[-1] / carbon[0] - 1.0) <= 1e-12
    assert mid.max() > 30e9  # the converging shock passes mid-radius above the 30 GPa onset
    assert yield_ > 0.5
    assert d["closure"]["failed"].sum() == 0


@pytest.mark.slow
def test_graphitization_variant_runs_to_10_us():
    """``dupont-cylinder-graphitization`` to 10 us (its scene stops at 5 us): the spalled core
    on the axis holds voids that close around carbon with no zero-pressure state. With the
    closing solve started from an isostrain predictor the run stopped at 7.2 us (copper strained
    to -88 GPa, no equilibrium near it); graphitization on release takes back some diamond."""
    result = shockmix.run(shockmix.load_scene("dupont-cylinder-graphitization", ["run.t_end=1e-5", "output.times=[]"]))
    carbon, yield_, _ = flagship_figures(result)
    d = result.diagnostics
    print(f"\ndupont-cylinder-graphitization to 10 us: {result.steps} steps, yield {100 * yield_:.4f} %, voids opened {int(d['closure']['void_opened'].sum())}")
    assert result.time == 1e-5
    assert abs(carbon[-1] / carbon[0] - 1.0) <= 1e-12
    assert 0.99 < yield_ < 1.0
    assert d["closure"]["failed"].sum() == 0
