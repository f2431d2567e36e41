"""Never silent: the anomalies the kernels detect (:mod:`shockmix.anomalies`) are counted per
step in ``/diagnostics/anomalies``, ``result.diagnostics`` and the summary, and the policy
``run.on_anomaly`` rejects (retries smaller) or accepts the steps whose closure failed.

The provoking scene is the built-in water-air shock tube on 200 cells with a starved closure:
``pressure_relaxation`` with 6 iterations per cell leaves interface cells unconverged when
the step is large (4 cell-steps in 5e-5 s at CFL 0.4), and converges at half the step."""

import json
import math

import h5py
import numpy as np
import pytest
from numba import njit

import shockmix
from shockmix.anomalies import FAILURES, REPAIRS
from shockmix.cli import main
from shockmix.errors import NumericalFailure
from shockmix.mixture import STAT_KEYS
from shockmix.plugin import FAILED, KERNEL, closure_rule, hookimpl
from shockmix.registry import Registry, make_plugin_manager

STARVED = ["grid.cells=[200]", "closure.max_iterations=6", "run.t_end=5e-5"]


def run(sets):
    return shockmix.run(shockmix.load_scene("water-air-shock-tube", sets))


def test_warn_accepts_the_step_and_counts_the_unconverged_cells(tmp_path, capsys):
    out = tmp_path / "starved.h5"
    args = [a for s in STARVED + ["run.on_anomaly=warn"] for a in ("--set", s)]
    assert main(["run", "water-air-shock-tube", "-o", str(out), *args]) == 0
    printed = capsys.readouterr().out
    with h5py.File(out) as f:
        table = f["diagnostics/anomalies"][...]
        names = json.loads(f["diagnostics/anomalies"].attrs["names"])
        closure = f["diagnostics/closure"][...]
        summary = json.loads(f["summary"].attrs["json"])
    assert names == ["closure_unconverged", "closure_failed", "closure_fallback", "restarted_constituents", "volume_repaired"]
    assert set(names) <= set(FAILURES) | set(REPAIRS)
    unconverged = table[:, names.index("closure_unconverged")]
    assert unconverged.sum() > 0 and table.shape == (closure.shape[0], len(names))
    # the same cells as the closure statistics, and the summary's count
    assert np.array_equal(unconverged, closure[:, STAT_KEYS.index("unconverged")])
    assert summary["anomalies"]["closure_unconverged"]["count"] == unconverged.sum()
    assert summary["on_anomaly"] == "warn"
    assert f"closure unconverged {unconverged.sum()}" in printed and "run.on_anomaly: warn" in printed


def test_reject_retries_smaller_until_the_closure_converges():
    warned = run(STARVED + ["run.on_anomaly=warn"])
    rejected = run(STARVED)  # the default policy
    assert rejected.summary["on_anomaly"] == "reject"
    assert warned.diagnostics["anomalies"]["closure_unconverged"].sum() > 0
    assert rejected.diagnostics["anomalies"]["closure_unconverged"].sum() == 0
    assert rejected.diagnostics["rejected"] > warned.diagnostics["rejected"]
    for result in (warned, rejected):
        assert max(c["residual"] for c in result.summary["conservation"].values()) <= 1e-12


def test_reject_stops_with_the_cell_when_smaller_steps_do_not_help():
    """energy_redistribution with 2 iterations does not converge at the interface whatever the step."""
    with pytest.raises(NumericalFailure) as failure:
        run(STARVED[:1] + ["closure.rule=energy_redistribution", "closure.max_iterations=2", "run.t_end=5e-5"])
    message = str(failure.value)
    assert "rejected 11 times: closure unconverged 1, first cell (140,) at (0.7025) m: rho = " in message
    assert "Y water" in message and "air" in message and "run.on_anomaly" in message


# a third-party closure rule whose every solve fails (the cell keeps its predictor phase states)
def make_failing_solve(P, C2, EN, G, T):
    @njit(**KERNEL)
    def solve(prms, n, mat, Y, v0, e0, v, e, settings, v_out, e_out):
        for a in range(n):
            v_out[a] = v0[a]
            e_out[a] = e0[a]
        return math.nan, 1, FAILED

    return solve


class FailingClosure:
    SHOCKMIX_API = "1"

    @hookimpl
    def shockmix_closures(self):
        yield closure_rule("always_fails", make_failing_solve, "fails in every mixed cell", "Fails in every mixed cell (a test rule).")


@pytest.fixture(scope="module")
def failing():
    return Registry.from_plugin_manager(make_plugin_manager(plugins=[FailingClosure()]))


def test_failed_closures_are_counted_and_rejected(failing):
    sets = STARVED[:1] + ["closure.rule=always_fails", "run.max_steps=5"]
    warned = shockmix.run(shockmix.load_scene("water-air-shock-tube", sets + ["run.on_anomaly=warn"], registry=failing), registry=failing)
    failed = warned.diagnostics["anomalies"]["closure_failed"]
    mixed = warned.diagnostics["closure"]["mixed_cells"]
    assert warned.steps == 5 and np.all(failed >= 1) and np.all(failed == mixed)
    assert warned.summary["anomalies"]["closure_failed"]["count"] == failed.sum()
    with pytest.raises(NumericalFailure, match=r"rejected 11 times: closure failed 1, first cell \(140,\) at \(0\.7025\) m"):
        shockmix.run(shockmix.load_scene("water-air-shock-tube", sets, registry=failing), registry=failing)
