"""The files of an FE modal analysis of a plate wing (`aeroarma modes`, commands/modes.py).

DIR/modes.json (documented in docs/results.md), DIR/modes.vtu (the plate mesh with thickness and the
w, bx, by of every mode, for ParaView), DIR/surface_modes.vtu (the surface points with the displacement
and normal change of the selected modes) and DIR/modes.png (the first modes over the planform).
"""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np

from .plate import DOFS_PER_NODE
from .plate_wing import WingModes
from .transfer import SurfaceModes
from ..atomic import write_mesh

__all__ = ["modes_report", "write_vtu", "write_surface_vtu", "surface_report"]


def modes_report(wing: WingModes) -> dict:
    """modes.json's content (docs/results.md): frequencies, generalized matrices, shapes."""
    m = wing.modes
    shapes = m.shapes.reshape(len(wing.mesh.nodes), DOFS_PER_NODE, -1)
    return {
        "frequencies_hz": m.frequencies_hz.tolist(),
        "selection": (wing.selection + 1).tolist(),
        "generalized_mass": m.generalized_mass.tolist(),
        "generalized_stiffness": m.generalized_stiffness.tolist(),
        "orthonormality_error": float(np.abs(m.generalized_mass - np.eye(len(m.omega_squared))).max()),
        "residual": m.residual.tolist(),
        "structural_nodes": {"xy": wing.mesh.nodes.tolist(), "thickness": wing.mesh.thickness.tolist(),
                             "w": shapes[:, 0].T.tolist(), "bx": shapes[:, 1].T.tolist(),
                             "by": shapes[:, 2].T.tolist()},
        "surface_points": surface_report(wing.surface),
    }


def write_vtu(wing: WingModes, out: Path) -> None:
    """modes.vtu (the plate with every mode's w, bx, by) and surface_modes.vtu (the kept modes at the surface points)."""
    m, mesh = wing.modes, wing.mesh
    points = np.column_stack([mesh.nodes, np.zeros(len(mesh.nodes))])
    data = {"thickness": mesh.thickness}
    for k in range(len(m.frequencies_hz)):
        for d, name in enumerate(("w", "bx", "by")):
            data[f"mode{k + 1}_{name}"] = m.shapes[d::DOFS_PER_NODE, k]
    write_mesh(out / "modes.vtu", meshio.Mesh(points, [("quad", mesh.quads)], point_data=data))
    write_surface_vtu(wing.surface, [k + 1 for k in wing.selection], out / "surface_modes.vtu")


def write_surface_vtu(s: SurfaceModes, numbers, path: Path) -> None:
    """The kept modes (numbered `numbers`) at the surface points: displacement and normal change."""
    surface_data = {"normal": s.normal, "area": s.area}
    for j, number in enumerate(numbers):
        surface_data[f"mode{number}_displacement"] = s.phi[:, j]
        surface_data[f"mode{number}_dnormal"] = s.dnormal[:, j]
    vertices = np.arange(len(s.points))[:, None]
    write_mesh(path, meshio.Mesh(s.points, [("vertex", vertices)], point_data=surface_data))


def surface_report(s: SurfaceModes) -> dict:
    """modes.json's surface_points: points, normals, areas and the kept modes' phi and dnormal."""
    return {"points": s.points.tolist(), "normal": s.normal.tolist(), "area": s.area.tolist(),
            "phi": np.moveaxis(s.phi, 1, 0).tolist(), "dnormal": np.moveaxis(s.dnormal, 1, 0).tolist()}
