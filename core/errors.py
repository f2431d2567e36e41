"""Exceptions raised by shockmix, with the CLI exit code each one maps to."""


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
