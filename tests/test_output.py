"""HDF5 layout, XDMF sidecar and bit-for-bit resume."""

import json

import h5py
import numpy as np

import shockmix
from shockmix.cli import main


def test_hdf5_layout(tmp_path, capsys):
    out = tmp_path / "sod.h5"
    # closed walls: the snapshots' mass is then conserved to round-off whatever leaks through an open side
    sets = ["grid.cells=[100]", "output.fields=[rho,u,p,e,E]", "boundaries.x=[reflective,reflective]"]
    assert main(["run", "sod", "-o", str(out), *[arg for s in sets for arg in ("--set", s)]]) == 0
    with h5py.File(out) as h5:
        names = sorted(h5["snapshots"])
        assert names == ["0000", "0001", "0002"]
        times = [h5["snapshots"][n].attrs["time"] for n in names]
        assert times == [0.0, 0.1, 0.2]
        final = h5["snapshots"]["0002"]
        assert sorted(final) == ["E", "e", "p", "rho", "u"]
        assert final["rho"].shape == (100,)
        np.testing.assert_allclose(h5["grid"]["x"][...], (np.arange(100) + 0.5) / 100, rtol=0, atol=1e-15)
        mass = [h5["snapshots"][n].attrs["mass"] for n in names]
        assert abs(mass[-1] - mass[0]) <= 1e-13 * mass[0]
        assert np.isclose(mass[0], np.sum(h5["snapshots"]["0000"]["rho"][...]) / 100, rtol=1e-14)
        assert json.loads(h5.attrs["scene"])["grid"]["cells"] == [100]
        rows = json.loads(h5.attrs["plugins"])
        assert any({"name": "ideal_gas", "kind": "eos", "package": "shockmix"}.items() <= row.items() for row in rows)
    xdmf = out.with_suffix(".xdmf").read_text()
    assert xdmf.count('GridType="Uniform"') == 3 and "sod.h5:/snapshots/0002/rho" in xdmf


def test_resume_is_bit_for_bit(tmp_path):
    sets = ["grid.cells=[120]", "output.times=[0.05, 0.1]"]
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    assert main(["run", "sod", "-o", str(whole), *[a for s in sets for a in ("--set", s)]]) == 0
    assert main(["run", "sod", "-o", str(part), "--set", "run.max_steps=77", *[a for s in sets for a in ("--set", s)]]) == 0
    assert main(["run", "sod", "-o", str(part), "--resume", *[a for s in sets for a in ("--set", s)]]) == 0
    with h5py.File(whole) as a, h5py.File(part) as b:
        last_a, last_b = sorted(a["snapshots"])[-1], sorted(b["snapshots"])[-1]
        assert a["snapshots"][last_a].attrs["time"] == b["snapshots"][last_b].attrs["time"] == 0.2
        assert a["snapshots"][last_a].attrs["step"] == b["snapshots"][last_b].attrs["step"]
        for name in ("rho", "u", "p", "e"):
            assert np.array_equal(a["snapshots"][last_a][name][...], b["snapshots"][last_b][name][...])
        assert np.array_equal(a["diagnostics"]["energy"][...], b["diagnostics"]["energy"][...])


def test_diagnostics_grow_and_resume_cuts_rows_past_the_checkpoint(tmp_path):
    """The per-step diagnostics are appended at each snapshot, not rewritten; rows a run
    killed in mid-write appended past its checkpoint are cut back by --resume, which then
    ends bit for bit equal to the uninterrupted run."""
    sets = [a for s in ("grid.cells=[120]", "output.times=[0.05, 0.1]") for a in ("--set", s)]
    whole, part = tmp_path / "whole.h5", tmp_path / "part.h5"
    assert main(["run", "sod", "-o", str(whole), *sets]) == 0
    assert main(["run", "sod", "-o", str(part), "--set", "run.max_steps=77", *sets]) == 0
    with h5py.File(part, "a") as h5:
        diag, steps = h5["diagnostics"], h5["checkpoint"].attrs["step"]
        assert diag["time"].maxshape == (None,) and diag["time"].shape == (steps,) == (77,)
        for ds in diag.values():  # the rows of steps after the checkpoint, as a killed run appends them
            if ds.maxshape[0] is None:
                ds.resize(steps + 5, axis=0)
                ds[steps:] = ds[steps - 5 : steps]
    assert main(["run", "sod", "-o", str(part), "--resume", *sets]) == 0
    with h5py.File(whole) as a, h5py.File(part) as b:
        assert sorted(a["diagnostics"]) == sorted(b["diagnostics"])
        for key in a["diagnostics"]:
            assert np.array_equal(a["diagnostics"][key][...], b["diagnostics"][key][...]), key
        assert len(b["diagnostics"]["time"]) == b["checkpoint"].attrs["step"]


def test_resume_refuses_another_scene(tmp_path, capsys):
    out = tmp_path / "run.h5"
    assert main(["run", "sod", "-o", str(out), "--set", "run.max_steps=5"]) == 0
    assert main(["run", "sod", "-o", str(out), "--resume", "--set", "grid.cells=[50]"]) == 2
    assert "differs" in capsys.readouterr().err


def test_numerical_failure_writes_last_good_state(tmp_path, capsys):
    out = tmp_path / "fail.h5"
    # Toro's 123 problem without the expansion term drives the centre to negative internal energy
    code = main(["run", "toro-2", "-o", str(out), "--set", "numerics.artificial_viscosity=null", "--set", "run.max_rejections=2"])
    assert code == 3
    assert "rejected" in capsys.readouterr().err
    with h5py.File(out) as h5:
        last = h5["snapshots"][sorted(h5["snapshots"])[-1]]
        assert last.attrs["step"] > 0 and np.all(np.isfinite(last["p"][...])) and np.all(last["p"][...] > 0)


def test_dry_run_lists_only_the_split_step(capsys):
    assert main(["run", "sod", "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "euler -> lagrange -> final -> boundary -> eos" in out
    for absent in ("averaging", "inclusion", "phase", "source"):
        assert absent not in out
    assert shockmix.Simulation(shockmix.load_scene("sod")).stages[0].name == "euler"


def test_plot_writes_a_png(tmp_path):
    out = tmp_path / "sod.h5"
    assert main(["run", "sod", "-o", str(out), "--set", "grid.cells=[50]"]) == 0
    assert main(["plot", str(out)]) == 0
    png = out.with_suffix(".png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
