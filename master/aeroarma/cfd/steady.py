"""Steady Euler solutions: meshes of a [geometry], forces, the steady iterations, surface Cp.

A steady case (case.load_steady_case: a [geometry] section, keys in docs/cases.md) names the
geometry, its mesh sizes, the free stream, the numerics and the iteration controls.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from functools import singledispatch
from typing import Any

import numpy as np

from . import mesh as cfd_mesh
from .c_grid import airfoil_c_grid
from ..geometry.bodies import FlatPlate, HalfWing, UnitChordSection, WedgeChannel
from ..geometry.kinds import geometry_kind
from ..errors import CfdError
from .solver import CflRamp, Mesh, SolverConfig, EulerSolver, pressure_coefficient, run, sonic_pressure_coefficient

__all__ = ["build_mesh", "mesh_body", "SteadySolution", "solve_steady", "steady_summary", "Forces", "wall_forces",
           "pitch_by_transpiration", "solver_config", "iterate_to_convergence", "reference_geometry",
           "surface_table", "shock_positions", "force_coefficients", "friction_forces", "check_wall_resolution",
           "Y_PLUS_WARNING", "Y_PLUS_LIMIT"]

log = logging.getLogger(__name__)

def build_mesh(geometry: dict) -> Mesh:
    """The mesh (gmsh, renumbered) of a [geometry] section: its kind's body meshed by its type.

    Parameters
    ----------
    geometry : dict
        A validated [geometry] section.
    """
    return mesh_body(geometry_kind(geometry["kind"]).body(geometry), geometry)


@singledispatch
def mesh_body(body, geometry: dict) -> Mesh:
    """The mesh of `body` (a geometry.bodies body) with the sizes of its [geometry] section; a new
    body type registers its mesher (``@mesh_body.register``).

    Parameters
    ----------
    body : object
        A body of geometry.bodies (or a plugin's type).
    geometry : dict
        The [geometry] section (the mesh sizes).
    """
    raise TypeError(f"no CFD mesh for a body of type {type(body).__name__} ({body!r})")


@mesh_body.register
def _(body: WedgeChannel, geometry: dict) -> Mesh:
    return cfd_mesh.wedge(body.angle_deg, geometry["wall_size"])


@mesh_body.register
def _(body: FlatPlate, geometry: dict) -> Mesh:
    from .flat_plate import PlateMesh, flat_plate
    return flat_plate(PlateMesh(geometry["plate_nodes"], geometry["upstream_nodes"], geometry["normal_nodes"],
                                geometry["wall_spacing"], geometry["edge_spacing"], body.length, body.length / 6.0,
                                body.length / 2.0))


@mesh_body.register
def _(body: UnitChordSection, geometry: dict) -> Mesh:
    if geometry["grid"] == "c_grid":
        return airfoil_c_grid(body.section, geometry["surface_points"], geometry["wake_nodes"],
                              geometry["normal_nodes"], geometry["wall_spacing"], geometry["farfield_chords"],
                              geometry["cells"])
    return cfd_mesh.airfoil(body.section, geometry["surface_points"], geometry["wall_size"],
                            geometry["leading_edge_size"], geometry["trailing_edge_size"],
                            geometry["farfield_chords"], geometry["farfield_size"], geometry["growth"],
                            geometry["layer_spacing"], geometry["layer_ratio"], geometry["layer_thickness"])


@mesh_body.register
def _(body: HalfWing, geometry: dict) -> Mesh:
    return cfd_mesh.half_wing(body.planform, body.section, geometry["surface_points"], geometry["wall_size"],
                              geometry["leading_edge_size"], geometry["farfield_chords"], geometry["farfield_size"],
                              geometry["growth"])


@dataclass
class Forces:
    """Pressure-force coefficients: 2D per unit span on the unit chord; 3D (half wing) on the half
    wing's planform area and its root chord. Lift is normal to the stream in the x-y (2D) or x-z (3D)
    plane, CM about the reference point, positive nose up.

    Parameters
    ----------
    CL : float
        Lift coefficient.
    CD : float
        Drag coefficient (pressure drag: along the stream).
    CM : float
        Pitching-moment coefficient about the reference point, positive nose up.
    """

    CL: float
    CD: float
    CM: float

    def __repr__(self) -> str:
        return f"Forces(CL={self.CL:.5f}, CD={self.CD:.6f}, CM={self.CM:.5f})"


def wall_forces(solver: EulerSolver, reference=(0.25, 0.0, 0.0), area: float = 1.0, chord: float = 1.0) -> Forces:
    """Integrated gauge pressure over the wall nodes' dual faces (on the body: the fluid's outward normal).

    The forces act at the wall points and along the wall normals the solver holds (turned and moved
    by set_wall_motion, if it was called). Coefficients on the dynamic pressure 0.5 M^2 of the
    solver's units (free-stream density and speed of sound 1).

    Parameters
    ----------
    solver : EulerSolver
        The flow (its present state).
    reference : sequence of float, optional
        The moment's reference point, (x, y) or (x, y, z) in mesh units (only the mesh's dim are used).
    area : float, optional
        The reference area, in mesh units squared (a length in 2D: per unit span).
    chord : float, optional
        The moment's reference chord, in mesh units.

    Returns
    -------
    Forces
    """
    config, b = solver.config, solver.boundary
    p = solver.primitive()[:, -1]
    wall = solver.wall_entries()
    force = (p[b.node[wall], None] - 1.0 / config.gamma) * solver.wall_normals[wall]
    return force_coefficients(solver, force, solver.wall_points[wall], reference, area, chord)


def force_coefficients(solver: EulerSolver, force: np.ndarray, points: np.ndarray, reference=(0.25, 0.0, 0.0),
                       area: float = 1.0, chord: float = 1.0) -> Forces:
    """The coefficients of forces acting at points: lift normal to the stream in the x-y (2D) or x-z
    (3D) plane, drag along it, the nose-up moment about the reference point.

    Parameters
    ----------
    solver : EulerSolver
        The flow (its free stream: alpha_deg, mach).
    force : (m, dim) array
        The forces, in the solver's units (dynamic pressure 0.5 M^2).
    points : (m, dim) array
        Where they act, in mesh units.
    reference, area, chord
        As wall_forces'.

    Returns
    -------
    Forces
    """
    config, dim = solver.config, solver.mesh.dim
    total = force.sum(axis=0)
    alpha, q = math.radians(config.alpha_deg), 0.5 * config.mach**2 * area
    up = dim - 1  # y in 2D, z in 3D
    arm = points - np.asarray(reference[:dim])
    # the nose-up moment: about -z in 2D (x-y plane), about +y in 3D (x-z plane)
    moment = np.sum(arm[:, up] * force[:, 0] - arm[:, 0] * force[:, up])
    return Forces((-total[0] * math.sin(alpha) + total[up] * math.cos(alpha)) / q,
                  (total[0] * math.cos(alpha) + total[up] * math.sin(alpha)) / q, moment / (q * chord))


def friction_forces(solver: EulerSolver, friction, reference=(0.25, 0.0, 0.0), area: float = 1.0,
                    chord: float = 1.0) -> Forces:
    """The skin friction's part of the forces: each wall node's traction over its wall area (the
    lengths, in 2D, of its wall entries' dual faces), at the node.

    Parameters
    ----------
    solver : EulerSolver
        A viscous flow.
    friction : cfd.friction.WallFriction
        Its wall friction.
    reference, area, chord
        As wall_forces'.

    Returns
    -------
    Forces
    """
    b = solver.boundary
    wall = solver.wall_entries()
    node_area = np.zeros(len(solver.mesh.points))
    np.add.at(node_area, b.node[wall], np.linalg.norm(b.normal[wall], axis=1))
    force = friction.traction * node_area[friction.node, None]
    return force_coefficients(solver, force, solver.mesh.points[friction.node], reference, area, chord)


def pitch_by_transpiration(solver: EulerSolver, angle_deg: float, pivot=(0.25, 0.0), nonlinear: bool = False) -> None:
    """Pitch the walls nose up by angle_deg about the pivot without moving the mesh (2D): the wall
    normals turned by the rotation, exactly (nonlinear: the rotated normal) or to first order
    (n + theta x n, whose length grows as sqrt(1 + theta^2)); no wall velocity (a steady pitch).

    The forces' points (wall_points) are the boundary's, rotated about the pivot.

    Parameters
    ----------
    solver : EulerSolver
        A 2D flow; its wall motion is set (set_wall_motion).
    angle_deg : float
        The pitch, nose up [deg].
    pivot : sequence of float, optional
        (x, y) of the pitch axis, in mesh units.
    nonlinear : bool, optional
        Turn the normals by the exact rotation, else to first order in the angle.

    Raises
    ------
    ValueError
        If the mesh is not 2D.
    """
    if solver.mesh.dim != 2:
        raise ValueError("pitch_by_transpiration is for 2D sections")
    theta = -math.radians(angle_deg)  # nose up is clockwise in the x-y plane (x aft, y up)
    n = solver.boundary.normal
    rotation = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    turned = n @ rotation.T if nonlinear else n + theta * np.c_[-n[:, 1], n[:, 0]]
    # the forces act on the pitched body: its points rotated about the pivot
    points = (solver.mesh.points[solver.boundary.node] - np.asarray(pivot)) @ rotation.T + np.asarray(pivot)
    solver.set_wall_motion(turned, np.zeros_like(n), points)


VISCOUS_KEYS = ("model", "turbulence", "reynolds", "temperature", "prandtl", "turbulent_prandtl", "nu_tilde_ratio")


def solver_config(numerics: dict, mach: float, alpha_deg: float, gamma: float = 1.4, flow: dict | None = None) -> SolverConfig:
    """The solver's configuration from a case's [numerics] and its free stream.

    Parameters
    ----------
    numerics : dict
        The case's validated [numerics] (flux, gradient, order, entropy_fix, venkatakrishnan_k,
        sweeps, sweep_blocks, inner_solver and the krylov_ keys).
    mach : float
        The free-stream Mach number.
    alpha_deg : float
        The free stream's angle of attack [deg].
    gamma : float, optional
        The ratio of specific heats.
    flow : dict, optional
        The case's [flow], whose viscous keys (VISCOUS_KEYS: model, reynolds, ...) it takes; None:
        the Euler equations.

    Returns
    -------
    SolverConfig
    """
    viscous = {key: flow[key] for key in VISCOUS_KEYS if key in flow} if flow is not None else {}
    limiter = {key: numerics[key] for key in ("limiter", "limiter_range_k") if key in numerics}  # else SolverConfig's
    return SolverConfig(**viscous, **limiter, flux=numerics["flux"], gradient=numerics["gradient"], order=numerics["order"],
                        entropy_fix=numerics["entropy_fix"], venkatakrishnan_k=numerics["venkatakrishnan_k"],
                        gamma=gamma, mach=mach, alpha_deg=alpha_deg, sweeps=numerics["sweeps"],
                        sweep_blocks=numerics["sweep_blocks"], inner_solver=numerics["inner_solver"],
                        krylov_dimension=numerics["krylov_dimension"], krylov_forcing=numerics["krylov_forcing"],
                        krylov_preconditioner=numerics["krylov_preconditioner"],
                        krylov_lag=numerics["krylov_lag"])


Y_PLUS_WARNING, Y_PLUS_LIMIT = 5.0, 100.0  # a RANS mesh's estimated first-cell y+: warned above, refused above


def check_wall_resolution(solver: EulerSolver, length: float) -> float:
    """Before a RANS solve: the first cell's y+ estimated from the mesh (cfd.friction.estimated_y_plus).
    Above Y_PLUS_LIMIT the mesh has no wall layers (SA integrates to the wall: y+ about 1 is its
    design), above Y_PLUS_WARNING the friction will be off: logged as a warning.

    Parameters
    ----------
    solver : EulerSolver
        The RANS solver, not yet run.
    length : float
        The body's reference length (the Reynolds number's), in mesh units.

    Returns
    -------
    float
        The estimate.

    Raises
    ------
    CfdError
        Above Y_PLUS_LIMIT, naming the estimate and the first-cell height it needs.
    """
    from .friction import estimated_y_plus
    estimate = estimated_y_plus(solver, length)
    if estimate > Y_PLUS_LIMIT:
        raise CfdError(f"the mesh has no wall layers for model 'rans': its first cells' y+ is about {estimate:.3g} "
                       f"(Re {solver.config.reynolds * length:.3g} on the length {length:g}); SA needs y+ about 1, "
                       f"a first cell {estimate:.3g} times thinner")
    if estimate > Y_PLUS_WARNING:
        log.warning("the first cells' y+ is about %.3g (estimated before the solve): above %g the skin friction "
                    "is off; y+ about 1 wanted", estimate, Y_PLUS_WARNING)
    else:
        log.info("first cell y+ about %.3g (estimated before the solve)", estimate)
    return estimate


def iterate_to_convergence(solver: EulerSolver, iterations: dict, floor: float = 1e-14, progress=None):
    """The steady iterations of a case's [iterations] (CFL ramp, orders, limiter freezing).

    Parameters
    ----------
    solver : EulerSolver
        The flow, iterated in place from its present state.
    iterations : dict
        The case's validated [iterations] (cfl_start, cfl_end, cfl_growth, max_iterations, orders,
        freeze_limiter_orders: 0 never freezes the limiter).
    floor : float, optional
        The density residual below which the iterations stop (round-off).
    progress : callable, optional
        Called as progress(iteration, residual, cfl) (cfd.solver.run).

    Returns
    -------
    cfd.solver.Convergence
        The residual history and why the iterations stopped.
    """
    ramp = CflRamp(iterations["cfl_start"], iterations["cfl_end"], iterations["cfl_growth"])
    return run(solver, iterations["max_iterations"], ramp, iterations["orders"], floor=floor, progress=progress,
               freeze_orders=iterations["freeze_limiter_orders"] or None)


def reference_geometry(geometry: dict) -> dict:
    """Reference point, area and chord of the force coefficients of a [geometry] (its kind's).

    Parameters
    ----------
    geometry : dict
        A validated [geometry] section.
    """
    return geometry_kind(geometry["kind"]).reference(geometry)


@dataclass
class SteadySolution:
    """A steady solve.

    Parameters
    ----------
    solver : EulerSolver
        The solver in the state reached.
    history : convergence.History
        Its iterations.
    forces : Forces
        The forces on `reference`.
    reference : dict
        The reference point, area and chord of the forces (wall_forces' keywords; empty: its defaults).
    seconds : dict
        The times [s] of the mesh, the solve and the whole.
    """

    solver: EulerSolver
    history: Any
    forces: Forces
    reference: dict
    seconds: dict

    def __repr__(self) -> str:
        return (f"SteadySolution({self.history.stopped} after {len(self.history.residuals)} iterations, "
                f"{self.history.drop:.2f} orders; {self.forces!r})")


def solve_steady(geometry: dict, numerics: dict, iterations: dict, mach: float, alpha_deg: float = 0.0,
                 gamma: float = 1.4, reference: dict | None = None, floor: float = 1e-14,
                 progress_every: int = 0, flow: dict | None = None) -> SteadySolution:
    """Mesh a [geometry], set the solver up from [numerics] at the free stream and iterate by
    [iterations] (iterate_to_convergence); the forces on `reference` (wall_forces' defaults: the
    unit chord's quarter chord, area and chord 1). Whatever the iterations do, the state reached is
    returned (a divergence stops with the iteration and the node: history.stopped, bad_node).

    Parameters
    ----------
    geometry, numerics, iterations : dict
        The case's [geometry], [numerics] and [iterations].
    mach, alpha_deg, gamma : float
        The free stream.
    reference : dict, optional
        The reference point, area and chord of the forces.
    floor : float
        The residual below which the iterations stop.
    progress_every : int
        Log the residual and the forces every so many iterations (0: never).
    flow : dict, optional
        The case's [flow], for its viscous model (solver_config); None: the Euler equations.
    """
    reference = reference or {}
    start = time.perf_counter()
    mesh = build_mesh(geometry)
    meshed = time.perf_counter()
    log.info("mesh: %r (%.2f s)", mesh, meshed - start)
    solver = EulerSolver(mesh, solver_config(numerics, mach, alpha_deg, gamma, flow))
    if solver.config.model == "rans":
        check_wall_resolution(solver, reference.get("chord", 1.0))

    def progress(k, residual, cfl):
        if k % progress_every == 0:
            forces = wall_forces(solver, **reference)
            log.info("iteration %5d  residual %.3e  CFL %7.1f  CL %.5f  CD %.6f  CM %.5f", k, residual, cfl,
                     forces.CL, forces.CD, forces.CM)

    t0 = time.perf_counter()
    history = iterate_to_convergence(solver, iterations, floor=floor, progress=progress if progress_every else None)
    solve_time = time.perf_counter() - t0
    forces = wall_forces(solver, **reference)
    return SteadySolution(solver, history, forces, reference,
                          {"mesh": meshed - start, "solve": solve_time, "total": time.perf_counter() - start})


def steady_summary(case, alpha_deg: float | None = None, progress_every: int = 20) -> tuple[SteadySolution, dict]:
    """The steady solution of a steady case (case.load_steady_case), at its [flow] alpha_deg or at
    `alpha_deg`, and steady.json's content (docs/results.md): the forces, the iterations, the mesh,
    the numerics, the shocks of a kind that reports them, the reference.

    Parameters
    ----------
    case : Case
        A steady case.
    alpha_deg : float, optional
        The incidence, instead of [flow] alpha_deg.
    progress_every : int
        Log the residual and the forces every so many iterations.
    """
    geometry, flow, numerics, iterations = (case[s] for s in ("geometry", "flow", "numerics", "iterations"))
    if alpha_deg is not None:
        flow = dict(flow, alpha_deg=alpha_deg)
    kind = geometry_kind(geometry["kind"])
    solution = solve_steady(geometry, numerics, iterations, flow["mach"], flow["alpha_deg"], flow["gamma"],
                            kind.reference(geometry), progress_every=progress_every, flow=flow)
    solver, history, forces = solution.solver, solution.history, solution.forces
    log.info("%s after %d iterations (%.1f s): residual drop %.2f orders; %r", history.stopped,
             len(history.residuals), solution.seconds["solve"], history.drop, forces)
    result = {
        "case": case.name, "CL": forces.CL, "CD": forces.CD, "CM": forces.CM,
        "residual_drop": history.drop, "iterations": len(history.residuals), "stopped": history.stopped,
        "bad_node": history.bad_node, "limiter_frozen_at": history.frozen_at, "limiter_frozen_by": history.frozen_by,
        "mach": flow["mach"], "alpha_deg": flow["alpha_deg"],
        "nodes": len(solver.mesh.points), "elements": len(solver.mesh.elements), "numerics": numerics,
        "inner_solver": solver.config.inner_solver, "residual_evaluations": solver.residual_evaluations,
        "linear_iterations": solver.linear_iterations,
        "timing_s": {"solve": solution.seconds["solve"], "total": solution.seconds["total"]},
    }
    result.update(shock_positions(solver) if kind.reports_shocks else {})
    if solver.config.model != "euler":
        result.update(viscous_summary(solver, forces, solution.reference))
    result["reference"] = solution.reference
    return solution, result


def viscous_summary(solver: EulerSolver, pressure: Forces, reference: dict) -> dict:
    """steady.json's viscous part: the coefficients with the skin friction's (CL, CD, CM the totals;
    the pressure's and friction's parts apart), the model, and the first cell's y+ over the wall.

    Parameters
    ----------
    solver : EulerSolver
        A viscous flow.
    pressure : Forces
        Its pressure forces (wall_forces).
    reference : dict
        The forces' reference (wall_forces' keywords).
    """
    from .friction import first_cell_y_plus, wall_friction, y_plus_statistics
    friction = wall_friction(solver)
    viscous = friction_forces(solver, friction, **reference)
    y_plus = y_plus_statistics(first_cell_y_plus(solver, friction))
    log.info("skin friction: CD_friction %.6f, CL_friction %.6f; first cell y+ max %.3g, mean %.3g", viscous.CD,
             viscous.CL, y_plus["max"], y_plus["mean"])
    config = solver.config
    return {"CL": pressure.CL + viscous.CL, "CD": pressure.CD + viscous.CD, "CM": pressure.CM + viscous.CM,
            "CL_pressure": pressure.CL, "CD_pressure": pressure.CD, "CM_pressure": pressure.CM,
            "CL_friction": viscous.CL, "CD_friction": viscous.CD, "CM_friction": viscous.CM,
            "model": config.model, "turbulence": config.turbulence if config.model == "rans" else None,
            "reynolds": config.reynolds, "temperature_K": config.temperature, "y_plus": y_plus}


def surface_table(solver: EulerSolver, values: np.ndarray | None = None) -> np.ndarray:
    """Per wall node: its coordinates, Cp (or the nodal `values`, one or more columns), upper (1) or
    lower (0), ordered by x on each side.

    A node above the chord plane (z > 0 in 3D, y > 0 in 2D) is on the upper side; one on it (the
    leading and trailing edges, a tip face) by its normal. Rows are per wall boundary entry, the
    upper side's first.

    Parameters
    ----------
    solver : EulerSolver
        The flow (its present state).
    values : ndarray, optional
        A nodal field, (nodes,) or (nodes, columns), in place of Cp.

    Returns
    -------
    ndarray, shape (entries, dim + columns + 1)
    """
    mesh, b = solver.mesh, solver.boundary
    wall = solver.wall_entries()
    nodes = b.node[wall]
    if values is None:
        cp = pressure_coefficient(solver.primitive()[nodes, -1], solver.config)
    else:
        cp = np.asarray(values)[nodes]
    # upper side: above the chord plane; on it (leading and trailing edges, a tip face) the normal
    # decides: the fluid's outward (into-body) normal of the upper side points down
    height = mesh.points[nodes, mesh.dim - 1]
    upper = np.where(np.abs(height) > 1e-12, height > 0, b.normal[wall][:, mesh.dim - 1] < 0).astype(float)
    table = np.c_[mesh.points[nodes], cp, upper]
    return table[np.lexsort((table[:, 0], -table[:, -1]))]


def shock_positions(solver: EulerSolver) -> dict:
    """The chordwise positions where the surface Cp crosses the sonic value upward (compressions)
    behind the suction peak, on each side: the shock positions of a transonic section.

    The last such crossing aft of x = 0.05 on each side is taken, midway between the two wall nodes.

    Parameters
    ----------
    solver : EulerSolver
        A 2D flow (its present state).

    Returns
    -------
    dict
        ``upper_shock_x`` and ``lower_shock_x`` [mesh units] (None where Cp does not cross), and
        ``cp_sonic``.
    """
    cp_sonic = sonic_pressure_coefficient(solver.config)
    table = surface_table(solver)
    out = {}
    for name, side in (("upper_shock_x", 1.0), ("lower_shock_x", 0.0)):
        t = table[table[:, -1] == side]
        x, cp = t[:, 0], t[:, 2]
        crossings = [0.5 * (x[i] + x[i + 1]) for i in range(len(x) - 1)
                     if cp[i] < cp_sonic <= cp[i + 1] and x[i] > 0.05]
        out[name] = float(crossings[-1]) if crossings else None
    out["cp_sonic"] = cp_sonic
    return out
