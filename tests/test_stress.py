"""The stress suite at the default numerics (``shockmix.validation.stress``; report:
``python -m benchmarks.stress``): every problem runs to its end with positive density and
finite pressure, and its error against the exact or reference solution stays within a
bound measured with margin. Sedov 3D runs here on a coarser grid."""

import dataclasses

import pytest

from shockmix.validation.stress import PROBLEMS, run_problem, sedov_3d_scene

#: problem -> (lowest, highest) admissible error (the report's figure lies inside)
BOUNDS = {
    "toro-1": (0.0, 6.5e-3),  # Sod: the bound of tests/test_shock_tubes.py
    "toro-2": (0.0, 1.525e-2),  # docs/validation.md, N = 400 with the expansion term
    "toro-3": (0.0, 1.135e-1),  # docs/validation.md
    "toro-4": (0.0, 1.1e-1),
    "toro-5": (0.0, 2.781e-1),  # docs/validation.md
    "leblanc": (0.0, 4e-3),
    "woodward-colella": (4.0, 6.5),  # peak density
    # Noh: the worst density error from the 3rd cell off the centre to 3 cells behind the shock
    "noh-planar": (-0.045, 0.01),
    "noh-cylindrical": (-0.125, 0.0),
    "noh-spherical": (-0.2, 0.0),
    "sedov-3d": (0.0, 0.06),  # 24^3 here (the report: 32^3)
    "water-air": (0.0, 4.5),
    "water-air-cavitation": (0.5, 1.0),  # the air takes the cavity
    "copper-0.5km/s": (-1e-3, 1e-3),
    "copper-1km/s": (-1e-3, 1e-3),
    "copper-2km/s": (-1e-3, 1e-3),
    "copper-5km/s": (-1e-3, 1e-3),
    "near-vacuum": (0.0, 7e-3),
    "vacuum-expansion": (0.0, 5e-3),
    "sod-cfl-0.9": (0.0, 6.5e-3),
    "toro-3-cfl-0.9": (0.0, 1.135e-1),
}
COARSE = {
    "sedov-3d": sedov_3d_scene(cells=24),
}


def test_every_problem_has_a_bound():
    assert sorted(BOUNDS) == sorted(PROBLEMS)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_problem_finishes_at_default_numerics(name):
    problem = PROBLEMS[name]
    if name in COARSE:
        problem = dataclasses.replace(problem, scene=COARSE[name])
    outcome = run_problem(name, problem=problem)
    print(f"{name}: {'finished' if outcome.finished else 'stopped'} after {outcome.steps} steps; {outcome.what} {outcome.error:.4g} {outcome.reason}")
    assert outcome.finished, outcome.reason
    lo, hi = BOUNDS[name]
    assert lo <= outcome.error <= hi
