"""``shockmix info OUT.h5``: what a run file holds (scene, grid, snapshots, totals, summary)."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import SceneError
from ..summary import lines as summary_lines


def open_run_file(path):
    """``path`` opened read-only as a shockmix run file; SceneError (exit 2) when it is missing or is not one."""
    import h5py

    path = Path(path)
    if not path.is_file():
        raise SceneError(f"{path} does not exist")
    if path.suffix in (".yaml", ".yml", ".json"):
        raise SceneError(f"{path} is a scene file; this command reads the HDF5 file a run writes (shockmix run {path} -o OUT.h5)")
    try:
        h5 = h5py.File(path, "r")
    except OSError as err:
        raise SceneError(f"{path} is not an HDF5 file ({err})") from None
    if "snapshots" not in h5 or "scene" not in h5.attrs:
        h5.close()
        raise SceneError(f"{path} is not a shockmix run file (no /snapshots or scene attribute)")
    return h5


def info_lines(path) -> list[str]:
    with open_run_file(path) as h5:
        scene = json.loads(h5.attrs["scene"])
        grid = scene["grid"]
        out = [
            f"{path}: shockmix {h5.attrs.get('shockmix_version', '?')}",
            f"scene: {scene.get('description') or '(no description)'}",
            f"grid: {len(grid['cells'])}D {grid.get('geometry', 'cartesian')} {grid['cells']} cells, {grid['lower']} .. {grid['upper']} m; "
            f"materials: {', '.join(scene['materials'])}; t_end = {scene['run']['t_end']:g} s",
        ]
        names = sorted(h5["snapshots"])
        out.append(f"snapshots: {len(names)}, fields: {', '.join(_datasets(h5['snapshots'][names[-1]]))}")
        for name in names:
            a = h5["snapshots"][name].attrs
            momentum = ", ".join(f"{m:.6e}" for m in a["momentum"])
            out.append(f"  {name}  t = {a['time']:.6e} s  step {int(a['step']):>7d}  mass {a['mass']:.10e} kg  momentum [{momentum}] kg m/s  energy {a['energy']:.10e} J")
        if "summary" in h5:
            out.append("summary:")
            out += ["  " + line for line in summary_lines(json.loads(h5["summary"].attrs["json"]))]
        return out


def _datasets(group) -> list[str]:
    import h5py

    found = []
    group.visititems(lambda name, obj: found.append(name) if isinstance(obj, h5py.Dataset) and not name.startswith("inclusions") else None)
    return found
