"""Checks of an output path that need no computation, run before the simulation is built
(so a refusal comes before any kernel compiles): an existing file without ``--force``, a
missing folder, a ``--resume`` of a file that holds another scene or no checkpoint."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import SceneError

#: run keys that may differ between a stored run and its continuation
RESUMABLE_KEYS = ("t_end", "max_steps")


def check_output_path(path, *, force: bool = False) -> Path:
    """``path`` if a run file may be created there, else a :class:`SceneError` saying why: a
    ``.xdmf`` name (the sidecar's), a directory, a missing folder, or a file that exists
    (without ``force``)."""
    path = Path(path)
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


def check_resume_source(path) -> Path:
    """Refuse to resume from a ``path`` that is not a file."""
    path = Path(path)
    if not path.is_file():
        raise SceneError(f"{path} does not exist: nothing to resume", "output.path")
    return path


def check_resumable(path, scene) -> None:
    """Refuse to resume from ``path`` unless it holds a checkpoint of ``scene`` (equal but
    for :data:`RESUMABLE_KEYS`)."""
    import h5py

    path = check_resume_source(path)
    try:
        with h5py.File(path, "r") as h5:
            stored = json.loads(h5.attrs["scene"])
            has_checkpoint = "checkpoint" in h5
    except (OSError, KeyError) as err:
        raise SceneError(f"{path} is not a shockmix run file ({err})", "output.path") from None
    given = json.loads(scene.model_dump_json())
    for data in (stored, given):
        for key in RESUMABLE_KEYS:
            data["run"].pop(key)
    if stored != given:
        raise SceneError(f"the scene differs from the one stored in {path} (only run.t_end and run.max_steps may change on resume)", "output.path")
    if not has_checkpoint:
        raise SceneError(f"{path} holds no checkpoint", "output.path")
