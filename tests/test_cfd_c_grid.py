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


@pytest.mark.slow
def test_euler_on_flat_layers_needs_the_quadrilaterals():
    """The NACA 0012 at M 0.15, alpha 10 in Euler flow with a first interval of 1e-4 chords: on the
    grid's quadrilaterals the lift is that of the near-isotropic grid (first interval 2e-3); cut into
    triangles, the diagonals' dual faces lie along the wall and the lift falls to 0.44 of it (the
    converged numbers, 2026-12-25: 1.1946 and 1.191 against 0.52; docs/decisions.md, "Viscous flow")."""
    from aeroarma.cfd.solver import CflRamp, EulerSolver, SolverConfig, run
    from aeroarma.cfd.steady import wall_forces
    lift = {}
    for cells, spacing in (("quadrilaterals", 2e-3), ("quadrilaterals", 1e-4), ("triangles", 1e-4)):
        mesh = airfoil_c_grid(naca0012, wall_spacing=spacing, farfield_chords=50.0, cells=cells)
        solver = EulerSolver(mesh, SolverConfig(mach=0.15, alpha_deg=10.0, limiter="venkatakrishnan_wang",
                                              krylov_dimension=200))
        history = run(solver, 600, CflRamp(5.0, 100.0, 1.1), orders=8.0)
        lift[cells, spacing] = wall_forces(solver).CL
        if cells == "quadrilaterals":
            assert history.stopped == "converged"
    assert lift["quadrilaterals", 2e-3] == pytest.approx(1.19, abs=0.01)
    assert lift["quadrilaterals", 1e-4] == pytest.approx(lift["quadrilaterals", 2e-3], rel=0.01)
    assert lift["triangles", 1e-4] < 0.8 * lift["quadrilaterals", 1e-4]


@pytest.mark.parametrize("geometry, message", [
    ('kind = "flat_plate"\ngrid = "c_grid"', "grid = 'c_grid' is for a 2D section"),
    ('kind = "airfoil"\ngrid = "c_grid"\nwall_spacing = 0.02', "wall_spacing = 0.02 must be below 0.01"),
    ('kind = "airfoil"\ngrid = "c_grid"\nfarfield_chords = 1.5', "farfield_chords = 1.5 must be >= 2"),
    ('kind = "airfoil"\ngrid = "c_grid"\ncells = "hexahedra"', "cells"),
])
def test_a_case_s_c_grid_is_checked_before_meshing(tmp_path, geometry, message):
    (tmp_path / "case.toml").write_text(f"[geometry]\n{geometry}\n[flow]\nmach = 0.5\n")
    with pytest.raises(CaseError, match=message):
        load_steady_case(tmp_path)


def test_the_solver_takes_the_quadrilaterals():
    """cfd_core builds the quadrilaterals' dual (its cells fill the domain), and the wall's friction
    comes from the cells cut into triangles: in a linear shear u = a y (exact in every triangle) the
    traction at each wall node is -mu a (n_y, n_x), of one magnitude all round the wall."""
    from aeroarma.cfd.friction import wall_friction
    from aeroarma.cfd.solver import EulerSolver, SolverConfig
    mesh = airfoil_c_grid(naca0012, surface_points=33, wake_nodes=21, normal_nodes=25, wall_spacing=1e-3,
                          farfield_chords=20.0)
    assert mesh.quadrilateral and len(mesh.simplices()) == 2 * len(mesh.elements)
    solver = EulerSolver(mesh, SolverConfig(mach=0.3, model="navier_stokes", reynolds=1e5))
    assert solver.volume.sum() == pytest.approx(polygon_area(mesh, 1, (1.0, 0.0)) - polygon_area(mesh, 0, (0.5, 0.0)),
                                                rel=1e-12)
    state = solver.state.copy()
    rho, pressure = state[:, 0], 1.0 / 1.4
    u = 0.2 * mesh.points[:, 1]
    state[:, 1], state[:, 2], state[:, 3] = rho * u, 0.0, pressure / 0.4 + 0.5 * rho * u**2
    solver.state = state
    friction = wall_friction(solver)
    wall = solver.wall_entries()
    normal = np.zeros((len(mesh.points), 2))
    np.add.at(normal, solver.boundary.node[wall], solver.boundary.normal[wall])
    n = normal[friction.node] / np.linalg.norm(normal[friction.node], axis=1, keepdims=True)
    m = -n[:, ::-1]
    mu_a = np.sum(friction.traction * m) / np.sum(m * m)
    assert mu_a > 0 and np.abs(friction.traction - mu_a * m).max() < 1e-9 * mu_a
