"""The distance of every node to the nearest wall face, exactly (what Spalart-Allmaras's destruction
term and a y+ read).

The nearest point is on a face, not at a node: on a stretched boundary-layer mesh a node's nearest
wall node can be many times further than the wall itself. A k-d tree of the faces' centroids
(scipy's cKDTree) bounds the search: the face whose centroid is nearest gives an upper bound u of
the distance, and a face nearer than u has its centroid within u + R of the node (R the largest
distance of a face's vertex from its centroid), so only those faces are measured, each exactly
(point to segment in 2D, point to triangle in 3D).

Under mesh motion the distance is the one at rest (docs/decisions.md, "Viscous flow"): the moving
mesh's volume modes move the nodes near the wall with it, so their distances change only by the
mesh's strain.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["wall_distance", "point_segment_distance", "point_triangle_distance"]


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The distance of each point p[k] from the segment (a[k], b[k]).

    Parameters
    ----------
    p, a, b : (m, dim) float arrays
        The points and the segments' ends, row by row.

    Returns
    -------
    (m,) float array
        The distances.
    """
    ab, ap = b - a, p - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("ij,ij->i", ap, ab) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    return np.linalg.norm(ap - t[:, None] * ab, axis=1)


def point_triangle_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The distance of each point p[k] from the triangle (a[k], b[k], c[k]) in 3D.

    Where the point's projection on the triangle's plane falls inside it, the distance is the
    plane's; elsewhere the nearest point is on an edge.

    Parameters
    ----------
    p, a, b, c : (m, 3) float arrays
        The points and the triangles' vertices, row by row.

    Returns
    -------
    (m,) float array
        The distances.
    """
    ab, ac, ap = b - a, c - a, p - a
    normal = np.cross(ab, ac)
    area2 = np.einsum("ij,ij->i", normal, normal)
    with np.errstate(divide="ignore", invalid="ignore"):  # a degenerate triangle: its edges decide
        # barycentric coordinates of the projection (v on b, w on c)
        v = np.einsum("ij,ij->i", np.cross(ap, ac), normal) / area2
        w = np.einsum("ij,ij->i", np.cross(ab, ap), normal) / area2
        inside = (area2 > 0) & (v >= 0) & (w >= 0) & (v + w <= 1)
        plane = np.abs(np.einsum("ij,ij->i", ap, normal)) / np.sqrt(area2)
    edges = np.minimum(np.minimum(point_segment_distance(p, a, b), point_segment_distance(p, b, c)),
                       point_segment_distance(p, c, a))
    return np.where(inside, plane, edges)


def wall_distance(points: np.ndarray, wall_faces: np.ndarray) -> np.ndarray:
    """The distance of each point from the nearest of the wall faces.

    Parameters
    ----------
    points : (n, dim) float array
        The nodes, dim 2 or 3.
    wall_faces : (nf, dim, dim) float array
        Each wall face's vertex coordinates: segments in 2D, triangles in 3D.

    Returns
    -------
    (n,) float array
        The exact distances (0 on the wall).

    Raises
    ------
    ValueError
        If there are no wall faces, the shapes do not agree, or a coordinate is not finite.
    """
    points = np.asarray(points, float)
    faces = np.asarray(wall_faces, float)
    dim = points.shape[1] if points.ndim == 2 else 0
    if dim not in (2, 3) or faces.ndim != 3 or faces.shape[1:] != (dim, dim):
        raise ValueError(f"wall_distance: points {points.shape} and wall faces {faces.shape} do not agree "
                         "(points (n, 2 or 3), faces (nf, dim, dim))")
    if len(faces) == 0:
        raise ValueError("wall_distance: the mesh has no wall faces (a viscous case needs a wall)")
    if not (np.isfinite(points).all() and np.isfinite(faces).all()):
        raise ValueError("wall_distance: a node or wall coordinate is not finite")
    centroids = faces.mean(axis=1)
    reach = float(np.linalg.norm(faces - centroids[:, None, :], axis=2).max())
    tree = cKDTree(centroids)
    _, nearest = tree.query(points)
    bound = measure(points, faces, np.arange(len(points)), nearest)
    candidates = tree.query_ball_point(points, bound + reach * (1 + 1e-12) + 1e-300)
    counts = np.fromiter((len(c) for c in candidates), int, len(points))
    point_of_pair = np.repeat(np.arange(len(points)), counts)
    face_of_pair = np.fromiter((f for c in candidates for f in c), int, counts.sum())
    distance = measure(points, faces, point_of_pair, face_of_pair)
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    return np.minimum(np.minimum.reduceat(distance, starts), bound)


def measure(points: np.ndarray, faces: np.ndarray, point_index: np.ndarray, face_index: np.ndarray) -> np.ndarray:
    """The exact distances of points[point_index[k]] from faces[face_index[k]], in chunks.

    Parameters
    ----------
    points : (n, dim) float array
        The nodes.
    faces : (nf, dim, dim) float array
        The faces' vertices.
    point_index, face_index : (m,) int arrays
        The pairs to measure.

    Returns
    -------
    (m,) float array
        The distances.
    """
    out = np.empty(len(point_index))
    chunk = 1 << 18
    for start in range(0, len(point_index), chunk):
        k = slice(start, start + chunk)
        p, f = points[point_index[k]], faces[face_index[k]]
        if points.shape[1] == 2:
            out[k] = point_segment_distance(p, f[:, 0], f[:, 1])
        else:
            out[k] = point_triangle_distance(p, f[:, 0], f[:, 1], f[:, 2])
    return out
