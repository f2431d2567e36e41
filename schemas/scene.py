"""The scene model: grid, materials, initial state, boundaries, numerics, run, output.

The EOS part is a tagged union on ``eos`` built from the registry at composition time
(:func:`build_scene_model`), so installed plugins appear in it and in its JSON Schema.
All quantities are SI.
"""

from __future__ import annotations

import functools
import math
from typing import Annotated, Literal, Optional, Union

import numpy as np
from pydantic import Field, create_model, model_validator

from .base import KeyedValueError, StrictModel
from .regions import Region
from shockmix.errors import did_you_mean

Geometry = Literal["cartesian", "cylindrical", "axisymmetric", "spherical"]
#: number of grid axes of each curvilinear geometry (axis 0 is the radius r; axisymmetric: (r, z))
CURVILINEAR_AXES = {"cylindrical": 1, "axisymmetric": 2, "spherical": 1}
BoundaryKind = Literal["transmissive", "reflective", "periodic"]
FieldName = Literal["rho", "u", "v", "w", "p", "e", "E", "T", "c", "alpha", "Y", "mass"]
AXES = ("x", "y", "z")
VELOCITY_FIELDS = ("u", "v", "w")


def per_axis(n: int) -> str:
    return "1 entry, one per axis" if n == 1 else f"{n} entries, one per axis"


def unknown_material(name: str, materials) -> str:
    return f"unknown material {name!r}; the scene defines {sorted(materials)}{did_you_mean(name, materials)}"


class GridConfig(StrictModel):
    """Uniform grid: ``cells`` per axis between ``lower`` and ``upper`` [m]. In
    ``cylindrical`` (1D: r), ``axisymmetric`` (2D: r, z) and ``spherical`` (1D: r) grids axis 0
    is the radius, ``lower[0] >= 0``, and metrics are per radian of azimuth (per steradian in
    ``spherical`` grids)."""

    geometry: Geometry = Field("cartesian", description="cartesian; cylindrical (1D, axis 0 = r); axisymmetric (2D, axes r, z); spherical (1D, axis 0 = r)")
    cells: list[Annotated[int, Field(gt=0)]] = Field(min_length=1, max_length=3)
    lower: list[float]
    upper: list[float]

    @model_validator(mode="after")
    def _consistent(self):
        n = len(self.cells)
        for key in ("lower", "upper"):
            if len(getattr(self, key)) != n:
                raise KeyedValueError(f"grid.{key}", f"needs {per_axis(n)} of cells = {self.cells}; got {getattr(self, key)}")
        for d, (lo, hi) in enumerate(zip(self.lower, self.upper)):
            if not (hi > lo and math.isfinite(hi - lo)):
                raise KeyedValueError(f"grid.upper.{d}", f"{hi} must exceed lower[{d}] = {lo} (and both be finite)")
        axes = CURVILINEAR_AXES.get(self.geometry)
        if axes is not None:
            if n != axes:
                want = "1 axis (r)" if axes == 1 else "2 axes (r, z)"
                raise KeyedValueError("grid.cells", f"a {self.geometry} grid has {want}, got {n}")
            if not self.lower[0] >= 0.0:
                raise KeyedValueError("grid.lower", f"axis 0 of a {self.geometry} grid is the radius: lower[0] = {self.lower[0]} must be >= 0")
        return self


class Constituent(StrictModel):
    """One carrier material of a mixed cell: volume fraction and phase density."""

    material: str = Field(min_length=1)
    alpha: float = Field(gt=0.0, le=1.0, description="volume fraction [-]")
    rho: float = Field(gt=0.0, description="phase density [kg/m^3]")


class InitialEntry(StrictModel):
    """A painted part of the initial state: one ``material`` with ``rho``, or ``constituents``."""

    material: Optional[str] = Field(None, min_length=1)
    rho: Optional[float] = Field(None, gt=0.0, description="density [kg/m^3]")
    constituents: Optional[list[Constituent]] = Field(None, min_length=2)
    velocity: Optional[list[float]] = Field(None, description="[m/s], one entry per axis; zero when absent")
    p: float = Field(ge=0.0, description="pressure [Pa]")
    region: Optional[Region] = Field(None, description="the whole domain when absent")

    @model_validator(mode="after")
    def _one_kind(self):
        if (self.material is None) == (self.constituents is None):
            raise ValueError("give either material (with rho) or constituents")
        if self.material is not None and self.rho is None:
            raise ValueError("rho is required with material")
        if self.constituents is not None:
            if self.rho is not None:
                raise ValueError("rho belongs to each constituent, not to the entry")
            total = sum(c.alpha for c in self.constituents)
            if not math.isclose(total, 1.0, rel_tol=0.0, abs_tol=1e-9):
                raise ValueError(f"constituent volume fractions sum to {total}, not 1")
            names = [c.material for c in self.constituents]
            if len(set(names)) != len(names):
                raise ValueError(f"each material may appear once among the constituents, got {names}")
        return self


class InclusionConfig(StrictModel):
    """Small particles (PIC) of one material seeded in the cells whose centre lies in
    ``region``; they start at the carrier's pressure and velocity."""

    material: str = Field(description="the inclusions' material (not a carrier material of the initial state)")
    region: Optional[Region] = Field(None, description="the whole domain when absent")
    volume_fraction: float = Field(gt=0.0, lt=1.0, description="volume of each seeded cell the inclusions take [-]")
    per_cell: int = Field(1, ge=1, le=4096, description="particles per seeded cell")
    rho: float = Field(gt=0.0, description="initial density of the inclusions [kg/m^3]")


class ClosureConfig(StrictModel):
    """Base of every closure-rule parameter model (scene key ``closure``: the averaging stage
    of multi-material cells); a plugin's subclass declares the tag ``rule: Literal["<name>"]``."""

    rule: str
    tolerance: float = Field(1e-13, gt=0.0, le=1e-6, description="relative tolerance of the equilibrium solve [-]")
    max_iterations: int = Field(60, ge=1, description="iterations of the equilibrium solve per cell before it counts as unconverged")

    def settings(self) -> np.ndarray:
        """The solver's float64 settings ``[tolerance, max_iterations]`` (``ClosureRule.settings``)."""
        return np.array([self.tolerance, float(self.max_iterations)])


class BoundariesConfig(StrictModel):
    """Boundary kind of the lower and upper side of each axis."""

    x: Optional[tuple[BoundaryKind, BoundaryKind]] = None
    y: Optional[tuple[BoundaryKind, BoundaryKind]] = None
    z: Optional[tuple[BoundaryKind, BoundaryKind]] = None


class ArtificialViscosity(StrictModel):
    """Face viscous pressure q added to p_f in the Euler stage (and, in curvilinear grids, its
    cell mean to the hoop term), with du the jump of the normal velocity across the face:
    q = rho_f (a c_f + b |du|) |du| in compression (du < 0); in expansion (du > 0)
    q = -rho_f c_f du (expansion + strong_expansion du / (du + c_f)): a linear acoustic term
    and one that acts only in expansions near or beyond the sound speed, which keeps
    near-vacuum rarefactions positive."""

    a: float = Field(0.9, ge=0.0, description="linear (sound-speed) coefficient in compression [-]")
    b: float = Field(0.5, ge=0.0, description="quadratic coefficient in compression [-]")
    expansion: float = Field(0.0, ge=0.0, description="linear coefficient in expansion [-]; 0 keeps q compression-only")
    strong_expansion: float = Field(0.0, ge=0.0, description="coefficient s_x of the expansion term -s_x rho_f c_f du^2 / (du + c_f), which acts in expansions faster than sound [-]")


#: the artificial viscosity of order-1 scenes whose ``numerics`` has no ``artificial_viscosity`` key
#: (docs/numerics.md, "Default numerics": the coefficients that carry the stress suite)
DEFAULT_VISCOSITY = {"a": 0.7, "b": 0.5, "expansion": 0.0, "strong_expansion": 0.25}

#: the ``expansion`` coefficient of that default in scenes with inclusions: their cloud-in-cell
#: deposit drives an odd-even mode, which a linear term in compression only damps on every other
#: face (docs/numerics.md, "Grid-scale modes")
INCLUSION_EXPANSION = 0.5


#: the artificial heat flux coefficient h of order-1 single-material curvilinear scenes whose
#: ``numerics`` has no ``artificial_heat_flux`` key (docs/numerics.md, "Converging shocks: the axis and the centre")
DEFAULT_HEAT_FLUX = 0.5


class NumericsConfig(StrictModel):
    order: Literal[1, 2] = Field(1, description="1: the large-particles method of the paper; 2: second-order variant")
    limiter: Literal["minmod", "mc", "van_leer", "superbee"] = Field("mc", description="slope limiter of the second-order variant")
    artificial_viscosity: Optional[ArtificialViscosity] = Field(
        None,
        description=(
            f"absent at order 1: {DEFAULT_VISCOSITY}, with expansion {INCLUSION_EXPANSION} in scenes with inclusions; "
            "absent at order 2 (whose face Riemann problems dissipate) or null: none"
        ),
    )
    artificial_heat_flux: Optional[float] = Field(
        None,
        ge=0.0,
        le=0.5,
        description=(
            "coefficient h of the artificial heat flux H = h rho c (e_L - e_R) through faces in compression (after Noh 1987) [-]; "
            f"absent: {DEFAULT_HEAT_FLUX} at order 1 in single-material cylindrical, axisymmetric and spherical scenes, 0 otherwise; "
            "0: none; single-material scenes only; "
            "h <= 0.5 keeps its explicit step stable up to CFL 1"
        ),
    )

    @model_validator(mode="after")
    def _default_viscosity(self):
        """Order 1 without the key gets :data:`DEFAULT_VISCOSITY`: the paper's step amplifies
        acoustic modes about a rest state without it (docs/numerics.md). It stays a default, not
        a set value: ``model_dump(exclude_unset=True)`` leaves it out, so a scene validated again
        at order 2 gets order 2's default."""
        if "artificial_viscosity" not in self.model_fields_set and self.order == 1:
            self.__dict__["artificial_viscosity"] = ArtificialViscosity(**DEFAULT_VISCOSITY)
        return self


class RunConfig(StrictModel):
    t_end: float = Field(gt=0.0, description="end time [s]")
    cfl: float = Field(0.4, gt=0.0, le=1.0, description="Courant number [-]")
    max_steps: int = Field(1_000_000, ge=1)
    max_rejections: int = Field(10, ge=0, description="step retries with halved dt before giving up")
    on_anomaly: Literal["reject", "warn"] = Field(
        "reject",
        description="a step in which a mixed cell's closure did not converge or failed, or a phase transition found no admissible "
        "product: reject it and retry with half the dt, or accept it and count the anomaly (shockmix.anomalies)",
    )


class ProbeConfig(StrictModel):
    """A point whose cell's pressure, density and temperature are recorded every step."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$", description="label of the probe")
    point: list[float] = Field(description="[m], one entry per grid axis")


class OutputConfig(StrictModel):
    path: Optional[str] = Field(None, description="HDF5 file; no file is written when absent")
    fields: list[FieldName] = Field(default_factory=lambda: ["rho", "u", "p", "e"])
    times: list[float] = Field(default_factory=list, description="snapshot times [s] besides the initial and final state")
    precision: Literal["float64", "float32"] = Field("float64", description="of snapshot fields (checkpoints stay float64)")
    probes: list[ProbeConfig] = Field(default_factory=list, description="time histories of p, rho, T at points, every step")


class SceneBase(StrictModel):
    """Fields and cross-checks common to every scene model; ``materials`` is added per registry."""

    description: str = ""
    grid: GridConfig
    initial: list[InitialEntry] = Field(min_length=1)
    boundaries: BoundariesConfig
    numerics: NumericsConfig = NumericsConfig()
    run: RunConfig
    output: OutputConfig = OutputConfig()
    inclusions: list[InclusionConfig] = Field(default_factory=list, description="small particles (PIC) homogenized into the cells")

    @property
    def ndim(self) -> int:
        return len(self.grid.cells)

    @model_validator(mode="after")
    def _axis_boundary(self):
        """Curvilinear grids: the side r = 0 is the axis (the centre of a spherical grid), a
        reflective boundary (its face area is exactly 0); r is never periodic."""
        grid, sides = self.grid, self.boundaries.x
        if grid.geometry in CURVILINEAR_AXES and sides is not None:
            if "periodic" in sides:
                raise KeyedValueError("boundaries.x", f"axis 0 of a {grid.geometry} grid is the radius r, which cannot be periodic")
            if grid.lower[0] == 0.0 and sides[0] != "reflective":
                where = "centre" if grid.geometry == "spherical" else "axis"
                raise KeyedValueError("boundaries.x", f"the lower r side of a {grid.geometry} grid at r = 0 is the {where}: it must be reflective, got {sides[0]!r}")
        return self

    def _check_region(self, region: Optional[Region], key: str) -> None:
        """A region has one entry per grid axis in each vector and overlaps the domain."""
        if region is None:
            return
        n, grid = self.ndim, self.grid
        for name, vec in region.vectors().items():
            if len(vec) != n:
                raise KeyedValueError(f"{key}.{name}", f"needs {per_axis(n)} of the {n}D grid; got {vec}")
        for d, (lo, hi) in enumerate(region.extent()):
            if not (lo < grid.upper[d] and hi > grid.lower[d]):
                raise KeyedValueError(
                    f"{key}.{region.kind}",
                    f"the region lies outside the domain: it spans [{lo}, {hi}] along axis {AXES[d]}, the grid [{grid.lower[d]}, {grid.upper[d]}]",
                )

    @model_validator(mode="after")
    def _cross_references(self):
        n = self.ndim
        for d, axis in enumerate(AXES):
            sides = getattr(self.boundaries, axis)
            if d < n and sides is None:
                raise KeyedValueError(f"boundaries.{axis}", f"axis {axis} of the grid has no boundaries")
            if d >= n and sides is not None:
                raise KeyedValueError(f"boundaries.{axis}", f"the grid has {n} axis(es); there is no axis {axis}")
            if sides is not None and ("periodic" in sides) and sides[0] != sides[1]:
                raise KeyedValueError(f"boundaries.{axis}", "periodic needs both sides periodic")
        for i, entry in enumerate(self.initial):
            names = [entry.material] if entry.material is not None else [c.material for c in entry.constituents]
            for j, name in enumerate(names):
                if name not in self.materials:
                    key = f"initial.{i}.material" if entry.material is not None else f"initial.{i}.constituents.{j}.material"
                    raise KeyedValueError(key, unknown_material(name, self.materials))
            if entry.velocity is not None and len(entry.velocity) != n:
                raise KeyedValueError(f"initial.{i}.velocity", f"needs {per_axis(n)} of the {n}D grid; got {entry.velocity}")
            self._check_region(entry.region, f"initial.{i}.region")
        for i, inc in enumerate(self.inclusions):
            if inc.material not in self.materials:
                raise KeyedValueError(f"inclusions.{i}.material", unknown_material(inc.material, self.materials))
            self._check_region(inc.region, f"inclusions.{i}.region")
        for name in self.output.fields:
            if name in VELOCITY_FIELDS and VELOCITY_FIELDS.index(name) >= n:
                raise KeyedValueError("output.fields", f"{name!r} is not a velocity component of a {n}D grid")
        if "T" in self.output.fields:
            for name, cfg in self.materials.items():
                if getattr(cfg, "cv", 0.0) is None:
                    raise KeyedValueError(f"materials.{name}.cv", "output field T needs cv for every material")
        for k, probe in enumerate(self.output.probes):
            if len(probe.point) != n:
                raise KeyedValueError(f"output.probes.{k}.point", f"needs {per_axis(n)}; got {probe.point}")
            for d, x in enumerate(probe.point):
                if not self.grid.lower[d] <= x <= self.grid.upper[d]:
                    raise KeyedValueError(f"output.probes.{k}.point", f"{x} lies outside the grid along axis {d} [{self.grid.lower[d]}, {self.grid.upper[d]}]")
        if len({probe.name for probe in self.output.probes}) != len(self.output.probes):
            raise KeyedValueError("output.probes", "probe names must be unique")
        for k, t in enumerate(self.output.times):
            if not 0.0 < t <= self.run.t_end:  # t_end itself: the final snapshot, written once
                raise KeyedValueError(f"output.times.{k}", f"{t} is not inside (0, t_end = {self.run.t_end}]")
        return self


def tagged_union(models: list, tag: str):
    """Union of config models discriminated by ``tag``; the model itself when there is
    only one (pydantic cannot discriminate a one-member union)."""
    return models[0] if len(models) == 1 else Annotated[Union[tuple(models)], Field(discriminator=tag)]


@functools.cache
def eos_config_type(registry):
    """Tagged union (on ``eos``) of every registered EOS config model."""
    models = [spec.config_model for spec in registry.eos.values()]
    if not models:
        raise ValueError("no equation of state is registered")
    return tagged_union(models, "eos")


@functools.cache
def build_scene_model(registry) -> type[SceneBase]:
    """The scene model for ``registry``: ``materials`` maps names to EOS configs and, when
    such plugins are installed, ``sources`` lists source configs (tag: type), ``closure``
    picks the closure rule (tag: rule) and ``phase_diagrams`` lists phase diagrams (tag: type)."""
    fields = {
        "materials": (dict[str, eos_config_type(registry)], Field(min_length=1, description="material name -> EOS config (tag: eos)")),
    }
    sources = [spec.config_model for spec in registry["source"].values()]
    if sources:
        fields["sources"] = (list[tagged_union(sources, "type")], Field(default_factory=list, description="energy sources (tag: type)"))
    closures = [spec.config_model for spec in registry["closure"].values()]
    if closures:
        fields["closure"] = (
            Optional[tagged_union(closures, "rule")],
            Field(None, description="closure rule of the averaging stage in multi-material scenes (tag: rule); pressure_relaxation when absent"),
        )
    diagrams = [spec.config_model for spec in registry["phase_diagram"].values()]
    if diagrams:
        fields["phase_diagrams"] = (
            list[tagged_union(diagrams, "type")],
            Field(default_factory=list, description="phase transitions of the inclusions (tag: type)"),
        )
    return create_model("Scene", __base__=SceneBase, **fields)
