"""``shockmix plot``: line plots (1D) or colour maps (2D/3D mid-plane) of the
snapshots of a run file and, for runs with probes or inclusions, a second figure of
histories (``<run>-histories.png``): pressure and temperature at the probes, the product
mass fraction of the phase transitions over (r, t) (1D) and the yield against time.
Needs matplotlib (the ``plot`` extra)."""

from __future__ import annotations

from pathlib import Path

import json

import h5py
import numpy as np


def plot_run(path, output=None) -> list[Path]:
    """Write the snapshot figure (``output`` or ``<run>.png``) and, where the run has probes
    or phase diagrams, the histories figure beside it; returns the paths written."""
    out = _plot_snapshots(path, output)
    with h5py.File(path, "r") as h5:
        scene = json.loads(h5.attrs["scene"])
        if scene.get("output", {}).get("probes") or scene.get("phase_diagrams"):
            return [out, _plot_histories(h5, scene, out.with_name(out.stem + "-histories.png"))]
    return [out]


def _plot_histories(h5, scene, out: Path) -> Path:
    import matplotlib.pyplot as plt

    diag = h5["diagnostics"]
    t = diag["time"][...] * 1e6
    panels = []
    if "probes" in diag:
        names = json.loads(diag["probes"].attrs["names"])
        fields = json.loads(diag["probes"].attrs["fields"])
        panels += [("p", "pressure [GPa]", 1e-9), ("T", "temperature [K]", 1.0)]
    products = [(d["from_"], d["to"]) for d in scene.get("phase_diagrams", [])]
    one_d = len(scene["grid"]["cells"]) == 1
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
        materials = json.loads(h5["snapshots"]["0000"]["inclusions"].attrs["materials"])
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
            snaps = [h5["snapshots"][name] for name in sorted(h5["snapshots"])]
            product = products[0][1]
            if all(f"Y/{product}" in g for g in snaps):
                ts = np.array([g.attrs["time"] for g in snaps]) * 1e6
                Y = np.array([g[f"Y/{product}"][...] for g in snaps])
                r = h5["grid"]["x"][...] * 1e3
                im = ax.pcolormesh(r, ts, Y, shading="nearest")
                fig.colorbar(im, ax=ax, label=f"Y {product} [-]")
                ax.set_xlabel("r [mm]" if scene["grid"].get("geometry") == "cylindrical" else "x [mm]")
                ax.set_ylabel("t [us]")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _plot_snapshots(path, output=None) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    with h5py.File(path, "r") as h5:
        names = sorted(h5["snapshots"])
        last = h5["snapshots"][names[-1]]
        fields = [f for f in last if isinstance(last[f], h5py.Dataset)]  # per-material groups (alpha/, Y/, ...) left out
        grid = [h5["grid"][a][...] for a in "xyz" if a in h5["grid"]]
        fig, axes = plt.subplots(1, len(fields), figsize=(4 * len(fields), 3.2), squeeze=False)
        for ax, name in zip(axes[0], fields):
            if len(grid) == 1:
                for snap in names:
                    g = h5["snapshots"][snap]
                    ax.plot(grid[0], g[name][...], label=f"t = {g.attrs['time']:.3g} s")
                ax.set_xlabel("x [m]")
            else:
                data = h5["snapshots"][names[-1]][name][...]
                data = data[..., data.shape[2] // 2] if data.ndim == 3 else data
                im = ax.imshow(data.T, origin="lower", extent=[grid[0][0], grid[0][-1], grid[1][0], grid[1][-1]])
                fig.colorbar(im, ax=ax)
            ax.set_title(name)
        if len(grid) == 1:
            axes[0][0].legend(fontsize="small")
        fig.tight_layout()
        out = Path(output) if output else path.with_suffix(".png")
        fig.savefig(out, dpi=110)
        plt.close(fig)
    return out
