"""The structured plate mesh of a wing planform: quadrilaterals clustered at both edges of the
chord, the airfoil's thickness at each node, clamped at the root."""

from __future__ import annotations

import numpy as np

from ...geometry.planform import Planform, chordwise_stations
from .plate import PlateMesh

__all__ = ["wing_mesh"]


def wing_mesh(planform: Planform, thickness, chordwise: int, spanwise: int, fibre_angle_rad) -> PlateMesh:
    """The structured plate mesh: `chordwise` x `spanwise` quadrilaterals, clamped at the root.

    Parameters
    ----------
    planform : Planform
        The wing's planform.
    thickness : callable
        x/c -> t/c of the airfoil.
    chordwise, spanwise : int
        The elements along the chord and the span (at least 2 each).
    fibre_angle_rad : float or callable
        One angle for every element, or a function of the element centre (x, y) returning it.
    """
    if chordwise < 2 or spanwise < 2:
        raise ValueError(f"mesh of {chordwise} x {spanwise} elements is too coarse: at least 2 x 2")
    xi = chordwise_stations(chordwise)
    eta = np.linspace(0.0, 1.0, spanwise + 1)
    XI, ETA = np.meshgrid(xi, eta, indexing="ij")
    x, y = planform.point(XI, ETA)
    nodes = np.column_stack([x.ravel(), y.ravel()])
    h = (thickness(XI) * planform.chord(y)).ravel()
    index = np.arange(XI.size).reshape(XI.shape)
    # counter-clockwise in (x, y): chordwise then spanwise
    quads = np.column_stack([index[:-1, :-1].ravel(), index[1:, :-1].ravel(), index[1:, 1:].ravel(),
                             index[:-1, 1:].ravel()])
    centres = nodes[quads].mean(axis=1)
    angles = (fibre_angle_rad(centres[:, 0], centres[:, 1]) if callable(fibre_angle_rad)
              else np.full(len(quads), float(fibre_angle_rad)))
    return PlateMesh(nodes, quads, h, np.asarray(angles, float), nodes[:, 1] == 0.0)
