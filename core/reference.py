"""Reference documentation generated from the code: ``python -m shockmix.reference OUT``.

* ``OUT/scene.md``: the scene format from the JSON Schema of the scene model
  (:func:`scene_reference`): every top-level key, then every equation of state, closure
  rule, phase diagram and source of the registry with its parameters, units (the bracket
  of each description, SI), defaults and bounds; ``docs/reference/scene.md`` is the copy
  for the built-in plugins (a test keeps it fresh).
* ``OUT/api/``: HTML of the plugin API and its contracts (:data:`API_MODULES`), rendered
  from the docstrings by pdoc (``pip install -e ".[docs]"``); any warning fails the build.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

from .registry import Registry, default_registry
from .scene import scene_json_schema

#: the modules of the rendered API reference: the public API and the contracts it documents
API_MODULES = ("shockmix.plugin", "shockmix.hookspecs", "shockmix.specs", "shockmix.eos", "shockmix.stage_context", "shockmix.mixture")
#: plugin kinds: (registry kind, section title, the scene key that selects one)
KINDS = (
    ("eos", "Equations of state", "materials.<name>: {eos: <tag>, ...}"),
    ("closure", "Closure rules", "closure: {rule: <tag>, ...}"),
    ("phase_diagram", "Phase diagrams", "phase_diagrams: [{type: <tag>, ...}]"),
    ("source", "Sources", "sources: [{type: <tag>, ...}]"),
)
UNIT = re.compile(r"\[([^\]]*)\]")
BOUNDS = (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="), ("exclusiveMaximum", "<"), ("minItems", "items >="), ("maxItems", "items <="))


def _type(prop: dict) -> str:
    """A short type of a JSON Schema property."""
    if "$ref" in prop:
        return prop["$ref"].rsplit("/", 1)[-1]
    if "const" in prop:
        return f"`{prop['const']}`"
    if "enum" in prop:
        return " \\| ".join(f"`{v}`" for v in prop["enum"])
    if "anyOf" in prop:
        return " or ".join(_type(p) for p in prop["anyOf"] if p.get("type") != "null")
    if prop.get("type") == "array":
        return f"list of {_type(prop.get('items', {}))}"
    if prop.get("type") == "object" and isinstance(prop.get("additionalProperties"), dict):
        return f"mapping of {_type(prop['additionalProperties'])}"
    return prop.get("type", "any")


def _bounds(prop: dict) -> str:
    parts = [f"{sign} {prop[key]:g}" for key, sign in BOUNDS if key in prop]
    for alt in prop.get("anyOf", ()):
        parts += [f"{sign} {alt[key]:g}" for key, sign in BOUNDS if key in alt]
    return ", ".join(parts)


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def fields_table(schema: dict) -> list[str]:
    """Markdown rows (key, type, unit, default, bounds, description) of an object schema."""
    required = set(schema.get("required", ()))
    rows = ["| key | type | unit | default | bounds | description |", "|---|---|---|---|---|---|"]
    for key, prop in schema.get("properties", {}).items():
        description = prop.get("description", "")
        unit = UNIT.search(description)
        default = "required" if key in required else json.dumps(prop["default"]) if "default" in prop else ""
        rows.append(
            f"| `{key}` | {_cell(_type(prop))} | {_cell(unit.group(1) if unit else '')} | {_cell(default)} | {_cell(_bounds(prop))} | {_cell(description)} |"
        )
    return rows


def _section(title: str, schema: dict, level: str = "###") -> list[str]:
    out = [f"{level} {title}", ""]
    if schema.get("description"):
        out += [schema["description"].strip(), ""]
    return out + fields_table(schema) + [""]


def scene_reference(registry: Registry) -> str:
    """The scene format reference (Markdown) for the plugins of ``registry``."""
    scene = json.loads(scene_json_schema(registry))
    defs = scene.get("$defs", {})
    out = [
        "# Scene format reference",
        "",
        "Generated from the JSON Schema of the scene format (`shockmix schema`) by `python -m shockmix.reference`;",
        "do not edit. SI units throughout; *unit* is the bracket of each description.",
        "",
        "## Top-level keys",
        "",
        *fields_table(scene),
        "",
    ]
    components = {kind: {tag: spec.config_model.model_json_schema() for tag, spec in registry[kind].items()} for kind, _, _ in KINDS}
    own = {name for schemas in components.values() for schema in schemas.values() for name in [schema["title"], *schema.get("$defs", {})]}
    out += ["## Scene sections", ""]
    for name in sorted(set(defs) - own):
        out += _section(name, defs[name])
    for kind, title, key in KINDS:
        out += [f"## {title}", "", f"Selected by `{key}`.", ""]
        for tag, schema in components[kind].items():
            provider = registry.providers[kind, tag]
            origin = f" (package {provider})" if provider.version != "unversioned" else ""
            out += [f"### `{tag}`", "", f"{registry[kind][tag].summary}{origin}.", ""]
            out += _section("", schema)[2:]
            for name, nested in schema.get("$defs", {}).items():
                out += _section(f"`{tag}`: {name}", nested, "####")
    return "\n".join(out).rstrip() + "\n"


def build_api(out: Path) -> None:
    """Render :data:`API_MODULES` with pdoc into ``out``; any warning is an error."""
    import os
    import warnings

    os.environ.setdefault("PDOC_ALLOW_EXEC", "1")  # numba's import runs uname
    import pdoc

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pdoc.render.configure(docformat="restructuredtext", footer_text="shockmix plugin API")
        pdoc.pdoc(*API_MODULES, output_directory=out)
    problems = [w for w in caught if issubclass(w.category, UserWarning)]
    if problems:
        raise SystemExit("pdoc warnings (errors here):\n" + "\n".join(f"  {w.filename}:{w.lineno}: {w.message}" for w in problems))


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0] if argv else "docs/_build")
    out.mkdir(parents=True, exist_ok=True)
    (out / "scene.md").write_text(scene_reference(default_registry()))
    build_api(out / "api")
    print(f"wrote {out / 'scene.md'} and {out / 'api'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
