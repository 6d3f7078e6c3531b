"""The plot of `aeroarma modes`: the first modes over the planform, as a model's modes_output gives them."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..structure.base import ModesGrid
from .flutter import plt

from . import save_figure

__all__ = ["plot_modes", "mode_panels"]


def _field(ax, x, y, w):
    """A mesh's deflection as a field, with its node line."""
    ax.tricontourf(x, y, w / np.abs(w).max(), levels=21, cmap="RdBu_r", vmin=-1, vmax=1)
    ax.tricontour(x, y, w, levels=[0.0], colors="k", linewidths=0.8)  # the node line


def _points(ax, x, y, values):
    """Grids coloured each by its deflection."""
    ax.scatter(x, y, c=values / (np.abs(values).max() or 1.0), cmap="RdBu_r", vmin=-1, vmax=1, s=12)


def plot_modes(grid: ModesGrid, path: Path, count: int = 6) -> None:
    """The first `count` modes of a ModesGrid over the planform."""
    mode_panels(grid.xy, grid.w, grid.numbers, grid.frequencies_hz, grid.selection, grid.ylabel,
                _field if grid.continuous else _points, path, count)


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
