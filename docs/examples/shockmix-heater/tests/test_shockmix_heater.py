"""shockmix-heater: discovered through its entry point, validated by the schema, run in its scene."""

import numpy as np
import pytest

import shockmix


def test_demo_scene_gains_exactly_the_deposited_energy():
    scene = shockmix.load_scene("heater-demo")
    result = shockmix.run(scene)
    d = result.diagnostics
    source = scene.sources[0]
    heated = 0.1 * 1.0  # volume of the heated cells [m^3 per unit area]
    expected = source.power * heated * min(source.stop, result.time)
    assert d["energy"][-1] - d["initial"]["energy"] == pytest.approx(expected, rel=1e-12)
    assert np.max(np.abs(d["mass"] / d["initial"]["mass"] - 1.0)) <= 1e-14


def test_a_bad_key_is_named():
    bad = shockmix.load_scene("heater-demo").model_dump()
    bad["sources"][0]["power"] = -1.0
    with pytest.raises(shockmix.SceneError) as info:
        shockmix.load_scene(bad)
    assert "sources.0" in str(info.value) and "power" in str(info.value)
