"""cfd.c_grid: the C-grid about an airfoil, of quadrilaterals or triangles, closes (every edge used
once is a listed boundary face), its cells share one orientation and are convex, its first interval
off the wall is the one asked for, the trailing edge is an ordinary node of the grid (no fan: nothing nearer to it than the
wall spacing), the far field is where it was asked, and a case's `grid = "c_grid"` builds it."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from aeroarma.cfd.c_grid import airfoil_c_grid
from aeroarma.case import load_steady_case
from aeroarma.errors import CaseError
from aeroarma.cfd.steady import build_mesh
from aeroarma.geometry.thickness import naca4_thickness

MODELS = Path(__file__).resolve().parents[1] / "models"


def naca0012(x):
    return naca4_thickness(x, 0.12)


def polygon_area(mesh, tag, centre):
    """The area inside a boundary of the given tag, its nodes taken in angle about `centre`."""
    nodes = mesh.points[np.unique(mesh.faces[mesh.face_tags == tag])] - centre
    x, y = nodes[np.argsort(np.arctan2(nodes[:, 1], nodes[:, 0]))].T
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


@pytest.fixture(scope="module", params=["quadrilaterals", "triangles"])
def grid(request):
    return airfoil_c_grid(naca0012, surface_points=65, wake_nodes=41, normal_nodes=49, wall_spacing=4e-6,
                          farfield_chords=100.0, cells=request.param)


def test_the_grid_closes_and_is_oriented(grid):
    p, e = grid.points, grid.elements
    assert e.shape[1] == (4 if grid.quadrilateral else 3)
    corners = [p[np.roll(e, -k, axis=1)[:, :3]] for k in range(e.shape[1])]
    turn = np.array([np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 1]) for c in corners])
    assert np.all(turn > 0)  # as built: the grid refuses a folded or (quadrilateral) non-convex cell
    x, y = p[e, 0], p[e, 1]
    area = 0.5 * (np.sum(x * np.roll(y, -1, axis=1), axis=1) - np.sum(y * np.roll(x, -1, axis=1), axis=1))
    # the cells tile the domain without overlap: their areas sum to the far field's polygon less the
    # section's (both star-shaped, about the trailing edge and mid-chord)
    assert area.sum() == pytest.approx(polygon_area(grid, 1, (1.0, 0.0)) - polygon_area(grid, 0, (0.5, 0.0)),
                                       rel=1e-12)
    sides = np.stack([e, np.roll(e, -1, axis=1)], axis=-1).reshape(-1, 2)
    edges = Counter(map(tuple, np.sort(sides, axis=1)))
    assert max(edges.values()) == 2
    once = {edge for edge, count in edges.items() if count == 1}
    assert once == {tuple(sorted(face)) for face in grid.faces}
    # nodes: (2 surface - 1 + 2 (wake - 1)) lines of normal_nodes, the cut's two sides one row
    assert len(p) == (2 * 65 - 1 + 2 * 40) * 49 - 41
    assert np.count_nonzero(grid.face_tags == 0) == 2 * 64


def test_first_interval_and_trailing_edge(grid):
    p = grid.points
    wall = np.unique(grid.faces[grid.face_tags == 0])
    neighbours = {}
    for t in grid.elements:
        for a in t:
            neighbours.setdefault(a, set()).update(t)
    off_wall = [min(np.linalg.norm(p[b] - p[a]) for b in neighbours[a] if b not in wall) for a in wall]
    assert np.allclose(off_wall, 4e-6, rtol=1e-5, atol=0.0)  # the bend moves it by 4e-6 / 0.5 of itself
    te = np.argmin(np.linalg.norm(p - [1.0, 0.0], axis=1))
    assert np.linalg.norm(p[te] - [1.0, 0.0]) == 0.0
    nearest = min(np.linalg.norm(p[b] - p[te]) for b in neighbours[te] if b != te)
    assert nearest == pytest.approx(4e-6, rel=1e-6)  # gmsh's fan put nodes at the first layer's height all round it
    radius = np.linalg.norm(p[np.unique(grid.faces[grid.face_tags == 1])] - [1.0, 0.0], axis=1)
    assert radius.min() == pytest.approx(100.0, rel=1e-9)


def test_a_case_builds_it(tmp_path):
    (tmp_path / "case.toml").write_text(
        '[geometry]\nkind = "airfoil"\ngrid = "c_grid"\nsurface_points = 33\nwake_nodes = 21\n'
        'normal_nodes = 25\nwall_spacing = 1e-5\nfarfield_chords = 20.0\n[flow]\nmach = 0.5\n')
    mesh = build_mesh(load_steady_case(tmp_path)["geometry"])
    assert len(mesh.points) == (2 * 33 - 1 + 2 * 20) * 25 - 21


def test_bad_counts_are_refused_by_name():
    with pytest.raises(ValueError, match="normal_nodes = 2"):
        airfoil_c_grid(naca0012, normal_nodes=2)
    with pytest.raises(ValueError, match="cells = 'hexahedra'"):
        airfoil_c_grid(naca0012, cells="hexahedra")


def test_a_flutter_case_refuses_quadrilaterals_before_any_cfd(tmp_path):
    """cfd.fmu builds the dual of simplices: the case says so when it is read."""
    from aeroarma.case import load_case
    text = (MODELS / "typical_section_cfd" / "case.toml").read_text()
    (tmp_path / "case.toml").write_text(text.replace("[geometry]", '[geometry]\ngrid = "c_grid"\nwall_spacing = 1e-4', 1))
    with pytest.raises(CaseError, match="cells = 'quadrilaterals' is for steady flow"):
        load_case(tmp_path)
    (tmp_path / "case.toml").write_text(text.replace("[geometry]", '[geometry]\ngrid = "c_grid"\nwall_spacing = 1e-4\n'
                                                     'cells = "triangles"', 1))
    assert load_case(tmp_path)["geometry"]["cells"] == "triangles"
