"""The plot of `aeroarma modes`: the first plate modes over the planform."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..structure.plate import DOFS_PER_NODE
from ..structure.plate_wing import WingModes
from .flutter import plt

from . import save_figure

__all__ = ["plot_modes", "plot_grid_modes", "mode_panels"]


def plot_modes(wing: WingModes, path: Path, count: int = 6) -> None:
    """The first plate modes' w over the planform, with their node lines."""
    m, mesh = wing.modes, wing.mesh

    def draw(ax, x, y, w):
        ax.tricontourf(x, y, w / np.abs(w).max(), levels=21, cmap="RdBu_r", vmin=-1, vmax=1)
        ax.tricontour(x, y, w, levels=[0.0], colors="k", linewidths=0.8)  # the node line
    mode_panels(mesh.nodes, m.shapes[0::DOFS_PER_NODE], np.arange(1, len(m.frequencies_hz) + 1), m.frequencies_hz,
                wing.selection, "y [m] (root clamped at y = 0)", draw, path, count)


def plot_grid_modes(xy, w, numbers, frequencies_hz, selection, path: Path, count: int = 6) -> None:
    """Modes given at grids (NASTRAN's T3): each grid coloured by its deflection."""
    def draw(ax, x, y, values):
        ax.scatter(x, y, c=values / (np.abs(values).max() or 1.0), cmap="RdBu_r", vmin=-1, vmax=1, s=12)
    mode_panels(xy, w, numbers, frequencies_hz, selection, "y [m] (T3, basic system)", draw, path, count)


def mode_panels(xy, w, numbers, frequencies_hz, selection, ylabel: str, draw, path: Path, count: int) -> None:
    """One panel a mode (the first `count`): draw(ax, x, y, w[:, k]), titled with its number and
    frequency, "(kept)" for the 0-based indices in `selection`."""
    count = min(count, len(frequencies_hz))
    fig, axes = plt.subplots(1, count, figsize=(2.6 * count, 4.2), squeeze=False)
    x, y = np.asarray(xy)[:, 0], np.asarray(xy)[:, 1]
    for k, ax in enumerate(axes[0]):
        draw(ax, x, y, w[:, k])
        ax.set_aspect("equal")
        kept = " (kept)" if k in selection else ""
        ax.set_title(f"mode {numbers[k]}: {frequencies_hz[k]:.2f} Hz{kept}", fontsize=8)
        ax.set_xlabel("x [m]")
    axes[0, 0].set_ylabel(ylabel)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
