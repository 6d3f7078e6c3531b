"""`aeroarma steady`: the steady Euler solution of a case's geometry, with forces, Cp and files.

Results (docs/results.md): steady.json, surface_cp.csv, convergence.csv, volume.vtu, surface.vtu,
convergence.png, cp.png.
"""

from __future__ import annotations

import csv
import logging
import time
from pathlib import Path

import numpy as np

from ..case import Case, load_steady_case
from ..cfd.solver import EulerSolver, pressure_coefficient
from ..geometry.kinds import geometry_kind
from ..cfd.steady import (build_mesh, iterate_to_convergence, reference_geometry, shock_positions, solver_config,
                          surface_table, wall_forces)

from .logs import run_folder
from ..atomic import atomic_open, write_json, write_mesh

__all__ = ["HELP", "run_steady", "write_results", "write_surface_vtu", "vtu_points", "main"]

log = logging.getLogger(__name__)

HELP = """\
Mesh the case's geometry with gmsh (physical groups wall / farfield / symmetry), solve the steady
Euler equations (edge-based finite volumes on the median dual, Roe or HLLC fluxes, MUSCL with
Venkatakrishnan's limiter, implicit local time stepping) and write steady.json (CL, CD, CM,
residual drop, iterations), surface_cp.csv, convergence.csv, volume.vtu and surface.vtu (Mach, Cp,
density), convergence.png and cp.png. Progress every 20 iterations."""



def run_steady(case: Case, out_dir: Path, progress_every: int = 20, alpha_deg: float | None = None) -> dict:
    """Mesh, solve, write; returns the steady.json content. Whatever happens in the iterations, the
    state reached is written (a divergence stops with the iteration and the node)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    geometry, flow, numerics, iterations = (case[s] for s in ("geometry", "flow", "numerics", "iterations"))
    if alpha_deg is not None:
        flow = dict(flow, alpha_deg=alpha_deg)
    reference = reference_geometry(geometry)
    start = time.perf_counter()
    mesh = build_mesh(geometry)
    log.info("mesh: %r (%.2f s)", mesh, time.perf_counter() - start)
    solver = EulerSolver(mesh, solver_config(numerics, flow["mach"], flow["alpha_deg"], flow["gamma"]))
    forces_history = []

    def progress(k, residual, cfl):
        if k % progress_every == 0:
            forces = wall_forces(solver, **reference)
            forces_history.append((k, forces))
            log.info("iteration %5d  residual %.3e  CFL %7.1f  CL %.5f  CD %.6f  CM %.5f", k, residual, cfl,
                     forces.CL, forces.CD, forces.CM)

    t0 = time.perf_counter()
    history = iterate_to_convergence(solver, iterations, progress=progress)
    solve_time = time.perf_counter() - t0
    forces = wall_forces(solver, **reference)
    log.info("%s after %d iterations (%.1f s): residual drop %.2f orders; %r", history.stopped,
             len(history.residuals), solve_time, history.drop, forces)
    result = {
        "case": case.name, "CL": forces.CL, "CD": forces.CD, "CM": forces.CM,
        "residual_drop": history.drop, "iterations": len(history.residuals), "stopped": history.stopped,
        "bad_node": history.bad_node, "limiter_frozen_at": history.frozen_at, "limiter_frozen_by": history.frozen_by,
        "mach": flow["mach"], "alpha_deg": flow["alpha_deg"],
        "nodes": len(mesh.points), "elements": len(mesh.elements), "numerics": numerics,
        "inner_solver": solver.config.inner_solver, "residual_evaluations": solver.residual_evaluations,
        "linear_iterations": solver.linear_iterations,
        "timing_s": {"solve": solve_time, "total": time.perf_counter() - start},
    }
    write_results(solver, history, out_dir, flow, geometry)
    result.update(shock_positions(solver) if geometry_kind(geometry["kind"]).reports_shocks else {})
    result["reference"] = reference
    write_json(out_dir / "steady.json", result)
    return result


def write_section_pressure(solver: EulerSolver, planform, path: Path) -> list:
    """A half wing's Cp on true span sections (cfd/sections.py) at SPAN_STATIONS: written to
    surface_cp_sections.csv (station, span fraction, side, x/c, x, z, Cp); returned for the plot."""
    from ..cfd.sections import planform_sections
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


def vtu_points(mesh) -> np.ndarray:
    """The mesh's points in 3D (a 2D mesh at z = 0), as VTU files hold them."""
    return np.c_[mesh.points, np.zeros(len(mesh.points))] if mesh.dim == 2 else mesh.points


def write_surface_vtu(mesh, path: Path, point_data: dict) -> None:
    """The boundary faces (lines in 2D, triangles in 3D) with nodal fields and each face's boundary tag."""
    import meshio
    write_mesh(path, meshio.Mesh(vtu_points(mesh), [("line" if mesh.dim == 2 else "triangle", mesh.faces)],
                                 point_data=point_data, cell_data={"boundary": [mesh.face_tags]}))


def write_results(solver: EulerSolver, history, out_dir: Path, flow: dict, geometry: dict | None = None) -> None:
    """surface_cp.csv, convergence.csv, volume.vtu, surface.vtu and the plots of a steady solution
    (and, on a half wing, surface_cp_sections.csv: Cp on true span sections)."""
    import meshio

    from ..plots import steady as steady_plots
    table = surface_table(solver)
    columns = ["x", "y", "cp", "upper"] if solver.mesh.dim == 2 else ["x", "y", "z", "cp", "upper"]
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
    cell = "triangle" if solver.mesh.dim == 2 else "tetra"
    data = {"Mach": mach, "Cp": cp, "density": w[:, 0] * flow["density"], "velocity": np.c_[w[:, 1:-1], np.zeros(
        (len(w), 3 - solver.mesh.dim))], "pressure": w[:, -1] * flow["gamma"] * flow["pressure"]}
    write_mesh(out_dir / "volume.vtu", meshio.Mesh(vtu_points(solver.mesh), [(cell, solver.mesh.elements)],
                                                   point_data=data))
    write_surface_vtu(solver.mesh, out_dir / "surface.vtu", data)
    steady_plots.convergence(history.residuals, out_dir / "convergence.png")
    planform = geometry_kind(geometry["kind"]).planform(geometry) if geometry is not None else None
    if solver.mesh.dim == 3 and planform is not None:
        sections = write_section_pressure(solver, planform, out_dir / "surface_cp_sections.csv")
        steady_plots.section_pressure(sections, solver.config, out_dir / "cp.png")
    else:
        steady_plots.pressure(table, solver.config, out_dir / "cp.png", solver.mesh.dim)


def main(args) -> int:
    """`aeroarma steady CASE --out DIR [--alpha A]`: 0 when the solve converged or reached its limit."""
    case = load_steady_case(args.case)
    with run_folder(args, 'steady', case.path) as run:
        result = run_steady(case, run.path, alpha_deg=args.alpha)
        if result["stopped"] not in ("converged", "iteration limit"):  # diverged: the state reached is written
            raise RuntimeError(f"the steady solve {result['stopped']} after {result['iterations']} iterations "
                               f"(residual drop {result['residual_drop']:.2f} orders; bad node "
                               f"{result.get('bad_node')}); what it reached is in {run.path}")
    print(f"\n{result['stopped']} after {result['iterations']} iterations, residual drop "
          f"{result['residual_drop']:.2f} orders")
    print(f"CL {result['CL']:.5f}  CD {result['CD']:.6f}  CM {result['CM']:.5f}")
    if result.get("upper_shock_x") is not None or result.get("lower_shock_x") is not None:
        print(f"shocks at x/c: upper {result.get('upper_shock_x')}, lower {result.get('lower_shock_x')}")
    print(f"results in {args.out}/steady.json; total {result['timing_s']['total']:.1f} s")
    return 0
