"""HDF5 output of a run.

Layout::

    /                      attrs: shockmix_version, scene (JSON), plugins (JSON)
    /grid/x, /grid/y, /grid/z       cell centres [m]
    /grid/nodes            node coordinates [m] of the XDMF sidecar (:func:`~shockmix.io.xdmf.node_coordinates`)
    /snapshots/NNNN        attrs: time [s], step, mass [kg], momentum [kg m/s] (per axis), energy [J]
        rho, u, ..., T     one dataset per requested field, shaped like the grid
        alpha/<material>   volume fraction per constituent (output field ``alpha``; likewise
                           ``Y/<material>`` mass fraction, ``mass/<material>`` mass per cell [kg])
        inclusions/        where there are inclusions: positions (n, ndim) [m], mass [kg],
                           volume [m^3], material (index into attrs materials), phase
                           (product mass fraction [-])
    /checkpoint            the full float64 state (rho, W, E) of the latest snapshot,
                           attrs time, step, snapshot (next index), dt_history, for --resume
    /diagnostics           time, dt, mass, momentum, energy per accepted step; probes
                           (steps x probes x fields, attrs names, fields) with output.probes

``0000`` is the initial state and the last snapshot the final one. Each snapshot is
flushed to disk with its checkpoint (a run killed between snapshots leaves a readable
file holding every snapshot so far, resumable with ``--resume``). Next to ``run.h5`` an
XDMF file ``run.xdmf``, rewritten after each snapshot, lets ParaView open the snapshots.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from ..errors import SceneError
from ..simulation import PROBE_FIELDS
from .xdmf import node_coordinates, snapshot_xml, write_xdmf


def version() -> str:
    from importlib.metadata import PackageNotFoundError, version as dist_version

    try:
        return dist_version("shockmix")
    except PackageNotFoundError:
        return "unknown"


def writable(path: Path, force: bool) -> Path:
    """``path`` if a run file may be created there, else a :class:`SceneError` saying why."""
    given = repr(str(path))
    if path.suffix == ".xdmf":
        raise SceneError(f"{given} ends in .xdmf, the name of the run file's ParaView sidecar; use .h5", "output.path")
    if path.is_dir():
        raise SceneError(f"{given} is a directory; give a file name, e.g. {str(path / 'run.h5')!r}", "output.path")
    if not path.parent.is_dir():
        raise SceneError(f"the folder of {given}, {str(path.parent)!r}, does not exist", "output.path")
    if path.exists() and not force:
        raise SceneError(f"{given} exists; pass --force to overwrite it, or choose another path", "output.path")
    return path


#: groups of the latest checkpoint, and the suffix of their successors while being written
CHECKPOINT, DIAGNOSTICS, NEW = "checkpoint", "diagnostics", ".new"

#: run keys that may differ between a stored run and its continuation
RESUMABLE_KEYS = ("t_end", "max_steps")


class RunFile:
    """An open HDF5 run file; create with :meth:`create`, reopen with :meth:`resume`."""

    def __init__(self, path: Path, h5: h5py.File, fields, precision):
        self.path, self.h5, self.fields, self.dtype = path, h5, list(fields), np.dtype(precision)
        #: the XDMF ``<Grid>`` of each snapshot in the file
        self.xdmf_grids = [snapshot_xml(path.name, group) for group in h5["snapshots"].values()]

    @classmethod
    def create(cls, path, sim, *, force: bool = False) -> "RunFile":
        path = writable(Path(path), force)
        try:
            h5 = h5py.File(path, "w")
        except OSError as err:
            raise SceneError(f"cannot write {str(path)!r}: {err}", "output.path") from None
        h5.attrs["shockmix_version"] = version()
        h5.attrs["scene"] = sim.scene.model_dump_json()
        h5.attrs["plugins"] = json.dumps([dict(zip(("name", "kind", "package", "version"), r)) for r in sim.registry.rows()])
        grid = h5.create_group("grid")
        for axis, x in zip("xyz", sim.grid.centers):
            grid[axis] = x
        grid["nodes"] = node_coordinates(sim.grid)
        h5.create_group("snapshots")
        out = sim.scene.output
        return cls(path, h5, out.fields, out.precision)

    @classmethod
    def resume(cls, path, sim) -> "RunFile":
        """Reopen ``path`` and load its checkpoint into ``sim`` (the scenes must agree
        on everything but :data:`RESUMABLE_KEYS`)."""
        path = Path(path)
        if not path.is_file():
            raise SceneError(f"{path} does not exist: nothing to resume", "output.path")
        try:
            h5 = h5py.File(path, "a")
        except OSError as err:
            raise SceneError(f"cannot open {str(path)!r} to resume: {err}", "output.path") from None
        stored = json.loads(h5.attrs["scene"])
        given = json.loads(sim.scene.model_dump_json())
        for scene in (stored, given):
            for key in RESUMABLE_KEYS:
                scene["run"].pop(key)
        if stored != given:
            h5.close()
            raise SceneError(f"the scene differs from the one stored in {path} (only run.t_end and run.max_steps may change on resume)", "output.path")
        if "checkpoint" not in h5:
            h5.close()
            raise SceneError(f"{path} holds no checkpoint", "output.path")
        for name in (CHECKPOINT, DIAGNOSTICS):  # a successor a killed run left half written
            if name + NEW in h5:
                del h5[name + NEW]
        ck = h5["checkpoint"]
        extras = {key: ck[key][...] for key in ck if key not in ("rho", "W", "E")}  # multi-material: X, p, c, cf
        sim.restore(ck["rho"][...], ck["W"][...], ck["E"][...], float(ck.attrs["time"]), int(ck.attrs["step"]), h5["diagnostics"], extras or None)
        if "nodes" not in h5["grid"]:  # a file written before the XDMF sidecar used node coordinates
            h5["grid"]["nodes"] = node_coordinates(sim.grid)
        for name in list(h5["snapshots"]):
            if int(name) >= int(ck.attrs["snapshot"]):
                del h5["snapshots"][name]
        return cls(path, h5, sim.scene.output.fields, sim.scene.output.precision)

    @property
    def n_snapshots(self) -> int:
        return len(self.h5["snapshots"])

    def write_snapshot(self, sim) -> None:
        """Append a snapshot of the accepted state, replace the checkpoint, flush, and
        rewrite the XDMF sidecar: a killed run leaves every snapshot written so far."""
        group = self.h5["snapshots"].create_group(f"{self.n_snapshots:04d}")
        totals = sim.totals()
        group.attrs.update(time=sim.t, step=sim.n, mass=totals[0], momentum=totals[1:-1], energy=totals[-1])
        for name in sim.field_names(self.fields):  # "alpha" -> alpha/<material> per constituent
            group.create_dataset(name, data=sim.field(name).astype(self.dtype))
        if sim.inclusions is not None:
            inc = group.create_group("inclusions")
            for name, data in sim.inclusions.snapshot().items():
                inc.create_dataset(name, data=data)
            inc.attrs["materials"] = json.dumps(sim.mixture.names)
        self.write_checkpoint(sim)
        self.xdmf_grids.append(snapshot_xml(self.path.name, group))
        write_xdmf(self.path, self.xdmf_grids)

    def write_checkpoint(self, sim) -> None:
        """Replace /checkpoint and /diagnostics with the current state: written beside the
        previous ones (``<name>.new``) and flushed, then moved into place and flushed again,
        so that the file on disk holds a complete checkpoint at every moment (space freed
        by the previous one is reused only after the flush that stops referencing it)."""
        ck = self.h5.create_group(CHECKPOINT + NEW)
        s, inner = sim.state, sim.grid.interior
        ck["rho"], ck["W"], ck["E"] = s.rho[inner], np.moveaxis(s.W[(*inner, slice(None))], -1, 0), s.E[inner]
        for key, value in sim.checkpoint_extras().items():
            ck[key] = value
        ck.attrs.update(time=sim.t, step=sim.n, snapshot=self.n_snapshots)
        diag = self.h5.create_group(DIAGNOSTICS + NEW)
        d = sim.diagnostics.as_dict()
        for key in ("time", "dt", "mass", "momentum", "energy"):
            diag[key] = d[key]
        for key, value in sim.diagnostics_extras().items():
            diag[key] = value
        if "probes" in diag:
            diag["probes"].attrs.update(names=json.dumps([p.name for p in sim.scene.output.probes]), fields=json.dumps(list(PROBE_FIELDS)))
        diag.attrs.update(rejected=d["rejected"], initial=sim.diagnostics.initial)
        self.h5.flush()
        for name in (CHECKPOINT, DIAGNOSTICS):
            if name in self.h5:
                del self.h5[name]
            self.h5.move(name + NEW, name)
        self.h5.flush()

    def close(self, sim) -> None:
        write_xdmf(self.path, self.xdmf_grids)
        self.h5.close()
