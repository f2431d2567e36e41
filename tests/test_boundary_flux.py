"""The cumulative boundary outflow (``diagnostics["boundary_flux"]``): with it every total
balances to round-off, ``Q(t) - Q(0) + outflow(t)``, in open and closed domains, at both
orders, in 2D, in cylindrical grids and in a multi-material scene; and the outflow itself
equals what the boundary states carry out when they do not change."""

import h5py
import numpy as np
import pytest

import shockmix
from shockmix.cli import main

TOL = 1e-12


def residuals(result, skip_radial=False):
    """Largest |Q(t) - Q(0) + outflow(t)| over the steps, relative to the initial total
    (momentum: to sqrt(2 M E) or the largest |momentum| or |outflow| seen), per total."""
    d = result.diagnostics
    flux = d["boundary_flux"]
    totals = np.column_stack([d["mass"], d["momentum"], d["energy"]])
    initial = np.concatenate([[d["initial"]["mass"]], d["initial"]["momentum"], [d["initial"]["energy"]]])
    assert flux.shape == totals.shape
    out = []
    for q in range(totals.shape[1]):
        if skip_radial and q == 1:
            continue
        scale = max(abs(initial[q]), np.abs(totals[:, q]).max(), np.abs(flux[:, q]).max())
        if 0 < q < totals.shape[1] - 1:
            scale = max(scale, np.sqrt(2.0 * initial[0] * initial[-1]))
        out.append(np.abs(totals[:, q] - initial[q] + flux[:, q]).max() / scale)
    return out


@pytest.mark.parametrize("order", [1, 2])
def test_sod_transmissive_balances_and_the_momentum_outflow_is_the_pressure_difference(order):
    # inviscid (the paper's method): the default viscosity's expansion term lets ~1e-19 of
    # mass through the open sides ahead of the waves
    result = shockmix.run("sod", output__path=None, grid__cells=[200], numerics__order=order, numerics__artificial_viscosity=None)
    assert max(residuals(result)) <= TOL
    # the waves stay inside: the boundary faces keep p = 1 (left) and 0.1 (right), u = 0
    flux = result.diagnostics["boundary_flux"][-1]
    assert abs(flux[1] - (0.1 - 1.0) * 0.2) <= TOL * 0.18
    assert flux[0] == 0.0 and flux[2] == 0.0


def test_uniform_inflow_and_outflow_carry_rho_u():
    """Both states moving at u = 1: the mass outflow is (rho_R - rho_L) u t."""
    result = shockmix.run("sod", output__path=None, grid__cells=[200], initial__0__velocity=[1.0], initial__1__velocity=[1.0], run__t_end=0.1, output__times=[0.05])
    assert max(residuals(result)) <= TOL
    mass_out = result.diagnostics["boundary_flux"][-1, 0]
    assert abs(mass_out - (0.125 - 1.0) * 1.0 * 0.1) <= TOL
    assert mass_out < 0.0  # more enters on the left than leaves on the right


def test_closed_box_has_no_mass_or_energy_outflow_only_pressure_forces():
    result = shockmix.run("sod", output__path=None, grid__cells=[200], boundaries__x=["reflective", "reflective"], run__t_end=0.5)
    flux = result.diagnostics["boundary_flux"]
    assert np.all(flux[:, 0] == 0.0) and np.all(flux[:, 2] == 0.0)
    assert flux[-1, 1] != 0.0  # the walls push back
    assert max(residuals(result)) <= TOL


def test_periodic_box_has_no_outflow():
    result = shockmix.run("sod", output__path=None, grid__cells=[100], boundaries__x=["periodic", "periodic"], run__t_end=0.15)
    assert np.all(result.diagnostics["boundary_flux"] == 0.0)
    assert max(residuals(result)) <= TOL


def test_two_dimensions_with_viscosity():
    result = shockmix.run("sedov-2d", output__path=None, grid__cells=[24, 24], run__t_end=0.3)
    flux = result.diagnostics["boundary_flux"]
    assert flux.shape[1] == 4
    assert max(residuals(result)) <= TOL


def test_cylindrical_mass_and_energy_balance_per_radian():
    result = shockmix.run("sedov-cylindrical", output__path=None, grid__cells=[100], run__t_end=0.3)
    mass, energy = residuals(result, skip_radial=True)
    assert mass <= TOL and energy <= TOL


def test_multimaterial_outflow():
    result = shockmix.run("water-air-shock-tube", output__path=None, grid__cells=[100])
    assert max(residuals(result)) <= TOL


def test_boundary_flux_is_written_and_resumed_bit_for_bit(tmp_path):
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    sets = ["--set", "grid.cells=[100]", "--set", "initial.0.velocity=[0.5]"]
    assert main(["run", "sod", "-o", str(whole), "--quiet", *sets]) == 0
    assert main(["run", "sod", "-o", str(part), "--quiet", "--set", "run.max_steps=40", *sets]) == 0
    assert main(["run", "sod", "-o", str(part), "--quiet", "--resume", *sets]) == 0
    with h5py.File(whole) as a, h5py.File(part) as b:
        fa, fb = a["diagnostics/boundary_flux"], b["diagnostics/boundary_flux"]
        assert fa.shape == (a["diagnostics/time"].shape[0], 3)
        assert np.array_equal(fa[...], fb[...])
        assert fa[-1, 0] != 0.0
        assert a["diagnostics/boundary_flux"].attrs["units"].startswith("kg")
