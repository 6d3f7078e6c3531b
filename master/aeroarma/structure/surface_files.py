"""A model's modes at its surface points (a transfer.SurfaceModes) in the files of `aeroarma modes`:
surface_modes.vtu and modes.json's surface_points, the same for every model."""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np

from ..atomic import write_mesh
from .transfer import SurfaceModes

__all__ = ["write_surface_vtu", "surface_report"]


def write_surface_vtu(s: SurfaceModes, numbers, path: Path) -> None:
    """The kept modes at the surface points: displacement and normal change, as a VTU file.

    Parameters
    ----------
    s : SurfaceModes
        The kept modes at the surface points.
    numbers : list
        Each kept mode's number.
    path : Path
        The file.
    """
    surface_data = {"normal": s.normal, "area": s.area}
    for j, number in enumerate(numbers):
        surface_data[f"mode{number}_displacement"] = s.phi[:, j]
        surface_data[f"mode{number}_dnormal"] = s.dnormal[:, j]
    vertices = np.arange(len(s.points))[:, None]
    write_mesh(path, meshio.Mesh(s.points, [("vertex", vertices)], point_data=surface_data))


def surface_report(s: SurfaceModes) -> dict:
    """modes.json's surface_points: points, normals, areas and the kept modes' phi and dnormal.

    Parameters
    ----------
    s : SurfaceModes
        The kept modes at the surface points.
    """
    return {"points": s.points.tolist(), "normal": s.normal.tolist(), "area": s.area.tolist(),
            "phi": np.moveaxis(s.phi, 1, 0).tolist(), "dnormal": np.moveaxis(s.dnormal, 1, 0).tolist()}
