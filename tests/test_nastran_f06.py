"""The F06 fallback (structure.nastran.f06) against the OP2 of models/nastran_plate_2mode.

Neither of the case's F06s prints eigenvectors (their run asked for none) and pyNastran's package
holds no F06 that does, so the printed modes are built from the OP2's own numbers: once by
pyNastran's F06 writer (OP2.write_f06, pages without the EIGENVALUE line) after the real eigenvalue
table page of 0012_flutter.f06, once in NASTRAN's layout (the EIGENVALUE and CYCLES lines above each
title, 1P E13.6 numbers and 0.0 for zeros, a mode continued over a page break, a scalar point row).
Both must read as the OP2's modes to the printed precision (six digits after the point)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyNastran")

from aeroarma.case import load_case  # noqa: E402
from aeroarma.errors import CaseError  # noqa: E402
from aeroarma.structure.base import structural_model  # noqa: E402
from aeroarma.structure.nastran.f06 import read_f06_modes  # noqa: E402
from aeroarma.structure.nastran.files import read_modes  # noqa: E402

CASE = Path(__file__).resolve().parents[1] / "models" / "nastran_plate_2mode"
PRINTED = 5.0000001e-7  # relative half-unit of the sixth digit after the point of 1P E13.6
PAGE = "1    MSC.NASTRAN JOB CREATED ON 29-NOV-17 AT 14:54:26                         APRIL   5, 2018  PAGE {}\n"
SUBCASE = "0" + " " * 108 + "SUBCASE 1\n"
HEADING = ("      POINT ID.   TYPE          T1             T2             T3             R1             R2"
           "             R3\n")


@pytest.fixture(scope="module")
def op2_modes():
    return read_modes(CASE / "0012_flutter.bdf", CASE / "0012_flutter.op2", "m-kg-s")


@pytest.fixture(scope="module")
def table():
    """The OP2's real eigenvector table (pyNastran)."""
    from pyNastran.op2.op2 import OP2
    op2 = OP2(debug=None)
    op2.read_op2(str(CASE / "0012_flutter.op2"), build_dataframe=False)
    return next(t for t in op2.eigenvectors.values() if type(t).__name__ == "RealEigenvectorArray")


def eigenvalue_page() -> str:
    """The page of 0012_flutter.f06 (MSC 2005r2) with its REAL EIGENVALUES table, as printed."""
    lines = (CASE / "0012_flutter.f06").read_text().splitlines(keepends=True)
    title = next(i for i, line in enumerate(lines) if "R E A L   E I G E N V A L U E S" in line)
    start = max(i for i in range(title) if lines[i].startswith("1"))
    end = next(i for i in range(title, len(lines)) if lines[i].startswith("1"))
    return "".join(lines[start:end])


def nastran_number(value: float) -> str:
    return "0.0" if value == 0 else f"{value:.6E}"


def nastran_layout(table) -> str:
    """The OP2's modes printed as NASTRAN prints them; mode 1 breaks onto a second page after 60 rows."""
    text, page = [], 1
    for k, (mode, eigenvalue) in enumerate(zip(table.modes, table.eigns)):
        rows = [f"{nid:14d}      G     " + "".join(f" {nastran_number(v):<14s}" for v in table.data[k, j]).rstrip()
                + "\n" for j, nid in enumerate(table.node_gridtype[:, 0])]
        rows.insert(3, f"{900:14d}      S      {nastran_number(0.5):<14s}\n")  # a scalar point: skipped
        header = (f"      EIGENVALUE = {nastran_number(eigenvalue):>13s}\n"
                  f"          CYCLES = {nastran_number(np.sqrt(eigenvalue) / (2 * np.pi)):>13s}         "
                  f"R E A L   E I G E N V E C T O R   N O . {mode:10d}\n \n{HEADING}")
        for part in ([rows[:60], rows[60:]] if k == 0 else [rows]):
            text += [PAGE.format(page), SUBCASE, header] + part
            page += 1
    return "".join(text)


def pynastran_layout(tmp_path) -> str:
    """The OP2's real eigenvectors written by pyNastran's F06 writer (its other results dropped)."""
    from pyNastran.op2.op2 import OP2
    op2 = OP2(debug=None)
    op2.read_op2(str(CASE / "0012_flutter.op2"), build_dataframe=False)
    op2.eigenvectors = {k: t for k, t in op2.eigenvectors.items() if type(t).__name__ == "RealEigenvectorArray"}
    op2.eigenvalues = {}
    op2.write_f06(str(tmp_path / "written.f06"), quiet=True)
    return (tmp_path / "written.f06").read_text()


def assert_same_modes(f06, op2_modes):
    assert f06.grids.tolist() == op2_modes.grids.tolist() and f06.mode_numbers.tolist() == [1, 2]
    np.testing.assert_allclose(f06.shapes, op2_modes.shapes, rtol=PRINTED, atol=0)
    np.testing.assert_allclose(f06.omega_squared, op2_modes.omega_squared, rtol=PRINTED, atol=0)
    np.testing.assert_allclose(f06.frequencies_hz, [2.667090, 10.62820], rtol=PRINTED)  # the F06's CYCLES
    np.testing.assert_array_equal(f06.generalized_mass, [1.0, 1.0])
    np.testing.assert_array_equal(f06.positions, op2_modes.positions)


def test_pynastran_pages_after_the_real_eigenvalue_table(tmp_path, op2_modes):
    path = tmp_path / "modes.f06"
    path.write_text(eigenvalue_page() + pynastran_layout(tmp_path))
    assert "EIGENVALUE =" not in path.read_text()  # the eigenvalues come from the table
    assert_same_modes(read_modes(CASE / "0012_flutter.bdf", path, "m-kg-s"), op2_modes)
    printed = read_f06_modes(path)
    np.testing.assert_array_equal(printed.omega_squared, [2.808246e2, 4.459431e3])  # MSC 2005r2's table
    np.testing.assert_array_equal(printed.generalized_mass, [1.0, 1.0])


def test_nastran_layout_with_a_page_break(tmp_path, table, op2_modes):
    path = tmp_path / "modes.f06"
    path.write_text(nastran_layout(table))
    modes = read_modes(CASE / "0012_flutter.bdf", path, "m-kg-s")  # no eigenvalue table: EIGRL's MASS
    assert_same_modes(modes, op2_modes)
    printed = read_f06_modes(path)
    assert printed.data.shape == (2, 117, 6) and printed.generalized_mass is None  # 60 + 57 rows of mode 1


def test_a_case_on_the_f06(tmp_path, table):
    folder = tmp_path / "case"
    shutil.copytree(CASE, folder)
    (folder / "modes.f06").write_text(nastran_layout(table))
    toml = folder / "case.toml"
    toml.write_text(toml.read_text().replace('results = "0012_flutter.op2"', 'results = "modes.f06"'))
    structure = structural_model("nastran").build(load_case(folder))
    M, C, K = structure.matrices()
    np.testing.assert_allclose(np.sqrt(np.diag(K) / np.diag(M)) / (2 * np.pi), [2.667090, 10.62820], rtol=PRINTED)


def test_the_cases_flutter_f06_prints_no_eigenvectors(tmp_path):
    folder = tmp_path / "case"
    shutil.copytree(CASE, folder)
    toml = folder / "case.toml"
    toml.write_text(toml.read_text().replace('results = "0012_flutter.op2"', 'results = "0012_flutter.f06"'))
    with pytest.raises(CaseError, match=r"0012_flutter.f06' prints no real eigenvectors .*subcases with them: none"):
        load_case(folder)


@pytest.mark.parametrize("old, new, message", [
    ("  -4.655984E-02", "  -4.6559.4E-02", r"line 7: a malformed eigenvector row \(6 finite numbers expected\)"),
    ("   2.530666E-02   0.0\n", "   2.530666E-02\n", r"line 7: a malformed eigenvector row"),
    ("   2.530666E-02   0.0\n", "   2.530666E-02   NaN\n", r"line 7: a malformed eigenvector row"),
    ("         2      G", "         1      G", r"line 8: GRID 1 printed twice in eigenvector 1"),
    ("N O .          2", "N O .  two", r"an eigenvector title without a mode number"),
    ("      EIGENVALUE =  4.459430E+03\n", "\n", r"eigenvector 2 has no EIGENVALUE line"),
])
def test_malformed_blocks_are_named_by_line(tmp_path, table, old, new, message):
    text = nastran_layout(table)
    assert old in text
    path = tmp_path / "bad.f06"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(CaseError, match=r"bad.f06'.*" + message):
        read_f06_modes(path)


def test_a_malformed_eigenvalue_table_row_is_named(tmp_path):
    page = eigenvalue_page()
    assert "1.062820E+01        1.000000E+00" in page
    path = tmp_path / "bad.f06"
    path.write_text(page.replace("1.062820E+01        1.000000E+00", "1.062820E+01        ******", 1))
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if "******" in text)
    with pytest.raises(CaseError, match=rf"bad.f06', line {line}: a malformed eigenvalue table row \(7 finite"):
        read_f06_modes(path)
