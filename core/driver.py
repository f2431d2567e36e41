"""Running a simulation with output: snapshots at the initial state, at
``output.times`` and at the end; the last good state is written before a numerical
failure or an interrupt propagates."""

from __future__ import annotations

from pathlib import Path

from .io.hdf5 import RunFile
from .simulation import Result, Simulation


def execute(sim: Simulation, path: str | Path | None = None, *, force: bool = False, resume: bool = False, observer=None) -> Result:
    """Run ``sim`` to its end, writing ``path`` (HDF5) when given; ``observer(sim)`` is
    called after each accepted step."""
    if path is None:
        return sim.run(observer)
    run_file = RunFile.resume(path, sim) if resume else RunFile.create(path, sim, force=force)
    last_written = None if resume else sim.n
    try:
        if not resume:
            run_file.write_snapshot(sim)
        times = set(sim.scene.output.times)
        with sim.threads():
            while sim.proceed:
                sim.step()
                if observer is not None:
                    observer(sim)
                if sim.t in times:
                    run_file.write_snapshot(sim)
                    last_written = sim.n
    finally:
        if last_written != sim.n:
            run_file.write_snapshot(sim)
        run_file.close(sim)
    return sim.result()
