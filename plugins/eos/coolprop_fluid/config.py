"""Scene configuration of the CoolProp plugin: ``{eos: coolprop, fluid: ..., table: {...}}``."""

from __future__ import annotations

import difflib
import functools
from typing import ClassVar, Literal, Optional

from pydantic import Field, field_validator

from shockmix.plugin import EOSConfig, StrictModel

from .heos import HEOS, coolprop, default_T_min


class TableSettings(StrictModel):
    """Size and bounds of the CoolProp table (defaults: relative errors of p and c below
    1e-4 in liquid and vapour away from the critical point; see the package docstring)."""

    n_rho_vapour: int = Field(400, ge=8, description="ln-density nodes from rho_min to the critical density (vapour and supercritical gas)")
    n_rho_dense: int = Field(200, ge=8, description="ln-density nodes of the dense supercritical block (above the critical density)")
    n_e: int = Field(160, ge=8, description="energy nodes per density of the vapour and dense supercritical blocks")
    n_liquid_rows: int = Field(240, ge=8, description="energy rows of the liquid block")
    n_liquid_rho: int = Field(120, ge=8, description="density nodes per row of the liquid block")
    n_sat: int = Field(400, ge=16, description="nodes of the saturation curve (two-phase dome)")
    n_bot: int = Field(1000, ge=16, description="nodes of each piece of the liquid block's reference curve")
    boundary_refine: int = Field(8, ge=1, description="saturated-liquid boundary nodes per liquid row")
    stretch: float = Field(0.25, gt=0.0, le=1.0, description="energy-node spacing at the lower boundary relative to the mean (xi = s (a + (1 - a) s))")
    T_min: Optional[float] = Field(None, gt=0.0, description="[K]; default the fluid's minimum (water: its density maximum, 277.15 K)")
    T_max: Optional[float] = Field(None, gt=0.0, description="[K]; default the fluid's maximum in CoolProp")
    p_max: Optional[float] = Field(None, gt=0.0, description="[Pa] at T_min, sets rho_max; default the fluid's maximum in CoolProp")
    rho_min: Optional[float] = Field(None, gt=0.0, description="[kg/m^3]; default the lower of rho_v(T_min) / 100 and the ideal-gas density of 1 kPa at T_max")


#: named table sizes (``shockmix validate coolprop --size``); "default" is TableSettings()
SIZES = {
    "small": dict(n_rho_vapour=100, n_rho_dense=50, n_e=40, n_liquid_rows=60, n_liquid_rho=30, n_sat=150, n_bot=300, boundary_refine=8),
    "default": {},
}


@functools.lru_cache(maxsize=None)
def fluid_names() -> dict:
    """lower-case name or alias -> canonical CoolProp name, of the pure and pseudo-pure fluids."""
    CP = coolprop()
    names = {}
    for name in CP.get_global_param_string("FluidsList").split(","):
        names[name.lower()] = name
        for alias in CP.get_fluid_param_string(name, "aliases").split(","):
            if alias.strip():
                names.setdefault(alias.strip().lower(), name)
    return names


def canonical_fluid(name: str) -> str:
    """The canonical CoolProp name of ``name``; ValueError with close matches if unknown."""
    names = fluid_names()
    if name.lower() in names:
        return names[name.lower()]
    close = difflib.get_close_matches(name.lower(), list(names), n=5, cutoff=0.6)
    hint = f"; did you mean {', '.join(sorted({names[c] for c in close}))}?" if close else ""
    raise ValueError(f"unknown CoolProp fluid {name!r}{hint} (shockmix plugins lists the EOS; CoolProp.CoolProp.FluidsList() the fluids)")


class CoolPropConfig(EOSConfig):
    """A real fluid from CoolProp's Helmholtz-energy EOS (HEOS), tabulated on (ln rho, e)
    with a homogeneous-equilibrium two-phase dome; e.g. ``{eos: coolprop, fluid: Water}``."""

    eos: Literal["coolprop"]
    mode: Literal["table", "direct"] = Field("table", description="table: interpolated in numba kernels; direct: HEOS per state, a reference for make_eos (refused by a simulation)")
    fluid: str = Field(description="CoolProp fluid name or alias (Water, CO2, Nitrogen, ...)")
    out_of_table: Literal["error", "clamp"] = Field("error", description="states outside the table: an error naming the state, or clamped into it (counted)")
    table: TableSettings = Field(default_factory=TableSettings, description="size and bounds of the table (mode: table)")

    #: named table sizes (``table: {...}`` mappings; ``shockmix validate coolprop --size``)
    SIZES: ClassVar[dict] = SIZES

    @staticmethod
    def canonical_fluid(name: str) -> str:
        """The canonical CoolProp name of fluid ``name`` (ValueError with close matches if unknown)."""
        return canonical_fluid(name)

    @staticmethod
    def default_T_min(fluid: str) -> float:
        """The table's default T_min [K] of ``fluid``: its minimum, raised to the temperature of
        the saturated-liquid density maximum where that density is not monotone in T (water)."""
        return default_T_min(HEOS(coolprop(), canonical_fluid(fluid)))

    @field_validator("fluid")
    @classmethod
    def _known_fluid(cls, value, info):
        # imports CoolProp: runs only where a scene or make_eos uses eos: coolprop
        name = canonical_fluid(value)
        if info.data.get("mode", "table") == "table" and coolprop().get_fluid_param_string(name, "pure") != "true":
            raise ValueError(f"{name} is a pseudo-pure fluid (a mixture with a bubble and a dew curve); the table handles pure fluids only (mode: direct does not tabulate)")
        return value
