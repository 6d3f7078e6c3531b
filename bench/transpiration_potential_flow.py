"""The transpiration wall in incompressible potential flow, an independent check of the condition
itself (no Euler discretization): a Hess-Smith panel method (constant sources per panel, one
vortex strength, the Kutta condition of equal speeds on the two trailing-edge panels) on NACA 00tt
sections with the closed trailing edge, 0.05 deg nose up about the quarter chord:

1. geometry: the free stream at the incidence;
2. transpiration: the free stream at 0, the normal velocity -v0 . (n_turned - n0) on the unmoved
   panels (the first-order condition v . n_turned = 0), forces with the turned normals;
3. the "extended" condition of a translation d (no rotation): the normal velocity -(d . grad v0) . n0
   from the surface derivatives of the steady flow, which should give no force (a translated body
   feels none) but does, because the Kutta condition at the sharp trailing edge is not linearized
   with it (the velocity gradient is singular there).

    python bench/transpiration_potential_flow.py
"""

from __future__ import annotations

import math

import numpy as np

from aeroarma.geometry.thickness import naca4_thickness

PANELS = 400
ANGLE = math.radians(0.05)
PIVOT = np.array([0.25, 0.0])


def section(thickness: float, panels: int):
    """Panel end points, clockwise from the lower trailing edge; midpoints, lengths, tangents, normals."""
    beta = np.linspace(0.0, math.pi, panels // 2 + 1)
    x = 0.5 * (1 - np.cos(beta))
    half = 0.5 * (naca4_thickness(x, thickness) - x**4 * naca4_thickness(1.0, thickness))  # as cfd_mesh closes it
    points = np.r_[np.c_[x[::-1], -half[::-1]], np.c_[x[1:], half[1:]]]
    a, b = points[:-1], points[1:]
    length = np.linalg.norm(b - a, axis=1)
    tangent = (b - a) / length[:, None]
    normal = np.c_[-tangent[:, 1], tangent[:, 0]]  # into the fluid for this (clockwise) order
    return a, 0.5 * (a + b), length, tangent, normal


def influence(a, mid, length, tangent):
    """Velocity at each midpoint from a unit source density and a unit vortex density on each panel."""
    n = len(mid)
    source, vortex = np.zeros((n, n, 2)), np.zeros((n, n, 2))
    for j in range(n):
        along, across = tangent[j], np.array([-tangent[j, 1], tangent[j, 0]])
        d = mid - a[j]
        x, y = d @ along, d @ across
        angle = np.arctan2(y, x - length[j]) - np.arctan2(y, x)
        angle[j] = math.pi
        log = np.log(np.hypot(x, y) / np.hypot(x - length[j], y))
        log[j] = 0.0
        source[:, j] = ((log / (2 * math.pi))[:, None] * along + (angle / (2 * math.pi))[:, None] * across)
        vortex[:, j] = ((angle / (2 * math.pi))[:, None] * along - (log / (2 * math.pi))[:, None] * across)
    return source, vortex


def surface_velocity(panels, free_stream, normal_velocity):
    a, mid, length, tangent, normal = panels["geometry"]
    source, vortex = panels["influence"]
    n = len(mid)
    matrix, rhs = np.zeros((n + 1, n + 1)), np.zeros(n + 1)
    matrix[:n, :n] = np.einsum("ijk,ik->ij", source, normal)
    matrix[:n, n] = np.einsum("ijk,ik->i", vortex, normal)
    rhs[:n] = normal_velocity - normal @ free_stream
    first, last = 0, n - 1  # Kutta: equal speeds leaving the trailing edge
    matrix[n, :n] = source[first] @ tangent[first] + source[last] @ tangent[last]
    matrix[n, n] = np.sum(vortex[first] @ tangent[first]) + np.sum(vortex[last] @ tangent[last])
    rhs[n] = -(free_stream @ tangent[first] + free_stream @ tangent[last])
    strength = np.linalg.solve(matrix, rhs)
    return np.einsum("ijk,j->ik", source, strength[:n]) + vortex.sum(axis=1) * strength[n] + free_stream


def lift_and_moment(velocity, normal, points, length, alpha=0.0, extra_cp=0.0):
    cp = 1.0 - np.sum(velocity**2, axis=1) + extra_cp
    force = -(cp * length)[:, None] * normal
    arm = points - PIVOT
    lift = np.sum(-force[:, 0] * math.sin(alpha) + force[:, 1] * math.cos(alpha))
    return lift, np.sum(arm[:, 1] * force[:, 0] - arm[:, 0] * force[:, 1])


def main() -> None:
    print("| section | dCL/dalpha geometry | transpiration / geometry, lift | moment (c/4) | "
          "translation by the extended condition: dCL/dalpha (should be 0) |")
    print("|---|---|---|---|---|")
    for thickness in (0.12, 0.06, 0.03):
        geometry = section(thickness, PANELS)
        a, mid, length, tangent, normal = geometry
        panels = dict(geometry=geometry, influence=influence(a, mid, length, tangent))
        at_rest = surface_velocity(panels, np.array([1.0, 0.0]), np.zeros(len(mid)))
        base = lift_and_moment(at_rest, normal, mid, length)
        incidence = surface_velocity(panels, np.array([math.cos(ANGLE), math.sin(ANGLE)]), np.zeros(len(mid)))
        geometric = np.subtract(lift_and_moment(incidence, normal, mid, length, ANGLE), base)
        rotation = np.array([[math.cos(-ANGLE), -math.sin(-ANGLE)], [math.sin(-ANGLE), math.cos(-ANGLE)]])
        turned = normal @ rotation.T  # nose up: clockwise
        transpired = surface_velocity(panels, np.array([1.0, 0.0]), -np.sum(at_rest * (turned - normal), axis=1))
        moved = (mid - PIVOT) @ rotation.T + PIVOT
        transpiration = np.subtract(lift_and_moment(transpired, turned, moved, length), base)
        # the extended condition for a translation d = (0, c/4 x angle): -(d . grad v0) . n0 from
        # the surface derivatives (dv/ds . n = -v_t t . dn/ds, dv_n/dn = -dv_t/ds), with the pressure
        # moved to the displaced point (d . grad p0); the two should cancel
        s = np.r_[0.0, np.cumsum(0.5 * (length[:-1] + length[1:]))]
        v_t = np.sum(at_rest * tangent, axis=1)
        curvature = np.sum(tangent * np.c_[np.gradient(normal[:, 0], s), np.gradient(normal[:, 1], s)], axis=1)
        d = np.array([0.0, 0.25 * ANGLE])
        d_t, d_n = tangent @ d, normal @ d
        translated = surface_velocity(panels, np.array([1.0, 0.0]),
                                      d_t * v_t * curvature + d_n * np.gradient(v_t, s))
        cp_moved = d_t * np.gradient(1 - v_t**2, s) + d_n * 2 * v_t**2 * curvature
        translation = lift_and_moment(translated, normal, mid, length, extra_cp=cp_moved)[0] - base[0]
        print(f"| NACA 00{round(thickness * 100):02d} | {geometric[0] / ANGLE:.4f} | {transpiration[0] / geometric[0]:.4f} | "
              f"{transpiration[1] / geometric[1]:.4f} | {translation / ANGLE:.2f} |")


if __name__ == "__main__":
    main()
