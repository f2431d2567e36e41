"""Porosity of the compact and the diamond yield: `dupont-cylinder-kinetic` (fully dense
graphite) against `dupont-cylinder-porous` (the same with the graphite a P-alpha compact,
alpha0 = 1.15), 1D, 600 cells, to 10 us. Per run: the yield at 2-10 us, the hottest carbon,
the particles' final distension, steps, CPU time and the conservation residuals.

    python -m benchmarks.porosity [--quick]     # --quick: to 5 us
"""

from __future__ import annotations

import numpy as np

from .common import begin, markdown_table, parse_args, write_report
from .convergence import run

NAME, TITLE = "porosity", "Porosity of the compact and the diamond yield"
SCENES = ("dupont-cylinder-kinetic", "dupont-cylinder-porous")


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    machine = begin(args.quick)
    t_end = 5e-6 if args.quick else 1e-5
    rows = []
    for name in SCENES:
        print(f"porosity: {name} to {t_end * 1e6:.3g} us ...", flush=True)
        r = run(name, [600], t_end)
        yields = [f"{r['yield'][k] * 100:.6g} %" if k in r["yield"] else "" for k in ("2", "4", "6", "8", "10")]
        rows.append([name, f"{r['t'] * 1e6:.4g}", r["steps"], r["stop"] or "", *yields, f"{r['T_carbon']:.0f}", f"{r['drift']:.1e}",
                     f"{r['cpu']:.0f}", f"{r['others']:.1f}"])
        print(f"  {rows[-1]}", flush=True)
    table = markdown_table(
        ["scene", "t [us]", "steps", "stop", "yield 2 us", "4 us", "6 us", "8 us", "10 us", "hottest carbon [K]", "drift", "CPU [s]", "other load"],
        rows,
    )
    body = "\n".join([
        __doc__.split("\n\n")[0].strip(), "",
        "Yield: diamond / carbon mass. Hottest carbon: the largest temperature over the particles' phases holding mass, sampled every",
        "5 steps (a porous parent at its own history). Drift: the largest relative mass or energy residual at the end, the boundary",
        "outflow accounted for. CPU: the stepping (kernels compiled before); other load: mean load of other processes [cores].", "",
        table,
    ])
    path = write_report(args.out, NAME, TITLE, body, machine, args.quick)
    return f"{path}: " + "; ".join(f"{r[0]} {r[8]}" for r in rows)


if __name__ == "__main__":
    print(main())
