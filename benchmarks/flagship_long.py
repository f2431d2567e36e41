"""The flagships to the end: `dupont-cylinder` to 10 us, `dupont-cylinder-2d` to 12 us and the
closed-box release `copper-box-release` to 10 us, with the tension model (spall of the copper,
the void constituent: docs/numerics.md, "Tension, spall and the void"). Per run: steps, wall
and CPU time, conservation, yield, peaks, probes, and what the tension model did.

    python -m benchmarks.flagship_long [--quick]     # --quick: the 2D run to 7 us
"""

from __future__ import annotations

import time

import numpy as np

import shockmix

from .common import LoadMeter, begin, markdown_table, parse_args, write_report

NAME, TITLE = "flagship_long", "The flagships to the end (tension model)"
#: (scene, t_end [s], t_end with --quick [s])
RUNS = (("dupont-cylinder", 1.0e-5, 1.0e-5), ("dupont-cylinder-2d", 1.2e-5, 7.0e-6), ("copper-box-release", 1.0e-5, 1.0e-5))


def run(name: str, t_end: float) -> dict:
    """One run to ``t_end``: its summary, drifts and timings."""
    scene = shockmix.load_scene(name, [f"run.t_end={t_end}", "output.times=[]"])
    sim = shockmix.Simulation(scene)
    meter, cpu, start = LoadMeter(), time.process_time(), time.perf_counter()
    result = sim.run()
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    d = result.diagnostics
    flux = d["boundary_flux"]
    mass = np.abs(d["mass"] - d["initial"]["mass"] + flux[:, 0]) / d["initial"]["mass"]
    energy = np.abs(d["energy"] - d["initial"]["energy"] + flux[:, -1]) / d["initial"]["energy"]
    return {"name": name, "summary": result.summary, "wall": wall, "cpu": cpu, "others": meter.others(), "mass": float(mass.max()), "energy": float(energy.max())}


def row(r: dict) -> list:
    s, spall = r["summary"], r["summary"].get("spall", {})
    yields = ", ".join(f"{y['yield'] * 100:.1f} %" for y in s.get("yield", {}).values())
    return [
        r["name"], f"{s['time'] * 1e6:.3g}", s["steps"], s["rejected"], f"{r['wall']:.0f}", f"{r['cpu']:.0f}", f"{r['others']:.1f}",
        f"{r['mass']:.1e}", f"{r['energy']:.1e}", yields, f"{s['peaks']['p']['value'] / 1e9:.4g}",
        spall.get("opened", ""), spall.get("closed", ""), spall.get("cells", ""), f"{spall.get('fraction', 0.0):.3f}", spall.get("gas_held", ""),
    ]


def probe_rows(runs: list[dict]) -> list:
    out = []
    for r in runs:
        for probe, entry in r["summary"].get("probes", {}).items():
            out.append([r["name"], probe, f"{entry['p_max'] / 1e9:.4g}", f"{entry['t_p_max'] * 1e6:.3f}", f"{entry.get('T_max', float('nan')):.5g}",
                        f"{entry.get('t_T_max', float('nan')) * 1e6:.3f}"])
    return out


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    machine = begin(args.quick)
    runs = []
    for name, t_end, quick in RUNS:
        print(f"flagship_long: {name} to {(quick if args.quick else t_end) * 1e6:.3g} us ...", flush=True)
        runs.append(run(name, quick if args.quick else t_end))
    body = [
        __doc__.split("\n\n")[0].strip(),
        "",
        "Wall and CPU time of the stepping (the kernels were compiled before, by a first run); `other load` is the",
        "mean load of other processes during the run [cores]. Drift: the largest relative mass and energy residual",
        "with the boundary outflow accounted for. Voids: cell-steps where one opened and closed, the most cells",
        "holding one in a step, the largest void fraction; gas held: cell-steps whose gas traces were kept out of a",
        "tension equilibrium.",
        "",
        markdown_table(
            ["scene", "t [us]", "steps", "rejected", "wall [s]", "CPU [s]", "other load", "mass drift", "energy drift", "yield", "peak p [GPa]",
             "voids opened", "closed", "most cells", "largest fraction", "gas held"],
            [row(r) for r in runs],
        ),
        "",
        "Probes (largest pressure and temperature, and when):",
        "",
        markdown_table(["scene", "probe", "p max [GPa]", "at [us]", "T max [K]", "at [us]"], probe_rows(runs)),
    ]
    path = write_report(args.out, NAME, TITLE, "\n".join(body), machine, args.quick)
    return f"{path}: " + ", ".join(f"{r['name']} to {r['summary']['time'] * 1e6:.3g} us in {r['wall']:.0f} s" for r in runs)


if __name__ == "__main__":
    print(main())
