"""Loading a scene: from a file (YAML or JSON), a mapping or a built-in scene name;
``dotted.key=value`` overrides; validation errors turned into :class:`SceneError`
naming the dotted key."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml
from pydantic import TypeAdapter, ValidationError

from shockmix.schemas import build_scene_model, eos_config_type

from .errors import SceneError, did_you_mean, shown
from .input_errors import validation_error
from .registry import Registry, default_registry


class SceneLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """YAML with YAML 1.2 floats: ``1e-9`` is a number (PyYAML's 1.1 rules want ``1.0e-9``);
    libyaml's parser where PyYAML has it (ten times faster than the pure-Python one)."""


SceneLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"), list("-+0123456789")
)


def read_yaml(text: str):
    """The value of a YAML document (a scene file, or the value of an override)."""
    return yaml.load(text, Loader=SceneLoader)


def _parse_failure(path: Path, err: Exception) -> str:
    """Where and why a scene file does not parse: ``line L, column C: problem``."""
    mark = getattr(err, "problem_mark", None)
    if mark is not None:
        return f"cannot parse {path}: line {mark.line + 1}, column {mark.column + 1}: {err.problem}"
    if isinstance(err, json.JSONDecodeError):
        return f"cannot parse {path}: line {err.lineno}, column {err.colno}: {err.msg}"
    return f"cannot parse {path}: {err}"


def read_scene_file(path: Path) -> dict:
    """The raw mapping of a ``.yaml``/``.yml``/``.json`` scene file."""
    text = path.read_text()
    try:
        data = json.loads(text) if path.suffix == ".json" else read_yaml(text)
    except (yaml.YAMLError, json.JSONDecodeError) as err:
        raise SceneError(_parse_failure(path, err)) from None
    if not isinstance(data, dict):
        raise SceneError(f"{path} does not hold a mapping of scene keys; got {type(data).__name__} {data!r:.60}")
    return data


def raw_scene(source: str | Path | Mapping, registry: Registry) -> dict:
    """A deep copy of the raw scene mapping named by ``source``."""
    if isinstance(source, Mapping):
        return copy.deepcopy(dict(source))
    path = Path(source)
    if path.is_file():
        return read_scene_file(path)
    name = str(source)
    if name in registry.scenes:
        return copy.deepcopy(registry.scenes[name].load())
    raise SceneError(
        f"{name!r} is neither a scene file nor a built-in scene{did_you_mean(name, registry.scenes)}"
        f" (built-in scenes: {', '.join(registry.scenes)})"
    )


def parse_override(text: str) -> tuple[list[str], Any]:
    """``"run.t_end=0.1"`` -> (["run", "t_end"], 0.1); the value is read as YAML."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise SceneError(f"override {text!r} is not of the form dotted.key=value")
    return key.split("."), read_yaml(value)


def apply_override(data: dict, path: list[str], value: Any) -> None:
    """Set ``data[path]`` in place; list entries are addressed by index."""
    node = data
    for depth, part in enumerate(path[:-1]):
        try:
            node = node[int(part)] if isinstance(node, list) else node.setdefault(part, {})
        except (IndexError, TypeError, ValueError, AttributeError):
            raise SceneError(f"no such key to override (it holds {shown(node)})", ".".join(path[: depth + 1])) from None
    last = path[-1]
    try:
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
    except (IndexError, ValueError, TypeError):
        raise SceneError(f"no such key to override (it holds {shown(node)})", ".".join(path)) from None


def load_scene(source: str | Path | Mapping, overrides: Iterable[str] = (), registry: Registry | None = None, **values):
    """The validated scene model of ``source`` (file path, built-in name or mapping).

    ``overrides`` are ``"dotted.key=value"`` strings; keyword ``values`` are the same with
    ``__`` for the dots (``run__t_end=0.1``).
    """
    registry = registry or default_registry()
    data = raw_scene(source, registry)
    for text in overrides:
        apply_override(data, *parse_override(text))
    for key, value in values.items():
        apply_override(data, key.split("__"), value)
    model = build_scene_model(registry)
    try:
        return model.model_validate(data)
    except ValidationError as err:
        raise validation_error(err, model) from None


def eos_config(config: Mapping, registry: Registry):
    """Validate one EOS configuration mapping against the registry's EOS models."""
    union = eos_config_type(registry)
    try:
        return TypeAdapter(union).validate_python(dict(config))
    except ValidationError as err:
        raise validation_error(err, union) from None


def scene_json_schema(registry: Registry) -> str:
    """The JSON Schema of the scene format with the registry's plugins, as indented JSON."""
    return json.dumps(build_scene_model(registry).model_json_schema(), indent=2) + "\n"


def build_eos(config, registry: Registry):
    """The EOS object of a validated EOS config."""
    return registry.eos[config.eos].build(config)
