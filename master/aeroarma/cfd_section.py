"""The CFD aerodynamics of the typical section: the section's mesh, its steady Euler flow at the
flight condition (the paper's step 1) and cfd.fmu with the pitch and plunge on the wall.

The mesh is the case's [geometry] at chord 1, so one mesh length is the section's chord 2b; the
elastic axis at x = a b from mid-chord is x = (1 + a) / 2 chords from the leading edge.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

from . import units
from .case import Case
from .cfd import EulerSolver
from .cfd_unsteady import InnerControls, section_shapes
from .steady import build_mesh, iterate_to_convergence, solver_config, wall_forces

log = logging.getLogger(__name__)


def steady_section_flow(case: Case) -> tuple[EulerSolver, dict]:
    """The converged steady flow of the case's section at its Mach number, zero incidence."""
    geometry, numerics, iterations = case["geometry"], case["numerics"], case["iterations"]
    start = time.perf_counter()
    mesh = build_mesh(geometry)
    solver = EulerSolver(mesh, solver_config(numerics, case["flow"]["mach"], 0.0))
    history = iterate_to_convergence(solver, iterations, floor=1e-13)
    forces = wall_forces(solver)
    summary = dict(nodes=len(mesh.points), iterations=len(history.residuals), residual_drop=history.drop,
                   stopped=history.stopped, CL=forces.CL, CD=forces.CD, CM=forces.CM,
                   seconds=time.perf_counter() - start)
    log.info("step 1: steady Euler flow on %d nodes: %s after %d iterations (%.1f orders), CD %.5f (%.1f s)",
             summary["nodes"], history.stopped, summary["iterations"], history.drop, forces.CD, summary["seconds"])
    if history.stopped != "converged":
        raise RuntimeError(f"step 1: the steady flow did not converge ({history.stopped}; {history.drop:.1f} of "
                           f"{iterations['orders']:g} orders in {len(history.residuals)} iterations): raise "
                           f"[iterations] max_iterations or lower orders")
    solver.freeze_limiter(True)  # the unit keeps this limiter: the unsteady scheme stays the same
    return solver, summary


def section_cfd_fmu(case: Case, dt: float, coordinates, out_dir: Path) -> Path:
    """Step 1 and the unit: the steady flow and cfd.fmu in out_dir/fmus (writes out_dir/cfd_steady.json)."""
    solver, summary = steady_section_flow(case)
    section, flow, cfd = case["typical_section"], case["flow"], case["cfd"]
    chord = 2.0 * section["semichord"]
    phi, dnormal = section_shapes(solver, ((1.0 + section["elastic_axis"]) / 2.0, 0.0))
    phi[:, 1] *= chord  # pitch: mesh lengths per radian -> metres per radian (plunge: metres per metre)
    inner = InnerControls(cfl=cfd["inner_cfl"], tolerance=cfd["inner_tolerance"],
                          max_iterations=cfd["inner_max_iterations"])
    fmu_dir = Path(out_dir) / "fmus"
    fmu_dir.mkdir(parents=True, exist_ok=True)
    (fmu_dir.parent / "cfd_steady.json").write_text(json.dumps(summary, indent=2))
    return units.cfd_fmu(solver, phi, dnormal, rho=flow["training_density"], speed_of_sound=flow["speed_of_sound"],
                         length_scale=chord, dt=dt, inner=inner, coordinates=coordinates, out_dir=fmu_dir,
                         model_name=case.name, renormalize=cfd["renormalize_normals"])
