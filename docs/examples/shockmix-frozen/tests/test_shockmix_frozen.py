"""shockmix-frozen: discovered through its entry point, validated by the schema, run in its scene."""

import numpy as np

import shockmix


def test_demo_scene_conserves_and_keeps_mixed_cells_out_of_equilibrium():
    result = shockmix.run("frozen-demo")
    d = result.diagnostics
    for key in ("mass", "energy"):
        assert np.max(np.abs(d[key] / d["initial"][key] - 1.0)) <= 1e-12
    closure = d["closure"]
    assert closure["mixed_cells"].max() > 0 and closure["failed"].sum() == 0 and closure["iterations"].sum() == 0
    assert np.all(np.isfinite(result.fields["p"]))


def test_the_rule_is_the_scene_closure():
    scene = shockmix.load_scene("frozen-demo")
    assert scene.closure.rule == "frozen"
