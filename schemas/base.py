"""Base models: every scene model forbids unknown keys and is immutable once validated."""

from typing import Optional

from pydantic import BaseModel, ConfigDict, Field


class KeyedValueError(ValueError):
    """A cross-check failure that knows the dotted key it is about: the full key from the
    scene's root, or with ``relative`` the key below the model that raised it."""

    def __init__(self, key: str, message: str, relative: bool = False):
        self.key, self.relative = key, relative
        super().__init__(message)


class StrictModel(BaseModel):
    """Unknown keys are errors (a typo must not be silently ignored), numbers are finite
    (nan and inf are refused where given, not found as an inadmissible state later);
    instances are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False)


class SourceConfig(StrictModel):
    """Base of every source parameter model (scene key ``sources``); a plugin's subclass
    declares the tag field ``type: Literal["<name>"]``."""

    type: str

    def added_materials(self) -> list[str]:
        """Carrier materials the source creates in the cells (e.g. detonation products) that
        the initial state need not paint; they join the scene's mixture."""
        return []


class EOSConfig(StrictModel):
    """Base of every EOS parameter model. A plugin's subclass declares the tag field
    ``eos: Literal["<name>"]`` and its parameters (SI units), each with a description."""

    eos: str
    spall_strength: Optional[float] = Field(
        None, gt=0.0,
        description="tension at which the material fails (spall): a cell whose equilibrium pressure falls below "
        "-spall_strength opens a void, which carries no tension until it closes again under compression "
        "(copper about 1.35e9, docs/numerics.md); absent: the material holds any tension its EOS admits [Pa]",
    )
