"""HDF5 output of a run.

Layout::

    /                      attrs: shockmix_version, scene (JSON), plugins (JSON)
    /grid/x, /grid/y, /grid/z       cell centres [m]
    /snapshots/NNNN        attrs: time [s], step, mass [kg], momentum [kg m/s] (per axis), energy [J]
        rho, u, ..., T     one dataset per requested field, shaped like the grid
        alpha/<material>   volume fraction per constituent (output field ``alpha``; likewise
                           ``Y/<material>`` mass fraction, ``mass/<material>`` mass per cell [kg])
        inclusions/        where there are inclusions: positions (n, ndim) [m], mass [kg],
                           volume [m^3], material (index into attrs materials), phase
                           (product mass fraction [-])
    /checkpoint            the full float64 state (rho, W, E) of the latest snapshot,
                           attrs time, step, snapshot (next index), dt_history, for --resume
    /grid/nodes            node coordinates [m] of the XDMF sidecar (:func:`~shockmix.io.xdmf.node_coordinates`)
    /diagnostics           time, dt, mass, momentum, energy per accepted step; boundary_flux
                           (steps x [mass, momentum per axis, energy]: cumulative net outflow);
                           probes (steps x probes x fields, attrs names, fields) with output.probes;
                           anomalies (steps x kinds, attrs names; shockmix.anomalies)
    /summary               the result summary (:mod:`shockmix.summary`): one scalar or vector
                           dataset per entry, nested groups as in ``result.summary``; attrs
                           json (the whole summary), axes

Every dataset carries a ``units`` attribute (SI; "1" for dimensionless; extensive
quantities are per radian (steradian in spherical grids) in curvilinear grids).

``0000`` is the initial state and the last snapshot the final one. Each snapshot is
flushed to disk with its checkpoint (a run killed between snapshots leaves a readable
file holding every snapshot so far, resumable with ``--resume``). The per-step datasets
of ``/diagnostics`` are chunked and grow by the steps since the previous snapshot (they
are not rewritten); a run killed in mid-write may leave them longer than the checkpoint's
step count, and ``--resume`` cuts them back. Next to ``run.h5`` an XDMF file
``run.xdmf``, rewritten after each snapshot, lets ParaView open the snapshots.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from ..errors import SceneError
from ..metadata import version
from ..simulation import PROBE_FIELDS
from ..summary import summarize, unit_of
from .checks import check_output_path, check_resumable
from .xdmf import node_coordinates, snapshot_fields, snapshot_xml, write_xdmf


#: unit of every dataset the run file holds, by name (the part before "/" for per-material
#: fields); checkpoint and particle arrays by the same names
UNITS = {
    "x": "m", "y": "m", "z": "m", "rho": "kg/m^3", "u": "m/s", "v": "m/s", "w": "m/s", "W": "m/s", "p": "Pa",
    "e": "J/kg", "E": "J/kg", "T": "K", "c": "m/s", "cf": "m/s", "alpha": "1", "Y": "1", "mass": "kg",
    "time": "s", "dt": "s", "momentum": "kg m/s", "energy": "J", "boundary_flux": "kg | kg m/s (per axis) | J",
    "probes": "Pa | kg/m^3 | K (attrs fields)", "constituent_mass": "kg", "initial_constituents": "kg",
    "closure": "1 (columns: shockmix.mixture.STAT_KEYS)", "anomalies": "1 (counts per step; columns: attrs names)", "inclusions": "1", "converted": "kg", "reverted": "kg",
    "X": "1 | m^3/kg | J/kg (mixture layout: Y, phi, q per constituent; see shockmix.mixture)",
    "positions": "m", "volume": "m^3", "material": "1", "phase": "1",
    "inclusions_pos": "m", "inclusions_mass": "kg", "inclusions_mat": "1", "inclusions_prod": "1", "inclusions_frac": "1",
    "inclusions_v": "m^3/kg", "inclusions_en": "J/kg", "inclusions_alive": "1",
    "inclusions_hist": "1 (the parent EOS's history value, e.g. the distension of p_alpha; 0 without)",
}


def units_of(name: str) -> str:
    """The ``units`` attribute of dataset ``name`` (:data:`UNITS`; "unspecified" for a name it lacks)."""
    return UNITS.get(name.partition("/")[0], "unspecified")


#: what ``h5py``'s ``create_dataset`` and ``attrs[...] = str`` use (intermediate groups, UTF-8
#: names, no modification times; a variable-length UTF-8 string), set up once: :func:`put`
#: calls the low-level API, at half the cost per dataset (about 1300 datasets per run of
#: the flagship scene)
_LCPL = h5py.h5p.create(h5py.h5p.LINK_CREATE)
_LCPL.set_create_intermediate_group(True)
_LCPL.set_char_encoding(h5py.h5t.CSET_UTF8)
_STRING = h5py.h5t.py_create(h5py.string_dtype(), logical=True)
_SCALAR = h5py.h5s.create(h5py.h5s.SCALAR)
#: rows per chunk of the growing diagnostics datasets
DIAGNOSTICS_CHUNK = 1024


def _dcpl(chunks=None):
    dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
    dcpl.set_obj_track_times(False)
    if chunks is not None:
        dcpl.set_chunk(chunks)
    return dcpl


_CONTIGUOUS = _dcpl()


def put(group, name: str, data, units: str | None = None, *, growing: bool = False) -> None:
    """Create dataset ``name`` in ``group`` with its ``units`` attribute; ``growing``: chunked
    and unlimited along the first axis (:func:`append`)."""
    data = np.asarray(data, order="C")
    if growing:
        space = h5py.h5s.create_simple(data.shape, (h5py.h5s.UNLIMITED, *data.shape[1:]))
        dcpl = _dcpl((DIAGNOSTICS_CHUNK, *data.shape[1:]))
    else:
        space, dcpl = (h5py.h5s.create_simple(data.shape) if data.ndim else _SCALAR), _CONTIGUOUS
    ds = h5py.h5d.create(group.id, name.encode(), h5py.h5t.py_create(data.dtype, logical=True), space, dcpl=dcpl, lcpl=_LCPL)
    if data.size:
        ds.write(h5py.h5s.ALL, h5py.h5s.ALL, data)
    set_attrs(ds, units=units or units_of(name))


def set_attrs(obj, **values) -> None:
    """Create the attributes ``values`` of the new object ``obj`` (an h5py object or its id)
    as ``obj.attrs.update(values)`` would (a ``str`` as a variable-length UTF-8 string),
    through the low-level API."""
    oid = obj.id if isinstance(obj, h5py.HLObject) else obj
    for key, value in values.items():
        if isinstance(value, str):
            tid, data = _STRING, np.array(value, dtype=h5py.string_dtype())
        else:
            data = np.asarray(value, order="C")
            tid = h5py.h5t.py_create(data.dtype, logical=True)
        h5py.h5a.create(oid, key.encode(), tid, h5py.h5s.create_simple(data.shape) if data.ndim else _SCALAR).write(data)


def append(dsid, rows) -> None:
    """Append ``rows`` to the growing dataset ``dsid`` (low-level id; :func:`put` with ``growing``)."""
    rows = np.asarray(rows, order="C")
    if len(rows):
        n = dsid.shape[0]
        dsid.set_extent((n + len(rows), *rows.shape[1:]))
        space = dsid.get_space()
        space.select_hyperslab((n, *(0,) * (rows.ndim - 1)), rows.shape)
        dsid.write(h5py.h5s.create_simple(rows.shape), space, rows)


def write_summary(h5, summary: dict) -> None:
    """Replace ``/summary`` with ``summary``: nested groups, one dataset per entry with its unit."""
    if "summary" in h5:
        del h5["summary"]
    group = h5.create_group("summary")
    group.attrs["json"] = json.dumps(summary)

    def fill(g, mapping, keys):
        for key, value in mapping.items():
            if isinstance(value, dict):
                fill(g.create_group(key.replace("/", "_")), value, (*keys, key))
            elif isinstance(value, str) or isinstance(value, list) and value and isinstance(value[0], str):
                g.attrs[key] = value
            else:
                put(g, key, np.asarray(value, dtype=np.int64 if isinstance(value, int) else float), unit_of((*keys, key)))

    fill(group, summary, ())


#: groups of the latest checkpoint, and the suffix of their successors while being written
CHECKPOINT, DIAGNOSTICS, NEW = "checkpoint", "diagnostics", ".new"


class RunFile:
    """An open HDF5 run file; create with :meth:`create`, reopen with :meth:`resume`."""

    def __init__(self, path: Path, h5: h5py.File, fields, precision):
        self.path, self.h5, self.fields, self.dtype = path, h5, list(fields), np.dtype(precision)
        #: the XDMF ``<Grid>`` of each snapshot in the file
        self.nodes = h5["grid/nodes"].shape
        self.xdmf_grids = [snapshot_xml(path.name, name, group.attrs["time"], snapshot_fields(group), self.nodes) for name, group in h5["snapshots"].items()]
        #: rows of the per-step diagnostics in the file, and their datasets (low-level ids, by name)
        self.rows, self.diagnostics = 0, None

    @classmethod
    def create(cls, path, sim, *, force: bool = False) -> "RunFile":
        path = check_output_path(path, force=force)
        try:
            h5 = h5py.File(path, "w")
        except OSError as err:
            raise SceneError(f"cannot write {str(path)!r}: {err}", "output.path") from None
        h5.attrs["shockmix_version"] = version()
        h5.attrs["scene"] = sim.scene.model_dump_json()
        h5.attrs["plugins"] = json.dumps([dict(zip(("name", "kind", "package", "version"), r)) for r in sim.registry.rows()])
        grid = h5.create_group("grid")
        for axis, x in zip("xyz", sim.grid.centers):
            put(grid, axis, x)
        put(grid, "nodes", node_coordinates(sim.grid), "m")
        h5.create_group("snapshots")
        out = sim.scene.output
        return cls(path, h5, out.fields, out.precision)

    @classmethod
    def resume(cls, path, sim) -> "RunFile":
        """Reopen ``path`` and load its checkpoint into ``sim`` (the scenes must agree
        on everything but :data:`.checks.RESUMABLE_KEYS`)."""
        path = Path(path)
        check_resumable(path, sim.scene)
        try:
            h5 = h5py.File(path, "a")
        except OSError as err:
            raise SceneError(f"cannot open {str(path)!r} to resume: {err}", "output.path") from None
        for name in (CHECKPOINT, DIAGNOSTICS):  # a successor a killed run left half written
            if name + NEW in h5:
                del h5[name + NEW]
        ck = h5["checkpoint"]
        steps = int(ck.attrs["step"])
        for ds in h5["diagnostics"].values():  # rows a run killed in mid-write appended past its checkpoint
            if ds.maxshape and ds.maxshape[0] is None and ds.shape[0] > steps:
                ds.resize(steps, axis=0)
        extras = {key: ck[key][...] for key in ck if key not in ("rho", "W", "E")}  # multi-material: X, p, c, cf
        sim.restore(ck["rho"][...], ck["W"][...], ck["E"][...], float(ck.attrs["time"]), steps, h5["diagnostics"], extras or None)
        if "peaks" in ck.attrs:
            sim.peaks.load(json.loads(ck.attrs["peaks"]))
            sim.wall = float(ck.attrs["wall"])
        if "nodes" not in h5["grid"]:  # a file written before the XDMF sidecar used node coordinates
            put(h5["grid"], "nodes", node_coordinates(sim.grid), "m")
        for name in list(h5["snapshots"]):
            if int(name) >= int(ck.attrs["snapshot"]):
                del h5["snapshots"][name]
        run = cls(path, h5, sim.scene.output.fields, sim.scene.output.precision)
        run._write_diagnostics(sim, DIAGNOSTICS + NEW)  # growing datasets (a file written before they grew holds fixed ones)
        run._replace(DIAGNOSTICS)
        run.rows = len(sim.diagnostics.time)
        return run

    @property
    def n_snapshots(self) -> int:
        return len(self.h5["snapshots"])

    def write_snapshot(self, sim) -> None:
        """Append a snapshot of the accepted state, replace the checkpoint, flush, and
        rewrite the XDMF sidecar: a killed run leaves every snapshot written so far."""
        name = f"{self.n_snapshots:04d}"
        group = self.h5["snapshots"].create_group(name)
        totals = sim.totals()
        set_attrs(group, time=sim.t, step=sim.n, mass=totals[0], momentum=totals[1:-1], energy=totals[-1])
        fields = []
        for field in sim.field_names(self.fields):  # "alpha" -> alpha/<material> per constituent
            data = sim.field(field).astype(self.dtype)
            put(group, field, data)
            fields.append((field, data.shape, data.dtype.itemsize))
        if sim.inclusions is not None:
            inc = group.create_group("inclusions")
            for key, data in sim.inclusions.snapshot().items():
                put(inc, key, data)
            inc.attrs["materials"] = json.dumps(sim.mixture.names)
        self.write_checkpoint(sim)
        fields.sort(key=lambda f: [part.encode() for part in f[0].split("/")])  # HDF5's order, as snapshot_fields reads them
        self.xdmf_grids.append(snapshot_xml(self.path.name, name, sim.t, fields, self.nodes))
        write_xdmf(self.path, self.xdmf_grids)

    def write_checkpoint(self, sim) -> None:
        """Append the steps since the previous checkpoint to /diagnostics and replace
        /checkpoint with the current state: written beside the previous one
        (``checkpoint.new``) and flushed, then moved into place and flushed again, so that
        the file on disk holds a complete checkpoint at every moment (space freed by the
        previous one is reused only after the flush that stops referencing it), and
        diagnostics at least as far as it (:meth:`resume` cuts them back to it)."""
        if self.diagnostics is None:
            self._write_diagnostics(sim, DIAGNOSTICS)
        else:
            for key, rows in sim.diagnostics_rows(self.rows).items():
                append(self.diagnostics[key], rows)
            self.h5[DIAGNOSTICS].attrs["rejected"] = sim.diagnostics.rejected
        self.rows = len(sim.diagnostics.time)
        ck = self.h5.create_group(CHECKPOINT + NEW)
        s, inner = sim.state, sim.grid.interior
        for key, value in {"rho": s.rho[inner], "W": np.moveaxis(s.W[(*inner, slice(None))], -1, 0), "E": s.E[inner], **sim.checkpoint_extras()}.items():
            put(ck, key, value)
        set_attrs(ck, time=sim.t, step=sim.n, snapshot=self.n_snapshots, peaks=json.dumps(sim.peaks.state()), wall=sim.wall)
        self.h5.flush()
        self._replace(CHECKPOINT)

    def _replace(self, name: str) -> None:
        """Move ``<name>.new`` over ``name`` and flush."""
        if name in self.h5:
            del self.h5[name]
        self.h5.move(name + NEW, name)
        self.h5.flush()

    def _write_diagnostics(self, sim, name: str) -> None:
        """Create group ``name`` holding the whole diagnostics of ``sim`` (per-step datasets growing)."""
        diag = self.h5.create_group(name)
        rows = sim.diagnostics_rows()
        for key, value in rows.items():
            put(diag, key, value, growing=True)
        self.diagnostics = {key: diag[key].id for key in rows}
        if sim.mixture is not None:
            put(diag, "initial_constituents", np.asarray(sim.diagnostics.initial_constituents, dtype=float))
        if "anomalies" in diag:
            diag["anomalies"].attrs["names"] = json.dumps(list(sim.anomalies.names))
        if "probes" in diag:
            diag["probes"].attrs.update(names=json.dumps([p.name for p in sim.scene.output.probes]), fields=json.dumps(list(PROBE_FIELDS)))
        diag.attrs.update(rejected=sim.diagnostics.rejected, initial=sim.diagnostics.initial)

    def close(self, sim) -> None:
        write_summary(self.h5, summarize(sim, sim.diagnostics.as_dict()))
        write_xdmf(self.path, self.xdmf_grids)
        self.h5.close()
