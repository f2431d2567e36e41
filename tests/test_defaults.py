"""Default numerics: order 1 without an ``artificial_viscosity`` key gets the default viscosity,
which damps the rest state's acoustic modes that the inviscid step amplifies; the default
heat flux; a stop names the cell (converging shocks: ``tests/test_focus.py``)."""

import pytest

import shockmix
from shockmix.errors import NumericalFailure, SceneError
from shockmix.schemas.scene import DEFAULT_HEAT_FLUX, DEFAULT_VISCOSITY, INCLUSION_EXPANSION
from shockmix.simulation import viscosity_coefficients
from shockmix.validation.stress import PROBLEMS, rest_state_growth


def viscosity(*overrides):
    av = shockmix.load_scene("sod", list(overrides)).numerics.artificial_viscosity
    return None if av is None else av.model_dump()


def test_absent_key_gets_the_default_at_order_1_only():
    assert viscosity() == DEFAULT_VISCOSITY
    assert viscosity("numerics.order=1") == DEFAULT_VISCOSITY
    assert viscosity("numerics.order=2") is None
    assert viscosity("numerics.artificial_viscosity=null") is None
    # a written key keeps the entries' former defaults: built-in scenes are unchanged
    assert viscosity("numerics.artificial_viscosity={expansion: 0.5}") == {"a": 0.9, "b": 0.5, "expansion": 0.5, "strong_expansion": 0.0}
    assert shockmix.load_scene("toro-3").numerics.artificial_viscosity.model_dump() == {"a": 0.9, "b": 0.5, "expansion": 0.0, "strong_expansion": 0.0}


def test_overrides_of_a_validated_scene_get_their_own_defaults():
    """``shockmix.run(model, numerics__order=2)`` runs order 2 with order 2's default (no
    viscosity), bit for bit like the scene loaded at order 2: the order-1 default of the model
    is not carried over as if it had been written."""
    sets = ["grid.cells=[100]", "run.t_end=0.05", "output.times=[]"]
    model = shockmix.load_scene("sod", sets)
    assert "artificial_viscosity" not in model.model_dump(exclude_unset=True).get("numerics", {})
    again = shockmix.run(model, numerics__order=2)
    loaded = shockmix.run(shockmix.load_scene("sod", sets + ["numerics.order=2"]))
    assert again.steps == loaded.steps and (again.fields["rho"] == loaded.fields["rho"]).all()


def test_scenes_with_inclusions_get_the_linear_term_in_expansion_by_default():
    """The Euler stage's (a, b, expansion, strong_expansion): a scene with inclusions whose
    numerics has no viscosity key gets the default with expansion 0.5 (docs/numerics.md,
    "Grid-scale modes"); a written key, order 2 and scenes without inclusions are unchanged."""
    def av(scene, *overrides):
        model = shockmix.load_scene(scene, list(overrides))
        return viscosity_coefficients(model.numerics, bool(model.inclusions)).tolist()

    default = [DEFAULT_VISCOSITY[k] for k in ("a", "b", "expansion", "strong_expansion")]
    assert av("dupont-cylinder", "numerics={}") == default[:2] + [INCLUSION_EXPANSION] + default[3:]
    assert av("dupont-cylinder") == [0.9, 0.5, 0.5, 0.0]  # the scene's own key
    assert av("dupont-cylinder", "numerics={artificial_viscosity: {a: 0.9}}") == [0.9, 0.5, 0.0, 0.0]
    assert av("dupont-cylinder", "numerics={order: 2}") == [0.0, 0.0, 0.0, 0.0]
    assert av("sod") == default


def test_heat_flux_by_default_in_single_material_curvilinear_scenes_at_order_1():
    def h(scene, *overrides):
        return shockmix.Simulation(shockmix.load_scene(scene, list(overrides))).heat_flux

    assert h("sedov-cylindrical") == DEFAULT_HEAT_FLUX
    assert h("sedov-cylindrical", "numerics.order=2") == 0.0
    assert h("sedov-cylindrical", "numerics.artificial_heat_flux=0") == 0.0
    assert h("sod") == 0.0
    assert h("sod", "numerics.artificial_heat_flux=0.25") == 0.25
    with pytest.raises(SceneError) as err:
        h("water-air-shock-tube", "numerics.artificial_heat_flux=0.1")
    print(err.value)
    assert err.value.key == "numerics.artificial_heat_flux" and "single-material" in str(err.value)


@pytest.mark.parametrize("gamma, cfl", [(1.4, 0.4), (1.4, 0.9), (5.0 / 3.0, 0.4), (5.0 / 3.0, 0.9), (3.0, 0.4)])
def test_default_viscosity_damps_the_rest_state(gamma, cfl):
    growth = rest_state_growth(None, cfl, gamma=gamma)
    inviscid = rest_state_growth({"artificial_viscosity": None}, cfl, gamma=gamma)
    print(f"rest state, gamma {gamma:.3g}, CFL {cfl}: {growth:+.3%} per step (inviscid {inviscid:+.3%})")
    assert inviscid > 0.005
    assert growth < 0.0


def test_a_stop_names_the_cell_time_and_state():
    scene = dict(PROBLEMS["toro-2"].scene, numerics={"artificial_viscosity": None})
    with pytest.raises(NumericalFailure) as err:
        shockmix.run(scene)
    message = str(err.value)
    print(message)
    for part in ("step 33 at t = 0.0107", "cell (199,) at (0.49875) m", "rho = ", "e = -", "p = ", "velocity ("):
        assert part in message
