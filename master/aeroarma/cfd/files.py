"""The data files of Euler solutions (docs/results.md): a steady one's surface_cp.csv, convergence.csv,
volume.vtu, surface.vtu and, on a half wing, surface_cp_sections.csv (Cp on true span sections); the
harmonic pressure's surface_cp_harmonic.csv, surface_harmonic.vtu and, on a half wing,
surface_cp_harmonic_sections.csv. Their plots are the commands' (plots.steady)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..atomic import atomic_open, write_mesh
from ..geometry.kinds import geometry_kind
from .sections import planform_sections
from .solver import EulerSolver, pressure_coefficient
from .steady import surface_table

__all__ = ["vtu_points", "write_surface_vtu", "write_section_pressure", "viscous_surface_columns",
           "write_steady_files", "write_harmonic_files"]


def vtu_points(mesh) -> np.ndarray:
    """The mesh's points in 3D (a 2D mesh at z = 0), as VTU files hold them.

    Parameters
    ----------
    mesh : Mesh
        A 2D or 3D mesh.
    """
    return np.c_[mesh.points, np.zeros(len(mesh.points))] if mesh.dim == 2 else mesh.points


def write_surface_vtu(mesh, path: Path, point_data: dict) -> None:
    """The boundary faces (lines in 2D, triangles in 3D) with nodal fields and each face's boundary tag.

    Parameters
    ----------
    mesh : Mesh
        The mesh.
    path : Path
        The VTU file.
    point_data : dict
        Nodal fields by name.
    """
    import meshio
    write_mesh(path, meshio.Mesh(vtu_points(mesh), [("line" if mesh.dim == 2 else "triangle", mesh.faces)],
                                 point_data=point_data, cell_data={"boundary": [mesh.face_tags]}))


def write_section_pressure(solver: EulerSolver, planform, path: Path) -> list:
    """A half wing's Cp on true span sections (cfd/sections.py) at SPAN_STATIONS: written to
    surface_cp_sections.csv (station, span fraction, side, x/c, x, z, Cp); returned for the plot.

    Parameters
    ----------
    solver : EulerSolver
        The solution's solver.
    planform : Planform
        The half wing's.
    path : Path
        The CSV file.
    """
    cp = pressure_coefficient(solver.primitive()[:, -1], solver.config)
    sections = planform_sections(solver.mesh, planform, cp)
    with atomic_open(path, newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["y", "span_fraction", "side", "x_over_c", "x", "z", "cp"])
        for fraction, sides in sections:
            for side in sides:
                for row in zip(side.x_over_c, side.x, side.z, side.values):
                    writer.writerow([f"{side.station:.9g}", f"{fraction:g}", side.side] + [f"{v:.9g}" for v in row])
    return sections


def viscous_surface_columns(solver: EulerSolver) -> tuple[list, np.ndarray]:
    """The skin friction's columns of surface_cp.csv and their nodal values (0 off the wall): cf, the
    traction's magnitude along the wall over 0.5 rho U^2, signed by its x component (negative:
    reversed flow); its components cf_x, cf_y (cf_z); the first cell's y+.

    Parameters
    ----------
    solver : EulerSolver
        A viscous flow.

    Returns
    -------
    (names, (nodes, columns) array)
    """
    from .friction import first_cell_y_plus, wall_friction
    friction = wall_friction(solver)
    dim = solver.mesh.dim
    cf = np.linalg.norm(friction.cf, axis=1) * np.where(friction.cf[:, 0] < 0, -1.0, 1.0)
    values = np.zeros((len(solver.mesh.points), dim + 2))
    values[friction.node] = np.c_[cf, friction.cf, first_cell_y_plus(solver, friction)]
    return ["cf"] + [f"cf_{axis}" for axis in "xyz"[:dim]] + ["y_plus"], values


def write_steady_files(solver: EulerSolver, history, out_dir: Path, flow: dict, geometry: dict | None = None):
    """surface_cp.csv, convergence.csv, volume.vtu, surface.vtu of a steady solution and, on a half
    wing (a [geometry] kind with a planform, meshed in 3D), surface_cp_sections.csv.

    Parameters
    ----------
    solver : EulerSolver
        The solution's solver.
    history : convergence.History
        Its iterations.
    out_dir : Path
        The folder of the files.
    flow : dict
        The case's [flow] (the dimensional density, pressure and gamma of the VTU fields).
    geometry : dict, optional
        The case's [geometry] (a half wing's span sections).

    Returns
    -------
    (table, sections) : the surface table (surface_table) and the span sections of a half wing (or
        None), which the plots take.
    """
    import meshio
    columns = ["x", "y", "cp", "upper"] if solver.mesh.dim == 2 else ["x", "y", "z", "cp", "upper"]
    if solver.config.model == "euler":
        table = surface_table(solver)
    else:  # the skin friction and y+ beside Cp
        friction_columns, friction_values = viscous_surface_columns(solver)
        table = surface_table(solver, np.c_[pressure_coefficient(solver.primitive()[:, -1], solver.config),
                                            friction_values])
        columns = columns[:-1] + friction_columns + ["upper"]
    with atomic_open(out_dir / "surface_cp.csv", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        writer.writerows([[f"{v:.9g}" for v in row[:-1]] + [int(row[-1])] for row in table])
    with atomic_open(out_dir / "convergence.csv", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["iteration", "density_residual"])
        writer.writerows([[k, f"{r:.6e}"] for k, r in enumerate(history.residuals)])
    w = solver.primitive()
    speed = np.linalg.norm(w[:, 1:-1], axis=1)
    mach = speed / np.sqrt(solver.config.gamma * w[:, -1] / w[:, 0])
    cp = pressure_coefficient(w[:, -1], solver.config)
    cell = "quad" if solver.mesh.quadrilateral else "triangle" if solver.mesh.dim == 2 else "tetra"
    data = {"Mach": mach, "Cp": cp, "density": w[:, 0] * flow["density"], "velocity": np.c_[w[:, 1:-1], np.zeros(
        (len(w), 3 - solver.mesh.dim))], "pressure": w[:, -1] * flow["gamma"] * flow["pressure"]}
    write_mesh(out_dir / "volume.vtu", meshio.Mesh(vtu_points(solver.mesh), [(cell, solver.mesh.elements)],
                                                   point_data=data))
    write_surface_vtu(solver.mesh, out_dir / "surface.vtu", data)
    planform = geometry_kind(geometry["kind"]).planform(geometry) if geometry is not None else None
    if solver.mesh.dim == 3 and planform is not None:
        return table, write_section_pressure(solver, planform, out_dir / "surface_cp_sections.csv")
    return table, None


def write_harmonic_files(solver: EulerSolver, geometry: dict, results, out_dir: Path):
    """surface_cp_harmonic.csv, surface_harmonic.vtu and, on a half wing, surface_cp_harmonic_sections.csv
    of the modes' first harmonics of Cp.

    Parameters
    ----------
    solver : EulerSolver
        The solution's solver.
    geometry : dict
        The case's [geometry].
    results : list
        (HarmonicPressure, seconds, steps) per mode.
    out_dir : Path
        The folder of the files.

    Returns
    -------
    (table, per_mode) : the surface table of the harmonics' columns, and per mode (its number, the
        real and the imaginary part on the span sections) on a half wing (else None), for the plots.
    """
    mesh, dim = solver.mesh, solver.mesh.dim
    names = [f"mode{r.mode + 1}_{part}" for r, _, _ in results for part in ("re", "im")]
    columns = np.column_stack([getattr(r.cp, part) for r, _, _ in results for part in ("real", "imag")])
    table = surface_table(solver, columns)
    with atomic_open(out_dir / "surface_cp_harmonic.csv", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["x", "y"] + (["z"] if dim == 3 else []) + names + ["upper"])
        writer.writerows([[f"{v:.9g}" for v in row[:-1]] + [int(row[-1])] for row in table])
    write_surface_vtu(mesh, out_dir / "surface_harmonic.vtu",
                      {f"Cp1 mode {r.mode + 1} {part}": getattr(r.cp, part) for r, _, _ in results
                       for part in ("real", "imag")})
    planform = geometry_kind(geometry["kind"]).planform(geometry)
    if dim != 3 or planform is None:
        return table, None
    per_mode = [(r.mode + 1, planform_sections(mesh, planform, r.cp.real), planform_sections(mesh, planform, r.cp.imag))
                for r, _, _ in results]
    with atomic_open(out_dir / "surface_cp_harmonic_sections.csv", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["mode", "y", "span_fraction", "side", "x_over_c", "cp_re", "cp_im", "magnitude",
                         "phase_deg"])
        for mode, real, imag in per_mode:
            for (fraction, re_sides), (_, im_sides) in zip(real, imag):
                for re_side, im_side in zip(re_sides, im_sides):
                    for xc, re, im in zip(re_side.x_over_c, re_side.values, im_side.values):
                        writer.writerow([mode, f"{re_side.station:.9g}", f"{fraction:g}", re_side.side,
                                         f"{xc:.9g}", f"{re:.9g}", f"{im:.9g}", f"{math.hypot(re, im):.9g}",
                                         f"{math.degrees(math.atan2(im, re)):.6g}"])
    return table, per_mode
