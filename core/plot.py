"""``shockmix plot``: figures of a run file (needs matplotlib, the ``plot`` extra).

* ``<run>.png``: in 1D one panel per field with a line per snapshot coloured by its time
  (one colour bar, no legend), the per-material fields (``alpha``, ``Y``, ``mass``) of the
  last snapshot with a line per material, the inclusions' product fraction against position,
  and the exact solution dashed where the scene is a Riemann problem of one ideal or
  stiffened gas; in 2D (3D: the mid-plane) a row of colour maps per chosen snapshot (the
  first, middle and last, or those nearest ``times``) with its time in the titles and the
  inclusions scattered coloured by phase.
* ``<run>-materials.png`` (2D/3D with per-material fields): a map per material and field
  at the last snapshot.
* ``<run>-histories.png`` for runs with probes or phase diagrams: pressure and temperature
  at the probes, the yield against time and (1D) the product mass fraction over (r, t).

Axes are named from the geometry (r, z in curvilinear grids). Bad input (a missing file,
a scene file, a file that is not a run file, ``-o`` into a missing folder, no matplotlib)
raises :class:`~shockmix.errors.SceneError` (exit 2).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .errors import SceneError
from .io.info import open_run_file
from .summary import axis_names, si

#: fields of the exact Riemann solution, by output field name
EXACT_FIELDS = ("rho", "u", "p")


def plot_run(path, output=None, times=None) -> list[Path]:
    """Write the figures of run file ``path`` (the snapshot figure to ``output`` or
    ``<run>.png``, the others beside it); returns the paths written."""
    path = Path(path)
    out = Path(output) if output else path.with_suffix(".png")
    if not out.parent.is_dir():
        raise SceneError(f"the folder of {out} does not exist; create it or choose another -o")
    with open_run_file(path) as h5:
        plt = _pyplot()
        scene = json.loads(h5.attrs["scene"])
        run = RunData(h5, scene)
        written = [_snapshots_1d(plt, run, out) if run.ndim == 1 else _snapshots_maps(plt, run, out, times)]
        if run.ndim > 1 and run.material_fields:
            written.append(_materials_maps(plt, run, out.with_name(out.stem + "-materials.png")))
        if scene.get("output", {}).get("probes") or scene.get("phase_diagrams"):
            written.append(_plot_histories(plt, h5, scene, run, out.with_name(out.stem + "-histories.png")))
    return written


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise SceneError('shockmix plot needs matplotlib: pip install "shockmix[plot]"') from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


class RunData:
    """The snapshots of an open run file: names, times [s], grid, axis names, field names."""

    def __init__(self, h5, scene):
        self.h5, self.scene = h5, scene
        self.names = sorted(h5["snapshots"])
        self.times = np.array([h5["snapshots"][n].attrs["time"] for n in self.names])
        self.grid = [h5["grid"][a][...] for a in "xyz" if a in h5["grid"]]
        self.ndim = len(self.grid)
        self.axes = axis_names(scene["grid"].get("geometry", "cartesian"), self.ndim)
        last = self.snapshot(-1)
        order = list(scene.get("output", {}).get("fields", []))
        self.fields = sorted((f for f in last if hasattr(last[f], "shape")), key=lambda f: order.index(f) if f in order else len(order))
        self.material_fields = {kind: list(last[kind]) for kind in ("alpha", "Y", "mass") if kind in last}

    def snapshot(self, i):
        return self.h5["snapshots"][self.names[i]]

    def unit(self, name: str) -> str:
        group = self.snapshot(-1)
        return group[name].attrs.get("units", "") if name in group else ""

    def label(self, name: str) -> str:
        unit = self.unit(name)
        return f"{name} [{unit}]" if unit and unit != "1" else name


def _time_colours(plt, fig, axes, times):
    """A colour per snapshot time and one colour bar for the figure (time in s)."""
    import matplotlib as mpl

    norm = mpl.colors.Normalize(vmin=times.min(), vmax=times.max() if times.max() > times.min() else times.min() + 1.0)
    cmap = plt.get_cmap("viridis")
    fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, label="t [s]", fraction=0.025, pad=0.01)
    return [cmap(norm(t)) for t in times]


def _snapshots_1d(plt, run, out: Path) -> Path:
    exact = riemann_of_scene(run.scene)
    kinds = list(run.material_fields)
    inclusions = "inclusions" in run.snapshot(-1)
    n = len(run.fields) + len(kinds) + inclusions
    cols = min(n, 4)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False, layout="constrained")
    flat = list(axes.flat)
    colours = _time_colours(plt, fig, flat[: len(run.fields)], run.times)
    x, xlabel = run.grid[0], f"{run.axes[0]} [m]"
    for ax, name in zip(flat, run.fields):
        for i, colour in enumerate(colours):
            ax.plot(x, run.snapshot(i)[name][...], color=colour, lw=1.0)
        if exact is not None and name in EXACT_FIELDS and run.times[-1] > 0.0:
            profile = dict(zip(EXACT_FIELDS, exact(x, run.times[-1])))
            ax.plot(x, profile[name], "k--", lw=0.9, label=f"exact, t = {si(run.times[-1], 's')}")
            ax.legend(fontsize="small")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(run.label(name))
    last = run.snapshot(-1)
    for ax, kind in zip(flat[len(run.fields):], kinds):
        for material in run.material_fields[kind]:
            ax.plot(x, last[kind][material][...], label=material, lw=1.0)
        ax.set_title(f"{kind} at t = {si(run.times[-1], 's')}")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(run.label(f"{kind}/{run.material_fields[kind][0]}").replace(f"/{run.material_fields[kind][0]}", ""))
        ax.legend(fontsize="x-small", ncol=2)
    if inclusions:
        ax = flat[len(run.fields) + len(kinds)]
        inc = last["inclusions"]
        sc = ax.scatter(inc["positions"][:, 0], inc["phase"][...], c=inc["phase"][...], s=6, cmap="plasma", vmin=0.0, vmax=1.0)
        ax.set_title(f"inclusions at t = {si(run.times[-1], 's')}")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("product fraction [-]")
        ax.set_ylim(-0.05, 1.05)
        fig.colorbar(sc, ax=ax, label="product fraction [-]")
    for ax in flat[n:]:
        ax.set_visible(False)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def chosen_snapshots(times: np.ndarray, wanted=None) -> list[int]:
    """Indices of the snapshots nearest the ``wanted`` times [s] (default first, middle, last)."""
    if not wanted:
        return sorted({0, len(times) // 2, len(times) - 1})
    return sorted({int(np.argmin(np.abs(times - t))) for t in wanted})


def _plane(a: np.ndarray) -> np.ndarray:
    return a[..., a.shape[2] // 2] if a.ndim == 3 else a


def _map(fig, ax, run, data, title):
    x, y = run.grid[0], run.grid[1]
    im = ax.imshow(_plane(data).T, origin="lower", extent=[x[0], x[-1], y[0], y[-1]], aspect="auto")
    fig.colorbar(im, ax=ax)
    ax.set_title(title, fontsize="small")
    ax.set_xlabel(f"{run.axes[0]} [m]")
    ax.set_ylabel(f"{run.axes[1]} [m]")


def _snapshots_maps(plt, run, out: Path, times=None) -> Path:
    chosen = chosen_snapshots(run.times, times)
    inclusions = "inclusions" in run.snapshot(-1)
    cols = len(run.fields) + inclusions
    fig, axes = plt.subplots(len(chosen), cols, figsize=(4.0 * cols, 3.4 * len(chosen)), squeeze=False, layout="constrained")
    for row, i in zip(axes, chosen):
        group, when = run.snapshot(i), si(run.times[i], "s")
        for ax, name in zip(row, run.fields):
            _map(fig, ax, run, group[name][...], f"{run.label(name)} at t = {when}")
        if inclusions:
            ax, inc = row[-1], group["inclusions"]
            pos = inc["positions"][...]
            sc = ax.scatter(pos[:, 0], pos[:, 1], c=inc["phase"][...], s=2, cmap="plasma", vmin=0.0, vmax=1.0)
            ax.set_xlim(run.grid[0][0], run.grid[0][-1])
            ax.set_ylim(run.grid[1][0], run.grid[1][-1])
            fig.colorbar(sc, ax=ax, label="product fraction [-]")
            ax.set_title(f"inclusions by phase at t = {when}", fontsize="small")
            ax.set_xlabel(f"{run.axes[0]} [m]")
            ax.set_ylabel(f"{run.axes[1]} [m]")
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def _materials_maps(plt, run, out: Path) -> Path:
    kinds = list(run.material_fields)
    materials = run.material_fields[kinds[0]]
    group, when = run.snapshot(-1), si(run.times[-1], "s")
    fig, axes = plt.subplots(len(materials), len(kinds), figsize=(4.0 * len(kinds), 3.2 * len(materials)), squeeze=False, layout="constrained")
    for row, material in zip(axes, materials):
        for ax, kind in zip(row, kinds):
            _map(fig, ax, run, group[kind][material][...], f"{kind} {material} [{run.unit(f'{kind}/{material}')}] at t = {when}")
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


def riemann_of_scene(scene: dict):
    """``exact(x, t) -> (rho, u, p)`` when ``scene`` is a 1D Cartesian Riemann problem of one
    ideal or stiffened gas (a whole-domain entry and a box from ``x0`` to the upper end);
    None otherwise."""
    from .exact import ExactRiemannSolver, RiemannState

    grid, initial = scene["grid"], scene["initial"]
    if len(grid["cells"]) != 1 or grid.get("geometry", "cartesian") != "cartesian" or len(initial) != 2:
        return None
    left, right = initial
    box = (right.get("region") or {}).get("box")
    if left.get("region") or not box or box["upper"][0] < grid["upper"][0] or left.get("material") != right.get("material"):
        return None
    material = scene["materials"].get(left.get("material"), {})
    if material.get("eos") not in ("ideal_gas", "stiffened_gas"):
        return None
    gamma, p_inf = material["gamma"], material.get("p_inf", 0.0)
    states = [RiemannState(e["rho"], (e.get("velocity") or [0.0])[0], e["p"], gamma, p_inf) for e in (left, right)]
    solver, x0 = ExactRiemannSolver(*states), box["lower"][0]
    return lambda x, t: solver.sample((np.asarray(x) - x0) / t)


def _plot_histories(plt, h5, scene, run, out: Path) -> Path:
    diag = h5["diagnostics"]
    t = diag["time"][...] * 1e6
    panels = []
    if "probes" in diag:
        names = json.loads(diag["probes"].attrs["names"])
        fields = json.loads(diag["probes"].attrs["fields"])
        panels += [("p", "pressure [GPa]", 1e-9), ("T", "temperature [K]", 1.0)]
    products = [(d["from_"], d["to"]) for d in scene.get("phase_diagrams", [])]
    one_d = run.ndim == 1
    n = len(panels) + (1 + one_d if products else 0)
    fig, axes = plt.subplots(1, n, figsize=(4.4 * n, 3.4), squeeze=False)
    axes = list(axes[0])
    for (field, label, scale), ax in zip(panels, axes):
        data = diag["probes"][:, :, fields.index(field)]
        for k, name in enumerate(names):
            ax.plot(t, data[:, k] * scale, label=name)
        ax.set_xlabel("t [us]")
        ax.set_ylabel(label)
        ax.legend(fontsize="small")
    axes = axes[len(panels):]
    if products:
        materials = json.loads(run.snapshot(0)["inclusions"].attrs["materials"])
        mass = diag["constituent_mass"][...]
        ax = axes.pop(0)
        for parent, product in products:
            total = mass[0, materials.index(parent)] + mass[0, materials.index(product)]
            ax.plot(t, mass[:, materials.index(product)] / total, label=f"{product} / ({parent} + {product})")
        ax.set_xlabel("t [us]")
        ax.set_ylabel("yield [-]")
        ax.set_ylim(0.0, 1.05)
        ax.legend(fontsize="small")
        if one_d:
            ax = axes.pop(0)
            snaps = [run.snapshot(i) for i in range(len(run.names))]
            product = products[0][1]
            if all(f"Y/{product}" in g for g in snaps):
                Y = np.array([g[f"Y/{product}"][...] for g in snaps])
                im = ax.pcolormesh(run.grid[0] * 1e3, run.times * 1e6, Y, shading="nearest")
                fig.colorbar(im, ax=ax, label=f"Y {product} [-]")
                ax.set_xlabel(f"{run.axes[0]} [mm]")
                ax.set_ylabel("t [us]")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
