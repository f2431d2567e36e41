"""The result summary: ``result.summary``, the ``/summary`` group and the lines printed;
units on every dataset of a run file; the flagship's figures (slow)."""

import json

import h5py
import numpy as np
import pytest

import shockmix
from shockmix.cli import main
from shockmix.summary import lines as summary_lines


def datasets(h5):
    found = {}
    h5.visititems(lambda name, obj: found.__setitem__(name, obj) if isinstance(obj, h5py.Dataset) else None)
    return found


def test_summary_of_a_shock_tube():
    result = shockmix.run("sod", output__path=None, grid__cells=[200])
    s = result.summary
    assert s["steps"] == result.steps and s["rejected"] == result.diagnostics["rejected"] and s["time"] == result.time
    assert s["wall"] > 0.0
    assert set(s["conservation"]) == {"mass", "momentum_x", "energy"}
    assert all(c["residual"] <= 1e-12 for c in s["conservation"].values())
    assert s["conservation"]["momentum_x"]["outflow_abs"] == pytest.approx(-0.18, rel=1e-12)
    p = result.fields["p"]
    assert s["peaks"]["p"]["value"] == 1.0 and s["peaks"]["p"]["at_time"] == 0.0 >= p.max() - 1.0
    assert "T" not in s["peaks"]  # the gas has no cv
    assert "yield" not in s and "probes" not in s and "anomalies" not in s


def test_peaks_follow_the_run_and_probes_report_theirs():
    scene = {
        "grid": {"cells": [100], "lower": [0.0], "upper": [1.0]},
        "materials": {"gas": {"eos": "ideal_gas", "gamma": 1.4, "cv": 717.5}},
        "initial": [{"material": "gas", "rho": 1.0, "p": 1.0, "velocity": [1.0]},
                    {"material": "gas", "rho": 1.0, "p": 1.0, "velocity": [-1.0], "region": {"box": {"lower": [0.5], "upper": [1.0]}}}],
        "boundaries": {"x": ["transmissive", "transmissive"]},
        "numerics": {"artificial_viscosity": {"a": 0.9, "b": 0.5}},
        "run": {"t_end": 0.1},
        "output": {"fields": ["rho", "p", "T"], "probes": [{"name": "centre", "point": [0.5]}, {"name": "edge", "point": [0.02]}]},
    }
    result = shockmix.run(scene)
    s = result.summary
    peak = s["peaks"]["p"]
    assert peak["value"] > 2.0 and 0.0 < peak["at_time"] <= 0.1  # the collision raises p
    assert abs(peak["position"][0] - 0.5) < 0.1
    probes = result.diagnostics["probes"]
    centre = s["probes"]["centre"]
    assert centre["p_max"] == probes[:, 0, 0].max() <= peak["value"]
    assert centre["t_p_max"] == result.diagnostics["time"][probes[:, 0, 0].argmax()]
    assert s["probes"]["edge"]["p_max"] == pytest.approx(1.0, rel=1e-9)  # the waves have not reached it
    assert s["peaks"]["T"]["value"] >= centre["T_max"] > 1.0 / (0.4 * 717.5)
    # the lowest temperature: the initial state's, p / (rho (gamma - 1) cv), nowhere undercut
    lowest = s["peaks"]["T_min"]
    assert lowest["value"] == pytest.approx(1.0 / (0.4 * 717.5), rel=1e-12) and lowest["at_time"] == 0.0
    assert "lowest T 0.0034843 K at t = 0 s, x = 0.005 m" in summary_lines(s)  # the first of the equal cells


def test_a_temperature_below_zero_is_named_in_the_summary_lines():
    s = {"time": 1e-6, "steps": 3, "rejected": 0, "wall": 0.1, "conservation": {}, "axes": ["r"],
         "peaks": {"T_min": {"value": -22.3, "at_time": 3.94e-6, "position": [7.5e-3]}}}
    assert summary_lines(s)[1] == "lowest T -22.3 K (below 0 K: no admissible thermal state) at t = 3.94 us, r = 0.0075 m"


def test_summary_group_matches_the_result_and_every_dataset_has_units(tmp_path):
    out = tmp_path / "run.h5"
    assert main(["run", "water-air-shock-tube", "-o", str(out), "--quiet", "--set", "grid.cells=[100]", "--set", "output.fields=[rho,u,p,e,alpha,Y,mass]"]) == 0
    with h5py.File(out) as h5:
        summary = json.loads(h5["summary"].attrs["json"])
        assert summary["conservation"]["mass"]["residual"] <= 1e-12
        assert h5["summary/conservation/mass/residual"][()] == summary["conservation"]["mass"]["residual"]
        assert h5["summary/steps"][()] == summary["steps"] == h5["diagnostics/time"].shape[0]
        assert h5["summary/peaks/p/value"].attrs["units"] == "Pa" and h5["summary/wall"].attrs["units"] == "s"
        assert h5["summary/conservation/energy/outflow_abs"].attrs["units"] == "J"
        assert list(summary["anomalies"]) == json.loads(h5["diagnostics/anomalies"].attrs["names"])
        assert set(summary["anomalies"]) == {"closure_unconverged", "closure_failed", "closure_fallback", "held_out_constituents", "restarted_constituents", "volume_repaired"}
        assert h5["summary"].attrs["on_anomaly"] == "reject" and h5["diagnostics/anomalies"].attrs["units"].startswith("1")
        units = {name: ds.attrs.get("units") for name, ds in datasets(h5).items()}
    assert all(u not in (None, "unspecified") for u in units.values()), {n: u for n, u in units.items() if u in (None, "unspecified")}
    assert units["grid/x"] == "m" and units["snapshots/0000/rho"] == "kg/m^3" and units["snapshots/0001/p"] == "Pa"
    assert units["snapshots/0001/alpha/water"] == "1" and units["snapshots/0001/mass/air"] == "kg"
    assert units["diagnostics/energy"] == "J" and units["checkpoint/W"] == "m/s"


def test_flagship_first_microsecond_summary(tmp_path, capsys):
    out = tmp_path / "dupont.h5"
    assert main(["run", "-o", str(out), "--set", "run.t_end=1.0e-6", "--set", "output.times=[]"]) == 0
    printed = capsys.readouterr().out
    with h5py.File(out) as h5:
        s = json.loads(h5["summary"].attrs["json"])
        units = {name: ds.attrs.get("units") for name, ds in datasets(h5).items()}
    assert all(u not in (None, "unspecified") for u in units.values())
    assert set(s["conservation"]) == {"mass", "energy"}  # radial momentum has the hoop source
    assert s["conservation"]["mass"]["residual"] <= 1e-12 and s["conservation"]["energy"]["residual"] <= 1e-12
    assert s["yield"]["graphite->diamond"] == {"yield": 0.0, "product_mass": 0.0} and s["converted"] == 0.0
    assert set(s["probes"]) == {"axis", "mid-radius"}
    assert s["peaks"]["p"]["value"] > 1e10 and s["peaks"]["p"]["position"][0] > 0.01  # the detonation, outside the core
    assert "yield graphite->diamond: 0.00 %" in printed and "conservation residual" in printed and "probe axis:" in printed


@pytest.mark.slow
def test_flagship_summary(tmp_path, capsys):
    out = tmp_path / "dupont.h5"
    assert main(["run", "-o", str(out)]) == 0
    print(capsys.readouterr().out)
    with h5py.File(out) as h5:
        s = json.loads(h5["summary"].attrs["json"])
        m0 = h5["snapshots/0000"].attrs["mass"]
        m1 = h5[f"snapshots/{sorted(h5['snapshots'])[-1]}"].attrs["mass"]
    c = s["conservation"]
    assert c["mass"]["residual"] <= 1e-12 and c["energy"]["residual"] <= 1e-12
    assert c["mass"]["outflow_abs"] == pytest.approx(m0 - m1, rel=1e-10)  # what left through r = 30 mm
    assert 0.01 < c["mass"]["outflow"] < 0.1
    assert s["yield"]["graphite->diamond"]["yield"] > 0.9
    assert s["converted"] == pytest.approx(s["yield"]["graphite->diamond"]["product_mass"], rel=1e-9)
    assert s["probes"]["mid-radius"]["p_max"] > 30e9
    assert s["peaks"]["p"]["value"] >= s["probes"]["axis"]["p_max"]
    assert np.isfinite(s["peaks"]["T"]["value"])
