"""Pydantic models of a shockmix scene. The EOS union is composed from the plugin
registry by :func:`build_scene_model`; nothing here loads plugins at import."""

from .base import EOSConfig, KeyedValueError, SourceConfig, StrictModel
from .scene import ClosureConfig, SceneBase, build_scene_model, eos_config_type

__all__ = ["ClosureConfig", "EOSConfig", "SourceConfig", "KeyedValueError", "SceneBase", "StrictModel", "build_scene_model", "eos_config_type"]
