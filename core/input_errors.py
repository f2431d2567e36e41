"""Messages of refused input: pydantic validation errors turned into one
:class:`~shockmix.errors.SceneError` that names the dotted key, shows the value given and,
for a misspelt name or key, suggests the nearest known one (``did you mean ...?``)."""

from __future__ import annotations

import re
import types
import typing
from typing import Any, Iterable, Optional

from pydantic import BaseModel, ValidationError

from .errors import SceneError, did_you_mean, one_of, shown

#: error types whose pydantic input is the enclosing mapping, not the offending value
_NO_VALUE = ("missing", "union_tag_not_found")


def _members(annotation) -> tuple[list, Optional[str]]:
    """The alternatives of ``annotation`` (``Annotated``/``Optional``/``Union`` unwrapped,
    ``None`` dropped) and the discriminator of a tagged union."""
    tag = None
    while typing.get_origin(annotation) is typing.Annotated:
        annotation, *meta = typing.get_args(annotation)
        tag = next((m.discriminator for m in meta if getattr(m, "discriminator", None)), tag)
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        members = []
        for arg in typing.get_args(annotation):
            if arg is not type(None):
                inner, inner_tag = _members(arg)
                members += inner
                tag = tag or inner_tag
        return members, tag
    return [annotation], tag


def _tag_value(model, tag: str):
    """The literal value of ``tag`` in a tagged-union member ``model``."""
    field = getattr(model, "model_fields", {}).get(tag)
    args = typing.get_args(field.annotation) if field is not None else ()
    return args[0] if len(args) == 1 else None


def locate(root: type[BaseModel], loc: Iterable) -> tuple[list[str], Any]:
    """The dotted parts of a pydantic error location without the tags pydantic inserts
    for tagged unions (``materials.gas.ideal_gas.gamma`` -> ``materials.gas.gamma``), and
    the annotation found there (``None`` where the walk loses the type)."""
    parts, annotation = [], root
    for part in loc:
        members, tag = _members(annotation) if annotation is not None else ([], None)
        if tag is not None and len(members) > 1:
            chosen = next((m for m in members if _tag_value(m, tag) == part), None)
            if chosen is not None:
                annotation = chosen
                continue
        node = members[0] if len(members) == 1 else None
        parts.append(str(part))
        if isinstance(node, type) and issubclass(node, BaseModel):
            field = node.model_fields.get(str(part))
            annotation = None if field is None else _annotated(field)
        elif typing.get_origin(node) in (list, tuple, dict):
            args = typing.get_args(node)
            if typing.get_origin(node) is tuple and args and args[-1] is not Ellipsis:
                annotation = args[part] if isinstance(part, int) and part < len(args) else None
            else:
                annotation = args[-1] if args else None
        else:
            annotation = None
    return parts, annotation


def _annotated(field):
    """A pydantic field's annotation with its discriminator, if any, re-attached."""
    if field.discriminator:
        return typing.Annotated[field.annotation, field]
    return field.annotation


def _fields_at(annotation) -> list[str]:
    members = _members(annotation)[0] if annotation is not None else []
    models = [m for m in members if isinstance(m, type) and issubclass(m, BaseModel)]
    return list(models[0].model_fields) if len(models) == 1 else []


def _quoted(text: str) -> list[str]:
    return re.findall(r"'([^']*)'", text)


def describe(item: dict, root) -> tuple[Optional[str], str]:
    """(dotted key, message) of one pydantic error ``item`` of the model (or type) ``root``."""
    kind, ctx, value = item["type"], item.get("ctx", {}), item.get("input")
    parts, _ = locate(root, item["loc"])
    cause = ctx.get("error")
    if getattr(cause, "key", None):
        key = cause.key if not getattr(cause, "relative", False) else ".".join([*parts, cause.key])
        return key, str(cause)
    if kind == "extra_forbidden":
        _, parent = locate(root, item["loc"][:-1])
        known = _fields_at(parent)
        name = parts[-1]
        hint = did_you_mean(name, known) if known else ""
        listed = f"; known keys: {', '.join(known)}" if known else ""
        return ".".join(parts), f"unknown key {name!r} (value {shown(value)}){hint or listed}"
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        tag = ctx["discriminator"].strip("'")
        key = ".".join([*parts, tag])
        if kind == "union_tag_not_found":
            return key, f"missing; give one of {_tags(root, item['loc'], tag)}"
        return key, one_of(ctx["tag"], _quoted(ctx["expected_tags"]))
    if kind == "literal_error":
        options = _quoted(ctx["expected"])
        if options and isinstance(value, str):
            return ".".join(parts), one_of(value, options)
    message = str(cause) if cause is not None else item["msg"]
    if kind not in _NO_VALUE:
        message += f"; got {shown(value)}"
    return ".".join(parts) or None, message


def _tags(root, loc, tag) -> str:
    _, annotation = locate(root, loc)
    members, _ = _members(annotation)
    return ", ".join(repr(_tag_value(m, tag)) for m in members)


#: order of the errors of one input: a misspelt key before the missing key it stands for
_PRIORITY = {"extra_forbidden": 0, "missing": 2}


def validation_error(err: ValidationError, root) -> SceneError:
    """``err`` (from validating the model or type ``root``) as a :class:`SceneError` keyed
    by its first error; the others follow in the message, one per line."""
    items = sorted(err.errors(), key=lambda item: _PRIORITY.get(item["type"], 1))
    # required keys missing beside another error of the same mapping (a misspelt key or
    # preset, whose values would have filled them) are listed on one line
    blamed = {item["loc"][:-1] for item in items if item["type"] != "missing"}
    missing = {}
    for item in items:
        if item["type"] == "missing" and item["loc"][:-1] in blamed:
            missing.setdefault(item["loc"][:-1], []).append(str(item["loc"][-1]))
    found = [describe(item, root) for item in items if not (item["type"] == "missing" and item["loc"][:-1] in blamed)]
    found += [(".".join(locate(root, loc)[0]), f"also missing {', '.join(names)}") for loc, names in missing.items()]
    key, message = found[0]
    message += "".join(f"\n  {k or '<scene>'}: {m}" for k, m in found[1:])
    return SceneError(message, key)
