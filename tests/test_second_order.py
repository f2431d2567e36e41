"""The second-order variant (numerics.order: 2): accuracy, monotonicity, conservation."""

import numpy as np
import pytest

import shockmix
from conftest import riemann_l1, run_builtin
from test_conservation import closed_box, drift
from test_symmetry import sod_along


def periodic_wave(n, kind, order):
    """L1(rho) after one period of a smooth wave: density advected at u = 1, or a
    right-going linear acoustic wave of relative amplitude 1e-6 (gamma = 1.4)."""
    x = (np.arange(n) + 0.5) / n
    wave = np.sin(2 * np.pi * x)
    if kind == "advection":
        rho, u, p, period = 1 + 0.2 * wave, np.ones(n), np.ones(n), 1.0
    else:
        eps, c = 1e-6, np.sqrt(1.4)
        rho, u, p, period = 1 + eps * wave, c * eps * wave, 1 + 1.4 * eps * wave, 1 / c
    scene = shockmix.load_scene(
        {
            "grid": {"cells": [n], "lower": [0.0], "upper": [1.0]},
            "materials": {"gas": {"eos": "ideal_gas", "gamma": 1.4}},
            "initial": [{"material": "gas", "rho": 1.0, "p": 1.0}],
            "boundaries": {"x": ["periodic", "periodic"]},
            "numerics": {"order": order},
            "run": {"t_end": period},
        }
    )
    sim = shockmix.Simulation(scene)
    e = p / (0.4 * rho)
    sim.restore(rho.reshape(-1, 1, 1), u.reshape(1, -1, 1, 1), (e + 0.5 * u * u).reshape(-1, 1, 1), 0.0, 0)
    return np.abs(sim.run().fields["rho"] - rho).mean()


@pytest.mark.parametrize("kind", ["advection", "acoustic"])
def test_smooth_order_of_accuracy(kind):
    coarse, fine = periodic_wave(100, kind, 2), periodic_wave(200, kind, 2)
    order = np.log2(coarse / fine)
    print(f"{kind}: L1 {coarse:.3e} -> {fine:.3e}, order {order:.2f}")
    assert order >= 1.8


def test_sod_second_order_error_and_monotonicity():
    scene, result = run_builtin("sod", "numerics.order=2")
    err = riemann_l1(result, scene)
    rho = result.fields["rho"]
    print(f"Sod order 2, N=400: L1(rho) = {err:.4e}; rho in [{rho.min():.6f}, {rho.max():.6f}]")
    assert err <= 1.0e-3  # measured 8.50e-4 (MC; N = 200: 1.75e-3, N = 800: 3.84e-4); first order: 5.42e-3
    assert rho.max() <= 1.0 * 1.01 and rho.min() >= 0.125 * 0.99


@pytest.mark.parametrize("limiter", ["minmod", "mc", "van_leer", "superbee"])
def test_limiters_beat_first_order(limiter):
    scene, first = run_builtin("sod")
    scene2, second = run_builtin("sod", "numerics.order=2", f"numerics.limiter={limiter}")
    assert riemann_l1(second, scene2) < 0.65 * riemann_l1(first, scene)


@pytest.mark.parametrize("ndim, cells", [(1, 200), (2, 24), (3, 10)])
def test_second_order_conserves(ndim, cells):
    scene = closed_box(ndim, "periodic", cells, steps=300)
    scene["numerics"]["order"] = 2
    d = shockmix.run(scene).diagnostics
    for key in ("mass", "momentum", "energy"):
        assert drift(d[key], d["initial"][key]) <= 1e-12, key


def test_second_order_direction_independence():
    reference = None
    for axis, ndim in [(0, 1), (1, 2), (2, 3)]:
        scene = sod_along(axis, ndim)
        scene["numerics"] = {"order": 2}
        rho = shockmix.run(scene).fields["rho"].ravel()
        if reference is None:
            reference = rho
        assert np.max(np.abs(rho - reference)) <= 1e-12
