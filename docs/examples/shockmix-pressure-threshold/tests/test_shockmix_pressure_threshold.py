"""shockmix-pressure-threshold: discovered through its entry point, validated by the schema, run in its scene."""

import numpy as np

import shockmix


def test_demo_scene_converts_behind_the_shock_and_conserves():
    result = shockmix.run("pressure-threshold-demo")
    d = result.diagnostics
    for key in ("mass", "energy"):
        assert np.max(np.abs(d[key] / d["initial"][key] - 1.0)) <= 1e-12
    materials = list(d["materials"])
    total = d["constituent_mass"]
    soft, hard = materials.index("soft"), materials.index("hard")
    assert total[0, hard] == 0.0 and total[-1, hard] > 0.1 * total[0, soft]  # the shock converted a part
    assert abs(total[-1, soft] + total[-1, hard] - total[0, soft]) <= 1e-12 * total[0, soft]
