"""Converging shocks at the axis and the centre at the default numerics (docs/numerics.md,
"Converging shocks: the axis and the centre"): Noh's planar, cylindrical and spherical
implosions against the exact post-shock density 4^nu (gamma 5/3, u_r = -1, rho0 = 1,
p0 = 1e-6, shock speed 1/3), and a copper cylinder imploding on its axis."""

import numpy as np
import pytest

import shockmix
from shockmix.validation.stress import CONVERGING_SHOCK_NUMERICS, noh_band, noh_scene

#: geometry -> lowest relative density error at 100 cells, (from the 3rd cell off the centre,
#: from the centre cell), both up to 3 cells behind the exact shock; measured -0.040, -0.375
#: (planar: wall heating in the first 3 cells, no heat flux in Cartesian grids by default);
#: -0.147, -0.186; -0.237, -0.275 (docs/numerics.md)
NOH_100 = {"cartesian": (-0.045, -0.40), "cylindrical": (-0.16, -0.20), "spherical": (-0.25, -0.29)}


def lowest(sim, name):
    """Run ``sim`` to its end; the lowest value of field ``name`` over every cell and step."""
    low = [np.inf]
    sim.run(lambda s: low.__setitem__(0, min(low[0], float(np.nanmin(s.field(name))))))
    return low[0]


@pytest.mark.parametrize("geometry", sorted(NOH_100))
def test_noh_density_against_the_exact_solution(geometry):
    sim = shockmix.Simulation(shockmix.load_scene(noh_scene(geometry, cells=100)))
    e_min = lowest(sim, "e")
    _, band = noh_band(sim)
    _, every = noh_band(sim, centre=0)
    print(f"Noh {geometry}, 100 cells, {sim.n} steps: rho / 4^nu - 1 in [{band.min():+.3f}, {band.max():+.3f}] from the 3rd cell, "
          f"lowest {every.min():+.3f} from the centre; lowest e over the run {e_min:.3g}")
    lo_band, lo_every = NOH_100[geometry]
    assert lo_band <= band.min() and band.max() <= 0.01
    assert every.min() >= lo_every
    assert e_min > 0.0  # e > 0 is T > 0 for the ideal gas: no cell of any step below 0 K


@pytest.mark.parametrize("geometry", sorted(NOH_100))
def test_noh_within_5_percent_at_200_cells_with_the_converging_shock_numerics(geometry):
    """Order 2, heat flux h = 0.5, linear viscosity a = 0.05 (``CONVERGING_SHOCK_NUMERICS``):
    the acceptance band of issue 15, |rho / 4^nu - 1| <= 5 % from the 3rd cell to 3 cells behind
    the shock at 200 cells; measured [-0.014, +0.014], [-0.021, +0.019], [-0.044, -0.001]
    (planar, cylindrical, spherical), from the centre cell -0.014, -0.021, -0.059."""
    scene = noh_scene(geometry, cells=200) | {"numerics": CONVERGING_SHOCK_NUMERICS}
    sim = shockmix.Simulation(shockmix.load_scene(scene))
    e_min = lowest(sim, "e")
    _, band = noh_band(sim)
    _, every = noh_band(sim, centre=0)
    print(f"Noh {geometry}, 200 cells, order 2 + h 0.5 + a 0.05, {sim.n} steps: rho / 4^nu - 1 in [{band.min():+.3f}, {band.max():+.3f}] "
          f"from the 3rd cell, lowest {every.min():+.3f} from the centre; lowest e over the run {e_min:.3g}")
    assert np.abs(band).max() <= 0.05
    assert every.min() >= -0.07
    assert e_min > 0.0


def test_copper_cylinder_implosion_stays_above_0_kelvin():
    """A copper cylinder (r < 10 mm, 100 cells) moving inwards at 1 km/s: the converging shock
    reflects at the axis by 4 us; temperature from cv (Steinberg's 383 J/(kg K))."""
    scene = {
        "grid": {"geometry": "cylindrical", "cells": [100], "lower": [0.0], "upper": [0.01]},
        "materials": {"copper": {"eos": "mie_gruneisen", "preset": "copper"}},
        "initial": [{"material": "copper", "rho": 8930.0, "velocity": [-1000.0], "p": 1e5}],
        "boundaries": {"x": ["reflective", "transmissive"]},
        "run": {"t_end": 4e-6},
    }
    sim = shockmix.Simulation(shockmix.load_scene(scene))
    t_min = lowest(sim, "T")
    print(f"copper implosion at 1 km/s, 100 cells, {sim.n} steps: lowest T over the run {t_min:.1f} K")
    assert sim.t == 4e-6
    assert t_min > 200.0  # measured 240.6 K (the start, next to the axis); 298 K initially
