"""What `aeroarma modes` writes of NASTRAN modes (the modes read, as for a plate wing; its registry
entry's modes_output).

DIR/modes.json (frequencies, mode numbers, generalized masses and stiffnesses in SI, the files read,
the shapes at every grid and at the surface points), DIR/modes.vtu (the grids as vertices with each
mode's translation and rotation), DIR/surface_modes.vtu (the kept modes at piston theory's points,
structure.surface_files) and the grid of DIR/modes.png (T3 of the first modes over the grids' x, y).
"""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np

from ...atomic import write_mesh
from ..base import ModesGrid, ModesOutput
from ..surface_files import surface_report, write_surface_vtu
from ..rigid_modes import rigid_mode_count
from .files import UNIT_SYSTEMS, read_reference

__all__ = ["nastran_modes_report", "write_nastran_modes", "nastran_grid", "NASTRAN_MODES"]


def nastran_modes_report(structure) -> dict:
    """modes.json's content for NASTRAN modes (SI, basic system).

    Parameters
    ----------
    structure : NastranStructure
        The built structure.
    """
    m = structure.modes
    return {
        "frequencies_hz": m.frequencies_hz.tolist(),
        "mode_numbers": m.mode_numbers.tolist(),
        "selection": m.mode_numbers[structure.selection].tolist(),
        "generalized_mass": m.generalized_mass.tolist(),
        "generalized_stiffness": (m.omega_squared * m.generalized_mass).tolist(),
        "files": {"bdf": str(m.bdf), "results": str(m.results) if m.results else "solved from the deck"},
        "grids": {"id": m.grids.tolist(), "position": m.positions.tolist(),
                  "spline": m.grids[structure.spline].tolist(),
                  "translation": np.moveaxis(m.shapes[:, :, :3], 1, 0).tolist(),
                  "rotation": np.moveaxis(m.shapes[:, :, 3:], 1, 0).tolist()},
        "surface_points": surface_report(structure.surface),
        "reference": reference_report(structure),
    }


def reference_report(structure) -> dict | None:
    """NASTRAN's own modes beside the ones solved here ([nastran] reference), mode by mode.

    Parameters
    ----------
    structure : NastranStructure
        The built structure.

    Returns
    -------
    dict or None
        The file, NASTRAN's frequencies [Hz] and generalized masses (SI; null without them), and
        the relative differences of the modes both have; None without a reference.
    """
    if structure.reference is None:
        return None
    path, units = structure.reference
    modes, omega2, mass = read_reference(path)
    m = structure.modes
    length, force = UNIT_SYSTEMS[units]
    count = min(len(omega2), len(m.omega_squared))
    theirs = np.sqrt(np.clip(omega2[:count], 0.0, None)) / (2 * np.pi)
    ours = m.frequencies_hz[:count]
    rigid = rigid_mode_count(np.sort(omega2[:count]))
    difference = [None if k < rigid else float(ours[k] / theirs[k] - 1) for k in range(count)]
    return {"file": str(path), "frequencies_hz": theirs.tolist(),
            "generalized_mass": None if mass is None else (mass[:count] * force * length).tolist(),
            "frequency_difference": difference, "rigid_modes": rigid}


def write_nastran_modes(structure, out: Path) -> None:
    """modes.vtu and surface_modes.vtu of NASTRAN modes.

    Parameters
    ----------
    structure : NastranStructure
        The built structure.
    out : Path
        The folder of the files.
    """
    m = structure.modes
    data = {}
    for k, number in enumerate(m.mode_numbers):
        data[f"mode{number}_translation"] = m.shapes[:, k, :3]
        data[f"mode{number}_rotation"] = m.shapes[:, k, 3:]
    vertices = np.arange(len(m.grids))[:, None]
    write_mesh(out / "modes.vtu", meshio.Mesh(m.positions, [("vertex", vertices)],
                                              point_data=dict(data, grid=m.grids.astype(float))))
    write_surface_vtu(structure.surface, m.mode_numbers[structure.selection].tolist(), out / "surface_modes.vtu")


def nastran_grid(structure) -> ModesGrid:
    """T3 of every mode at the grids, for modes.png.

    Parameters
    ----------
    structure : NastranStructure
        The built structure.
    """
    m = structure.modes
    return ModesGrid(m.positions, m.shapes[:, :, 2], m.mode_numbers, m.frequencies_hz, structure.selection,
                     "y [m] (T3, basic system)", continuous=False)


NASTRAN_MODES = ModesOutput(nastran_modes_report, write_nastran_modes, nastran_grid)
