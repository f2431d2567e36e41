"""``shockmix new-plugin KIND NAME [--dir D]``: write a working plugin package skeleton.

The package ``shockmix-<name>`` (import name ``shockmix_<name>``) holds one component of
the kind (``eos``, ``closure``, ``phase_diagram`` or ``source``) named ``<name>``, a demo
scene ``<name>-demo`` (``_`` written ``-``) and its tests; it imports only :mod:`shockmix.plugin` and installs
with ``pip install -e shockmix-<name>``. The templates are ``shockmix/templates/<kind>``
(``string.Template`` files, ``${...}`` placeholders).
"""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path
from string import Template

from .errors import SceneError

#: kind -> one-line summary of the skeleton's component
KINDS = {
    "eos": "Noble-Abel gas, p = (gamma - 1) rho e / (1 - b rho)",
    "closure": "no relaxation: constituents keep their transported volumes and energies",
    "phase_diagram": "conversion of inclusions above a pressure threshold",
    "source": "constant power density deposited in a region",
}
NAME = re.compile(r"[a-z][a-z0-9_]*\Z")


def placeholders(kind: str, name: str) -> dict[str, str]:
    """The values of the templates' placeholders for component ``name`` of ``kind``."""
    camel = "".join(part.capitalize() for part in name.split("_"))
    return {
        "kind": kind, "name": name, "dist": "shockmix-" + name.replace("_", "-"), "package": "shockmix_" + name,
        "title": f"shockmix-{name.replace('_', '-')}", "summary": KINDS[kind], "scene": f"{name.replace('_', '-')}-demo",
        "config": camel + "Config", "stage": camel + "Stage", "diagram": camel + "Diagram", "eos_class": camel + "EOS",
    }


def render(kind: str, name: str) -> dict[str, str]:
    """Relative path -> text of every file of the package."""
    if kind not in KINDS:
        raise SceneError(f"unknown plugin kind {kind!r}; one of {', '.join(KINDS)}", "KIND")
    if not NAME.match(name):
        raise SceneError(f"{name!r} is not a component name: lower-case letters, digits and _, starting with a letter", "NAME")
    values = placeholders(kind, name)
    templates = resources.files("shockmix") / "templates"

    def fill(*parts: str) -> str:
        return Template(templates.joinpath(*parts).read_text()).substitute(values)

    package = values["package"]
    return {
        "pyproject.toml": fill("common", "pyproject.toml.tmpl"),
        "README.md": fill("common", "README.md.tmpl"),
        f"{package}/__init__.py": fill(kind, "package.py.tmpl"),
        f"tests/test_{package}.py": fill(kind, "test.py.tmpl"),
    }


def write(kind: str, name: str, directory: str | Path = ".") -> Path:
    """Write the package into ``directory``/shockmix-<name> (which must not exist); returns it."""
    files = render(kind, name)
    root = Path(directory) / placeholders(kind, name)["dist"]
    if root.exists():
        raise SceneError(f"{root} exists; choose another NAME or --dir", "--dir")
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


def main(args) -> int:
    """The ``shockmix new-plugin`` subcommand."""
    root = write(args.kind, args.name, args.dir)
    print(f"wrote {root}: pip install -e {root} && python -m pytest -q {root / 'tests'}")
    return 0
