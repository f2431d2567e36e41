"""``shockmix scene show NAME``: a built-in scene as commented YAML that runs as a scene
file (``shockmix scene show sod > my.yaml && shockmix run my.yaml``)."""

from __future__ import annotations

import textwrap

import yaml

from .registry import Registry

#: the comment above each top-level key (SI units throughout)
KEY_COMMENTS = {
    "description": "what the scene models, with the sources of its set-up",
    "grid": "geometry (cartesian | cylindrical (1D r) | axisymmetric (2D r, z) | spherical (1D r)), cells per axis, lower and upper corner [m]",
    "materials": "material name -> EOS config, tagged by `eos` (shockmix plugins lists the EOS installed)",
    "initial": "painted in order, later entries win: material, rho [kg/m^3], velocity [m/s], p [Pa], region",
    "inclusions": "small particles (PIC) homogenized into the cells: material, volume fraction, particles per cell",
    "phase_diagrams": "phase transitions of the inclusions (tag: type)",
    "sources": "sources acting each step (tag: type), e.g. a programmed burn",
    "boundaries": "per axis [lower, upper]: transmissive | reflective | periodic",
    "closure": "closure rule of the mixed cells (tag: rule)",
    "numerics": "order 1 | 2, limiter, artificial viscosity q = rho (a c + b |du|) |du| in compression",
    "run": "t_end [s], Courant number cfl, max_steps, max_rejections",
    "output": "path (HDF5), fields, snapshot times [s] inside (0, t_end], probes",
}


def scene_yaml(name: str, registry: Registry) -> str:
    """The raw mapping of built-in scene ``name`` as YAML, one comment line above each
    top-level key (:data:`KEY_COMMENTS`) and a header saying how to use it."""
    data = registry.scenes[name].load()
    out = [
        f"# shockmix scene {name!r}: save this to a file, edit it, and run it with",
        "#   shockmix run FILE.yaml [-o OUT.h5] [--set dotted.key=value ...]",
        "# Units are SI. Every key is documented in docs/scene_format.md; shockmix schema prints the JSON Schema.",
    ]
    for key, value in data.items():
        out.append("")
        comment = KEY_COMMENTS.get(key)
        if comment:
            out += textwrap.wrap(comment, 96, initial_indent="# ", subsequent_indent="#   ")
        block = isinstance(value, (dict, list))  # nested values flow style at the leaves; a scalar plain
        out.append(yaml.safe_dump({key: value}, sort_keys=False, width=100, default_flow_style=None if block else False).rstrip())
    return "\n".join(out) + "\n"
