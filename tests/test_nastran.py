"""[structure] model = "nastran": pyNastran's public 2-mode example (models/nastran_plate_2mode)
read against independent references: the F06's printed eigenvalue table, the rigid plate's mass,
the rotations the OP2 carries, exact unit factors; and the case check's errors."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyNastran")

from aeroarma.aero.piston import piston_surface  # noqa: E402
from aeroarma.case import load_case  # noqa: E402
from aeroarma.errors import CaseError  # noqa: E402
from aeroarma.structure.base import structural_model  # noqa: E402
from aeroarma.structure.nastran.files import LBF, read_modes  # noqa: E402

CASE = Path(__file__).resolve().parents[1] / "models" / "nastran_plate_2mode"


@pytest.fixture(scope="module")
def modes():
    return read_modes(CASE / "0012_flutter.bdf", CASE / "0012_flutter.op2", "m-kg-s")


def f06_eigenvalues():
    """The REAL EIGENVALUES table printed in 0012_flutter.f06 (mode, eigenvalue, cycles, mass)."""
    text = (CASE / "0012_flutter.f06").read_text()
    block = text[text.index("R E A L   E I G E N V A L U E S"):][:2000]
    rows = re.findall(r"^\s+(\d+)\s+\d+\s+(\S+)\s+\S+\s+(\S+)\s+(\S+)\s+\S+\s*$", block, re.M)
    return np.array([[float(v) for v in row] for row in rows])


def test_frequencies_and_masses_are_the_results(modes):
    table = f06_eigenvalues()
    assert table.shape == (2, 4)
    np.testing.assert_allclose(modes.frequencies_hz, [2.667090, 10.62820], rtol=1e-6)  # the F06's CYCLES
    np.testing.assert_allclose(modes.frequencies_hz, table[:, 2], rtol=1e-6)
    np.testing.assert_allclose(modes.omega_squared, table[:, 1], rtol=1e-6)
    np.testing.assert_array_equal(modes.generalized_mass, table[:, 3])  # 1.0: EIGRL's MASS normalization
    assert modes.mode_numbers.tolist() == [1, 2] and len(modes.grids) == 117


def test_mass_normalization_matches_the_rigid_plate(modes):
    """Rigid plate (RBE2): w(x) = T3 - R5 x at every grid. NASTRAN's lumped mass puts the plate's
    1 x 10 x 0.01 x 2800 = 280 kg on the grid lines x = 0, 0.333, 0.667, 1 in proportion to half
    their adjacent intervals; phi' M phi over those lines must be the OP2's unit generalized mass."""
    t3, r5 = modes.shapes[0, :, 2], modes.shapes[0, :, 4]
    x = np.unique(modes.positions[:, 0])
    assert x.tolist() == [0.0, 0.333, 0.667, 1.0]
    weights = np.diff(x, prepend=x[0]) / 2 + np.diff(x, append=x[-1]) / 2
    w = t3[None, :] - x[:, None] * r5[None, :]
    np.testing.assert_allclose(280.0 * weights @ w**2, modes.generalized_mass, rtol=2e-3)


def test_spline_reproduces_the_rigid_motion_from_the_rotations():
    case = load_case(CASE)
    structure = structural_model("nastran").build(case)
    rng = np.random.default_rng(1)
    points = np.column_stack([rng.uniform(0, 1, 50), rng.uniform(0, 5, 50), np.zeros(50)])
    normals = np.tile([0.0, 0.0, 1.0], (50, 1))
    phi, dnormal = structure.surface_modes(points, normals)
    t3, r5 = structure.modes.shapes[0, :, 2], structure.modes.shapes[0, :, 4]
    expected = t3[None, :] - points[:, :1] * r5[None, :]   # w = T3 - x R5 (rotation about +y)
    np.testing.assert_allclose(phi[:, :, 2], expected, atol=1e-9)
    np.testing.assert_allclose(dnormal[:, :, 0], r5[None, :].repeat(50, 0), atol=1e-6)  # z turned by R5 about +y
    M, C, K = structure.matrices()  # symmetric half: half the unit generalized masses
    np.testing.assert_array_equal(np.diag(M), [0.5, 0.5])
    np.testing.assert_allclose(np.sqrt(np.diag(K) / np.diag(M)) / (2 * np.pi), [2.667090, 10.62820], rtol=1e-6)
    assert not C.any()
    assert len(piston_surface(structure, case)["area"]) == 100  # the 50 CAERO1 boxes on y >= 5, both faces


def test_declared_units_convert_exactly(modes):
    inches = read_modes(CASE / "0012_flutter.bdf", CASE / "0012_flutter.op2", "in-lbf-s")
    assert 0.0254 * LBF == pytest.approx(0.1129848290276167, rel=1e-15)  # 1 in lbf in J (0.0254 x 4.4482216152605)
    np.testing.assert_array_equal(inches.positions, modes.positions * 0.0254)
    np.testing.assert_array_equal(inches.shapes[:, :, :3], modes.shapes[:, :, :3] * 0.0254)
    np.testing.assert_array_equal(inches.shapes[:, :, 3:], modes.shapes[:, :, 3:])
    np.testing.assert_array_equal(inches.generalized_mass, modes.generalized_mass * (LBF * 0.0254))
    np.testing.assert_array_equal(inches.frequencies_hz, modes.frequencies_hz)
    slugs = read_modes(CASE / "0012_flutter.bdf", CASE / "0012_flutter.op2", "ft-slug-s")
    np.testing.assert_array_equal(slugs.positions, modes.positions * 0.3048)


def edited_case(tmp_path, old, new):
    folder = tmp_path / "case"
    shutil.copytree(CASE, folder)
    path = folder / "case.toml"
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))
    return folder


@pytest.mark.parametrize("old, new, message", [
    ('results = "0012_flutter.op2"', 'results = "absent.op2"', "absent.op2'?: no such file"),
    ('bdf = "0012_flutter.bdf"', 'bdf = "geom.inc"', "does not parse"),
    ('results = "0012_flutter.op2"', 'results = "0012_flutter.bdf"', "only OP2 and F06 results"),
    ('selection = [1, 2]', 'selection = [1, 3]', r"mode\(s\) \[3\] are not in"),
    ('spline_set = 10000', 'spline_set = 7', "has no SET1 of that id"),
    ('spline_set = 10000', 'spline_grids = [1, 2, 999]', r"grid\(s\) \[999\] are not GRIDs"),
    ('units = "m-kg-s"', 'units = "furlong"', "units = 'furlong' must be one of"),
    ('units = "m-kg-s"\n', '', r"\[nastran\] required key 'units' is missing"),
])
def test_bad_input_is_named(tmp_path, old, new, message):
    with pytest.raises(CaseError, match=message):
        load_case(edited_case(tmp_path, old, new))


def test_an_op2_without_real_eigenvectors(tmp_path):
    from pyNastran.op2.op2 import OP2
    op2 = OP2(debug=None)
    op2.read_op2(str(CASE / "0012_flutter.op2"), build_dataframe=False)
    assert op2.eigenvectors  # the real table is there: a copy without it must be refused
    folder = edited_case(tmp_path, 'selection = [1, 2]', 'selection = [1, 2]')
    from aeroarma.structure.nastran import files as nastran_files
    op2.eigenvectors = {k: v for k, v in op2.eigenvectors.items() if type(v).__name__ != "RealEigenvectorArray"}
    with pytest.raises(CaseError, match="holds no real eigenvectors"):
        nastran_files._eigenvectors(op2, folder / "0012_flutter.op2", None)


def test_modes_command_writes_the_nastran_modes(tmp_path):
    import json
    import subprocess
    import sys
    import meshio
    out = tmp_path / "modes"
    run = subprocess.run([sys.executable, "-m", "aeroarma", "modes", str(CASE), "--out", str(out)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "frequencies [Hz]: 2.667, 10.628" in run.stdout
    report = json.loads((out / "modes.json").read_text())
    np.testing.assert_allclose(report["frequencies_hz"], [2.667090, 10.62820], rtol=1e-6)
    assert report["selection"] == [1, 2] and len(report["grids"]["spline"]) == 116
    grids = meshio.read(out / "modes.vtu")
    assert len(grids.points) == 117
    np.testing.assert_allclose(grids.point_data["mode2_rotation"][-1], [0.0, 0.18553832, 0.0], rtol=1e-7)
    surface = meshio.read(out / "surface_modes.vtu")
    assert len(surface.points) == 100 and (out / "modes.png").stat().st_size > 0


def test_modal_damping_from_the_decks_sdamping(tmp_path):
    """A TABDMP1 of type G (g = 2 zeta) named by SDAMPING: zeta interpolated at 2.66709 and 10.6282 Hz."""
    folder = edited_case(tmp_path, "damping_ratio = 0.0\n", "")
    deck = folder / "0012_flutter.bdf"
    text = deck.read_text().replace("   FMETHOD = 50\n", "   FMETHOD = 50\n   SDAMPING = 7\n")
    deck.write_text(text.replace("include 'geom.inc'", "include 'geom.inc'\nTABDMP1,7,G\n,0.,0.02,20.,0.06,ENDT"))
    structure = structural_model("nastran").build(load_case(folder))
    f = np.array([2.667090, 10.62820])
    np.testing.assert_allclose(structure.damping_ratio, (0.02 + 0.04 * f / 20) / 2, rtol=1e-6)
    M, C, K = structure.matrices()
    np.testing.assert_allclose(np.diag(C), 2 * structure.damping_ratio * 2 * np.pi * f * np.diag(M), rtol=1e-6)
    assert not structural_model("nastran").build(load_case(CASE)).damping_ratio.any()  # 0.0 given
