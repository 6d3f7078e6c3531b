"""Modes carried to the aerodynamic surface: rigid motions exactly, and the piston forces they give."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from aeroarma.aero.piston import piston_matrices
from aeroarma.structure.transfer import transfer_modes
from aeroarma.geometry.airfoils import airfoil_thickness
from aeroarma.geometry.planform import Planform, surface_points
from aeroarma.structure.plate_wing.mesh import wing_mesh

PLANFORM = Planform(0.5587, 0.3682, 0.762, 45.0)
THICKNESS = airfoil_thickness("NACA 65A004")


def test_rigid_plunge_and_rotations_transfer_exactly():
    mesh = wing_mesh(PLANFORM, THICKNESS, 8, 12, 0.0)
    surface = surface_points(PLANFORM, THICKNESS, 10, 10)
    x, y = mesh.nodes[:, 0], mesh.nodes[:, 1]
    # w = plunge, roll about the x axis (w = y theta_x), pitch about the y axis (w = -x theta_y)
    w = np.column_stack([np.ones_like(x), y, -x])
    modes = transfer_modes(mesh.nodes, w, surface)
    p, n = surface["points"], surface["normal"]
    theta = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    for k in range(3):
        # the exact rigid motion of a face point r (at its height z): u = theta x r (+ the plunge)
        u = np.cross(theta[k], p) + (np.array([0.0, 0.0, 1.0]) if k == 0 else 0.0)
        assert np.abs(modes.phi[:, k] - u).max() < 1e-9, k
        assert np.abs(modes.dnormal[:, k] - np.cross(theta[k], n)).max() < 1e-9, k


def test_piston_matrices_of_a_pitching_flat_strip_match_the_typical_section():
    # a flat, thin rectangular wing in rigid pitch about mid-chord: the strip integral of piston theory
    # Q_alpha = -4 rho a V b^2 a_ea alpha - ... with a_ea = 0: the pitch stiffness term is zero and the
    # plunge force per span is -4 rho a b V alpha (typical_section.piston_matrices)
    span, chord = 2.0, 1.0
    planform = Planform(chord, chord, span)
    flat = lambda xi: np.full_like(np.asarray(xi, float), 1e-9)  # noqa: E731
    mesh = wing_mesh(planform, flat, 8, 8, 0.0)
    surface = surface_points(planform, flat, 40, 4)
    x = mesh.nodes[:, 0]
    # h positive down: w = -h; alpha nose up about mid-chord: w = -(x - c/2) alpha
    modes = transfer_modes(mesh.nodes, np.column_stack([-np.ones_like(x), -(x - chord / 2)]), surface)
    a_inf, mach = 340.0, 2.0
    E, D = piston_matrices(modes, mach, a_inf)
    V, b = mach * a_inf, chord / 2
    assert abs(E[0, 1] - (-4 * a_inf * b * V * span)) < 1e-6 * abs(E[0, 1])
    assert abs(D[0, 0] - (-4 * a_inf * b * span)) < 1e-6 * abs(D[0, 0])
    assert abs(D[1, 1] - (-4 * a_inf * b**3 / 3 * span)) < 2e-3 * abs(D[1, 1])  # midpoint quadrature


def test_modes_command_writes_its_files(tmp_path):
    case = Path(__file__).parents[1] / "models" / "agard445"
    run = subprocess.run([sys.executable, "-m", "aeroarma", "modes", str(case), "--out", str(tmp_path)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    report = json.loads((tmp_path / "modes.json").read_text())
    assert len(report["frequencies_hz"]) == 6 and report["selection"] == [1, 2, 3, 4]
    assert report["orthonormality_error"] < 1e-10 and max(report["residual"]) < 1e-8
    assert np.array(report["surface_points"]["phi"]).shape[:1] == (4,)
    for name in ("modes.vtu", "surface_modes.vtu", "modes.png"):
        assert (tmp_path / name).stat().st_size > 1000
    run = subprocess.run([sys.executable, "-m", "aeroarma", "modes", str(case.parent / "typical_section"),
                          "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert run.returncode == 2 and "needs [structure] model = 'nastran' or 'plate_wing'" in run.stderr


def test_surface_geometry_of_a_thick_wing():
    # the faces' total area against the arc length of the section (an independent integral), and
    # normals that lean forward on both faces ahead of the maximum thickness and aft behind it
    chord, span = 1.0, 2.0
    planform = Planform(chord, chord, span)
    thickness = airfoil_thickness("NACA 0012")
    surface = surface_points(planform, thickness, 200, 4)
    x = 0.5 * (1 - np.cos(np.linspace(0, np.pi, 20001)))
    z = 0.5 * thickness(x)
    arc = np.sum(np.hypot(np.diff(x), np.diff(z))) * chord
    assert abs(surface["area"].sum() / (2 * arc * span) - 1) < 2e-3
    n, p = surface["normal"], surface["points"]
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    front, back = p[:, 0] < 0.2, p[:, 0] > 0.5
    assert np.all(n[front, 0] < 0) and np.all(n[back, 0] > 0)
    assert np.all(np.sign(n[:, 2]) == np.sign(p[:, 2]))
