"""Other codes for the work-precision benchmark, behind one interface: shockmix itself
(order 1 and 2), pyro2's ``compressible`` solver and PyClaw's classic solver.

Each :class:`Code` runs the Sod shock tube on N cells (and, where it can, the 2D Sedov
blast on N x N cells) from the initial data of shockmix's built-in scenes, and returns a
:class:`Run`: the wall time of the stepping loop only (set-up and the final copy-out
excluded), the number of steps and the density on the cells. The peers are optional
(``pip install -e ".[bench]"``, see docs/benchmarks/README.md); :func:`codes` returns the
ones that import here and :func:`missing` says why the others do not. Nothing is
installed from here. Only the peers' public APIs are called.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.metadata
import importlib.util
import math
import os
import tempfile
import time
from dataclasses import dataclass

import numpy as np

import shockmix
from shockmix.simulation import Simulation

#: the peers, in report order: (label, module to import, distribution, how to get it)
PEERS = (
    ("pyro2", "pyro", "pyro-hydro", 'pip install "pyro-hydro>=4.5"'),
    ("PyClaw", "clawpack.pyclaw", "clawpack", 'apt-get install gfortran; pip install clawpack  (builds from source)'),
)
#: pyro2 is 2D only: Sod runs on N x SOD_PYRO_NY cells, periodic in y
SOD_PYRO_NY = 4
#: the Sedov energy is deposited in the central SEDOV_CELLS x SEDOV_CELLS cells at every N
SEDOV_CELLS = 8


@dataclass
class Run:
    wall: float  # [s] of the stepping loop
    steps: int
    rho: np.ndarray  # on the cells, shaped (N,) or (N, N)


# ----------------------------------------------------------------- problems
@dataclass(frozen=True)
class Riemann1D:
    """A two-state shock tube, as in a shockmix scene (``sod``)."""

    lower: float
    upper: float
    x0: float
    gamma: float
    left: tuple[float, float, float]  # rho, u, p
    right: tuple[float, float, float]
    t_end: float

    @classmethod
    def from_scene(cls, name: str = "sod") -> "Riemann1D":
        sc = shockmix.load_scene(name)
        left, right = sc.initial[0], sc.initial[1]
        gamma = sc.materials[left.material].gamma
        assert sc.materials[right.material].gamma == gamma
        return cls(sc.grid.lower[0], sc.grid.upper[0], right.region.box.lower[0], gamma,
                   (left.rho, left.velocity[0], left.p), (right.rho, right.velocity[0], right.p), sc.run.t_end)

    def edges(self, n: int) -> np.ndarray:
        return np.linspace(self.lower, self.upper, n + 1)


@dataclass(frozen=True)
class Sedov2D:
    """The ``sedov-2d`` scene: a square domain of uniform gas at rest, with the blast
    energy ``E`` [J/m] as internal energy in the central ``SEDOV_CELLS``^2 cells at every N
    (the scene's choice at N = 200), so that the runs converge to the point blast."""

    half: float  # domain [-half, half]^2
    rho0: float
    p0: float
    gamma: float
    energy: float
    t_end: float

    @classmethod
    def from_scene(cls, name: str = "sedov-2d") -> "Sedov2D":
        sc = shockmix.load_scene(name)
        g, amb, hot = sc.grid, sc.initial[0], sc.initial[1]
        assert g.lower[0] == g.lower[1] == -g.upper[0] == -g.upper[1]
        box = hot.region.box
        area = (box.upper[0] - box.lower[0]) * (box.upper[1] - box.lower[1])
        gamma = sc.materials[amb.material].gamma
        energy = hot.p * area / (gamma - 1.0)  # the scene: p = (gamma-1) E / area
        return cls(g.upper[0], amb.rho, amb.p, gamma, energy, sc.run.t_end)

    def dx(self, n: int) -> float:
        return 2.0 * self.half / n

    def half_width(self, n: int) -> float:
        """Of the hot box, [m]."""
        return SEDOV_CELLS / 2 * self.dx(n)

    def p_hot(self, n: int) -> float:
        """Pressure in the hot box: the scene's at its N = 200."""
        return (self.gamma - 1.0) * self.energy / (2.0 * self.half_width(n)) ** 2

    def centers(self, n: int) -> np.ndarray:
        return -self.half + self.dx(n) * (np.arange(n) + 0.5)


# -------------------------------------------------------------------- codes
class Code:
    """One code under test. ``label``, ``version``, ``cfl``, ``settings`` (for the report);
    ``sod(problem, n)`` and, where ``has_2d``, ``sedov(problem, n)`` return a :class:`Run`.
    ``<problem>_fallback``, where set, is (description, label suffix, run function): what the
    benchmark runs instead when the default settings fail on that problem."""

    label = ""
    version = ""
    cfl = math.nan
    settings = ""
    has_2d = True

    def sod(self, problem: Riemann1D, n: int) -> Run:
        raise NotImplementedError

    def sedov(self, problem: Sedov2D, n: int) -> Run:
        raise NotImplementedError


class Shockmix(Code):
    has_2d = True

    def __init__(self, order: int, cfl: float | None = None):
        self.order = order
        self.limiter = None  # None: the scene's (default) limiter
        self.label = f"shockmix order {order}" + (f", CFL {cfl:g}" if cfl else "")
        self.version = importlib.metadata.version("shockmix")
        self.cfl = cfl or shockmix.load_scene("sod").run.cfl
        self.overrides = [f"run.cfl={cfl!r}"] if cfl else []
        num = self._scene("sod", 100).numerics
        self.settings = (f"`numerics.order={order}`" + (f", {num.limiter} limiter" if order == 2 else "")
                         + (f", CFL {cfl:g} (docs/numerics.md, \"Stable Courant numbers\")" if cfl else f", CFL {self.cfl:g} (the scenes' value)")
                         + ", 1 numba thread")
        if order == 2:
            #: what the benchmark runs where the default limiter fails on the blast
            self.sedov_fallback = ("the minmod limiter", "minmod", self._sedov_minmod)

    def _scene(self, name, n, extra=()):
        cells = f"[{n}]" if name == "sod" else f"[{n}, {n}]"
        limiter = [f"numerics.limiter={self.limiter}"] if self.limiter else []
        return shockmix.load_scene(name, [f"grid.cells={cells}", f"numerics.order={self.order}", *limiter, *self.overrides, *extra])

    @staticmethod
    def _run(scene) -> Run:
        sim = Simulation(scene)
        start = time.perf_counter()
        with sim.threads():
            while sim.proceed:
                sim.advance()
        wall = time.perf_counter() - start
        return Run(wall, sim.n, sim.field("rho").copy())

    def sod(self, problem, n):
        return self._run(self._scene("sod", n))

    def sedov(self, problem, n):
        w = problem.half_width(n)
        box = [f"initial.1.region.box.lower=[{-w!r}, {-w!r}]", f"initial.1.region.box.upper=[{w!r}, {w!r}]",
               f"initial.1.p={problem.p_hot(n)!r}"]
        return self._run(self._scene("sedov-2d", n, box))

    def _sedov_minmod(self, problem, n):
        self.limiter = "minmod"
        try:
            return self.sedov(problem, n)
        finally:
            self.limiter = None


@contextlib.contextmanager
def _in_scratch():
    """Run in a scratch folder: pyro2 writes ``inputs.auto`` and PyClaw ``pyclaw.log``
    into the working directory."""
    if not _SCRATCH:
        _SCRATCH.append(tempfile.TemporaryDirectory(prefix="shockmix-peers-"))
    here = os.getcwd()
    os.chdir(_SCRATCH[0].name)
    try:
        yield
    finally:
        os.chdir(here)


_SCRATCH: list = []


class Pyro2(Code):
    """pyro2's ``compressible`` solver (unsplit CTU, piecewise-linear reconstruction with its
    default limiter, HLLC), 2D only: Sod on N x 4 cells, periodic in y."""

    label = "pyro2"
    cfl = 0.8
    has_2d = True

    def __init__(self):
        import matplotlib

        matplotlib.use("Agg")  # pyro2 imports pyplot; no window
        with _in_scratch():
            from pyro import Pyro

        self._Pyro = Pyro
        self.version = importlib.metadata.version("pyro-hydro")
        rp = Pyro("compressible").rp
        self.defaults = {k: rp.get_param(k) for k in ("compressible.limiter", "compressible.riemann",
                                                       "compressible.use_flattening", "compressible.cvisc",
                                                       "driver.init_tstep_factor", "driver.max_dt_change")}
        d = self.defaults
        self.settings = (f"`compressible` solver, its defaults: limiter = {d['compressible.limiter']} "
                         f"(4th-order MC slopes), {d['compressible.riemann']} Riemann solver, flattening "
                         f"{d['compressible.use_flattening']}, cvisc = {d['compressible.cvisc']:g}, first step "
                         f"{d['driver.init_tstep_factor']:g} x CFL step; CFL {self.cfl:g}")

    def _common(self, t_end):
        return {"driver.cfl": self.cfl, "driver.tmax": t_end, "driver.max_steps": 10**8,
                "compressible.limiter": self.defaults["compressible.limiter"],  # not the Sod inputs file's 1
                "io.do_io": 0, "vis.dovis": 0, "driver.verbose": 0}

    def _run(self, p) -> Run:
        sim = p.get_sim()
        start = time.perf_counter()
        while not sim.finished():
            p.single_step()
        wall = time.perf_counter() - start
        return Run(wall, sim.n, np.array(p.get_var("density").v()))

    def sod(self, problem, n):
        (rl, ul, pl), (rr, ur, pr) = problem.left, problem.right
        assert problem.x0 == 0.5 * (problem.lower + problem.upper), "pyro2's sod puts the jump mid-domain"
        dx = (problem.upper - problem.lower) / n
        params = {**self._common(problem.t_end),
                  "mesh.nx": n, "mesh.ny": SOD_PYRO_NY, "mesh.xmin": problem.lower, "mesh.xmax": problem.upper,
                  "mesh.ymin": 0.0, "mesh.ymax": SOD_PYRO_NY * dx,
                  "mesh.xlboundary": "outflow", "mesh.xrboundary": "outflow",
                  "mesh.ylboundary": "periodic", "mesh.yrboundary": "periodic",
                  "eos.gamma": problem.gamma, "sod.direction": "x",
                  "sod.dens_left": rl, "sod.u_left": ul, "sod.p_left": pl,
                  "sod.dens_right": rr, "sod.u_right": ur, "sod.p_right": pr}
        with _in_scratch():
            p = self._Pyro("compressible")
            p.initialize_problem("sod", inputs_dict=params)
        run = self._run(p)
        rho = run.rho
        assert np.ptp(rho, axis=1).max() <= 1e-12 * rho.max(), "thin 2D Sod run not uniform in y"
        run.rho = rho.mean(axis=1)
        return run

    def sedov(self, problem, n):
        gamma, p0, p_hot, rho0, w = problem.gamma, problem.p0, problem.p_hot(n), problem.rho0, problem.half_width(n)

        def init_data(data, rp):
            g = data.grid
            dens, xmom, ymom, ener = (data.get_var(v) for v in ("density", "x-momentum", "y-momentum", "energy"))
            dens[:, :] = rho0
            xmom[:, :] = 0.0
            ymom[:, :] = 0.0
            hot = (np.abs(g.x2d) < w) & (np.abs(g.y2d) < w)
            ener[:, :] = np.where(hot, p_hot, p0) / (gamma - 1.0)

        params = {**self._common(problem.t_end),
                  "mesh.nx": n, "mesh.ny": n, "mesh.xmin": -problem.half, "mesh.xmax": problem.half,
                  "mesh.ymin": -problem.half, "mesh.ymax": problem.half,
                  **{f"mesh.{s}boundary": "outflow" for s in ("xl", "xr", "yl", "yr")},
                  "eos.gamma": gamma}
        with _in_scratch():
            p = self._Pyro("compressible")
            p.add_problem("shockmix_sedov", init_data)
            p.initialize_problem("shockmix_sedov", inputs_dict=params)
        return self._run(p)


class PyClaw(Code):
    """PyClaw's classic solver (Lax-Wendroff with wave limiters, Fortran kernels), 1D only."""

    label = "PyClaw"
    has_2d = False
    cfl = 0.9

    def __init__(self):
        with _in_scratch():  # the import opens pyclaw.log in the working directory
            from clawpack import pyclaw, riemann
        self._pyclaw, self._riemann = pyclaw, riemann
        self.version = importlib.metadata.version("clawpack")
        self.settings = ("`ClawSolver1D`, `riemann.euler_with_efix_1D` (Roe, Harten-Hyman entropy fix), "
                         f"MC limiter, order 2, Fortran kernels; cfl_desired {self.cfl:g}, cfl_max 1")

    def sod(self, problem, n):
        pyclaw = self._pyclaw
        solver = pyclaw.ClawSolver1D(self._riemann.euler_with_efix_1D)
        solver.kernel_language = "Fortran"
        solver.order = 2
        solver.limiters = pyclaw.limiters.tvd.MC
        solver.cfl_desired, solver.cfl_max = self.cfl, 1.0
        solver.max_steps = 10**8
        solver.bc_lower[0] = solver.bc_upper[0] = pyclaw.BC.extrap
        domain = pyclaw.Domain([pyclaw.Dimension(problem.lower, problem.upper, n, name="x")])
        state = pyclaw.State(domain, 3)
        g = problem.gamma
        state.problem_data["gamma"] = g
        state.problem_data["gamma1"] = g - 1.0
        x = state.grid.x.centers
        left = x < problem.x0
        (rl, ul, pl), (rr, ur, pr) = problem.left, problem.right
        rho, u, p = np.where(left, rl, rr), np.where(left, ul, ur), np.where(left, pl, pr)
        state.q[0, :], state.q[1, :], state.q[2, :] = rho, rho * u, p / (g - 1.0) + 0.5 * rho * u**2
        solution = pyclaw.Solution(state, domain)
        solver.setup(solution)
        speed = max(abs(v) + math.sqrt(g * pp / r) for r, v, pp in (problem.left, problem.right))
        solver.dt_initial = self.cfl * (problem.upper - problem.lower) / n / speed
        start = time.perf_counter()
        status = solver.evolve_to_time(solution, problem.t_end)
        wall = time.perf_counter() - start
        assert abs(solution.t - problem.t_end) <= 1e-12 * problem.t_end
        return Run(wall, int(status["numsteps"]), np.array(solution.state.q[0, :]))


_FACTORY = {"pyro2": Pyro2, "PyClaw": PyClaw}


def missing() -> list[tuple[str, str]]:
    """The peers that cannot be used here: (label, why and how to get it)."""
    out = []
    for label, module, dist, how in PEERS:
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):  # a parent package missing, or a None entry in sys.modules
            found = False
        if not found:
            out.append((label, f"`{module}` not importable (`{how}`, or `pip install -e \".[bench]\"`)"))
    return out


def codes() -> tuple[list[Code], list[tuple[str, str]]]:
    """shockmix order 1 and 2 (at the scenes' CFL 0.4, and order 2 at 0.6) and every peer that
    imports here; and the (label, reason) of those that do not."""
    found: list[Code] = [Shockmix(1), Shockmix(2), Shockmix(2, cfl=0.6)]
    absent = missing()
    for label, *_ in PEERS:
        if label in dict(absent):
            continue
        try:
            found.append(_FACTORY[label]())
        except Exception as err:  # broken install: report it, run the rest
            absent.append((label, f"import failed: {type(err).__name__}: {err}"))
    return found, absent
