"""Regions of the initial state. A cell belongs to a region when its centre does.

Vectors have one entry per grid axis; coordinates in metres. In axisymmetric and
cylindrical grids, axis 0 is the radius.
"""

from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import Field, model_validator

from .base import KeyedValueError, StrictModel

Axis = Literal["x", "y", "z"]


class Box(StrictModel):
    """Axis-aligned box: lower <= x < upper on every axis."""

    lower: list[float]
    upper: list[float]

    @model_validator(mode="after")
    def _ordered(self):
        for d, (lo, hi) in enumerate(zip(self.lower, self.upper)):
            if not hi > lo:
                raise KeyedValueError(f"upper.{d}", f"{hi} must exceed lower[{d}] = {lo}", relative=True)
        return self

    def extent(self) -> list[tuple[float, float]]:
        return list(zip(self.lower, self.upper))

    def contains(self, centers: list[np.ndarray]) -> np.ndarray:
        inside = np.ones(np.broadcast_shapes(*(c.shape for c in centers)), dtype=bool)
        for c, lo, hi in zip(centers, self.lower, self.upper):
            inside &= (c >= lo) & (c < hi)
        return inside


def _round_extent(center: list[float], radius: float, axis: Optional[Axis]) -> list[tuple[float, float]]:
    """Per-axis (lower, upper) bounds of a ball or, along ``axis``, an infinite cylinder."""
    skip = "xyz".index(axis) if axis else -1
    return [(-math.inf, math.inf) if d == skip else (x0 - radius, x0 + radius) for d, x0 in enumerate(center)]


def _distance2(centers: list[np.ndarray], center: list[float], axis: Optional[Axis]) -> np.ndarray:
    """Squared distance from ``center`` (a point, or a line along ``axis`` through it)."""
    skip = "xyz".index(axis) if axis else -1
    return sum((c - x0) ** 2 for d, (c, x0) in enumerate(zip(centers, center)) if d != skip)


class Sphere(StrictModel):
    """Ball |x - center| < radius (a disc in 2D, an interval in 1D)."""

    center: list[float]
    radius: float = Field(gt=0.0, description="[m]")

    def extent(self) -> list[tuple[float, float]]:
        return _round_extent(self.center, self.radius, None)

    def contains(self, centers):
        return _distance2(centers, self.center, None) < self.radius**2


class Cylinder(StrictModel):
    """Infinite cylinder of the given radius around the line along ``axis`` through ``center``."""

    axis: Axis
    center: list[float]
    radius: float = Field(gt=0.0, description="[m]")

    def extent(self) -> list[tuple[float, float]]:
        return _round_extent(self.center, self.radius, self.axis)

    def contains(self, centers):
        return _distance2(centers, self.center, self.axis) < self.radius**2


class Annulus(StrictModel):
    """Shell inner <= distance < outer: spherical without ``axis``, cylindrical with it."""

    center: list[float]
    inner: float = Field(ge=0.0, description="inner radius [m]")
    outer: float = Field(gt=0.0, description="outer radius [m]")
    axis: Optional[Axis] = None

    @model_validator(mode="after")
    def _ordered(self):
        if self.outer <= self.inner:
            raise ValueError("outer must exceed inner")
        return self

    def extent(self) -> list[tuple[float, float]]:
        return _round_extent(self.center, self.outer, self.axis)

    def contains(self, centers):
        r2 = _distance2(centers, self.center, self.axis)
        return (r2 >= self.inner**2) & (r2 < self.outer**2)


class Region(StrictModel):
    """Exactly one of ``box``, ``sphere``, ``cylinder``, ``annulus``."""

    box: Optional[Box] = None
    sphere: Optional[Sphere] = None
    cylinder: Optional[Cylinder] = None
    annulus: Optional[Annulus] = None

    @model_validator(mode="after")
    def _exactly_one(self):
        given = [name for name in type(self).model_fields if getattr(self, name) is not None]
        if len(given) != 1:
            raise ValueError(f"a region needs exactly one of box, sphere, cylinder, annulus (got {given or 'none'})")
        return self

    @property
    def kind(self) -> str:
        return next(name for name in type(self).model_fields if getattr(self, name) is not None)

    @property
    def shape(self):
        return getattr(self, self.kind)

    def extent(self) -> list[tuple[float, float]]:
        """Per-axis (lower, upper) bounds of the shape [m] (infinite along a cylinder's axis)."""
        return self.shape.extent()

    def vectors(self) -> dict[str, list[float]]:
        """The shape's per-axis vectors by dotted key (``box.lower``), for dimension checks."""
        return {f"{self.kind}.{k}": getattr(self.shape, k) for k in ("lower", "upper", "center") if hasattr(self.shape, k)}
