"""Mode shapes of a stick (beam) model carried to aerodynamic surface points: a beam spline with
rigid chordwise arms, in the manner of NASTRAN's SPLINE2.

The spline grids, ordered along their principal axis, make a polyline (the elastic axis). A surface
point p is attached to its nearest point a on the polyline (clamped to the ends: beyond the tip or
the root the end section carries it), at parameter s along a segment of length L and direction t:

    translation at a   u(s) = h00 u0 + h10 L (r0 x t) + h01 u1 + h11 L (r1 x t)   (cubic Hermite:
                        the slopes du/ds = r x t of a beam without shear deformation)
    rotation at a      r(s) = (1 - s) r0 + s r1
    displacement       phi(p) = u(s) + r(s) x (p - a)       (the section is rigid)
    normal change      dn = r(s) x n0

A rigid motion (u = c + w x x, r = w) is carried exactly: the Hermite cubic reproduces the linear u
along the axis and the arm adds w x (p - a). The grids' translations and rotations are the modes'
T1-T3 and R1-R3 in the aerodynamic frame (basic axes).
"""

from __future__ import annotations

import numpy as np

from .transfer import SurfaceModes

__all__ = ["beam_spline_modes", "axis_order"]


def axis_order(positions: np.ndarray) -> np.ndarray:
    """The grids' order along their principal axis (the stick's direction).

    Parameters
    ----------
    positions : ndarray, shape (G, 3)
        The spline grids [m].

    Returns
    -------
    ndarray of int, shape (G,)
        Indices into `positions`, from one end of the stick to the other.
    """
    centred = positions - positions.mean(axis=0)
    direction = np.linalg.svd(centred, full_matrices=False)[2][0]
    return np.argsort(centred @ direction, kind="stable")


def beam_spline_modes(positions: np.ndarray, shapes: np.ndarray, surface: dict) -> SurfaceModes:
    """Carry the stick's modes to the surface points of `surface` (the module's formulas).

    Parameters
    ----------
    positions : ndarray, shape (G, 3)
        The spline grids in the aerodynamic frame [m], G >= 2 and distinct.
    shapes : ndarray, shape (G, n, 6)
        Their translations [m] and rotations [rad] per unit of each mode's coordinate.
    surface : dict
        ``points`` (P, 3), ``normal`` (P, 3) and ``area`` (P,) of the surface.

    Returns
    -------
    SurfaceModes

    Raises
    ------
    ValueError
        For fewer than two grids or two grids at one position.
    """
    positions = np.asarray(positions, float)
    if len(positions) < 2:
        raise ValueError(f"a beam spline needs at least 2 grids ({len(positions)} given)")
    order = axis_order(positions)
    x, shape = positions[order], np.asarray(shapes, float)[order]
    segment = np.diff(x, axis=0)                                   # (S, 3)
    length = np.linalg.norm(segment, axis=1)
    if np.any(length <= 1e-12 * max(1.0, np.abs(x).max())):
        raise ValueError("two spline grids at one position: a beam spline needs distinct ones")
    tangent = segment / length[:, None]
    points = np.asarray(surface["points"], float)
    # the nearest point of each segment, then the nearest segment
    s = np.clip(np.einsum("psk,sk->ps", points[:, None, :] - x[None, :-1], tangent) / length, 0.0, 1.0)
    foot = x[None, :-1] + s[..., None] * segment[None]
    k = np.argmin(np.linalg.norm(points[:, None, :] - foot, axis=2), axis=1)
    p_index = np.arange(len(points))
    s, foot, t, L = s[p_index, k], foot[p_index, k], tangent[k], length[k]
    u0, u1 = shape[k, :, :3], shape[k + 1, :, :3]                  # (P, n, 3)
    r0, r1 = shape[k, :, 3:], shape[k + 1, :, 3:]
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    slope = lambda r: np.cross(r, t[:, None, :])                   # noqa: E731  du/ds = r x t
    u = (h00[:, None, None] * u0 + (h10 * L)[:, None, None] * slope(r0)
         + h01[:, None, None] * u1 + (h11 * L)[:, None, None] * slope(r1))
    r = (1 - s)[:, None, None] * r0 + s[:, None, None] * r1
    arm = (points - foot)[:, None, :]
    phi = u + np.cross(r, arm)
    normal = np.asarray(surface["normal"], float)
    dnormal = np.cross(r, normal[:, None, :])
    return SurfaceModes(points, normal, np.asarray(surface["area"], float), phi, dnormal)
