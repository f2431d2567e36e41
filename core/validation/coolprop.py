"""``shockmix validate coolprop``: relative errors of p, c and T of shockmix's fluid EOS
against CoolProp's Helmholtz-energy backend (HEOS) over a grid of states.

Models: the ``coolprop`` table (at the chosen size, for each ``--fluid``); ``ideal_gas``
for air and nitrogen (gamma = 1.4, c_v = R_s / 0.4); ``stiffened_gas`` fitted to liquid
water at 1e5 Pa, 300 K (:func:`shockmix.validation.fits.stiffened_gas_fit`);
``peng_robinson`` for methane and CO2.

States (per fluid, from HEOS' (p, T) flash; n x n per region, log-spaced in p):

* liquid: T_min <= T <= 0.98 T_c, p_sat(T) (1 + 1e-3) <= p <= 0.999 p_max
* vapour: T_min <= T <= 0.98 T_c, p_sat(T) / 50 <= p <= p_sat(T) / (1 + 1e-3)
* supercritical: 1.02 T_c <= T <= T_max, 1e4 Pa <= p <= 0.999 p_max
* near-critical: 0.98 T_c < T < 1.02 T_c, p_c / 2 <= p <= 2 p_c (outside the accuracy target)
* two-phase: T_min <= T <= 0.98 T_c, vapour fraction 0.01 ... 0.99 (HEOS' QT flash), for
  the table only; reference sound speed: the HEM (equilibrium) value, by central
  differences of HEOS' (rho, e) flash along the isentrope direction (de = p / rho^2 drho)

T_min is the table's (the fluid's minimum; water: its density maximum, 277.15 K), T_max
and p_max CoolProp's. States HEOS refuses (colder than the melting line) are left out.
Each model is evaluated at the reference state's (rho, e + offset), where the offset
aligns the model's energy zero with CoolProp's at a reference state (e_model - e_HEOS at
1e5 Pa, 300 K; zero for the table, which uses CoolProp's energies). Error: |x / x_HEOS - 1|.

Writes ``summary.csv`` and ``summary.md`` (max and median errors per model, fluid and
region), ``errors.csv.gz`` (every state) and one PNG per model and fluid into ``--out``.
"""

from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: the accuracy target of the table: liquid and vapour with |T - T_c| > 0.02 T_c
TARGET = 1e-4
TARGET_REGIONS = ("liquid", "vapour")
REGIONS = ("liquid", "vapour", "supercritical", "near-critical", "two-phase")
GRID = {"small": 10, "default": 40}
REFERENCE_STATE = (1e5, 300.0)


@dataclass
class States:
    """Reference states of one region: HEOS' p, T, rho, e, c (arrays)."""

    p: np.ndarray
    T: np.ndarray
    rho: np.ndarray
    e: np.ndarray
    c: np.ndarray
    Q: np.ndarray | None = None  # vapour mass fraction (two-phase states)


@dataclass
class Result:
    model: str
    fluid: str
    region: str
    states: States
    p: np.ndarray
    c: np.ndarray
    T: np.ndarray
    info: dict = field(default_factory=dict)

    def errors(self) -> dict:
        s = self.states
        return {q: np.abs(getattr(self, q) / getattr(s, q) - 1.0) for q in ("p", "c", "T")}

    def row(self) -> dict:
        err = self.errors()
        out = {"model": self.model, "fluid": self.fluid, "region": self.region, "states": int(self.states.p.size)}
        for q, v in err.items():
            finite = v[np.isfinite(v)]
            out[f"max_{q}"] = float(finite.max()) if finite.size else math.nan
            out[f"median_{q}"] = float(np.median(finite)) if finite.size else math.nan
        out["failed"] = int(np.sum(~(np.isfinite(err["p"]) & np.isfinite(err["c"]) & np.isfinite(err["T"]))))
        # the pressure error on the scale of the bulk modulus rho c^2 (p is a small difference in a liquid)
        s = self.states
        dpK = np.abs(self.p - s.p) / (s.rho * s.c**2)
        out["max_dp_K"] = float(np.nanmax(dpK)) if np.isfinite(dpK).any() else math.nan
        return out


def _cp():
    import CoolProp.CoolProp as CP

    return CP


def _coolprop_config(registry=None):
    """The config model of the installed ``coolprop`` EOS (its table sizes, fluid names and
    default T_min), from the registry: the core imports no plugin."""
    from shockmix.registry import default_registry

    return (registry or default_registry()).eos["coolprop"].config_model


def state_grid(fluid: str, n: int, T_min: float) -> dict[str, States]:
    """The reference states of ``fluid`` per region (see the module docstring)."""
    CP = _cp()
    AS = CP.AbstractState("HEOS", fluid)
    Tc, pc, T_max, p_max = AS.T_critical(), AS.p_critical(), AS.Tmax(), 0.999 * AS.pmax()

    def psat(T):
        AS.update(CP.QT_INPUTS, 0.0, T)
        return AS.p()

    plans = {}
    Ts = np.linspace(T_min + 1e-6, 0.98 * Tc, n)
    plans["liquid"] = [(p, T) for T in Ts for p in np.geomspace(psat(T) * (1 + 1e-3), p_max, n)]
    plans["vapour"] = [(p, T) for T in Ts for p in np.geomspace(psat(T) / 50, psat(T) / (1 + 1e-3), n)]
    plans["supercritical"] = [(p, T) for T in np.linspace(1.02 * Tc, T_max, n) for p in np.geomspace(1e4, p_max, n)]
    near = []
    for T in np.linspace(0.98 * Tc, 1.02 * Tc, n + 2)[1:-1]:
        ps = psat(T) if T < Tc else math.nan
        near += [(p, T) for p in np.geomspace(pc / 2, 2 * pc, n) if not abs(p / ps - 1) < 1e-3]
    plans["near-critical"] = near
    out = {}
    for region, plan in plans.items():
        rows = []
        for p, T in plan:
            try:
                AS.update(CP.PT_INPUTS, p, T)
                rows.append((p, T, AS.rhomass(), AS.umass(), AS.speed_sound()))
            except ValueError:
                continue  # e.g. colder than the melting line
        a = np.array(rows).reshape(-1, 5)
        out[region] = States(*a.T)
    rows = []
    for T in Ts:
        for Q in np.linspace(0.01, 0.99, n):
            AS.update(CP.QT_INPUTS, Q, T)
            rho, e, p = AS.rhomass(), AS.umass(), AS.p()
            rows.append((p, T, rho, e, hem_sound_speed(AS, CP, rho, e, p), Q))
    out["two-phase"] = States(*np.array(rows).T)
    return out


def hem_sound_speed(AS, CP, rho, e, p) -> float:
    """Equilibrium (HEM) sound speed of HEOS at a two-phase (rho, e): c^2 = (dp/drho)_s by
    differences of the (rho, e) flash along de = p / rho^2 drho; central, or one-sided
    (second order) where a neighbour is refused (e.g. solid next to the triple point)."""

    def pressure(k):
        d = k * 1e-6 * rho
        AS.update(CP.DmassUmass_INPUTS, rho + d, e + p / rho**2 * d)
        return AS.p()

    d = 1e-6 * rho
    try:
        c2 = (pressure(1) - pressure(-1)) / (2 * d)
    except ValueError:
        try:
            c2 = (-3 * p + 4 * pressure(1) - pressure(2)) / (2 * d)
        except ValueError:
            c2 = (3 * p - 4 * pressure(-1) + pressure(-2)) / (2 * d)
    return math.sqrt(c2) if c2 > 0 else math.nan


def _evaluate(eos, states: States, offset: float, model, fluid, region, info=None) -> Result:
    from shockmix.errors import NumericalFailure

    e = states.e + offset
    p, c, T = (np.full(states.p.size, np.nan) for _ in range(3))
    for k, (name, arr) in enumerate((("pressure", p), ("sound_speed", c), ("temperature", T))):
        try:
            arr[:] = getattr(eos, name)(states.rho, e)
        except NumericalFailure:  # out of the table: evaluate one by one, nan where out
            for i in range(states.p.size):
                try:
                    arr[i] = getattr(eos, name)(states.rho[i], e[i])
                except NumericalFailure:
                    arr[i] = math.nan
    return Result(model, fluid, region, states, p, c, T, info or {})


def energy_offset(eos, fluid: str) -> float:
    """e_model - e_HEOS at the reference state (1e5 Pa, 300 K)."""
    CP = _cp()
    AS = CP.AbstractState("HEOS", fluid)
    AS.update(CP.PT_INPUTS, *REFERENCE_STATE)
    return float(eos.state_from_pT(*REFERENCE_STATE)[1]) - AS.umass()


def run(fluids=("Water",), size: str = "default", out: Path | None = None, log=print) -> list[Result]:
    """Run the suite; write the report into ``out`` when given. Returns every Result."""
    import shockmix

    from .fits import stiffened_gas_fit

    n = GRID[size]
    coolprop_model = _coolprop_config()
    table = coolprop_model.SIZES[size]
    results: list[Result] = []
    grids: dict[str, dict] = {}
    t_min: dict[str, float] = {}

    def grid(fluid):
        if fluid not in grids:
            t_min[fluid] = coolprop_model.default_T_min(fluid)
            grids[fluid] = state_grid(fluid, n, t_min[fluid])
        return grids[fluid]

    for name in fluids:
        fluid = coolprop_model.canonical_fluid(name)
        start = time.perf_counter()
        eos = shockmix.make_eos({"eos": "coolprop", "fluid": fluid, "table": table})
        load = time.perf_counter() - start
        info = dict(eos.info, load_seconds=load, size_mb=eos.params.nbytes / 2**20, settings=size)
        log(f"coolprop table {fluid} ({size}): {info['nodes']} nodes, {info['size_mb']:.1f} MiB, built in {info['build_seconds']:.1f} s")
        for region, states in grid(fluid).items():
            results.append(_evaluate(eos, states, 0.0, "coolprop table", fluid, region, info))
    models = [
        ("ideal_gas", "Air", {"eos": "ideal_gas", "gamma": 1.4, "cv": 287.05 / 0.4}, ("vapour", "supercritical")),
        ("ideal_gas", "Nitrogen", {"eos": "ideal_gas", "gamma": 1.4, "cv": 8.314462618 / 0.0280134 / 0.4}, ("vapour", "supercritical")),
        ("stiffened_gas", "Water", None, ("liquid",)),
        ("peng_robinson", "Methane", {"eos": "peng_robinson", "chemical": "methane"}, ("liquid", "vapour", "supercritical", "near-critical")),
        ("peng_robinson", "CarbonDioxide", {"eos": "peng_robinson", "chemical": "CO2"}, ("liquid", "vapour", "supercritical", "near-critical")),
    ]
    for model, fluid, config, regions in models:
        info = {}
        if config is None:
            fit = stiffened_gas_fit(fluid, *REFERENCE_STATE)
            config = {k: fit[k] for k in ("eos", "gamma", "p_inf", "q", "cv")}
            info = {"fit at": "1e5 Pa, 300 K", **{k: fit[k] for k in ("gamma", "p_inf", "q", "cv")}}
        eos = shockmix.make_eos(config)
        offset = energy_offset(eos, fluid) if model != "stiffened_gas" else 0.0
        info["energy offset [J/kg]"] = offset
        if fluid == "Air":  # pseudo-pure: no saturation curve in the table sense; gas states only
            states = air_grid(n)
        else:
            states = grid(fluid)
        for region in regions:
            if region in states:
                results.append(_evaluate(eos, states[region], offset, model, fluid, region, info))
        log(f"{model} {fluid}: done")
    if out is not None:
        write_report(results, Path(out), size, fluids)
    return results


def air_grid(n: int) -> dict[str, States]:
    """Air (pseudo-pure in CoolProp): supercritical gas, 200-1000 K, 1e4 Pa - 1e7 Pa."""
    CP = _cp()
    AS = CP.AbstractState("HEOS", "Air")
    rows = []
    for T in np.linspace(200.0, 1000.0, n):
        for p in np.geomspace(1e4, 1e7, n):
            AS.update(CP.PT_INPUTS, p, T)
            rows.append((p, T, AS.rhomass(), AS.umass(), AS.speed_sound()))
    return {"supercritical": States(*np.array(rows).T)}


def summary_rows(results: list[Result]) -> list[dict]:
    return [r.row() for r in results]


def _fmt(x) -> str:
    return "n/a" if not np.isfinite(x) else f"{x:.2e}"


def write_report(results: list[Result], out: Path, size: str, fluids) -> None:
    import gzip

    out.mkdir(parents=True, exist_ok=True)
    with gzip.open(out / "errors.csv.gz", "wt", newline="") as f:
        w = csv.writer(f)
        w.writerow(["model", "fluid", "region", "p_ref", "T_ref", "rho", "e", "c_ref", "p", "c", "T", "err_p", "err_c", "err_T"])
        for r in results:
            s, err = r.states, r.errors()
            for i in range(s.p.size):
                w.writerow([r.model, r.fluid, r.region, *(f"{v:.12g}" for v in (s.p[i], s.T[i], s.rho[i], s.e[i], s.c[i], r.p[i], r.c[i], r.T[i])),
                            *(f"{v:.3e}" for v in (err["p"][i], err["c"][i], err["T"][i]))])
    rows = summary_rows(results)
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = [f"# CoolProp validation ({size} size)", "", "Relative errors |x / x_HEOS - 1| over the state grid (see `shockmix.validation.coolprop`).", ""]
    lines += ["| model | fluid | region | states | max p | median p | max c | median c | max T | median T | max abs(dp) / (rho c^2) | failed |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in summary_rows(results):
        lines.append(
            f"| {row['model']} | {row['fluid']} | {row['region']} | {row['states']} | {_fmt(row['max_p'])} | {_fmt(row['median_p'])} | "
            f"{_fmt(row['max_c'])} | {_fmt(row['median_c'])} | {_fmt(row['max_T'])} | {_fmt(row['median_T'])} | {_fmt(row['max_dp_K'])} | {row['failed']} |"
        )
    lines += ["", "*failed*: states where the model gives no finite p, c or T (outside its admissible states).",
              "*abs(dp) / (rho c^2)*: the pressure error on the scale of the bulk modulus; in a liquid p is a small difference",
              "of large terms, so the relative error of p of a simple model is large at low pressure even where this is small."]
    lines += ["", f"Target of the table: max relative error of p and c <= {TARGET:g} in liquid and vapour (|T - T_c| > 0.02 T_c).", ""]
    lines += ["| fluid | max p (liquid, vapour) | max c (liquid, vapour) | status |", "|---|---|---|---|"]
    for fluid in dict.fromkeys(r.fluid for r in results if r.model == "coolprop table"):
        rows = [r.row() for r in results if r.model == "coolprop table" and r.fluid == fluid and r.region in TARGET_REGIONS]
        mp, mc = max(r["max_p"] for r in rows), max(r["max_c"] for r in rows)
        ok = mp <= TARGET and mc <= TARGET and all(r["failed"] == 0 for r in rows)
        lines.append(f"| {fluid} | {mp:.2e} | {mc:.2e} | {'met' if ok else '**missed**'} |")
    tables = {(r.fluid): r.info for r in results if r.model == "coolprop table"}
    if tables:
        lines += ["", "Tables:", "", "| fluid | nodes | size [MiB] | build [s] | T_min [K] | T_max [K] | rho_min [kg/m^3] | rho_max [kg/m^3] |", "|---|---|---|---|---|---|---|---|"]
        for fluid, i in tables.items():
            lines.append(f"| {fluid} | {i['nodes']} | {i['size_mb']:.2f} | {i['build_seconds']:.1f} | {i['T_min']:.2f} | {i['T_max']:.0f} | {i['rho_min']:.3g} | {i['rho_max']:.1f} |")
    other = {(r.model, r.fluid): r.info for r in results if r.model != "coolprop table"}
    lines += ["", "Other models (energy offsets align e with HEOS at 1e5 Pa, 300 K):", ""]
    for (model, fluid), i in other.items():
        lines.append(f"* {model} {fluid}: " + ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}" for k, v in i.items()))
    pngs = plot_results(results, out)
    lines += ["", "Figures:", ""] + [f"![{p.stem}]({p.name})" for p in pngs]
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def plot_results(results: list[Result], out: Path) -> list[Path]:
    """One PNG per model and fluid: log10 of the relative errors of p, c, T over the (T, p)
    plane (single phase) and, for the table, over (T, vapour fraction) in the dome."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    groups: dict = {}
    for r in results:
        groups.setdefault((r.model, r.fluid), []).append(r)
    for (model, fluid), rs in groups.items():
        single = [r for r in rs if r.region != "two-phase"]
        dome = [r for r in rs if r.region == "two-phase"]
        nrow = 2 if dome else 1
        fig, axes = plt.subplots(nrow, 3, figsize=(13, 3.4 * nrow), squeeze=False, constrained_layout=True)
        for row, (group, ykey) in enumerate([(single, "p"), (dome, "Q")][:nrow]):
            for ax, q in zip(axes[row], ("p", "c", "T")):
                for r in group:
                    err = r.errors()[q]
                    y = getattr(r.states, ykey)
                    good = np.isfinite(err)
                    sc = ax.scatter(r.states.T[good], y[good], c=np.log10(np.maximum(err[good], 1e-16)), s=5, cmap="viridis", vmin=-12, vmax=0, linewidths=0)
                    if (~good).any():
                        ax.scatter(r.states.T[~good], y[~good], c="red", s=5, marker="s", linewidths=0)
                ax.set_xlabel("T [K]")
                if ykey == "p":
                    ax.set_yscale("log")
                    ax.set_ylabel("p [Pa]")
                else:
                    ax.set_ylabel("vapour mass fraction (two-phase)")
                ax.set_title(f"{model}, {fluid}: {q}", fontsize=10)
        fig.colorbar(sc, ax=axes, shrink=0.9, label="log10 |x / x_HEOS - 1| (red: no value)")
        path = out / f"{model.replace(' ', '_')}_{fluid}.png"
        fig.savefig(path, dpi=72)
        plt.close(fig)
        paths.append(path)
    return paths


def main(args) -> int:
    """The ``shockmix validate coolprop`` subcommand."""
    from shockmix.errors import ShockmixError

    for module, extra in (("CoolProp", "coolprop"), ("chemicals", "thermo"), ("matplotlib", "plot")):
        try:
            __import__(module)
        except ImportError:
            raise ShockmixError(f"shockmix validate coolprop needs {module}: pip install 'shockmix[{extra}]'") from None
    fluids = args.fluid or ["Water"]
    results = run(fluids, args.size, Path(args.out))
    rows = summary_rows(results)
    print(f"{'model':16s} {'fluid':14s} {'region':14s} {'states':>6s} {'max p':>9s} {'max c':>9s} {'max T':>9s}")
    for row in rows:
        print(f"{row['model']:16s} {row['fluid']:14s} {row['region']:14s} {row['states']:6d} {_fmt(row['max_p']):>9s} {_fmt(row['max_c']):>9s} {_fmt(row['max_T']):>9s}")
    print(f"wrote {Path(args.out) / 'summary.md'}, summary.csv, errors.csv.gz and figures")
    return 0


def reference_registry(registry=None):
    """A registry whose ``coolprop`` EOS is the direct HEOS wrapper, allowed in time steps.

    The validation path for whole runs: the EOS update of every cell and step is a Python
    loop calling CoolProp (some 50 us per cell; small grids only), never a numba kernel.
    ``Simulation(scene, reference_registry())`` runs a scene validated with the ordinary
    registry against HEOS itself; compare it with ``Simulation(scene)`` (the table)."""
    from types import MappingProxyType

    from shockmix.registry import Registry, default_registry
    from shockmix.specs import ComponentSpec

    registry = registry or default_registry()
    spec = registry.eos["coolprop"]

    def build_direct(config):
        eos = spec.build(config.model_copy(update={"mode": "direct"}))
        eos.allow_time_steps = True
        return eos

    eos = dict(registry.eos, coolprop=ComponentSpec(spec.name, spec.config_model, build_direct, "HEOS per cell and step (validation only)"))
    components = dict(registry.components, eos=MappingProxyType(eos))
    return Registry(MappingProxyType(components), registry.providers)
