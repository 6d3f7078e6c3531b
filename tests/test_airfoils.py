"""Airfoil coordinate files (geometry/coordinate_files.py): NACA 65A004 against its tabulated ordinates, Selig and
Lednicer of the same section in either ordering, the resampling against the 4-digit formula, the
meshes of a file section (2D and half wing), and each malformed file refused by line and value."""

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from aeroarma.case import CaseError, load_case
from aeroarma.geometry.coordinate_files import CLOSURE_LENGTH, SectionFileError, cosine_stations, read_section
from aeroarma.cfd.steady import build_mesh
from aeroarma.case import load_steady_case
from aeroarma.geometry.thickness import naca4_thickness

ROOT = Path(__file__).resolve().parents[1]
NACA65A004 = ROOT / "models" / "sections" / "naca65a004.dat"

# NACA 65A010 basic thickness form, x/c and y/c in percent chord (Abbott & von Doenhoff, Theory of
# Wing Sections, Appendix I); NACA 65A004 is 0.4 times these ordinates.
STATIONS_PERCENT = [0, 0.5, 0.75, 1.25, 2.5, 5.0, 7.5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80,
                    85, 90, 95, 100]
NACA65A010_PERCENT = [0, 0.765, 0.928, 1.183, 1.623, 2.182, 2.650, 3.040, 3.658, 4.127, 4.483, 4.742, 4.912, 4.995,
                      4.983, 4.863, 4.632, 4.304, 3.899, 3.432, 2.912, 2.352, 1.771, 1.188, 0.604, 0.021]
STATIONS = np.array(STATIONS_PERCENT) / 100
NACA65A004_HALF = 0.4 * np.array(NACA65A010_PERCENT) / 100
PRINTED = 0.5e-6  # half the last printed digit of the ordinates (0.4 x 0.001% = 4e-6 steps, printed to 1e-6)


def write_selig(path: Path, upper, lower, name="section", reverse=False) -> Path:
    """A Selig file: upper TE -> LE, then lower LE -> TE (without the shared LE); reverse: the other way."""
    upper, lower = np.asarray(upper), np.asarray(lower)
    loop = np.vstack([upper[::-1], lower[1:]])
    rows = loop[::-1] if reverse else loop
    path.write_text(name + "\n" + "".join(f"{x!r} {y!r}\n" for x, y in rows))
    return path


def write_lednicer(path: Path, upper, lower, name="section", lower_first=False, te_to_le=False) -> Path:
    """A Lednicer file: counts, the upper block LE -> TE, a blank line, the lower block LE -> TE."""
    blocks = [np.asarray(lower), np.asarray(upper)] if lower_first else [np.asarray(upper), np.asarray(lower)]
    if te_to_le:
        blocks = [b[::-1] for b in blocks]
    text = f"{name}\n{len(blocks[0])}.  {len(blocks[1])}.\n\n"
    text += "".join(f"{x!r} {y!r}\n" for x, y in blocks[0]) + "\n" + "".join(f"{x!r} {y!r}\n" for x, y in blocks[1])
    path.write_text(text)
    return path


def naca_2412(count: int):
    """Upper and lower surfaces (LE -> TE) of the cambered NACA 2412 (Abbott & von Doenhoff's 4-digit
    construction: thickness normal to the mean line), at cosine stations; open trailing edge."""
    x = cosine_stations(count)
    m, p = 0.02, 0.4
    camber = np.where(x < p, m / p**2 * (2 * p * x - x**2), m / (1 - p)**2 * (1 - 2 * p + 2 * p * x - x**2))
    slope = np.where(x < p, 2 * m / p**2 * (p - x), 2 * m / (1 - p)**2 * (p - x))
    half, theta = 0.5 * naca4_thickness(x, 0.12), np.arctan(slope)
    upper = np.c_[x - half * np.sin(theta), camber + half * np.cos(theta)]
    lower = np.c_[x + half * np.sin(theta), camber - half * np.cos(theta)]
    return upper, lower


def steady_case(folder: Path, airfoil: str, kind: str = "airfoil", **geometry) -> Path:
    """A steady case.toml in `folder` with [geometry] airfoil = `airfoil`."""
    folder.mkdir(parents=True, exist_ok=True)
    keys = dict(kind=kind, airfoil=airfoil, **geometry)
    text = "[geometry]\n" + "".join(f"{k} = {v!r}\n".replace("'", '"') for k, v in keys.items())
    (folder / "case.toml").write_text(text + "[flow]\nmach = 2.0\n")
    return folder


# ---------------------------------------------------------------- NACA 65A004 against its tabulation

def test_naca65a004_reproduces_its_tabulated_ordinates():
    """At the 26 tabulated stations the read section is the tabulation (0.4 x 65A010) to its printed
    precision on both surfaces; the closure changes only the last 5%: every station ahead of the
    trailing edge keeps its ordinate, the trailing edge is closed."""
    section = read_section(NACA65A004)
    assert section.format == "selig"
    assert section.trailing_edge_gap == pytest.approx(2 * 0.4 * 0.021 / 100, abs=1e-12)  # 0.000168 c
    for side, sign in (("upper", 1.0), ("lower", -1.0)):
        read = section.surface(STATIONS, side)
        assert np.abs(read - sign * NACA65A004_HALF).max() < PRINTED
        closed = section.closed_surface(STATIONS, side)
        assert np.abs(closed[:-1] - sign * NACA65A004_HALF[:-1]).max() < PRINTED  # x <= 0.95 = 1 - CLOSURE_LENGTH
        assert closed[-1] == 0.0
    assert CLOSURE_LENGTH == 0.05  # the tabulation's last interval: the stations 0.95 and 1.0


def test_naca65a004_between_the_stations_is_4_percent_thick_and_symmetric():
    """The closed outline at 161 cosine stations (the mesh's) is symmetric to round-off, 4.00% thick
    (the spline's maximum between 40% and 45% chord), and within the tabulation's bounds."""
    points = read_section(NACA65A004).closed_points(161)
    upper, lower = points[:161][::-1], points[161:]  # upper LE -> TE; lower without its LE and TE
    assert np.abs(upper[1:-1, 1] + lower[:, 1]).max() < 1e-15
    thickness = 2 * upper[:, 1].max()
    assert thickness == pytest.approx(0.04, abs=2e-5)  # measured 0.0400180 (tabulated maximum 0.039960 at 0.40)
    assert 0.40 < upper[np.argmax(upper[:, 1]), 0] < 0.45


def test_a_mesh_of_naca65a004_is_4_percent_thick_and_symmetric(tmp_path):
    """A 2D mesh of the file section (a few thousand nodes): the wall nodes span 4% of the chord in y,
    from x = 0 to 1, and every wall node has its mirror image."""
    shutil.copy(NACA65A004, tmp_path / "naca65a004.dat")
    case = load_steady_case(steady_case(tmp_path / "case", "file:../naca65a004.dat", surface_points=121,
                                        wall_size=0.01, leading_edge_size=0.004, trailing_edge_size=0.004,
                                        farfield_chords=4.0, farfield_size=0.4, growth=1.15))
    assert case["geometry"]["airfoil"] == "file:" + str((tmp_path / "naca65a004.dat").resolve())
    mesh = build_mesh(case["geometry"])
    assert 2000 < len(mesh.points) < 6000
    wall = mesh.points[np.unique(mesh.faces[mesh.face_tags == mesh.tags["wall"]])]
    assert wall[:, 0].min() == pytest.approx(0.0, abs=1e-12) and wall[:, 0].max() == pytest.approx(1.0, abs=1e-12)
    assert wall[:, 1].max() - wall[:, 1].min() == pytest.approx(0.04, abs=1e-4)
    mirror_distance, _ = cKDTree(wall).query(wall * [1.0, -1.0])
    assert mirror_distance.max() < 1e-6


def test_the_euler_lift_of_naca65a004_at_mach_2_is_ackerets(tmp_path):
    """The file section through the steady solver (the mesh above, M 2, alpha 1 deg): converged 8
    orders, the lift within 1% of Ackeret's 4 alpha / sqrt(M^2 - 1) (measured +0.16%, CL 0.040373;
    the table by name, linearly interpolated with a wedge nose, gives -0.31%)."""
    from aeroarma.cfd.steady import steady_summary
    shutil.copy(NACA65A004, tmp_path / "naca65a004.dat")
    folder = steady_case(tmp_path / "case", "file:../naca65a004.dat", surface_points=121, wall_size=0.01,
                         leading_edge_size=0.004, trailing_edge_size=0.004, farfield_chords=4.0, farfield_size=0.4,
                         growth=1.15)
    text = (folder / "case.toml").read_text().replace("mach = 2.0\n", "mach = 2.0\nalpha_deg = 1.0\n")
    (folder / "case.toml").write_text(text + "[iterations]\nmax_iterations = 1500\ncfl_end = 200.0\n"
                                             "cfl_growth = 1.15\n")
    _, result = steady_summary(load_steady_case(folder))
    assert result["stopped"] == "converged" and result["residual_drop"] >= 8
    assert result["CL"] == pytest.approx(4 / math.sqrt(3.0) * math.radians(1.0), rel=0.01)


def test_a_half_wing_of_naca65a004_is_4_percent_thick(tmp_path):
    """The half wing of a file section (capped trailing edge): the wall spans 4% of the local chord in z."""
    shutil.copy(NACA65A004, tmp_path / "naca65a004.dat")
    case = load_steady_case(steady_case(tmp_path, "file:naca65a004.dat", kind="half_wing", root_chord=1.0,
                                        tip_chord=1.0, semispan=1.0, surface_points=25, wall_size=0.08,
                                        leading_edge_size=0.04, farfield_chords=1.5, farfield_size=0.6, growth=1.3))
    mesh = build_mesh(case["geometry"])
    wall = mesh.points[np.unique(mesh.faces[mesh.face_tags == mesh.tags["wall"]])]
    assert wall[:, 0].min() == pytest.approx(0.0, abs=1e-9) and wall[:, 0].max() == pytest.approx(1.0, abs=1e-9)
    assert wall[:, 2].max() - wall[:, 2].min() == pytest.approx(0.04, abs=2e-4)


# ---------------------------------------------------------------- formats and orderings

@pytest.mark.parametrize("variant", ["selig reversed", "lednicer", "lednicer lower first", "lednicer TE to LE"])
def test_selig_and_lednicer_of_a_cambered_section_give_the_same_surface(tmp_path, variant):
    """NACA 2412 (cambered: a swapped surface would show) as Selig and as Lednicer, either ordering:
    the same closed outline to 1e-12, upper surface up."""
    upper, lower = naca_2412(41)
    reference = read_section(write_selig(tmp_path / "selig.dat", upper, lower)).closed_points(101)
    path = tmp_path / "variant.dat"
    if variant == "selig reversed":
        write_selig(path, upper, lower, reverse=True)
    else:
        write_lednicer(path, upper, lower, lower_first="lower" in variant, te_to_le="TE to LE" in variant)
    section = read_section(path)
    assert section.format == variant.split()[0]
    assert np.abs(section.closed_points(101) - reference).max() < 1e-12
    mid = np.array([0.4])
    assert section.surface(mid, "upper")[0] > 0.07 and section.surface(mid, "lower")[0] < -0.03


def test_the_resampled_surface_follows_the_formula_between_the_file_points(tmp_path):
    """NACA 0012 written at 41 and at 81 cosine stations, read and resampled at 641: exactly the file's
    ordinates at its own stations; between them within 5e-5 chord of the formula with 41 points
    (measured 4.65e-5, at x = 0.0002, the file's first interval) and 10 times closer with 81
    (4.65e-6); aft of 5% chord within 1e-6 (measured 6.5e-7 and 5.9e-8)."""
    fine = cosine_stations(641)
    errors = []
    for count in (41, 81):
        x = cosine_stations(count)
        half = 0.5 * naca4_thickness(x, 0.12)
        section = read_section(write_selig(tmp_path / f"naca0012_{count}.dat", np.c_[x, half], np.c_[x, -half]))
        assert np.abs(section.surface(x, "upper") - half).max() < 1e-15
        error = np.abs(section.surface(fine, "upper") - 0.5 * naca4_thickness(fine, 0.12))
        assert error[fine > 0.05].max() < 1e-6
        errors.append(error.max())
    assert errors[0] < 5e-5 and errors[0] / errors[1] > 8


def test_a_rotated_and_scaled_file_is_normalized(tmp_path):
    """The section given at 5 degrees and chord 250 (mm), shifted: normalized back to the unit chord."""
    x = cosine_stations(41)
    half = 0.5 * naca4_thickness(x, 0.12)
    angle = math.radians(5.0)
    turn = np.array([[math.cos(angle), math.sin(angle)], [-math.sin(angle), math.cos(angle)]])
    moved = [250.0 * p @ turn.T + [10.0, -3.0] for p in (np.c_[x, half], np.c_[x, -half])]
    section = read_section(write_selig(tmp_path / "turned.dat", *moved))
    assert np.abs(section.surface(x, "upper") - half).max() < 1e-12


# ---------------------------------------------------------------- malformed files

def table_lines() -> list[str]:
    """The Selig lines of NACA 65A004 (name first)."""
    return NACA65A004.read_text().splitlines()


def lednicer_lines() -> list[str]:
    upper = np.c_[STATIONS, NACA65A004_HALF]
    lines = ["NACA 65A004", "26.  26.", ""] + [f"{x:.6f} {y:.6f}" for x, y in upper] + [""]
    return lines + [f"{x:.6f} {-y:.6f}" for x, y in upper]


def edited(lines, line, text):
    """The lines with (1-based) line `line` replaced."""
    return lines[:line - 1] + [text] + lines[line:]


def upper_crossing_the_lower():
    lines = table_lines()  # line 12: x = 0.5 on the upper surface
    return edited(lines, 12, "0.500000 -0.030000")


MALFORMED = {
    "too few points": (lambda: table_lines()[:1] + table_lines()[24:31],
                       r"7 points \(lines 2-8\): a section needs at least 9"),
    "non-numeric row": (lambda: edited(table_lines(), 5, "0.850000 O.007084"),
                        r"line 5: '0\.850000 O\.007084' is not a coordinate row"),
    "three numbers": (lambda: edited(table_lines(), 5, "0.85 0.007084 1"), r"line 5: '0\.85 0\.007084 1' is not a"),
    "non-finite": (lambda: edited(table_lines(), 7, "0.750000 nan"), r"line 7: '0\.750000 nan' is not finite"),
    "lednicer count": (lambda: lednicer_lines()[:-1],
                       r"line 2: the counts 26 and 26 announce 52 coordinate rows, the file has 51 \(lines 4-55\)"),
    "lednicer too few": (lambda: ["NACA 65A004", "3. 3.", "0 0", "0.5 0.02", "1 0", "0 0", "0.5 -0.02", "1 0"],
                         r"line 2: '3\. 3\.': a surface needs at least 5 points"),
    "repeated point": (lambda: edited(table_lines(), 9, table_lines()[7]),
                       r"line 9: the point \(0\.7, 0\.013728\) repeats line 8's"),
    "self-crossing": (upper_crossing_the_lower, r"the outline crosses itself: the segment of lines 11-12 "
                                                r"\(0\.55, 0\.018528\)-\(0\.5, -0\.03\) meets that of lines"),
    "non-monotone": (lambda: edited(table_lines(), 16, "0.360000  0.018968"),  # 0.30 moved aft of 0.35
                     r"line 15: x = 0\.35 after x = 0\.36 on line 16: the upper surface must run monotonically"),
    "name only": (lambda: ["NACA 65A004"], r"1 non-blank line\(s\)"),
    "no name line": (lambda: table_lines()[1:], r"line 1: '1\.000000  0\.000084' is a coordinate row: the file "
                                                r"must start with the section's name"),
    "starts at the leading edge": (lambda: table_lines()[:1] + table_lines()[26:] + table_lines()[1:27],
                                   r"line 2: the outline starts and ends at x = 0\.0, ahead of the point farthest "
                                   r"from it \(x = 1\): the rows must start and end at the trailing edge"),
}


@pytest.mark.parametrize("name", sorted(MALFORMED))
def test_a_malformed_file_is_refused_by_line_and_value(tmp_path, name):
    """Each defect: a CaseError from the case check naming the case, the key, the file, the line, the value."""
    lines, message = MALFORMED[name]
    (tmp_path / "bad.dat").write_text("\n".join(lines()) + "\n")
    with pytest.raises(CaseError, match=message) as error:
        load_steady_case(steady_case(tmp_path, "file:bad.dat"))
    text = str(error.value)
    assert text.startswith(f"{tmp_path / 'case.toml'}: [geometry] airfoil = 'file:bad.dat': {tmp_path / 'bad.dat'}")
    assert isinstance(error.value.__cause__ or error.value, CaseError)


def test_the_reader_refuses_what_it_cannot_open(tmp_path):
    with pytest.raises(SectionFileError, match=r"nope\.dat: the airfoil coordinate file does not exist"):
        read_section(tmp_path / "nope.dat")
    with pytest.raises(SectionFileError, match="is a folder"):
        read_section(tmp_path)
    (tmp_path / "latin1.dat").write_bytes(b"caf\xe9\n0 0\n")
    with pytest.raises(SectionFileError, match=r"not UTF-8 text \(byte 3\)"):
        read_section(tmp_path / "latin1.dat")


def test_an_unknown_name_points_to_the_file_form(tmp_path):
    with pytest.raises(CaseError, match=r"unknown airfoil 'NACA 2412': .*, or a coordinate file \"file:PATH\""):
        load_steady_case(steady_case(tmp_path, "NACA 2412"))


def test_aeroarma_check_exits_2_on_a_missing_file(tmp_path):
    """The command line: one line naming the case, the key and the missing file; exit code 2."""
    steady_case(tmp_path, "file:sections/missing.dat")
    run = subprocess.run([sys.executable, "-m", "aeroarma", "check", str(tmp_path)], capture_output=True, text=True,
                         env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert run.returncode == 2
    assert f"[geometry] airfoil = 'file:sections/missing.dat': {tmp_path / 'sections' / 'missing.dat'}: the airfoil " \
           "coordinate file does not exist" in run.stderr + run.stdout


def test_a_typical_section_takes_a_file(tmp_path):
    """cfd.fmu's typical section: the file is read at the check and its path resolved."""
    shutil.copy(NACA65A004, tmp_path / "naca65a004.dat")
    text = (ROOT / "models" / "typical_section_cfd" / "case.toml").read_text()
    assert 'airfoil = "NACA 0012"' in text
    (tmp_path / "case.toml").write_text(text.replace('airfoil = "NACA 0012"', 'airfoil = "file:naca65a004.dat"'))
    case = load_case(tmp_path)
    assert case["geometry"]["airfoil"] == "file:" + str((tmp_path / "naca65a004.dat").resolve())
    (tmp_path / "case.toml").write_text(text.replace('airfoil = "NACA 0012"', 'airfoil = "file:bad.dat"'))
    with pytest.raises(CaseError, match="bad.dat: the airfoil coordinate file does not exist"):
        load_case(tmp_path)


def test_a_plate_wing_takes_a_file_for_its_plate_and_its_half_wing(tmp_path):
    """AGARD 445.6 with [wing] airfoil the 65A004 file: its modes within 0.1% of the name's (the table
    interpolated linearly; measured +0.035% to +0.083%, the file's round nose a little thicker than
    the name's wedge between 0 and 0.5% chord); a CFD half wing must name the [wing]'s file."""
    from aeroarma.structure.plate_wing import build_wing_modes
    shutil.copy(NACA65A004, tmp_path / "naca65a004.dat")
    agard = (ROOT / "models" / "agard445" / "case.toml").read_text()
    frequencies = {}
    for airfoil in ("NACA 65A004", "file:naca65a004.dat"):
        (tmp_path / "case.toml").write_text(agard.replace('airfoil = "NACA 65A004"', f'airfoil = "{airfoil}"'))
        frequencies[airfoil] = build_wing_modes(load_case(tmp_path)).modes.frequencies_hz
    change = frequencies["file:naca65a004.dat"] / frequencies["NACA 65A004"] - 1
    assert np.all((0 < change) & (change < 1e-3)), change
    wing = (ROOT / "models" / "cantilever_wing_cfd" / "case.toml").read_text()
    assert wing.count('airfoil = "NACA 0012"') == 2
    (tmp_path / "case.toml").write_text(wing.replace('airfoil = "NACA 0012"', 'airfoil = "file:naca65a004.dat"'))
    case = load_case(tmp_path)
    assert case["geometry"]["airfoil"] == case["wing"]["airfoil"] == "file:" + str(tmp_path / "naca65a004.dat")
    geometry = wing.index("[geometry]")
    wing = wing[:geometry] + wing[geometry:].replace('airfoil = "NACA 0012"', 'airfoil = "file:naca65a004.dat"', 1)
    (tmp_path / "case.toml").write_text(wing)
    with pytest.raises(CaseError, match=r"\[geometry\] airfoil = 'file:.*naca65a004\.dat' but \[wing\] airfoil = "
                                        r"'NACA 0012': the CFD half wing must be the structure's"):
        load_case(tmp_path)
