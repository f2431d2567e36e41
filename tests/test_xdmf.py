"""The XDMF sidecar read by VTK's ``vtkXdmfReader`` (what ParaView uses): every snapshot
at its time, with the requested arrays, the domain's bounds, and each cell's value at its
own x, y, z (x stays x) in 1D, 2D and 3D."""

import json

import h5py
import numpy as np
import pytest

from shockmix.cli import main

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

#: grids with a different extent and cell count on every axis, so that a swap of axes shows
GRIDS = {
    1: {"cells": [12], "lower": [-0.5], "upper": [1.5]},
    2: {"cells": [7, 5], "lower": [0.0, -1.0], "upper": [1.4, 2.0]},
    3: {"cells": [6, 5, 4], "lower": [0.0, -1.0, 2.0], "upper": [1.2, 1.5, 2.4]},
}


def blob_scene(ndim, path):
    """A dense off-centre ball in a gas at rest (no symmetry along any axis)."""
    grid = GRIDS[ndim]
    center = [lo + 0.3 * (hi - lo) for lo, hi in zip(grid["lower"], grid["upper"])]
    radius = 0.35 * min(hi - lo for lo, hi in zip(grid["lower"], grid["upper"]))
    return {
        "grid": grid,
        "materials": {"gas": {"eos": "ideal_gas", "gamma": 1.4}},
        "initial": [
            {"material": "gas", "rho": 1.0, "p": 1.0},
            {"material": "gas", "rho": 4.0, "p": 10.0, "region": {"sphere": {"center": center, "radius": radius}}},
        ],
        "boundaries": {axis: ["reflective", "transmissive"] for axis in "xyz"[:ndim]},
        "run": {"t_end": 0.02},
        "output": {"path": str(path), "fields": ["rho", "u", "p"], "times": [0.01]},
    }


def read_all(xdmf):
    """(time steps, {time: dataset}) of every snapshot read by vtkXdmfReader."""
    reader = vtk.vtkXdmfReader()
    reader.SetFileName(str(xdmf))
    reader.UpdateInformation()
    times = reader.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    out = {}
    for t in times:
        reader.UpdateTimeStep(t)
        data = reader.GetOutputDataObject(0).NewInstance()
        data.DeepCopy(reader.GetOutputDataObject(0))
        out[t] = data
    return list(times), out


@pytest.mark.parametrize("ndim", [1, 2, 3])
def test_vtk_reads_every_snapshot_with_x_kept_as_x(tmp_path, ndim):
    out = tmp_path / "blob.h5"
    scene = tmp_path / "blob.json"
    scene.write_text(json.dumps(blob_scene(ndim, out)))
    assert main(["run", str(scene)]) == 0
    times, datasets = read_all(out.with_suffix(".xdmf"))
    grid = GRIDS[ndim]
    spacing = [(hi - lo) / n for n, lo, hi in zip(grid["cells"], grid["lower"], grid["upper"])]
    with h5py.File(out) as h5:
        snapshots = [h5["snapshots"][name] for name in sorted(h5["snapshots"])]
        assert times == [s.attrs["time"] for s in snapshots] == [0.0, 0.01, 0.02]
        for snap, t in zip(snapshots, times):
            data = datasets[t]
            cells = data.GetCellData()
            names = sorted(cells.GetArrayName(i) for i in range(cells.GetNumberOfArrays()))
            assert names == ["p", "rho", "u"] and data.GetNumberOfCells() == np.prod(grid["cells"])
            bounds = np.array(data.GetBounds()).reshape(3, 2)
            # 1D: one row of square cells (y from 0 to dx); 2D: the plane z = 0
            want = [[lo, hi] for lo, hi in zip(grid["lower"], grid["upper"])] + {1: [[0.0, spacing[0]], [0.0, 0.0]], 2: [[0.0, 0.0]], 3: []}[ndim]
            np.testing.assert_allclose(bounds, want, rtol=0, atol=1e-12)
            # every cell carries the value the run file has at the cell's own position
            centres = vtk.vtkCellCenters()
            centres.SetInputData(data)
            centres.Update()
            xyz = vtk_to_numpy(centres.GetOutput().GetPoints().GetData())[:, :ndim]
            index = tuple(np.floor((xyz - grid["lower"]) / spacing).astype(int).T)
            for field in ("rho", "p"):
                stored = snap[field][...]
                assert np.unique(stored).size > 1  # the check can tell the axes apart
                assert np.array_equal(vtk_to_numpy(cells.GetArray(field)), stored[index]), field
