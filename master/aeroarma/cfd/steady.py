"""Steady Euler solutions: meshes of a [geometry], forces, the steady iterations, surface Cp.

A steady case (case.load_steady_case: a [geometry] section, keys in docs/cases.md) names the
geometry, its mesh sizes, the free stream, the numerics and the iteration controls.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from functools import singledispatch

import numpy as np

from . import mesh as cfd_mesh
from ..geometry.bodies import HalfWing, UnitChordSection, WedgeChannel
from ..geometry.kinds import geometry_kind
from .solver import CflRamp, Mesh, SolverConfig, EulerSolver, pressure_coefficient, run, sonic_pressure_coefficient

__all__ = ["build_mesh", "mesh_body", "Forces", "wall_forces",
           "pitch_by_transpiration", "solver_config", "iterate_to_convergence", "reference_geometry",
           "surface_table", "shock_positions"]

log = logging.getLogger(__name__)

def build_mesh(geometry: dict) -> Mesh:
    """The mesh (gmsh, renumbered) of a [geometry] section: its kind's body meshed by its type."""
    return mesh_body(geometry_kind(geometry["kind"]).body(geometry), geometry)


@singledispatch
def mesh_body(body, geometry: dict) -> Mesh:
    """The mesh of `body` (a geometry.bodies body) with the sizes of its [geometry] section; a new
    body type registers its mesher (``@mesh_body.register``)."""
    raise TypeError(f"no CFD mesh for a body of type {type(body).__name__} ({body!r})")


@mesh_body.register
def _(body: WedgeChannel, geometry: dict) -> Mesh:
    return cfd_mesh.wedge(body.angle_deg, geometry["wall_size"])


@mesh_body.register
def _(body: UnitChordSection, geometry: dict) -> Mesh:
    return cfd_mesh.airfoil(body.section, geometry["surface_points"], geometry["wall_size"],
                            geometry["leading_edge_size"], geometry["trailing_edge_size"],
                            geometry["farfield_chords"], geometry["farfield_size"], geometry["growth"])


@mesh_body.register
def _(body: HalfWing, geometry: dict) -> Mesh:
    return cfd_mesh.half_wing(body.planform, body.section, geometry["surface_points"], geometry["wall_size"],
                              geometry["leading_edge_size"], geometry["farfield_chords"], geometry["farfield_size"],
                              geometry["growth"])


@dataclass
class Forces:
    """Pressure-force coefficients: 2D per unit span on the unit chord; 3D (half wing) on the half
    wing's planform area and its root chord. Lift is normal to the stream in the x-y (2D) or x-z (3D)
    plane, CM about the reference point, positive nose up."""

    CL: float
    CD: float
    CM: float

    def __repr__(self) -> str:
        return f"Forces(CL={self.CL:.5f}, CD={self.CD:.6f}, CM={self.CM:.5f})"


def wall_forces(solver: EulerSolver, reference=(0.25, 0.0, 0.0), area: float = 1.0, chord: float = 1.0) -> Forces:
    """Integrated gauge pressure over the wall nodes' dual faces (on the body: the fluid's outward normal)."""
    config, mesh, b = solver.config, solver.mesh, solver.boundary
    dim = mesh.dim
    p = solver.primitive()[:, -1]
    wall = solver.wall_entries()
    force = (p[b.node[wall], None] - 1.0 / config.gamma) * solver.wall_normals[wall]
    total = force.sum(axis=0)
    alpha, q = math.radians(config.alpha_deg), 0.5 * config.mach**2 * area
    up = dim - 1  # y in 2D, z in 3D
    arm = solver.wall_points[wall] - np.asarray(reference[:dim])
    # the nose-up moment: about -z in 2D (x-y plane), about +y in 3D (x-z plane)
    moment = np.sum(arm[:, up] * force[:, 0] - arm[:, 0] * force[:, up])
    return Forces((-total[0] * math.sin(alpha) + total[up] * math.cos(alpha)) / q,
                  (total[0] * math.cos(alpha) + total[up] * math.sin(alpha)) / q, moment / (q * chord))


def pitch_by_transpiration(solver: EulerSolver, angle_deg: float, pivot=(0.25, 0.0), nonlinear: bool = False) -> None:
    """Pitch the walls nose up by angle_deg about the pivot without moving the mesh (2D): the wall
    normals turned by the rotation, exactly (nonlinear: the rotated normal) or to first order
    (n + theta x n, whose length grows as sqrt(1 + theta^2)); no wall velocity (a steady pitch)."""
    if solver.mesh.dim != 2:
        raise ValueError("pitch_by_transpiration is for 2D sections")
    theta = -math.radians(angle_deg)  # nose up is clockwise in the x-y plane (x aft, y up)
    n = solver.boundary.normal
    rotation = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    turned = n @ rotation.T if nonlinear else n + theta * np.c_[-n[:, 1], n[:, 0]]
    # the forces act on the pitched body: its points rotated about the pivot
    points = (solver.mesh.points[solver.boundary.node] - np.asarray(pivot)) @ rotation.T + np.asarray(pivot)
    solver.set_wall_motion(turned, np.zeros_like(n), points)


def solver_config(numerics: dict, mach: float, alpha_deg: float, gamma: float = 1.4) -> SolverConfig:
    """The solver's configuration from a case's [numerics] and its free stream."""
    return SolverConfig(flux=numerics["flux"], gradient=numerics["gradient"], order=numerics["order"],
                        entropy_fix=numerics["entropy_fix"], venkatakrishnan_k=numerics["venkatakrishnan_k"],
                        gamma=gamma, mach=mach, alpha_deg=alpha_deg, sweeps=numerics["sweeps"],
                        sweep_blocks=numerics["sweep_blocks"], inner_solver=numerics["inner_solver"],
                        krylov_dimension=numerics["krylov_dimension"], krylov_forcing=numerics["krylov_forcing"],
                        krylov_preconditioner=numerics["krylov_preconditioner"],
                        krylov_lag=numerics["krylov_lag"])


def iterate_to_convergence(solver: EulerSolver, iterations: dict, floor: float = 1e-14, progress=None):
    """The steady iterations of a case's [iterations] (CFL ramp, orders, limiter freezing)."""
    ramp = CflRamp(iterations["cfl_start"], iterations["cfl_end"], iterations["cfl_growth"])
    return run(solver, iterations["max_iterations"], ramp, iterations["orders"], floor=floor, progress=progress,
               freeze_orders=iterations["freeze_limiter_orders"] or None)


def reference_geometry(geometry: dict) -> dict:
    """Reference point, area and chord of the force coefficients of a [geometry] (its kind's)."""
    return geometry_kind(geometry["kind"]).reference(geometry)


def surface_table(solver: EulerSolver, values: np.ndarray | None = None) -> np.ndarray:
    """Per wall node: its coordinates, Cp (or the nodal `values`, one or more columns), upper (1) or
    lower (0), ordered by x on each side."""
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
    behind the suction peak, on each side: the shock positions of a transonic section."""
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
