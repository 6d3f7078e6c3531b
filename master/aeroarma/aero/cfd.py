"""cfd.fmu: the unsteady Euler solver as an aerodynamic unit (fmus/cfd, cfd_core).

Step 1 (the steady Euler flow at the flight condition) and the unit of a case: the mesh of its
[geometry], the converged flow and frozen limiter as the unit's initial state, and the structure's
coordinates on the wall (aero.cfd_wall: a typical section's pitch and plunge on a 2D section at
chord 1, a wing's modes at its half wing's wall points from ModalStructure.surface_modes).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from ..errors import CaseError
from ..enums import BOUNDARY_KINDS, FLUXES, GRADIENTS, INNER_SOLVERS, PRECONDITIONERS
from ..fmi.build import FmuSpec, build_fmu, coordinate_labels
from ..schema import Number, in_range, non_negative_int, positive
from ..cfd.schema import CFD_GEOMETRY, CFD_ITERATIONS, CFD_NUMERICS
from .base import AeroUnit, register_aero_unit
from .cfd_wall import cfd_wall, check_cfd_geometry
from ..atomic import write_json

__all__ = ["steady_flow", "inner_controls", "cfd_fmu", "amplitude_limits", "check_amplitudes", "CFD"]

log = logging.getLogger(__name__)

SECTIONS = {
    # the CFD mesh: a 2D airfoil or biconvex at chord 1 for the typical section, the plate wing's own
    # half wing in metres; the numerics and the steady iterations as in a steady case
    "geometry": CFD_GEOMETRY,
    "numerics": CFD_NUMERICS,
    "iterations": dict(CFD_ITERATIONS, orders=(Number, 12.0, positive), cfl_end=(Number, 200.0, positive)),
    "cfd": {
        "inner_cfl": (Number, 1000.0, positive),
        "inner_tolerance": (Number, 1e-2, in_range(1e-12, 0.5)),
        "inner_max_iterations": (int, 30, in_range(1, 100000)),
        "renormalize_normals": (bool, False, None),
        "checkpoint_every": (int, 50, non_negative_int),  # steps between training checkpoints; 0: none
    },
}


def steady_flow(case, alpha_deg: float = 0.0):
    """The converged steady flow of the case's [geometry] at its Mach number (at zero incidence: the
    flight condition; another for checks), and cfd_steady.json's content.

    Step 1 of a CFD case: cfd.steady.solve_steady with the case's [numerics] and [iterations], a
    residual floor of 1e-13 and gamma 1.4 (an aeroelastic case has no gamma); the limiter is left
    frozen, so that the unit's unsteady scheme is the one the flow converged with.

    Parameters
    ----------
    case : Case
        A validated CFD case ([geometry], [numerics], [iterations], [flow] mach).
    alpha_deg : float, optional
        The free stream's incidence [deg].

    Returns
    -------
    solver : cfd.solver.EulerSolver
        The solver in the converged state, its limiter frozen.
    summary : dict
        cfd_steady.json's content: nodes, iterations, residual_drop (orders), stopped, the force
        coefficients CL, CD, CM (cfd.steady.wall_forces' default reference: the unit chord's
        quarter chord, area and chord 1), inner_solver, residual_evaluations,
        linear_iterations and seconds (the mesh and the solve).

    Raises
    ------
    RuntimeError
        If the iterations stopped short of convergence (the iteration limit, a non-physical or
        non-finite state), with the orders reached.
    CfdError
        If cfd_core refuses the mesh or the numerics.
    """
    from ..cfd.steady import solve_steady  # the solver's modules load its native library: only when a CFD case runs
    solution = solve_steady(case["geometry"], case["numerics"], case["iterations"], case["flow"]["mach"], alpha_deg,
                            floor=1e-13)
    solver, history, forces, iterations = solution.solver, solution.history, solution.forces, case["iterations"]
    summary = dict(nodes=len(solver.mesh.points), iterations=len(history.residuals), residual_drop=history.drop,
                   stopped=history.stopped, CL=forces.CL, CD=forces.CD, CM=forces.CM,
                   inner_solver=solver.config.inner_solver, residual_evaluations=solver.residual_evaluations,
                   linear_iterations=solver.linear_iterations, seconds=solution.seconds["total"])
    log.info("step 1: steady Euler flow on %d nodes: %s after %d iterations (%.1f orders), CD %.5f (%.1f s)",
             summary["nodes"], history.stopped, summary["iterations"], history.drop, forces.CD, summary["seconds"])
    if history.stopped != "converged":
        raise RuntimeError(f"step 1: the steady flow did not converge ({history.stopped}; {history.drop:.1f} of "
                           f"{iterations['orders']:g} orders in {len(history.residuals)} iterations): raise "
                           f"[iterations] max_iterations or lower orders")
    solver.freeze_limiter(True)  # the unit keeps this limiter: the unsteady scheme stays the same
    return solver, summary


def inner_controls(case):
    """The inner iterations of the case's [cfd] (the floor at InnerControls' default).

    Parameters
    ----------
    case : Case
        A validated CFD case (its [cfd] inner_cfl, inner_tolerance, inner_max_iterations).

    Returns
    -------
    cfd.unsteady.InnerControls
        The pseudo-time controls of each physical step.
    """
    from ..cfd.unsteady import InnerControls
    cfd = case["cfd"]
    return InnerControls(cfl=cfd["inner_cfl"], tolerance=cfd["inner_tolerance"], max_iterations=cfd["inner_max_iterations"])


# per boundary kind how its nodes move with a moving mesh (fmus/cfd's tag_motion: 0 with the modes,
# 1 fixed, 2 in their plane)
TAG_MOTION = {"wall": 0, "farfield": 1, "symmetry": 2, "outlet": 1}


def cfd_fmu(solver, phi, dnormal, *, rho: float, speed_of_sound: float, length_scale: float, dt: float,
            inner, coordinates, out_dir: Path, model_name: str, renormalize: bool = False,
            wall: str = "transpiration", tag_motion: list[int] | None = None) -> Path:
    """cfd.fmu of a converged solver.

    Parameters
    ----------
    solver : cfd.solver.EulerSolver
        The converged steady solver: its mesh, numerics, state and frozen limiter are the unit's data.
    phi, dnormal : (entries, N, dim) arrays
        The wall's modal shapes per boundary entry: phi in metres per unit q, dnormal per unit q.
    rho : float
        The free-stream density [kg/m^3] the unit starts with.
    speed_of_sound : float
        a_inf [m/s].
    length_scale : float
        The metres of one mesh length.
    dt : float
        The physical time step [s], the only communication step the unit accepts.
    inner : cfd.unsteady.InnerControls
        The inner iterations' controls.
    coordinates : list of str
        The structure's coordinates, for the variables' descriptions.
    out_dir : Path
        Where the FMU is written.
    model_name : str
        The case's name, for the FMU's description.
    renormalize : bool
        The transpiration wall's turned normals keep their length.
    wall : str
        "transpiration" (the mesh at rest) or "moving" (the volume mesh follows the modes).
    tag_motion : list of int, optional
        With a moving wall, per boundary tag (in tag order) how its nodes move (TAG_MOTION's codes);
        by default from the tags' kinds.

    Returns
    -------
    Path
        The FMU.

    Raises
    ------
    ValueError
        If wall is neither "transpiration" nor "moving", or the mesh is of quadrilaterals.
    """
    if wall not in ("transpiration", "moving"):
        raise ValueError(f"cfd_fmu: wall = {wall!r}: must be 'transpiration' or 'moving'")
    if solver.mesh.quadrilateral:
        raise ValueError("cfd_fmu: the mesh is of quadrilaterals; cfd.fmu builds the dual of simplices")
    mesh, config = solver.mesh, solver.config
    n = phi.shape[1]
    names = sorted(mesh.tags, key=mesh.tags.get)
    si_units, text = coordinate_labels(coordinates, ("q", "qdot", "fa"))
    si_units.update(rho="kg/m3", a_inf="m/s", length_scale="m", step_size="s", inner_cfl="1", inner_tolerance="1",
                 inner_residual_drop="1")
    text.update(rho="free-stream density (the forces scale with it)", a_inf="free-stream speed of sound",
                length_scale="metres of one mesh length", step_size="the physical time step (the only one accepted)",
                inner_cfl="pseudo-time CFL of the inner iterations",
                inner_tolerance="an inner iteration stops when the unsteady residual has fallen by this factor",
                inner_max_iterations="the cap on inner iterations per step",
                renormalize_normals="1: the turned wall normals keep their length (large deflections)",
                inner_iterations="inner iterations of the last step",
                inner_residual_drop="last over first unsteady residual of the last step",
                residual_evaluations="evaluations of the residual in the last step (its cost)")
    records = dict(
        dim=mesh.dim, nodes=len(mesh.points), elements=len(mesh.elements), faces=len(mesh.faces), tags=len(names),
        flux=FLUXES[config.flux], gradient=GRADIENTS[config.gradient], order=config.order,
        sweeps=config.sweeps, sweep_blocks=config.sweep_blocks, inner_solver=INNER_SOLVERS[config.inner_solver],
        krylov_dimension=config.krylov_dimension, krylov_forcing=config.krylov_forcing,
        krylov_preconditioner=PRECONDITIONERS[config.krylov_preconditioner], krylov_lag=config.krylov_lag,
        points=mesh.points, element_nodes=mesh.elements,
        face_nodes=mesh.faces, face_tags=mesh.face_tags, kinds=[BOUNDARY_KINDS[mesh.kinds[name]] for name in names],
        steady_state=solver.state, limiter=solver.limiter,
        flow=[config.mach, config.alpha_deg, config.gamma, config.entropy_fix, config.venkatakrishnan_k],
        N=n, boundary_entries=len(solver.boundary.node), phi=phi, dnormal=dnormal,
        rho=rho, a_inf=speed_of_sound, length_scale=length_scale, step_size=dt, inner_cfl=inner.cfl,
        inner_tolerance=inner.tolerance, inner_max_iterations=inner.max_iterations, renormalize=int(renormalize),
        wall_motion=int(wall == "moving"))
    if wall == "moving":
        records["tag_motion"] = tag_motion if tag_motion is not None else [TAG_MOTION[mesh.kinds[name]] for name in names]
    spec = FmuSpec("cfd", records, dt, f"{model_name} Euler CFD",
                   f"Unsteady Euler (dual time stepping, {'moving mesh' if wall == 'moving' else 'transpiration wall'}) "
                   f"on {len(mesh.points)} nodes, Mach {config.mach:g}", si_units, text, variable_step=False)
    return build_fmu(spec, out_dir)


# a training amplitude above this fraction of its mode's amplitude limit is warned of: the cells
# nearest the wall are then squeezed to a small part of their volume at the signal's peaks
AMPLITUDE_WARNING = 0.5


def amplitude_limits(solver, phi, length_scale: float) -> np.ndarray:
    """The moving mesh's amplitude limit of each coordinate (in the coordinate's own measure: m, rad).

    Parameters
    ----------
    solver : cfd.solver.EulerSolver
        The solver of the case's mesh (at rest).
    phi : (entries, N, dim) array
        The wall's shapes in metres per unit q (cfd_wall).
    length_scale : float
        The metres of one mesh length.

    Returns
    -------
    (N,) array
        The largest |q_k| that keeps every cell positive (1e12: none).
    """
    names = sorted(solver.mesh.tags, key=solver.mesh.tags.get)
    return solver.amplitude_limits([TAG_MOTION[solver.mesh.kinds[name]] for name in names], phi / length_scale)


def check_amplitudes(case, limits, coordinates) -> list[str]:
    """The case's training amplitudes against the moving mesh's limits.

    Parameters
    ----------
    case : Case
        The case ([training] amplitude, per coordinate).
    limits : (N,) array
        The coordinates' amplitude limits (amplitude_limits).
    coordinates : list of str
        The coordinates' names, for messages.

    Returns
    -------
    list of str
        A warning per amplitude above AMPLITUDE_WARNING of its limit.

    Raises
    ------
    CaseError
        If an amplitude reaches its limit (the mesh would turn a cell over at the signal's peak).
    """
    from ..enums import DESIGNED, SIMULTANEOUS_PATTERNS
    from ..errors import CaseError
    warnings = []
    training = case["training"]
    if training["pattern"] in (*SIMULTANEOUS_PATTERNS, DESIGNED) or training["arrangement"] == "uncorrelated":
        # every mode at its peak at once: the limits are per mode, their shares add (a bound, not the exact
        # combined limit: a cell's measure is not linear in q)
        share = sum(a / limit for a, limit in zip(training["amplitude"], limits))
        if share > AMPLITUDE_WARNING:
            warnings.append(f"[training] pattern {training['pattern']!r} moves every mode at once: the amplitudes are "
                            f"{share:.0%} of the moving mesh's limits together (sum of amplitude / limit, more than "
                            f"{AMPLITUDE_WARNING:.0%}); the step that would turn a cell over is refused at run time")
    for name, amplitude, limit in zip(coordinates, training["amplitude"], limits):
        if amplitude >= limit:
            raise CaseError(f"{case.path}: [training] amplitude {amplitude:g} of {name} reaches the moving mesh's "
                            f"amplitude limit {limit:.4g} (a cell turns over): lower it, or use [aerodynamics] wall "
                            f"= \"transpiration\"")
        if amplitude > AMPLITUDE_WARNING * limit:
            warnings.append(f"[training] amplitude {amplitude:g} of {name} is {amplitude / limit:.0%} of the moving "
                            f"mesh's amplitude limit {limit:.4g} (more than {AMPLITUDE_WARNING:.0%})")
    return warnings


def mesh_check(case) -> list[str]:
    """What `aeroarma check` finds with the mesh: a moving-wall case's amplitude limits (the mesh is
    made and the structure's modes found, seconds in 2D), its training amplitudes against them."""
    if case["aerodynamics"]["wall"] != "moving":
        return []
    from ..cfd.solver import EulerSolver, SolverConfig
    from ..cfd.steady import build_mesh
    from ..structure.base import structural_model
    structure = structural_model(case["structure"]["model"]).build(case)
    solver = EulerSolver(build_mesh(case["geometry"]), SolverConfig(mach=case["flow"]["mach"]))
    phi, _, length_scale = cfd_wall(structure, solver)
    limits = amplitude_limits(solver, phi, length_scale)
    coordinates = [c[0] for c in structure.coordinates]
    notes = ["moving mesh: amplitude limits " + ", ".join(f"{c} {x:.4g}" for c, x in zip(coordinates, limits))]
    return notes + [f"warning: {w}" for w in check_amplitudes(case, limits, coordinates)]


def case_cfd_fmu(model, out_dir: Path) -> Path:
    """Step 1 and cfd.fmu of a case's model in out_dir/fmus (writes out_dir/cfd_steady.json)."""
    case = model.case
    solver, summary = steady_flow(case)
    phi, dnormal, length_scale = cfd_wall(model.structure, solver)
    if case["aerodynamics"]["wall"] == "moving":
        limits = amplitude_limits(solver, phi, length_scale)
        labels = [c[0] for c in model.coordinates]
        summary["amplitude_limits"] = dict(zip(labels, limits.tolist()))
        log.info("moving mesh: amplitude limits (the largest |q| that keeps every cell positive): %s",
                 ", ".join(f"{c} {x:.4g}" for c, x in zip(labels, limits)))
        for warning in check_amplitudes(case, limits, labels):
            log.warning(warning)
    flow, cfd = case["flow"], case["cfd"]
    fmu_dir = Path(out_dir) / "fmus"
    fmu_dir.mkdir(parents=True, exist_ok=True)
    write_json(fmu_dir.parent / "cfd_steady.json", summary)
    model.build_work["steady_flow"] = {key: summary[key] for key in ("iterations", "residual_evaluations",
                                                                     "linear_iterations", "seconds")}
    return cfd_fmu(solver, np.ascontiguousarray(phi), np.ascontiguousarray(dnormal), rho=flow["training_density"],
                   speed_of_sound=flow["speed_of_sound"], length_scale=length_scale, dt=model.dt,
                   inner=inner_controls(case), coordinates=model.coordinates, out_dir=fmu_dir, model_name=case.name,
                   renormalize=cfd["renormalize_normals"], wall=case["aerodynamics"]["wall"])


def check_case(sections: dict, source: str, structure_kind) -> None:
    """The [geometry] airfoil is known (a coordinate file read, its path resolved in place), the
    [geometry] must be a mesh of the geometry the case's structural model supplies, and a C-grid
    must be of triangles (cfd.fmu builds the dual of simplices)."""
    from ..geometry.kinds import check_geometry
    check_geometry(sections["geometry"], source)
    check_cfd_geometry(sections, source, structure_kind)
    geometry = sections["geometry"]
    if geometry.get("grid") == "c_grid" and geometry["cells"] == "quadrilaterals":
        raise CaseError(f"{source}: [geometry] cells = 'quadrilaterals' is for steady flow (aeroarma steady): "
                        "cfd.fmu and its moving mesh build the dual of simplices; set cells = 'triangles'")


CFD = register_aero_unit(AeroUnit("cfd", case_cfd_fmu, SECTIONS, check_case, closed_form=False,
                                  checkpoint_every=lambda case: case["cfd"]["checkpoint_every"],
                                  time_march_by_default=False, surface_pressure=True,
                                  walls=("transpiration", "moving"), mesh_check=mesh_check,
                                  description="unsteady Euler CFD with a transpiration wall or a moving mesh"))
