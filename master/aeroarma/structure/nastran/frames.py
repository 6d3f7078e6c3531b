"""Grid output (CD) systems of a NASTRAN deck: eigenvector components turned into the basic system.

NASTRAN prints and writes a grid's displacement components along the axes of its CD system at that
grid: the fixed axes (x, y, z) of a rectangular system (CORD1R, CORD2R), the local (r, theta, z) of
a cylindrical one (CORD1C, CORD2C) and the local (r, theta, phi) of a spherical one (CORD1S,
CORD2S), theta measured from the system's z axis and phi about it from its x-z plane. pyNastran's
coordinate objects give each system's axes in the basic system (``beta()``) and a grid's
(r, theta, z) or (r, theta, phi) (``transform_node_to_local_array``); the local unit vectors at the
grid follow:

- cylindrical: e_r = cos(t) i + sin(t) j, e_t = -sin(t) i + cos(t) j, e_z = k;
- spherical: e_r = sin(t) cos(p) i + sin(t) sin(p) j + cos(t) k,
  e_t = cos(t) cos(p) i + cos(t) sin(p) j - sin(t) k, e_p = -sin(p) i + cos(p) j.

A grid on a cylindrical system's axis (or at a spherical one's origin) gets theta = phi = 0, as
``arctan2(0, 0)`` gives. Translations and rotations turn alike (small rotations are vectors).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import CaseError

__all__ = ["output_frames", "to_basic"]

RECTANGULAR = ("CORD1R", "CORD2R")
CYLINDRICAL = ("CORD1C", "CORD2C")
SPHERICAL = ("CORD1S", "CORD2S")


def output_frames(coord, positions: np.ndarray) -> np.ndarray:
    """The local output axes of a coordinate system at points of the basic system.

    Parameters
    ----------
    coord : pyNastran coordinate card
        The system (cross-referenced).
    positions : ndarray, shape (G, 3)
        Points in the basic system, in the deck's length unit.

    Returns
    -------
    ndarray, shape (G, 3, 3)
        Row k of [g] is the k-th local unit vector at point g, in the basic system.
    """
    axes = coord.beta()  # rows: the system's i, j, k in the basic system
    count = len(positions)
    if coord.type in RECTANGULAR:
        return np.broadcast_to(axes, (count, 3, 3)).copy()
    i, j, k = axes
    local = coord.transform_node_to_local_array(np.asarray(positions, float))
    theta = np.radians(local[:, 1])[:, None]
    if coord.type in CYLINDRICAL:
        radial = np.cos(theta) * i + np.sin(theta) * j
        tangential = -np.sin(theta) * i + np.cos(theta) * j
        return np.stack([radial, tangential, np.broadcast_to(k, (count, 3))], axis=1)
    if coord.type in SPHERICAL:
        phi = np.radians(local[:, 2])[:, None]
        in_plane = np.cos(phi) * i + np.sin(phi) * j
        radial = np.sin(theta) * in_plane + np.cos(theta) * k
        polar = np.cos(theta) * in_plane - np.sin(theta) * k
        azimuthal = -np.sin(phi) * i + np.cos(phi) * j
        return np.stack([radial, polar, azimuthal], axis=1)
    raise ValueError(f"coordinate system type {coord.type!r}")


def to_basic(bdf, grids: np.ndarray, positions: np.ndarray, data: np.ndarray, path: Path) -> np.ndarray:
    """Eigenvector data from each grid's CD system into the basic system.

    Parameters
    ----------
    bdf : pyNastran BDF
        The cross-referenced deck.
    grids : ndarray of int, shape (G,)
        GRID ids.
    positions : ndarray, shape (G, 3)
        Their positions in the basic system (the deck's length unit).
    data : ndarray, shape (R, G, 6)
        Translations and rotations in the grids' CD systems.
    path : Path
        The deck (for errors).

    Returns
    -------
    ndarray, shape (R, G, 6)
        The translations and rotations in the basic system.

    Raises
    ------
    CaseError
        For a CD system that is not rectangular, cylindrical or spherical (CORD3G, a missing id).
    """
    out = np.array(data, float)
    cd = np.array([bdf.nodes[int(nid)].cd for nid in grids], int)
    for system in np.unique(cd[cd != 0]):
        rows = np.flatnonzero(cd == system)
        coord = bdf.coords.get(int(system))
        if coord is None or coord.type not in RECTANGULAR + CYLINDRICAL + SPHERICAL:
            kind = "no coordinate card" if coord is None else coord.type
            raise CaseError(f"[nastran] bdf = {str(path)!r}: GRID {int(grids[rows[0]])} gives its output in CD "
                            f"{int(system)} ({kind}): only rectangular, cylindrical and spherical systems "
                            "(CORD1R/C/S, CORD2R/C/S) are turned into the basic system")
        frames = output_frames(coord, positions[rows])
        for part in (slice(0, 3), slice(3, 6)):
            out[:, rows, part] = np.einsum("rgk,gkb->rgb", out[:, rows, part], frames)
    return out
