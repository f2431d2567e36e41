"""Disk cache of CoolProp tables: HDF5 (h5py), one file per fluid, CoolProp version and
table settings (and :data:`~.layout.TABLE_FORMAT`), in ``$SHOCKMIX_CACHE_DIR``, else
``$XDG_CACHE_HOME/shockmix``, else ``~/.cache/shockmix``; written atomically."""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from .layout import TABLE_FORMAT
from .tables import build_table_params

CACHE_ENV = "SHOCKMIX_CACHE_DIR"


def cache_dir() -> Path:
    """``$SHOCKMIX_CACHE_DIR``, else ``$XDG_CACHE_HOME/shockmix``, else ``~/.cache/shockmix``."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "shockmix"


def coolprop_version(CP) -> str:
    import CoolProp

    return f"{CoolProp.__version__}+{CP.get_global_param_string('gitrevision')[:12]}"


def table_key(fluid: str, settings, version: str) -> tuple[str, dict]:
    meta = {"format": TABLE_FORMAT, "fluid": fluid, "coolprop": version, "settings": settings.model_dump()}
    return hashlib.sha256(json.dumps(meta, sort_keys=True).encode()).hexdigest()[:16], meta


def read_or_build(fluid: str, settings, key: str, meta: dict) -> tuple[np.ndarray, dict]:
    """The table of ``fluid`` for ``settings`` (cache key and metadata from :func:`table_key`)
    from the HDF5 cache, else built from HEOS and written to it atomically (``info["built"]``)."""
    import h5py

    path = cache_dir() / "coolprop" / f"{fluid}-{key}.h5"
    found = None
    if path.is_file():
        try:
            with h5py.File(path, "r") as f:
                if json.loads(f.attrs["meta"]) == meta:
                    found = np.array(f["params"][...]), json.loads(f.attrs["info"])
        except (OSError, KeyError, ValueError):
            found = None  # unreadable or foreign: rebuilt and replaced below
    if found is None:
        params, info = build_table_params(fluid, settings)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".h5.tmp")
        os.close(fd)
        try:
            with h5py.File(tmp, "w") as f:
                f.create_dataset("params", data=params, compression="gzip", compression_opts=1, shuffle=True)
                f.attrs["meta"] = json.dumps(meta, sort_keys=True)
                f.attrs["info"] = json.dumps(info)
            os.chmod(tmp, 0o644)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
        info = dict(info, built=True)
        found = params, info
    found[0].setflags(write=False)
    return found
