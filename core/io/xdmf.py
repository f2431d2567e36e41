"""XDMF sidecar describing the snapshots of a run file as a temporal collection of
structured grids with cell-centred attributes (ParaView's "XDMF Reader", VTK's
``vtkXdmfReader``).

XDMF lists array dimensions slowest first and takes the fastest one as VTK's x; the
run file's fields are C arrays shaped like the grid (x slowest). A co-rectilinear mesh
would therefore turn x into VTK's z, so the grid is described by its node coordinates
(``/grid/nodes``, shaped ``(nodes x, [nodes y, [nodes z,]] 2 or 3)``): every cell sits at
its own x, y, z whatever the index order. 1D grids are one row of square cells
(y from 0 to dx); 2D grids lie in the plane z = 0. Curvilinear grids are drawn with
r as x (and z as y).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def node_coordinates(grid) -> np.ndarray:
    """Coordinates of the grid's nodes [m], shaped ``(*node dims, max(ndim, 2))``."""
    axes = [lo + h * np.arange(n + 1) for lo, h, n in zip(grid.lower, grid.spacing, grid.cells)]
    if grid.ndim == 1:
        axes.append(np.array([0.0, grid.spacing[0]]))
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)


def snapshot_fields(group, prefix=""):
    """(path, shape, itemsize) of every field dataset of the snapshot ``group`` of a run
    file, nested groups (alpha/<material>) included."""
    for key, item in group.items():
        if key == "inclusions":
            continue
        if hasattr(item, "dtype"):
            yield prefix + key, item.shape, item.dtype.itemsize
        else:
            yield from snapshot_fields(item, f"{prefix}{key}/")


def _dims(shape) -> str:
    return " ".join(str(n) for n in shape)


def snapshot_xml(h5name: str, name: str, time: float, fields, nodes: tuple) -> str:
    """The ``<Grid>`` element of snapshot ``name`` at ``time`` [s] of the run file named
    ``h5name``, whose ``/grid/nodes`` (:func:`node_coordinates`) is shaped ``nodes``:
    ``fields`` are the snapshot's datasets as (path, shape, itemsize) (:func:`snapshot_fields`)."""
    attributes = "".join(
        f'    <Attribute Name="{field}" AttributeType="Scalar" Center="Cell">\n'
        f'     <DataItem Dimensions="{_dims(shape)}" NumberType="Float" Precision="{itemsize}" '
        f'Format="HDF">{h5name}:/snapshots/{name}/{field}</DataItem>\n    </Attribute>\n'
        for field, shape, itemsize in fields
    )
    geometry = "XY" if nodes[-1] == 2 else "XYZ"
    return (
        f'   <Grid Name="{name}" GridType="Uniform">\n'
        f'    <Time Value="{float(time)!r}"/>\n'
        f'    <Topology TopologyType="{len(nodes) - 1}DSMesh" Dimensions="{_dims(nodes[:-1])}"/>\n'
        f'    <Geometry GeometryType="{geometry}">\n'
        f'     <DataItem Dimensions="{_dims(nodes)}" NumberType="Float" Precision="8" Format="HDF">{h5name}:/grid/nodes</DataItem>\n'
        f"    </Geometry>\n{attributes}   </Grid>\n"
    )


def write_xdmf(path: Path, grids: list[str]) -> Path:
    """Write ``<path stem>.xdmf`` next to the HDF5 file ``path``: the temporal collection of
    the snapshots' ``grids`` (:func:`snapshot_xml`), replacing any previous file atomically."""
    text = (
        '<?xml version="1.0" ?>\n<Xdmf Version="3.0">\n <Domain>\n'
        f'  <Grid Name="run" GridType="Collection" CollectionType="Temporal">\n{"".join(grids)}  </Grid>\n </Domain>\n</Xdmf>\n'
    )
    out = path.with_suffix(".xdmf")
    partial = out.with_name(out.name + ".partial")
    partial.write_text(text)
    os.replace(partial, out)
    return out
