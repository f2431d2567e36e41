"""Inclusions (PIC) homogenized into the cells, phase transitions of graphite inclusions,
and the burn of one constituent: uniform flow, conservation, the transition threshold
(figures printed with -s)."""

import json

import h5py
import numpy as np
import pytest

import shockmix
from shockmix import SceneError
from shockmix.cli import main

COPPER = {"eos": "mie_gruneisen", "preset": "copper"}
CARBON = {"graphite": {"eos": "graphite"}, "diamond": {"eos": "diamond"}}
#: a kinetic over-pressure of 12 GPa over the Berman-Simon line: onset near 15-18 GPa, the
#: Erskine & Nellis (1991) shock onset of oriented graphite
DIAGRAM = {"type": "graphite_diamond", "from": "graphite", "to": "diamond", "overpressure": 1.2e10}


def box(lo, hi):
    return {"box": {"lower": lo, "upper": hi}}


def uniform_flow(ndim):
    """Water with sand inclusions moving diagonally through a periodic unit box for one period."""
    u = [100.0, 100.0][:ndim]
    return {
        "grid": {"cells": [40, 16][:ndim], "lower": [0.0] * ndim, "upper": [1.0] * ndim},
        "materials": {"water": {"eos": "stiffened_gas", "gamma": 4.4, "p_inf": 6e8}, "sand": {"eos": "stiffened_gas", "gamma": 3.0, "p_inf": 2e9}},
        "initial": [{"material": "water", "rho": 1000.0, "p": 1e5, "velocity": u}],
        "inclusions": [{"material": "sand", "volume_fraction": 0.1, "per_cell": 3, "rho": 2500.0}],
        "boundaries": {axis: ["periodic", "periodic"] for axis in "xy"[:ndim]},
        "numerics": {"artificial_viscosity": {"expansion": 0.5}},
        "run": {"t_end": 0.01, "cfl": 0.4},
    }


@pytest.mark.parametrize("ndim", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_uniform_flow_returns_inclusions_and_stays_uniform(ndim):
    sim = shockmix.Simulation(shockmix.load_scene(uniform_flow(ndim)))
    start = sim.inclusions.particles.copy()
    initial = {name: sim.field(name).copy() for name in ("rho", "u", "e")}
    result = sim.run()
    end = sim.inclusions.particles
    drift = float(np.max(np.abs(end.pos - start.pos)))  # domain length 1 m: relative to it
    spread = {name: float(np.max(np.abs(result.fields[name] / initial[name] - 1.0))) for name in initial}
    print(f"\nuniform flow {ndim}D, {start.mass.size} inclusions, {result.steps} steps: position error {drift:.2e} m, field deviation {spread}")
    assert end.count == start.mass.size
    assert drift <= 1e-10
    assert max(spread.values()) <= 1e-12


def driven_box(boundary="periodic"):
    """A high-pressure gas slab drives copper holding graphite inclusions; periodic: the gas
    pushes both ways. The shock converts the graphite to diamond."""
    return {
        "grid": {"cells": [120], "lower": [0.0], "upper": [0.012]},
        "materials": {"copper": COPPER, "gas": {"eos": "ideal_gas", "gamma": 3.0}, **CARBON},
        "initial": [{"material": "copper", "rho": 8930.0, "p": 1e5}, {"material": "gas", "rho": 1600.0, "p": 4e10, "region": box([0.0], [0.003])}],
        "inclusions": [{"material": "graphite", "volume_fraction": 0.1, "per_cell": 3, "rho": 2266.0, "region": box([0.004], [0.012])}],
        "phase_diagrams": [DIAGRAM],
        "boundaries": {"x": [boundary, boundary]},
        "numerics": {"artificial_viscosity": {}},
        "run": {"t_end": 2e-6, "cfl": 0.4},
    }


def drifts(d) -> tuple[float, float, float]:
    """The largest relative drifts of mass, energy and momentum (against 1 km/s of the whole
    mass) over a closed run's diagnostics ``d``."""
    m0, e0 = d["initial"]["mass"], d["initial"]["energy"]
    mass = float(np.max(np.abs(d["mass"] / m0 - 1.0)))
    energy = float(np.max(np.abs(d["energy"] / e0 - 1.0)))
    return mass, energy, float(np.max(np.abs(d["momentum"]))) / (m0 * 1e3)


def test_conservation_with_inclusions_mixed_cells_and_phase_change():
    result = shockmix.run(shockmix.load_scene(driven_box()))
    d = result.diagnostics
    mass, energy, momentum = drifts(d)
    c = d["constituent_mass"]
    carbon = c[:, 2:].sum(axis=1)  # graphite + diamond
    converted = float(d["converted"].sum())
    print(
        f"\ndriven periodic box, {result.steps} steps: drift mass {mass:.1e}, energy {energy:.1e}, momentum {momentum:.1e}; "
        f"carbon mass {carbon[0]:.4f} -> {carbon[-1]:.4f} kg, converted {converted:.4f} kg, mixed cells <= {d['closure']['mixed_cells'].max()}"
    )
    assert mass <= 1e-12 and energy <= 1e-12 and momentum <= 1e-12
    assert set(d["inclusions"]) == {240}  # 80 seeded cells x 3
    assert abs(carbon[-1] / carbon[0] - 1.0) <= 1e-12
    assert converted > 0.5 * carbon[0]
    assert abs(c[-1, 3] - converted) <= 1e-12 * carbon[0]  # diamond mass = converted mass
    assert d["closure"]["mixed_cells"].min() > 0 and d["closure"]["failed"].sum() == 0
    assert d["closure"]["mismatch"].max() <= 1e-8


def flyer(U):
    """A copper flyer at U [m/s] hits copper holding 10 vol % graphite inclusions."""
    return {
        "grid": {"cells": [200], "lower": [0.0], "upper": [0.02]},
        "materials": {"copper": COPPER, **CARBON},
        "initial": [{"material": "copper", "rho": 8930.0, "p": 1e5}, {"material": "copper", "rho": 8930.0, "p": 1e5, "velocity": [U], "region": box([0.0], [0.005])}],
        "inclusions": [{"material": "graphite", "volume_fraction": 0.1, "per_cell": 2, "rho": 2266.0, "region": box([0.005], [0.02])}],
        "phase_diagrams": [DIAGRAM],
        "boundaries": {"x": ["transmissive", "transmissive"]},
        "numerics": {"artificial_viscosity": {}},
        "run": {"t_end": 1.2e-6, "cfl": 0.4},
        "output": {"fields": ["p", "mass"]},
    }


@pytest.mark.parametrize("U, transforms", [(400.0, False), (2000.0, True)])
def test_phase_threshold(U, transforms):
    sim = shockmix.Simulation(shockmix.load_scene(flyer(U)))
    p_peak = np.zeros(sim.grid.cells)
    while sim.proceed:
        sim.step()
        p_peak = np.maximum(p_peak, sim.field("p"))
    result = sim.result()
    x = result.centers[0]
    # the target cells the shock has crossed at full strength (its smeared front excluded)
    shocked = (x > 0.0055) & (p_peak > 0.7 * p_peak.max())
    diamond, graphite = result.fields["mass/diamond"], result.fields["mass/graphite"]
    yield_shocked = diamond[shocked].sum() / (diamond[shocked].sum() + graphite[shocked].sum())
    print(f"\nflyer {U:g} m/s: peak p {p_peak[shocked].min() / 1e9:.2f}-{p_peak.max() / 1e9:.2f} GPa over {shocked.sum()} cells, diamond share of the shocked carbon {yield_shocked:.4f}")
    if transforms:
        assert shocked.sum() >= 40 and p_peak[shocked].min() > 30e9 and yield_shocked >= 0.99
    else:
        assert p_peak.max() < 12e9 and diamond.sum() == 0.0 and result.diagnostics["converted"].sum() == 0.0


def test_stages_are_only_those_the_scene_needs():
    with_phase = shockmix.Simulation(shockmix.load_scene(flyer(400.0)))
    assert [s.name for s in with_phase.stages] == [
        "euler", "inclusion_work", "lagrange", "final", "fractions", "inclusions", "boundary", "eos", "averaging", "phase_transition",
    ]
    plain = shockmix.Simulation(shockmix.load_scene(uniform_flow(1)))
    assert "phase_transition" not in [s.name for s in plain.stages] and "inclusions" in [s.name for s in plain.stages]
    no_inclusions = driven_box()
    del no_inclusions["inclusions"], no_inclusions["phase_diagrams"]
    names = [s.name for s in shockmix.Simulation(shockmix.load_scene(no_inclusions)).stages]
    assert "inclusions" not in names and "inclusion_work" not in names


def test_snapshots_hold_inclusions_and_resume_is_bit_for_bit(tmp_path):
    scene = flyer(2000.0)
    scene["output"] = {"fields": ["rho", "p"], "probes": [{"name": "target", "point": [0.008]}]}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    assert main(["run", str(path), "-o", str(whole), "--set", "run.max_steps=60"]) == 0
    assert main(["run", str(path), "-o", str(part), "--set", "run.max_steps=25"]) == 0
    assert main(["run", str(path), "-o", str(part), "--resume", "--set", "run.max_steps=60"]) == 0
    with h5py.File(whole) as a, h5py.File(part) as b:
        last_a, last_b = (f["snapshots"][sorted(f["snapshots"])[-1]] for f in (a, b))
        first = a["snapshots"]["0000"]["inclusions"]
        assert first["positions"].shape == (300, 1) and json.loads(first.attrs["materials"]) == ["copper", "graphite", "diamond"]
        np.testing.assert_allclose(first["mass"][...].sum(), 0.1 * 2266.0 * 0.015, rtol=1e-12)
        for name in ("rho", "p", "inclusions/positions", "inclusions/phase", "inclusions/volume"):
            assert np.array_equal(last_a[name][...], last_b[name][...]), name
        assert last_a["inclusions"]["phase"][...].max() == 1.0  # converted by step 60
        probes = a["diagnostics"]["probes"]
        assert probes.shape == (60, 1, 3) and json.loads(probes.attrs["names"]) == ["target"]
        assert np.array_equal(probes[...], b["diagnostics"]["probes"][...])


@pytest.mark.parametrize(
    "change, key, words",
    [
        ({"inclusions": [{"material": "tin", "volume_fraction": 0.1, "rho": 7000.0}]}, "inclusions.0.material", ["unknown material"]),
        ({"inclusions": [{"material": "copper", "volume_fraction": 0.1, "rho": 8930.0}]}, "inclusions.0.material", ["carrier material"]),
        ({"inclusions": [{"material": "graphite", "volume_fraction": 1.2, "rho": 2266.0}]}, "inclusions.0.volume_fraction", ["less than 1"]),
        ({"numerics": {"order": 2}}, "numerics.order", ["first-order"]),
        ({"phase_diagrams": [dict(DIAGRAM, to="bronze")]}, "phase_diagrams.0.to", ["unknown material"]),
        ({"output": {"probes": [{"name": "far", "point": [0.5]}]}}, "output.probes.0.point", ["outside the grid"]),
    ],
)
def test_bad_inclusion_input_names_the_key(change, key, words):
    scene = dict(flyer(400.0), **change)
    with pytest.raises(SceneError) as info:
        shockmix.Simulation(shockmix.load_scene(scene))
    assert info.value.key.startswith(key), info.value.key
    for word in words:
        assert word in str(info.value)


def test_phase_diagrams_need_inclusions():
    scene = flyer(400.0)
    del scene["inclusions"]
    with pytest.raises(SceneError) as info:
        shockmix.Simulation(shockmix.load_scene(scene))
    assert info.value.key == "phase_diagrams"


def test_cloud_in_cell_cells_reproduce_positions_and_fold_into_the_interior():
    """``locate`` on a 2D grid (periodic x, reflective y), particles anywhere including the
    edge half-cells: the weights sum to 1, the raw cells' centres averaged with them give the
    particle's position (linear interpolation is exact for linear functions), and every folded
    cell is interior, the periodic image or the mirror of its raw cell."""
    from shockmix.kernels.boundary import PERIODIC, REFLECTIVE
    from shockmix.kernels.particles import locate

    g, n, h = 2, (8, 5), (0.5, 0.25)
    shape = (n[0] + 2 * g, n[1] + 2 * g, 1)
    kinds = np.array([[PERIODIC, PERIODIC], [REFLECTIVE, REFLECTIVE], [0, 0]], dtype=np.int64)
    rng = np.random.default_rng(3)
    pos = np.zeros((500, 3))
    pos[:, 0], pos[:, 1] = rng.uniform(0.0, n[0] * h[0], 500), rng.uniform(0.0, n[1] * h[1], 500)
    alive = np.ones(500, np.bool_)
    alive[7] = False
    cells, raw = np.zeros((500, 4, 3), np.int64), np.zeros((500, 4, 3), np.int64)
    wts, count = np.zeros((500, 4)), np.zeros(500, np.int64)
    locate(pos, alive, np.zeros(3), np.array([1 / h[0], 1 / h[1], 0.0]), np.array([g, g, 0]), kinds, shape, cells, raw, wts, count)
    live = alive.nonzero()[0]
    assert count[7] == 0 and np.all(count[live] == 4)
    assert np.abs(wts[live].sum(axis=1) - 1.0).max() < 4e-16
    for d in range(2):
        centre = (raw[live, :, d] - g + 0.5) * h[d]
        assert np.abs((wts[live] * centre).sum(axis=1) - pos[live, d]).max() < 1e-14
        assert np.all((cells[live, :, d] >= g) & (cells[live, :, d] < g + n[d]))
    # periodic x: the image; reflective y: the nearest interior cell (both occur here)
    assert (raw[live, :, 0] != cells[live, :, 0]).any() and (raw[live, :, 1] != cells[live, :, 1]).any()
    wrapped = np.where(raw[live, :, 0] < g, raw[live, :, 0] + n[0], np.where(raw[live, :, 0] >= g + n[0], raw[live, :, 0] - n[0], raw[live, :, 0]))
    assert np.array_equal(cells[live, :, 0], wrapped)
    assert np.array_equal(cells[live, :, 1], np.clip(raw[live, :, 1], g, g + n[1] - 1))
