"""Rigid motions of a section in its plane: plunge and a nose-up pitch about a spanwise axis, as
displacements phi and normal changes dnormal at surface points (docs/design.md, transpiration wall).

Points and normals are (P, 3), x aft, y spanwise, z up; a 2D CFD mesh's (x, y) are passed as (x, 0, y).
"""

from __future__ import annotations

import numpy as np

__all__ = ["pitch_shape", "plunge_and_pitch"]


def pitch_shape(points, normals, pivot, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A nose-up rotation theta about the y axis through `pivot` (x, z): u = theta x r and the
    normal's turn theta x n, per unit theta.

    Parameters
    ----------
    points, normals : (P, 3) arrays; normals of unit length.
    pivot : (x, z) of the axis, in the points' units.
    scale : the length of one unit of the points in the units phi is wanted in (the metres of one
        mesh length); the arm is scaled after the pivot is subtracted.

    Returns
    -------
    phi, dnormal : (P, 3) arrays.
    """
    points, normals = np.asarray(points, float), np.asarray(normals, float)
    dx, dz = points[:, 0] - pivot[0], points[:, 2] - pivot[1]
    zero = np.zeros(len(points))
    return np.c_[dz * scale, zero, -(dx * scale)], np.c_[normals[:, 2], zero, -normals[:, 0]]


def plunge_and_pitch(points, normals, pivot, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Plunge h (down, per unit h) and pitch alpha (nose up about `pivot`, per radian) at surface
    points: phi and dnormal of shape (P, 2, 3).

    Parameters
    ----------
    points, normals, pivot, scale
        As pitch_shape's.
    """
    points = np.asarray(points, float)
    phi, dnormal = np.zeros((len(points), 2, 3)), np.zeros((len(points), 2, 3))
    phi[:, 0, 2] = -1.0
    phi[:, 1], dnormal[:, 1] = pitch_shape(points, normals, pivot, scale)
    return phi, dnormal
