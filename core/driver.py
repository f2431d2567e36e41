"""Running a simulation with output: snapshots at the initial state, at
``output.times`` and at the end, each flushed to disk with its checkpoint; the last good
state is written before a numerical failure or an interrupt (SIGINT or SIGTERM, taken
between steps) propagates."""

from __future__ import annotations

from pathlib import Path

from .signals import stop_between_steps
from .simulation import Result, Simulation


def execute(sim: Simulation, path: str | Path | None = None, *, force: bool = False, resume: bool = False, observer=None) -> Result:
    """Run ``sim`` to its end, writing ``path`` (HDF5) when given; ``observer(sim)`` is
    called after each accepted step."""
    run_file = None
    if path is not None:
        from .io.hdf5 import RunFile  # h5py only where there is a file to write

        run_file = RunFile.resume(path, sim) if resume else RunFile.create(path, sim, force=force)
    last_written = None if resume else sim.n
    # False when a second signal cut a write short: the file keeps its last snapshot. A step
    # cut short leaves the accepted state as it was (the step builds a separate candidate),
    # so that state is still written
    consistent = True
    with stop_between_steps() as stop:
        try:
            if run_file is not None and not resume:
                run_file.write_snapshot(sim)
            times = set(sim.scene.output.times)
            with sim.threads():
                while sim.proceed:
                    if observer is None:
                        sim.advance()  # several steps where the scene has a fused step, up to the next output time
                    else:
                        sim.step()
                        observer(sim)
                    if run_file is not None and sim.t in times:
                        try:
                            run_file.write_snapshot(sim)
                        except KeyboardInterrupt:
                            consistent = False
                            raise
                        last_written = sim.n
                    stop.check()
        finally:
            if run_file is not None:
                if consistent and last_written != sim.n:
                    run_file.write_snapshot(sim)
                run_file.close(sim)
    return sim.result()
