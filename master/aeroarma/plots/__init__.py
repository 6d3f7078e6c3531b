"""The PNG plots of each command's results."""

from __future__ import annotations

__all__ = ["save_figure"]


def save_figure(fig, path, dpi: int = 120) -> None:
    """Write a figure atomically (a kill leaves the old picture or the new one) and close it."""
    import matplotlib.pyplot as plt

    from ..atomic import atomic_path
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
