"""Durable output: a real ``shockmix run`` subprocess stopped by SIGTERM or SIGINT at an
arbitrary step writes its state and exits 130; after SIGKILL the file opens and holds every
snapshot flushed so far; either file, resumed with ``--resume``, ends bit for bit equal to
the uninterrupted run."""

import re
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from shockmix.cli import main

#: a Sod tube long enough (about 0.3 s of stepping) to be signalled in mid-run, with
#: 49 snapshots besides the initial and final ones
TIMES = [round(0.02 * i, 2) for i in range(1, 50)]
SETS = ["grid.cells=[800]", "run.t_end=1.0", f"output.times=[{', '.join(map(str, TIMES))}]"]
ARGS = [a for s in SETS for a in ("--set", s)]
#: snapshots the file must show before the signal is sent
BEFORE_SIGNAL = 3


def snapshots_in_sidecar(out) -> int:
    """Snapshots listed in the XDMF sidecar (rewritten atomically after each one)."""
    try:
        return len(re.findall(r'<Grid Name="\d{4}"', out.with_suffix(".xdmf").read_text()))
    except FileNotFoundError:
        return 0


def signalled_run(out, signum):
    """Start ``shockmix run sod`` writing ``out``, send ``signum`` once the file shows
    :data:`BEFORE_SIGNAL` snapshots, and return (exit code, stderr)."""
    proc = subprocess.Popen([sys.executable, "-m", "shockmix.cli", "run", "sod", "-o", str(out), *ARGS], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while snapshots_in_sidecar(out) < BEFORE_SIGNAL:
        assert proc.poll() is None, f"the run ended before the signal: {proc.communicate()}"
        assert time.monotonic() < deadline
        time.sleep(0.002)
    time.sleep(0.005)  # a few steps on: an arbitrary step between two snapshots
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole") / "whole.h5"
    assert main(["run", "sod", "-o", str(out), *ARGS]) == 0
    return out


def assert_resumed_equals(part, whole):
    """Resume ``part`` and compare its final state, its snapshots at output times and its
    per-step diagnostics with ``whole``, bit for bit."""
    assert main(["run", "sod", "-o", str(part), "--resume", *ARGS]) == 0
    with h5py.File(whole) as a, h5py.File(part) as b:
        by_time = {b["snapshots"][n].attrs["time"]: b["snapshots"][n] for n in b["snapshots"]}
        assert len(a["snapshots"]) == len(TIMES) + 2
        for name in a["snapshots"]:
            snap_a = a["snapshots"][name]
            snap_b = by_time[snap_a.attrs["time"]]
            assert snap_a.attrs["step"] == snap_b.attrs["step"]
            for field in ("rho", "u", "p", "e"):
                assert np.array_equal(snap_a[field][...], snap_b[field][...]), (name, field)
        for key in ("time", "dt", "mass", "momentum", "energy"):
            assert np.array_equal(a["diagnostics"][key][...], b["diagnostics"][key][...]), key
        for key in ("rho", "W", "E"):
            assert np.array_equal(a["checkpoint"][key][...], b["checkpoint"][key][...])


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_stop_signal_writes_the_state_and_resumes_bit_for_bit(tmp_path, uninterrupted, signum):
    part = tmp_path / "part.h5"
    code, err = signalled_run(part, signum)
    assert code == 130, err
    assert "interrupted (state written)" in err and "Traceback" not in err
    with h5py.File(part) as h5, h5py.File(uninterrupted) as whole:
        names = sorted(h5["snapshots"])
        last = h5["snapshots"][names[-1]]
        total = whole["snapshots"][sorted(whole["snapshots"])[-1]].attrs["step"]
        print(f"{signal.Signals(signum).name}: stopped at step {last.attrs['step']} of {total}, t = {last.attrs['time']:.6g} s, {len(names)} snapshots")
        assert len(names) >= BEFORE_SIGNAL and 0 < last.attrs["step"] < total
        # the state at the signal (off the output times unless the signal came right after a snapshot), with its checkpoint
        assert last.attrs["time"] not in TIMES or last.attrs["time"] == TIMES[len(names) - 2]
        assert h5["checkpoint"].attrs["step"] == last.attrs["step"] and h5["checkpoint"].attrs["snapshot"] == len(names)
        assert len(h5["diagnostics"]["time"]) == last.attrs["step"]
    assert_resumed_equals(part, uninterrupted)


def test_killed_run_leaves_every_flushed_snapshot_and_resumes_bit_for_bit(tmp_path, uninterrupted):
    part = tmp_path / "part.h5"
    code, _ = signalled_run(part, signal.SIGKILL)
    assert code == -signal.SIGKILL
    listed = snapshots_in_sidecar(part)
    with h5py.File(part) as h5, h5py.File(uninterrupted) as whole:
        names = sorted(h5["snapshots"])
        print(f"SIGKILL: {len(names)} snapshots in the file, {listed} in the sidecar")
        assert len(names) >= BEFORE_SIGNAL and len(names) >= listed
        for name in names[:listed]:  # every snapshot the sidecar announced is complete and equal
            snap, ref = h5["snapshots"][name], whole["snapshots"][name]
            assert snap.attrs["time"] == ref.attrs["time"] and snap.attrs["step"] == ref.attrs["step"]
            for field in ("rho", "u", "p", "e"):
                assert np.array_equal(snap[field][...], ref[field][...])
        assert h5["checkpoint"].attrs["step"] == h5["snapshots"][names[h5["checkpoint"].attrs["snapshot"] - 1]].attrs["step"]
    assert_resumed_equals(part, uninterrupted)
