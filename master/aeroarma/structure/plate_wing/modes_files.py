"""What `aeroarma modes` writes of a plate wing's FE modes (its registry entry's modes_output).

DIR/modes.json (documented in docs/results.md), DIR/modes.vtu (the plate mesh with thickness and the
w, bx, by of every mode, for ParaView), DIR/surface_modes.vtu (the surface points with the displacement
and normal change of the selected modes), and the grid of DIR/modes.png (the first modes over the
planform, plots.modes).
"""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np

from ..base import ModesGrid, ModesOutput
from .plate import DOFS_PER_NODE
from ..surface_files import surface_report, write_surface_vtu
from ...atomic import write_mesh

__all__ = ["modes_report", "write_vtu", "plate_grid", "PLATE_MODES"]


def modes_report(wing) -> dict:
    """modes.json's content of a plate wing's modes (docs/results.md): frequencies, generalized
    matrices, shapes.

    Parameters
    ----------
    wing : WingModes
        The built plate wing.
    """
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


def write_vtu(wing, out: Path) -> None:
    """modes.vtu (the plate with every mode's w, bx, by) and surface_modes.vtu (the kept modes at the
    surface points).

    Parameters
    ----------
    wing : WingModes
        The built plate wing.
    out : Path
        The folder of the files.
    """
    m, mesh = wing.modes, wing.mesh
    points = np.column_stack([mesh.nodes, np.zeros(len(mesh.nodes))])
    data = {"thickness": mesh.thickness}
    for k in range(len(m.frequencies_hz)):
        for d, name in enumerate(("w", "bx", "by")):
            data[f"mode{k + 1}_{name}"] = m.shapes[d::DOFS_PER_NODE, k]
    write_mesh(out / "modes.vtu", meshio.Mesh(points, [("quad", mesh.quads)], point_data=data))
    write_surface_vtu(wing.surface, [k + 1 for k in wing.selection], out / "surface_modes.vtu")


def plate_grid(wing) -> ModesGrid:
    """The plate's w of every mode at its nodes, for modes.png.

    Parameters
    ----------
    wing : WingModes
        The built plate wing.
    """
    m = wing.modes
    return ModesGrid(wing.mesh.nodes, m.shapes[0::DOFS_PER_NODE], np.arange(1, len(m.frequencies_hz) + 1),
                     m.frequencies_hz, wing.selection, "y [m] (root clamped at y = 0)", continuous=True)


PLATE_MODES = ModesOutput(modes_report, write_vtu, plate_grid)
