"""Exceptions raised by shockmix, with the CLI exit code each one maps to, and the
phrases of their messages (the value given, the nearest known name)."""

import difflib
from typing import Any, Iterable

#: longest rendering of a value given in a message [characters]
VALUE_CHARS = 80


def did_you_mean(word: Any, known: Iterable[str]) -> str:
    """``"; did you mean 'x'?"`` for the known name closest to ``word``, or ``""``."""
    match = difflib.get_close_matches(str(word), [str(k) for k in known], n=1, cutoff=0.6)
    return f"; did you mean {match[0]!r}?" if match else ""


def one_of(word: Any, known: Iterable[str]) -> str:
    """``"'x' is not one of 'a', 'b'; did you mean 'a'?"``."""
    known = list(known)
    return f"{word!r} is not one of {', '.join(repr(k) for k in known)}{did_you_mean(word, known)}"


def shown(value: Any) -> str:
    """``value`` as a message shows it (its repr, shortened to :data:`VALUE_CHARS`)."""
    text = repr(value)
    return text if len(text) <= VALUE_CHARS else text[: VALUE_CHARS - 3] + "..."



class ShockmixError(Exception):
    """Base class of every error shockmix raises on purpose."""

    exit_code = 1


class SceneError(ShockmixError):
    """Invalid input: a scene key, an override, a plugin name or an output path.

    ``key`` is the dotted path of the offending key (``"materials.gas.gamma"``),
    or ``None`` where no single key is to blame.
    """

    exit_code = 2

    def __init__(self, message: str, key: str | None = None):
        self.key = key
        super().__init__(f"{key}: {message}" if key else message)


class PluginConflictError(ShockmixError):
    """Two installed plugins claim the same name for the same kind of component."""

    exit_code = 2


class IncompatiblePluginError(ShockmixError):
    """An installed plugin declares a plugin-API version (``SHOCKMIX_API``) this shockmix does not provide."""

    exit_code = 2


class NumericalFailure(ShockmixError):
    """The solver could not produce an admissible state (after retries with smaller steps)."""

    exit_code = 3


class StepRejected(Exception):
    """Raised inside a step by a stage whose admissibility check failed; the step is retried."""


class PluginError(ShockmixError):
    """A plugin breaks its contract (e.g. a kernel that is not an importable numba function)."""
