"""The wall's viscous traction of a viscous flow: the skin friction per wall node.

The velocity gradient at a wall node is the measure-weighted mean of the gradients of the linear
interpolant in the elements around it (each element's exact for a linear field). Next to a no-slip
wall this is first order in the wall spacing in general, and second order along a wall without a
pressure gradient (there d2u/dn2 = 0 at the wall).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .solver import EulerSolver

__all__ = ["SUTHERLAND_KELVIN", "WallFriction", "element_gradients", "wall_friction", "sutherland", "first_cell_y_plus",
           "first_cell_heights", "estimated_y_plus", "y_plus_statistics"]

SUTHERLAND_KELVIN = 110.4  # Sutherland's temperature of air (White, Viscous Fluid Flow, Table 1-2), as cfd_core


def element_gradients(points: np.ndarray, elements: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The gradient of the linear interpolant of nodal values in every simplex, and its measure.

    Parameters
    ----------
    points : (n, dim) array
    elements : (ne, dim + 1) int array
    values : (n, m) array
        m fields per node.

    Returns
    -------
    gradient : (ne, m, dim) array
    measure : (ne,) array
        Each simplex's area (2D) or volume (3D), positive.
    """
    dim = points.shape[1]
    edges = points[elements[:, 1:]] - points[elements[:, :1]]          # (ne, dim, dim): rows x_k - x_0
    jumps = values[elements[:, 1:]] - values[elements[:, :1]]          # (ne, dim, m)
    gradient = np.linalg.solve(edges, jumps).transpose(0, 2, 1)         # edges g = jumps, per field
    measure = np.abs(np.linalg.det(edges)) / (2.0 if dim == 2 else 6.0)
    return gradient, measure


def sutherland(temperature: np.ndarray, config) -> np.ndarray:
    """The viscosity in the solver's units (mu_inf = M / Re) at temperatures T / T_inf, Sutherland's law.

    Parameters
    ----------
    temperature : array
        T / T_inf.
    config : SolverConfig
        The free stream (mach, reynolds, temperature [K]).
    """
    s = SUTHERLAND_KELVIN / config.temperature
    return config.mach / config.reynolds * temperature**1.5 * (1.0 + s) / (temperature + s)


@dataclass
class WallFriction:
    """The skin friction at the wall nodes.

    Parameters
    ----------
    node : (nw,) int array
        The wall nodes (ascending).
    traction : (nw, dim) array
        The viscous force per unit area the fluid puts on the wall, in the solver's units.
    cf : (nw, dim) array
        traction over the free stream's dynamic pressure 0.5 M^2.
    """

    node: np.ndarray
    traction: np.ndarray
    cf: np.ndarray

    def __repr__(self) -> str:
        return f"WallFriction({len(self.node)} wall nodes, |cf| up to {np.abs(self.cf).max():.4g})"


def wall_friction(solver: EulerSolver) -> WallFriction:
    """The viscous traction -tau n on the wall at each wall node of a viscous flow.

    tau = mu (grad u + grad u^T - 2/3 div u I), mu Sutherland's at the node's temperature, n the
    wall's unit normal out of the fluid (the node's boundary normal, summed over its wall entries).

    Parameters
    ----------
    solver : EulerSolver
        A flow of a viscous model (config.model not "euler").

    Returns
    -------
    WallFriction

    Raises
    ------
    ValueError
        If the solver's model is "euler" (no viscosity).
    """
    config, mesh = solver.config, solver.mesh
    if config.model == "euler":
        raise ValueError("wall_friction: the flow is inviscid (model 'euler'); friction needs a viscous model")
    dim = mesh.dim
    w = solver.primitive()
    elements = mesh.simplices()
    gradient, measure = element_gradients(mesh.points, elements, w[:, 1:1 + dim])  # (ne, dim, dim): du_a/dx_b
    wall = solver.wall_entries()
    node = np.unique(solver.boundary.node[wall])
    normal = np.zeros((len(mesh.points), dim))
    np.add.at(normal, solver.boundary.node[wall], solver.boundary.normal[wall])
    normal = normal[node] / np.linalg.norm(normal[node], axis=1, keepdims=True)
    # the measure-weighted mean gradient over each wall node's elements
    slot = -np.ones(len(mesh.points), dtype=int)
    slot[node] = np.arange(len(node))
    summed, weight = np.zeros((len(node), dim, dim)), np.zeros(len(node))
    for corner in range(dim + 1):
        at = slot[elements[:, corner]]
        on = at >= 0
        np.add.at(summed, at[on], gradient[on] * measure[on, None, None])
        np.add.at(weight, at[on], measure[on])
    grad_u = summed / weight[:, None, None]
    mu = sutherland(config.gamma * w[node, -1] / w[node, 0], config)
    divergence = np.trace(grad_u, axis1=1, axis2=2)
    tau = mu[:, None, None] * (grad_u + grad_u.transpose(0, 2, 1) - 2.0 / 3.0 * divergence[:, None, None] * np.eye(dim))
    traction = -np.einsum("kab,kb->ka", tau, normal)
    return WallFriction(node, traction, traction / (0.5 * config.mach**2))


def first_cell_y_plus(solver: EulerSolver, friction: WallFriction) -> np.ndarray:
    """y+ of the first nodes off the wall: per wall node, the distance to the wall of the nearest
    node of its elements that is not on the wall, in wall units u_tau / nu_w.

    Parameters
    ----------
    solver : EulerSolver
        A viscous flow (its wall distance: solver.wall_distance, or computed here).
    friction : WallFriction
        Its wall_friction.

    Returns
    -------
    (nw,) array, in friction.node's order
    """
    w = solver.primitive()[friction.node]
    rho, temperature = w[:, 0], solver.config.gamma * w[:, -1] / w[:, 0]
    u_tau = np.sqrt(np.linalg.norm(friction.traction, axis=1) / rho)
    return first_cell_heights(solver, friction.node) * u_tau * rho / sutherland(temperature, solver.config)


def first_cell_heights(solver: EulerSolver, wall_nodes: np.ndarray) -> np.ndarray:
    """Per wall node, the distance to the wall of the nearest node of its elements that is not on
    the wall: the first cell's height.

    Parameters
    ----------
    solver : EulerSolver
        The flow (its wall distance: solver.wall_distance, or computed here).
    wall_nodes : (nw,) int array
        The wall's nodes.

    Returns
    -------
    (nw,) array, inf for a wall node whose elements are all on the wall
    """
    from .wall_distance import wall_distance
    mesh = solver.mesh
    distance = solver.wall_distance
    if distance is None:
        walls = [mesh.tags[name] for name, kind in mesh.kinds.items() if kind == "wall"]
        distance = wall_distance(mesh.points, mesh.points[mesh.faces[np.isin(mesh.face_tags, walls)]])
    on_wall = np.zeros(len(mesh.points), bool)
    on_wall[wall_nodes] = True
    elements = mesh.elements  # a quadrilateral's four nodes (a repeated one counts once: the same min)
    off = np.where(on_wall[elements], np.inf, distance[elements])
    nearest = np.full(len(mesh.points), np.inf)
    for corner in range(elements.shape[1]):
        np.minimum.at(nearest, elements[:, corner], off.min(axis=1))
    return nearest[wall_nodes]


def estimated_y_plus(solver: EulerSolver, length: float) -> float:
    """The first cell's y+ the mesh will have, estimated before any CFD runs: the largest first-cell
    height over the wall in the wall units of a turbulent flat plate of the case's Reynolds number
    on `length` (White's cf = 0.026 Re^(-1/7), Viscous Fluid Flow, 3rd ed., eq. 6-78).

    Parameters
    ----------
    solver : EulerSolver
        A viscous flow's solver (made, not run).
    length : float
        The body's reference length, in mesh units.

    Returns
    -------
    float
    """
    config = solver.config
    wall = np.unique(solver.boundary.node[solver.wall_entries()])
    reynolds = config.reynolds * length
    u_tau_over_u = np.sqrt(0.5 * 0.026 * reynolds ** (-1.0 / 7.0))
    heights = first_cell_heights(solver, wall)
    return float(np.max(heights[np.isfinite(heights)]) * config.reynolds * u_tau_over_u)


def y_plus_statistics(y_plus: np.ndarray) -> dict:
    """steady.json's y+ summary: the largest, the mean, the median and the share of wall nodes above 1.

    Parameters
    ----------
    y_plus : array
        Per wall node (first_cell_y_plus).
    """
    finite = y_plus[np.isfinite(y_plus)]
    return {"max": float(finite.max()), "mean": float(finite.mean()), "median": float(np.median(finite)),
            "fraction_above_1": float(np.mean(finite > 1.0))}
