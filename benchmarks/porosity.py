"""Porosity of the compact and the diamond yield: `dupont-cylinder-kinetic` (fully dense
graphite) against `dupont-cylinder-porous` (the same with the graphite a P-alpha compact,
alpha0 = 1.15) and that scene at alpha0 = 1.3, 1D, 600 cells, to 10 us. Per run: the yield
at 2-10 us, the hottest carbon, the median over the graphite particles of their peak
temperature, the particles' final distension, steps, CPU time and the conservation residuals.

    python -m benchmarks.porosity [--quick]     # --quick: to 5 us
"""

from __future__ import annotations

import json
import time

import numpy as np

import shockmix

from .common import LoadMeter, begin, markdown_table, parse_args, write_report
from .convergence import T_EVERY, YIELD_TIMES, phase_temperatures

NAME, TITLE = "porosity", "Porosity of the compact and the diamond yield"
#: graphite mass fraction of the core, kept at every alpha0 (that of the built-in scene)
Y_GRAPHITE = 0.05
RHO_SOLID, RHO_COPPER = 2266.0, 8930.0


def porous(alpha0: float) -> list[str]:
    """Overrides of `dupont-cylinder-porous` for another alpha0: the bulk density and the
    volume fraction that keep 5 % graphite by mass."""
    rho = RHO_SOLID / alpha0
    ratio = Y_GRAPHITE / (1.0 - Y_GRAPHITE) * RHO_COPPER / rho
    return [f"materials.graphite.alpha0={alpha0}", f"inclusions.0.rho={rho}", f"inclusions.0.volume_fraction={ratio / (1.0 + ratio)}"]


#: (label, scene, overrides)
RUNS = (
    ("dense (kinetic)", "dupont-cylinder-kinetic", []),
    ("alpha0 = 1.15", "dupont-cylinder-porous", []),
    ("alpha0 = 1.3", "dupont-cylinder-porous", porous(1.3)),
)


def graphite_temperatures(sim) -> np.ndarray:
    """Per particle, the temperature [K] of its graphite (nan where it holds none)."""
    P = sim.inclusions.particles
    m = sim.mixture.index["graphite"]
    T = np.full(P.mass.size, np.nan)
    pick = P.alive & (P.frac < 1.0) & (P.mat == m)
    T[pick] = phase_temperatures(sim.mixture.eos[m], 1.0 / P.v[pick, 0], P.en[pick, 0], P.hist[pick])
    return T


def run(scene_name: str, overrides: list[str], t_end: float) -> dict:
    scene = shockmix.load_scene(scene_name, [*overrides, f"run.t_end={t_end}", "output.times=[]"])
    sim = shockmix.Simulation(scene)
    peak = graphite_temperatures(sim)

    def observe(s):
        if s.n % T_EVERY == 0:
            np.fmax(peak, graphite_temperatures(s), out=peak)

    meter, cpu = LoadMeter(), time.process_time()
    result = sim.run(observe)
    cpu = time.process_time() - cpu
    np.fmax(peak, graphite_temperatures(sim), out=peak)
    d = result.diagnostics
    t, names, mass = d["time"], list(d["materials"]), d["constituent_mass"]
    carbon = mass[:, names.index("graphite")] + mass[:, names.index("diamond")]
    yields = {f"{tt * 1e6:.0f}": float(np.interp(tt, t, mass[:, names.index("diamond")] / carbon)) for tt in YIELD_TIMES if tt <= t[-1] * (1 + 1e-9)}
    drift = max(abs(d["mass"][-1] - d["mass"][0] + d["boundary_flux"][-1, 0]) / d["mass"][0],
                abs(d["energy"][-1] - d["energy"][0] + d["boundary_flux"][-1, -1]) / d["energy"][0])
    P = sim.inclusions.particles
    hist = P.hist[P.alive & (P.mat == names.index("graphite"))]
    return {"t": float(sim.t), "steps": int(sim.n), "yield": yields, "T_hot": float(np.nanmax(peak)), "T_median": float(np.nanmedian(peak)),
            "T_p90": float(np.nanpercentile(peak, 90)), "dense": float(np.mean(hist <= 1.0)) if np.any(hist > 0) else float("nan"),
            "drift": float(drift), "cpu": cpu, "others": meter.others(), "summary": json.dumps(result.summary.get("anomalies", {}))}


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    machine = begin(args.quick)
    t_end = 5e-6 if args.quick else 1e-5
    rows = []
    for label, name, overrides in RUNS:
        print(f"porosity: {label} ({name}) to {t_end * 1e6:.3g} us ...", flush=True)
        r = run(name, overrides, t_end)
        yields = [f"{r['yield'][k] * 100:.6g} %" if k in r["yield"] else "" for k in ("2", "4", "6", "8", "10")]
        dense = "" if r["dense"] != r["dense"] else f"{r['dense'] * 100:.1f} %"
        rows.append([label, f"{r['t'] * 1e6:.4g}", r["steps"], *yields, f"{r['T_hot']:.0f}", f"{r['T_median']:.0f}", f"{r['T_p90']:.0f}", dense,
                     f"{r['drift']:.1e}", f"{r['cpu']:.0f}", f"{r['others']:.1f}"])
        print(f"  {rows[-1]} anomalies {r['summary']}", flush=True)
    table = markdown_table(
        ["graphite", "t [us]", "steps", "yield 2 us", "4 us", "6 us", "8 us", "10 us", "hottest graphite [K]", "median peak T [K]", "90th pct [K]",
         "fully dense at end", "drift", "CPU [s]", "other load"],
        rows,
    )
    body = "\n".join([
        __doc__.split("\n\n")[0].strip(), "",
        "Yield: diamond / carbon mass. Peak T: per graphite particle the largest temperature of its graphite phase, sampled every",
        f"{T_EVERY} steps (a porous one at its own history); hottest, median and 90th percentile over the particles. Fully dense: the",
        "share of the graphite particles whose distension reached 1. Drift: the largest relative mass or energy residual at the end,",
        "the boundary outflow accounted for. CPU: the stepping (kernels compiled before); other load: mean load of other processes [cores].", "",
        table,
    ])
    path = write_report(args.out, NAME, TITLE, body, machine, args.quick)
    return f"{path}: " + "; ".join(f"{r[0]} {r[7]}" for r in rows)


if __name__ == "__main__":
    print(main())
