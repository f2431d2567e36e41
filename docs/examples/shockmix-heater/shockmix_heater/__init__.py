"""shockmix-heater: a shockmix source plugin (``sources: [{type: heater, ...}]``).

Deposits a power density ``power`` [W/m^3] into the cells of ``region`` from ``start`` to
``stop`` [s]: each step adds ``power dt / rho`` to the specific internal and total energy
of those cells and refreshes their pressure and sound speed through the material's EOS, so
the domain's total energy grows by exactly ``power * V_region`` per second (V_region: the
volume of the heated cells, per radian in curvilinear grids). Single-material scenes.
"""

from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from numba import njit
from pydantic import Field

from shockmix.plugin import NJIT, ComponentSpec, Region, SceneError, SceneSpec, SourceConfig, StageContext, hookimpl

SHOCKMIX_API = "1"
__version__ = "0.1"


class HeaterConfig(SourceConfig):
    """Constant power density deposited in a region over a time window."""

    type: Literal["heater"]
    power: float = Field(gt=0.0, description="deposited power per unit volume [W/m^3]")
    region: Optional[Region] = Field(None, description="the heated cells (centres inside); the whole domain when absent")
    start: float = Field(0.0, ge=0.0, description="start of the deposition [s]")
    stop: float = Field(float("inf"), gt=0.0, description="end of the deposition [s]")


@njit(**NJIT)
def deposit(cells, rho, e, E, power_dt):
    """e, E += power_dt / rho in the flat cell indices ``cells`` (padded Fortran-order arrays)."""
    for k in cells:
        de = power_dt / rho[k]
        e[k] += de
        E[k] += de


class HeaterStage:
    """The stage of one ``heater`` entry."""

    name = "heater"

    def __init__(self, ctx: StageContext, config: HeaterConfig):
        grid = ctx.grid
        self.config = config
        self.eos = ctx.make_eos(ctx.scene.materials[ctx.materials[0]])
        inside = np.zeros(grid.shape, dtype=bool, order="F")
        mesh = grid.mesh()
        inside[grid.interior] = True if config.region is None else np.broadcast_to(config.region.shape.contains(mesh), grid.cells3)
        self.cells = np.flatnonzero(inside.reshape(-1, order="F"))
        self.summary = f"heater: {config.power:g} W/m^3 into {self.cells.size} cell(s) from {config.start:g} s to {config.stop:g} s"

    def run(self, ctx: StageContext):
        t0, t1 = max(ctx.t, self.config.start), min(ctx.t + ctx.dt, self.config.stop)
        if t1 <= t0:
            return
        s = ctx.state
        flat = [a.reshape(-1, order="F") for a in (s.rho, s.e, s.E, s.p, s.c)]
        deposit(self.cells, flat[0], flat[1], flat[2], self.config.power * (t1 - t0))
        ctx.fill_ghosts(s.e)
        ctx.fill_ghosts(s.E)
        if self.eos.update_state(s.rho, s.e, s.p, s.c):
            ctx.reject("heater: heated cells left the admissible states of the EOS")


def build(config: HeaterConfig, ctx: StageContext) -> HeaterStage:
    if ctx.multi_material:
        raise SceneError("heater heats single-material scenes only", "sources")
    return HeaterStage(ctx, config)


def _demo() -> dict:
    """A closed box of air heated in its left tenth for 1 ms."""
    return {
        "description": "shockmix-heater: a closed box of air heated in its left tenth",
        "grid": {"cells": [100], "lower": [0.0], "upper": [1.0]},
        "materials": {"air": {"eos": "ideal_gas", "gamma": 1.4}},
        "initial": [{"material": "air", "rho": 1.2, "p": 1.0e5}],
        "boundaries": {"x": ["reflective", "reflective"]},
        "sources": [{"type": "heater", "power": 1.0e9, "region": {"box": {"lower": [0.0], "upper": [0.1]}}, "stop": 1.0e-3}],
        "run": {"t_end": 2.0e-3, "cfl": 0.4},
    }


@hookimpl
def shockmix_sources():
    yield ComponentSpec("heater", HeaterConfig, build, "constant power density deposited in a region")


@hookimpl
def shockmix_scenes():
    yield SceneSpec("heater-demo", _demo, "shockmix-heater: a closed box of air heated in its left tenth")
