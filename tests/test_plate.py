"""The MITC4 plate (structure_core) against Leissa's cantilever square plate, locking, orthogonality,
and bad input."""

import re
from pathlib import Path

import numpy as np
import pytest

from aeroarma.structure.plate_wing.plate import Material, assemble, clamped_dofs, rectangular_mesh, solve_modes
from aeroarma.geometry.airfoils import airfoil_thickness
from aeroarma.geometry.planform import Planform
from aeroarma.geometry.thickness import naca4_thickness
from aeroarma.structure.plate_wing.mesh import wing_mesh

# Leissa, Vibration of Plates (NASA SP-160, 1969): C-F-F-F square plate, nu = 0.3,
# lambda = omega a^2 sqrt(rho h / D) (also Code_Aster SDLS01, after Barton 1951)
LEISSA_CFFF = np.array([3.492, 8.525, 21.43, 27.33, 31.11])


def square_plate_lambda(n: int, h_over_a: float, count: int = 5):
    E, nu, rho, a = 70e9, 0.3, 2700.0, 1.0
    h = h_over_a * a
    mesh = rectangular_mesh(a, a, n, n, h)
    K, M = assemble(mesh, Material.isotropic(E, nu, rho))
    modes = solve_modes(K, M, clamped_dofs(mesh), count)
    D = E * h**3 / (12 * (1 - nu**2))
    return 2 * np.pi * modes.frequencies_hz * a**2 * np.sqrt(rho * h / D), modes


def test_cantilever_square_plate_matches_leissa_within_one_percent():
    lam, _ = square_plate_lambda(32, 0.001)
    assert np.all(np.abs(lam / LEISSA_CFFF - 1) < 0.01), lam
    # and it has converged: a 1.5 times finer mesh changes it by less than 0.2%
    fine, _ = square_plate_lambda(48, 0.001)
    assert np.all(np.abs(fine / lam - 1) < 0.002) and np.all(np.abs(fine / LEISSA_CFFF - 1) < 0.01)


def test_no_shear_locking_as_the_plate_gets_thin():
    # Reissner-Mindlin frequencies must approach the thin-plate values, not stiffen, as h -> 0
    lams = [square_plate_lambda(16, ratio)[0] for ratio in (1e-2, 1e-3, 1e-4)]
    assert np.all(np.abs(lams[1] / lams[2] - 1) < 1e-4)  # thin limit reached, no stiffening
    assert np.all(lams[0] <= lams[2] * (1 + 1e-9))        # thicker: shear makes it softer, never stiffer
    assert np.all(np.abs(lams[2] / LEISSA_CFFF - 1) < 0.01)


def test_modes_are_mass_orthonormal_and_accurate():
    _, modes = square_plate_lambda(16, 0.01, count=8)
    assert np.abs(modes.generalized_mass - np.eye(8)).max() < 1e-10
    assert np.abs(modes.generalized_stiffness - np.diag(modes.omega_squared)).max() < 1e-8 * modes.omega_squared.max()
    assert modes.residual.max() < 1e-8


def test_modes_have_one_sign_whatever_the_run():
    """A symmetric plate has mirror pairs of equal deflection: every build gives the same shapes, and
    each mode's largest deflection (the first of a mirror pair) is positive."""
    mesh = rectangular_mesh(1.0, 2.0, 8, 12, 0.01)
    K, M = assemble(mesh, Material(7e10, 7e10, 2.7e10, 2.7e10, 2.7e10, 0.3, 2700.0))
    shapes = [solve_modes(K, M, clamped_dofs(mesh), 10).shapes for _ in range(3)]
    assert all(np.array_equal(shapes[0], other) for other in shapes[1:])
    w = shapes[0][0::3]
    largest = np.abs(w).max(axis=0)
    first = np.argmax(np.abs(w) >= (1 - 1e-6) * largest, axis=0)
    assert np.all(w[first, np.arange(10)] > 0)


def test_orthotropic_fibre_direction_matters():
    # a plate whose fibres run along the span is stiffer in bending than one with chordwise fibres
    wood = Material(3.151e9, 0.4162e9, 0.4392e9, 0.4392e9, 0.4392e9, 0.31, 381.98)
    mesh_span = rectangular_mesh(0.2, 0.6, 8, 16, 0.01)
    frequencies = {}
    for name, angle in (("span", np.pi / 2), ("chord", 0.0)):
        mesh = mesh_span.__class__(mesh_span.nodes, mesh_span.quads, mesh_span.thickness,
                                   np.full(len(mesh_span.quads), angle), mesh_span.clamped)
        K, M = assemble(mesh, wood)
        frequencies[name] = solve_modes(K, M, clamped_dofs(mesh), 1).frequencies_hz[0]
    # first bending ~ sqrt(E along the span): sqrt(3.151 / 0.4162) = 2.75
    assert 2.5 < frequencies["span"] / frequencies["chord"] < 2.9


@pytest.mark.parametrize("material, message", [
    (Material(-1.0, 1.0, 1.0, 1.0, 1.0, 0.3, 1.0), "material E1 = -1"),
    (Material(1.0, 1.0, 1.0, 1.0, 0.0, 0.3, 1.0), "material G23 = 0"),
    (Material(1.0, 1.0, 1.0, 1.0, 1.0, 1.2, 1.0), "nu12 = 1.2"),
    (Material(1.0, 1.0, 1.0, 1.0, 1.0, 0.3, 0.0), "material density = 0"),
])
def test_bad_material_is_named(material, message):
    mesh = rectangular_mesh(1, 1, 2, 2, 0.01)
    with pytest.raises(ValueError, match=message):
        assemble(mesh, material)


def test_bad_geometry_is_named():
    mesh = rectangular_mesh(1, 1, 2, 2, 0.01)
    thin = mesh.__class__(mesh.nodes, mesh.quads, np.where(np.arange(len(mesh.nodes)) % 2, -0.01, 0.01),
                          mesh.fibre_angle, mesh.clamped)
    with pytest.raises(ValueError, match="element 0: non-positive thickness"):
        assemble(thin, Material.isotropic(1.0, 0.3, 1.0))
    flipped = mesh.__class__(mesh.nodes, mesh.quads[:, ::-1], mesh.thickness, mesh.fibre_angle, mesh.clamped)
    with pytest.raises(ValueError, match="clockwise"):
        assemble(flipped, Material.isotropic(1.0, 0.3, 1.0))
    with pytest.raises(ValueError, match="tip_chord = 0.0 must be positive"):
        Planform(1.0, 0.0, 2.0)
    with pytest.raises(ValueError, match="unknown airfoil 'NACA 2412'"):
        airfoil_thickness("NACA 2412")
    with pytest.raises(ValueError, match="too coarse"):
        wing_mesh(Planform(1.0, 1.0, 2.0), airfoil_thickness("NACA 0012"), 1, 4, 0.0)


def test_unsupported_model_is_refused():
    mesh = rectangular_mesh(1, 1, 4, 4, 0.01)
    K, M = assemble(mesh, Material.isotropic(70e9, 0.3, 2700.0))
    with pytest.raises(ValueError, match="unsupported"):
        solve_modes(K, M, np.array([], dtype=int), 4)
    with pytest.raises(ValueError, match="only .* free DOFs"):
        solve_modes(K, M, clamped_dofs(mesh), 1000)


def test_naca_thickness_distributions():
    assert abs(naca4_thickness(0.3, 0.12) - 0.12) < 2e-3  # maximum thickness near 30% chord
    t = airfoil_thickness("NACA 65A004")
    x = np.linspace(0, 1, 2001)
    # 4% thick, its maximum at 40% chord; AGARD R-765 tabulates y/c = 0.01997 at 0.40, 0.01213 at 0.10
    assert abs(t(x).max() - 0.04) < 2e-4 and abs(x[np.argmax(t(x))] - 0.40) < 0.03
    assert abs(t(0.40) / 2 - 0.01997) < 5e-5 and abs(t(0.10) / 2 - 0.01213) < 5e-5


def test_agard_445_6_first_four_frequencies_within_four_percent():
    # fibres along the mid-chord line, G13 = G23 = G12 (docs/structure_verification.md: the choices
    # tried and the sources of the measured values)
    planform = Planform(0.5587, 0.3682, 0.762, 45.0)
    mid_chord = np.arctan2(planform.semispan, planform.point(0.5, 1.0)[0] - planform.point(0.5, 0.0)[0])
    mesh = wing_mesh(planform, airfoil_thickness("NACA 65A004"), 32, 64, mid_chord)
    K, M = assemble(mesh, Material(3.151e9, 0.4162e9, 0.4392e9, 0.4392e9, 0.4392e9, 0.31, 381.98))
    modes = solve_modes(K, M, clamped_dofs(mesh), 4)
    measured = np.array([9.60, 38.10, 50.70, 98.50])
    assert np.all(np.abs(modes.frequencies_hz / measured - 1) < 0.04), modes.frequencies_hz
    assert modes.residual.max() < 1e-8 and np.abs(modes.generalized_mass - np.eye(4)).max() < 1e-10


def test_the_wing_s_total_mass_is_the_integral_of_density_times_thickness():
    """WingModes.total_mass (u^T M u, u a unit translation in w) against rho int c(y)^2 dy int t/c dxi
    (a tapered planform: int c^2 dy = s (c_r^2 + c_r c_t + c_t^2) / 3), the thickness integral by
    quadrature of the airfoil's function."""
    from scipy.integrate import quad
    from aeroarma.case import load_case
    from aeroarma.structure.base import structural_model
    case = load_case(Path(__file__).parents[1] / "models" / "agard445")
    wing = structural_model("plate_wing").build(case)
    thickness = airfoil_thickness("NACA 65A004")
    chord_squared = 0.762 * (0.5587**2 + 0.5587 * 0.3682 + 0.3682**2) / 3
    exact = 381.98 * chord_squared * quad(thickness, 0.0, 1.0, limit=200)[0]
    assert wing.total_mass == pytest.approx(exact, rel=2e-3)  # the bilinear thickness of 32 x 64 elements
    assert 1.70 < wing.total_mass < 1.73  # 8% below the test article's 1.866 kg (docs/validation_agard445.md)


def test_a_lumped_mass_lowers_the_frequencies():
    mesh = rectangular_mesh(0.3, 1.0, 4, 12, 0.01)
    material = Material.isotropic(70e9, 0.3, 2700.0)
    tip = int(np.argmax(mesh.nodes[:, 1] + 1e-3 * mesh.nodes[:, 0]))
    plate_mass = 2700.0 * 0.3 * 1.0 * 0.01
    bare = solve_modes(*assemble(mesh, material), clamped_dofs(mesh), 1).frequencies_hz[0]
    loaded = solve_modes(*assemble(mesh, material, {tip: plate_mass}), clamped_dofs(mesh), 1).frequencies_hz[0]
    # a tip mass equal to the plate's: Rayleigh estimate of the first bending, ratio about 0.5
    assert 0.4 < loaded / bare < 0.6


@pytest.mark.parametrize("edit, message", [
    (("tip_chord = 0.3682", "tip_chord = 0.0"), "[wing] tip_chord = 0.0 must be finite and > 0"),
    (('airfoil = "NACA 65A004"', 'airfoil = "NACA 2412"'), "[wing] airfoil = 'NACA 2412': unknown airfoil"),
    (("chordwise_elements = 32", "chordwise_elements = 1"), "[wing] chordwise_elements = 1 must be >= 2 (too coarse"),
    (("E1 = 3.151e9", "E1 = -3.151e9"), "[material] E1 = -3151000000.0 must be finite and > 0"),
    (("selection = [1, 2, 3, 4]", "selection = [1, 2, 9, 4]"), "asks for mode 9 but count = 6"),
    (('airfoil = "NACA 65A004"', 'airfoil = "NACA 65A000"'), "has zero thickness"),
    (("selection = [1, 2, 3, 4]", "selection = [1, 1, 3, 4]"), "must be distinct positive mode numbers"),
    (("semispan = 0.762", "semispan = inf"), "[wing] semispan = inf must be finite and > 0"),
    (("[wing]\n", "[wing]\nlumped_masses = [[30.0, 50.0, 1.0]]\n"), "lumped_masses[0] at x = 30, y = 50 m is off"),
    (("[wing]\n", "[wing]\nlumped_masses = [[nan, 0.3, 1.0]]\n"), "must be a list of finite [x, y, mass]"),
])
def test_bad_wing_case_is_named(tmp_path, edit, message):
    from pathlib import Path

    from aeroarma.case import CaseError, load_case
    text = (Path(__file__).parents[1] / "models" / "agard445" / "case.toml").read_text()
    assert edit[0] in text
    (tmp_path / "case.toml").write_text(text.replace(*edit))
    with pytest.raises(CaseError, match=re.escape(message)):
        load_case(tmp_path)


def test_frequencies_do_not_change_when_mesh_and_fibres_rotate_together():
    # off-axis orthotropy (Q16, Q26 != 0) and G13 != G23 on a thick plate: rotating the whole model,
    # geometry and fibre angle together, is a change of coordinates and must leave the frequencies
    material = Material(3.151e9, 0.4162e9, 0.4392e9, 0.30e9, 0.05e9, 0.31, 381.98)
    base = rectangular_mesh(0.3, 0.8, 6, 12, 0.04)
    fibre = np.radians(30.0)
    frequencies = []
    for turn in (0.0, np.radians(37.0)):
        c, s = np.cos(turn), np.sin(turn)
        nodes = base.nodes @ np.array([[c, s], [-s, c]])
        mesh = base.__class__(nodes, base.quads, base.thickness, np.full(len(base.quads), fibre + turn), base.clamped)
        frequencies.append(solve_modes(*assemble(mesh, material), clamped_dofs(mesh), 6).frequencies_hz)
    assert np.abs(frequencies[1] / frequencies[0] - 1).max() < 1e-9
    # and the transverse shear moduli are used: swapping G13 and G23 changes the thick plate
    swapped = Material(3.151e9, 0.4162e9, 0.4392e9, 0.05e9, 0.30e9, 0.31, 381.98)
    mesh = base.__class__(base.nodes, base.quads, base.thickness, np.full(len(base.quads), fibre), base.clamped)
    other = solve_modes(*assemble(mesh, swapped), clamped_dofs(mesh), 6).frequencies_hz
    assert np.abs(other / frequencies[0] - 1).max() > 1e-3


def test_a_disconnected_element_is_a_mechanism():
    mesh = rectangular_mesh(1, 1, 4, 4, 0.01)
    # one extra element whose nodes belong to nothing else and are not clamped
    extra = np.array([[2.0, 0.5], [2.2, 0.5], [2.2, 0.7], [2.0, 0.7]])
    n = len(mesh.nodes)
    floating = mesh.__class__(np.vstack([mesh.nodes, extra]), np.vstack([mesh.quads, [n, n + 1, n + 2, n + 3]]),
                              np.concatenate([mesh.thickness, np.full(4, 0.01)]),
                              np.concatenate([mesh.fibre_angle, [0.0]]), np.concatenate([mesh.clamped, [False] * 4]))
    K, M = assemble(floating, Material.isotropic(70e9, 0.3, 2700.0))
    with pytest.raises(ValueError, match="singular"):
        solve_modes(K, M, clamped_dofs(floating), 4)
