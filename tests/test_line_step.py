"""The fused step of 1D single-material scenes (:mod:`shockmix.fused_step`) against the stages
run one by one: the same state, diagnostics and rejections, bit for bit."""

import numpy as np
import pytest

import shockmix
from shockmix.validation.stress import CONVERGING_SHOCK_NUMERICS, noh_scene

VISCOSITY = {"artificial_viscosity": {"a": 0.3, "b": 1.0, "expansion": 0.2, "strong_expansion": 0.5}}
CASES = {
    "sod order 1": ("sod", ["numerics.order=1"]),
    "sod order 2 mc": ("sod", ["numerics.order=2"]),
    "sod order 2 superbee, viscosity": ("sod", ["numerics.order=2", "numerics.limiter=superbee", f"numerics={VISCOSITY}"]),
    "toro-3 order 1, reflective": ("toro-3", ["boundaries.x=[reflective, reflective]"]),
    "toro-1 order 2 minmod, periodic": ("toro-1", ["numerics.order=2", "numerics.limiter=minmod", "boundaries.x=[periodic, periodic]"]),
    "lax order 1, viscosity": ("lax", [f"numerics={VISCOSITY}"]),
}


def twins(scene):
    """(fused, stages): two simulations of ``scene``, the second with its stages run one by one."""
    fused, staged = shockmix.Simulation(scene), shockmix.Simulation(scene)
    assert fused.fused is not None
    staged.fused = None
    return fused, staged


def assert_same(a, b):
    for name in ("rho", "W", "E", "e", "p", "c"):
        np.testing.assert_array_equal(getattr(a.state, name), getattr(b.state, name), err_msg=name)
    da, db = a.result().diagnostics, b.result().diagnostics
    for key in ("time", "dt", "mass", "momentum", "energy", "boundary_flux"):
        np.testing.assert_array_equal(da[key], db[key], err_msg=key)
    assert a.result().summary["peaks"] == b.result().summary["peaks"]


@pytest.mark.parametrize("case", sorted(CASES))
def test_fused_step_equals_the_stages_bit_for_bit(case):
    name, overrides = CASES[case]
    fused, staged = twins(shockmix.load_scene(name, overrides + ["grid.cells=[150]"]))
    for sim in (fused, staged):
        sim.run()
    assert fused.n == staged.n > 50
    assert_same(fused, staged)


@pytest.mark.parametrize("geometry", ["cylindrical", "spherical"])
@pytest.mark.parametrize("numerics", ["default", "converging"])
def test_fused_step_equals_the_stages_on_the_axis(geometry, numerics):
    """Curvilinear faces, the hoop term, the axis cell and the artificial heat flux (the
    default at order 1 in these scenes; order 2 with ``CONVERGING_SHOCK_NUMERICS``)."""
    scene = noh_scene(geometry, cells=60)
    if numerics == "converging":
        scene |= {"numerics": CONVERGING_SHOCK_NUMERICS}
    fused, staged = twins(shockmix.load_scene(scene))
    assert fused.heat_flux > 0.0
    for sim in (fused, staged):
        sim.run()
    assert_same(fused, staged)


@pytest.mark.parametrize("order", [1, 2])
def test_fused_step_rejects_as_the_stages_do(order):
    """Toro's test 2 (two rarefactions leaving a near vacuum) at CFL 1: both paths reject the
    same steps and go on with the same halved steps."""
    scene = shockmix.load_scene("toro-2", [f"numerics.order={order}", "grid.cells=[100]", "run.cfl=1.0"])
    fused, staged = twins(scene)
    for sim in (fused, staged):
        sim.run()
    assert fused.diagnostics.rejected == staged.diagnostics.rejected > 0
    assert_same(fused, staged)


def test_scenes_that_add_to_the_split_step_run_their_stages():
    """Two axes, two materials or a source stage: no fused step."""
    assert shockmix.Simulation(shockmix.load_scene("sedov-2d", ["grid.cells=[20, 20]"])).fused is None
    assert shockmix.Simulation(shockmix.load_scene("water-air-shock-tube", ["grid.cells=[40]"])).fused is None


@pytest.mark.parametrize("order", [1, 2])
def test_march_records_what_the_steps_record(order):
    """``Simulation.run`` marches (many steps per compiled call) where ``step`` takes one:
    the same states, diagnostics, probes and peaks (temperature from cv) bit for bit. A march
    without probes runs first: its empty probe table is both C- and F-contiguous, and with the
    table 3D the next march wrote the probes of a C-ordered table as F-ordered (garbage peaks)."""
    shockmix.Simulation(shockmix.load_scene("sod", [f"numerics.order={order}", "grid.cells=[20]"])).run()
    overrides = [f"numerics.order={order}", "grid.cells=[120]", "materials.gas.cv=717.6", "output.probes=[{name: a, point: [0.3]}, {name: b, point: [0.71]}]"]
    scene = shockmix.load_scene("sod", overrides)
    marched, stepped = shockmix.Simulation(scene), shockmix.Simulation(scene)
    marched.run()
    while stepped.proceed:
        stepped.step()
    assert marched.n == stepped.n > 100
    assert_same(marched, stepped)
    np.testing.assert_array_equal(marched.result().diagnostics["probes"], stepped.result().diagnostics["probes"])
    assert marched.peaks.as_dict() == stepped.peaks.as_dict()
    assert marched.peaks.T[0] > 0.0
