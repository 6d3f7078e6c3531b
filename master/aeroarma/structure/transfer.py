"""Mode shapes carried from the structural plate to aerodynamic surface points.

The transverse displacement w of each mode is interpolated over the planform by a thin-plate spline
(scipy's RBFInterpolator, kernel "thin_plate_spline" with its linear polynomial), which reproduces
any affine w exactly, so the rigid plunge and the two rigid rotations transfer exactly. At a surface
point (x, y, z) of a face at height z above the mid-plane, with w and its slopes w_x, w_y there:

    displacement   u = (-z w_x, -z w_y, w)        (the section turns with the mid-surface normal)
    rotation       theta = (w_y, -w_x, 0)
    normal change  dn = theta x n0                 (docs/design.md, transpiration wall)

The slopes are central differences of the spline (step 1e-6 of the planform size), exact for affine w
to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import RBFInterpolator

__all__ = ["NEIGHBORS", "SurfaceModes", "transfer_modes"]

NEIGHBORS = 50  # structural nodes in each local thin-plate spline


@dataclass(frozen=True)
class SurfaceModes:
    """Per surface point p and mode k: displacement phi[p, k] and normal change dnormal[p, k] (3-vectors).

    Parameters
    ----------
    points : ndarray, shape (P, 3)
        The surface points [m] (x aft, y spanwise, z up).
    normal : ndarray, shape (P, 3)
        Their outward unit normals (into the fluid).
    area : ndarray, shape (P,)
        The surface area each point stands for [m^2] (quadrature weights).
    phi : ndarray, shape (P, modes, 3)
        The displacement of each point per unit of each mode's coordinate.
    dnormal : ndarray, shape (P, modes, 3)
        The change of each normal per unit of each mode's coordinate.
    """

    points: np.ndarray
    normal: np.ndarray
    area: np.ndarray
    phi: np.ndarray
    dnormal: np.ndarray

    def __repr__(self) -> str:
        return f"SurfaceModes({len(self.points)} points, {self.phi.shape[1]} modes)"


def transfer_modes(nodes_xy: np.ndarray, w: np.ndarray, surface: dict, step: float | None = None) -> SurfaceModes:
    """Carry the plate deflections w to the surface points of `surface` (the module's formulas).

    Parameters
    ----------
    nodes_xy : array_like, shape (nodes, 2)
        The structural nodes' planform positions x, y [m].
    w : array_like, shape (nodes, modes) or (nodes,)
        Each mode's transverse deflection (along z) at the nodes; 1-D for one mode.
    surface : dict
        The surface points: ``points`` (P, 3) [m], ``normal`` (P, 3) outward unit normals and
        ``area`` (P,) [m^2], as from geometry.planform.surface_points.
    step : float, optional
        The central-difference step of the slopes [m]; by default (None or 0) 1e-6 of the nodes'
        largest extent in x or y.

    Returns
    -------
    SurfaceModes
        The surface's points, normals and areas with phi and dnormal of every mode.

    Raises
    ------
    ValueError
        If `w` does not have one row per node.
    """
    nodes_xy, w = np.asarray(nodes_xy, float), np.asarray(w, float)
    if w.ndim == 1:
        w = w[:, None]
    if w.shape[0] != len(nodes_xy):
        raise ValueError(f"w has {w.shape[0]} rows but there are {len(nodes_xy)} structural nodes")
    points, normal = np.asarray(surface["points"], float), np.asarray(surface["normal"], float)
    # a local spline on the nearest nodes keeps the cost linear in the mesh size (a global one is
    # O(N^3)); its linear part still reproduces affine w, so rigid motions stay exact
    spline = RBFInterpolator(nodes_xy, w, kernel="thin_plate_spline", degree=1,
                             neighbors=min(NEIGHBORS, len(nodes_xy)))
    xy = points[:, :2]
    step = step or 1e-6 * np.ptp(nodes_xy, axis=0).max()
    dx, dy = np.array([step, 0.0]), np.array([0.0, step])
    value = spline(xy)
    wx = (spline(xy + dx) - spline(xy - dx)) / (2 * step)
    wy = (spline(xy + dy) - spline(xy - dy)) / (2 * step)
    z = points[:, 2:3]
    phi = np.stack([-z * wx, -z * wy, value], axis=-1)                 # (P, modes, 3)
    theta = np.stack([wy, -wx, np.zeros_like(wx)], axis=-1)
    dnormal = np.cross(theta, normal[:, None, :])
    return SurfaceModes(points, normal, np.asarray(surface["area"], float), phi, dnormal)
