"""cfd/wall_distance.py: the k-d tree search gives the brute force's distances exactly (2D segments
around a circle, 3D triangles of a sphere), a node's distance is to the face and not its nearest
node, and the analytic distances to a flat plate."""

from __future__ import annotations

import numpy as np
import pytest

from aeroarma.cfd.wall_distance import point_segment_distance, point_triangle_distance, wall_distance


def brute_force(points, faces):
    """Every point against every face."""
    n, nf = len(points), len(faces)
    p = np.repeat(points, nf, axis=0)
    f = np.tile(faces, (n, 1, 1))
    d = point_segment_distance(p, f[:, 0], f[:, 1]) if points.shape[1] == 2 else \
        point_triangle_distance(p, f[:, 0], f[:, 1], f[:, 2])
    return d.reshape(n, nf).min(axis=1)


def circle(segments=160):
    angle = np.linspace(0, 2 * np.pi, segments + 1)
    vertices = np.column_stack([np.cos(angle), 0.3 * np.sin(angle)])  # an ellipse: curvature varies
    return np.stack([vertices[:-1], vertices[1:]], axis=1)


def sphere(n=12):
    """A triangulated unit sphere (latitude-longitude, with its poles)."""
    theta, phi = np.linspace(0, np.pi, n + 1), np.linspace(0, 2 * np.pi, 2 * n + 1)
    x = lambda t, f: np.array([np.sin(t) * np.cos(f), np.sin(t) * np.sin(f), np.cos(t)])  # noqa: E731
    triangles = []
    for i in range(n):
        for j in range(2 * n):
            a, b = x(theta[i], phi[j]), x(theta[i + 1], phi[j])
            c, d = x(theta[i + 1], phi[j + 1]), x(theta[i], phi[j + 1])
            if i > 0:
                triangles.append([a, b, d])
            if i < n - 1:
                triangles.append([b, c, d])
    return np.array(triangles)


def test_the_search_is_the_brute_force_in_2d_and_3d():
    rng = np.random.default_rng(3)
    points = rng.uniform(-3, 3, (2000, 2))
    assert np.array_equal(wall_distance(points, circle()), brute_force(points, circle()))
    points = rng.uniform(-2.5, 2.5, (600, 3))
    faces = sphere()
    assert np.array_equal(wall_distance(points, faces), brute_force(points, faces))


def test_the_distance_is_to_the_face_not_its_nearest_node():
    # a boundary-layer node above a long face: its nearest wall node is 100 away, the wall 1e-3
    faces = np.array([[[-100.0, 0.0], [100.0, 0.0]], [[100.0, 0.0], [100.0, 5.0]]])
    assert wall_distance(np.array([[0.0, 1e-3]]), faces)[0] == pytest.approx(1e-3, rel=1e-14)


def test_distances_to_a_flat_plate_are_analytic():
    plate = np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]]], float)
    points = np.array([[0.3, 0.6, 0.25], [0.5, 0.5, -2.0], [2.0, 0.5, 0.0], [2.0, 3.0, 1.0], [0.0, 0.0, 0.0]])
    expected = [0.25, 2.0, 1.0, np.sqrt(1 + 4 + 1), 0.0]
    np.testing.assert_allclose(wall_distance(points, plate), expected, rtol=1e-14, atol=1e-15)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="no wall faces"):
        wall_distance(np.zeros((3, 2)), np.zeros((0, 2, 2)))
    with pytest.raises(ValueError, match="do not agree"):
        wall_distance(np.zeros((3, 3)), circle())
    with pytest.raises(ValueError, match="not finite"):
        wall_distance(np.array([[np.nan, 0.0]]), circle())
