"""The plot of `aeroarma modes`: the first plate modes over the planform."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..structure.plate import DOFS_PER_NODE
from ..structure.plate_wing import WingModes
from .flutter import plt

from . import save_figure

__all__ = ["plot_modes"]


def plot_modes(wing: WingModes, path: Path, count: int = 6) -> None:
    m, mesh = wing.modes, wing.mesh
    count = min(count, len(m.frequencies_hz))
    fig, axes = plt.subplots(1, count, figsize=(2.6 * count, 4.2), squeeze=False)
    x, y = mesh.nodes[:, 0], mesh.nodes[:, 1]
    for k, ax in enumerate(axes[0]):
        w = m.shapes[0::DOFS_PER_NODE, k]
        ax.tricontourf(x, y, w / np.abs(w).max(), levels=21, cmap="RdBu_r", vmin=-1, vmax=1)
        ax.tricontour(x, y, w, levels=[0.0], colors="k", linewidths=0.8)  # the node line
        ax.set_aspect("equal")
        kept = " (kept)" if k in wing.selection else ""
        ax.set_title(f"mode {k + 1}: {m.frequencies_hz[k]:.2f} Hz{kept}", fontsize=8)
        ax.set_xlabel("x [m]")
    axes[0, 0].set_ylabel("y [m] (root clamped at y = 0)")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
