"""Real modes printed in a NASTRAN F06: the fallback when a case has no OP2 (pyNastran 1.4.1 reads
no eigenvectors from an F06).

What is read, per subcase (the last "SUBCASE n" label printed before a block):

- the "R E A L   E I G E N V A L U E S" table: mode number, extraction order, eigenvalue, radians,
  cycles, generalized mass, generalized stiffness (seven numbers a row); a table printed twice for a
  subcase (before and after the augmentation of residual vectors) gives the later row of a mode;
- the "R E A L   E I G E N V E C T O R   N O .  n" blocks: the eigenvalue of the "EIGENVALUE = "
  line above the title when printed (else the table's), then rows of point id, type and T1 T2 T3 R1
  R2 R3 in the point's CD system. A block continued on the next page repeats its title with the
  same mode number: its rows are appended. GRID rows (type G) are kept; scalar and extra points
  (S, E) carry no position and are skipped, as the OP2 reader skips them.

A block ends at the first line that is neither blank, a column heading nor a row (a page eject,
"1" in column one, ends every block). NASTRAN prints six significant digits after the point
(1P E13.6): the modes read agree with the OP2's to about 5e-7 relative.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import CaseError

__all__ = ["ResultModes", "read_f06_modes", "read_f06_eigenvalues"]

VECTOR_TITLE = "R E A L   E I G E N V E C T O R   N O ."
VALUE_TITLE = "R E A L   E I G E N V A L U E S"
SUBCASE = re.compile(r"\bSUBCASE\s+(\d+)\s*$")
EIGENVALUE = re.compile(r"EIGENVALUE\s*=\s*(\S+)")
POINT_ROW = re.compile(r"^\s+(\d+)\s+([A-Z])(\s.*)?$")    # point id, type, the rest
NUMBER_ROW = re.compile(r"^\s+\d+\s+\d+\s")                # an eigenvalue table row's start
POINT_TYPES = ("G", "S", "E")                           # GRID, scalar, extra point


@dataclass(frozen=True)
class ResultModes:
    """The real modes of one subcase of a result file, as NASTRAN gives them (no conversion).

    Parameters
    ----------
    subcase : int
        The subcase id.
    grids : ndarray of int, shape (G,)
        GRID ids, in the result's order.
    data : ndarray, shape (R, G, 6)
        Translations and rotations in the grids' CD systems, in the deck's units.
    omega_squared : ndarray, shape (R,)
        Eigenvalues [rad^2/s^2].
    mode_numbers : ndarray of int, shape (R,)
        The result's mode numbers.
    generalized_mass : ndarray, shape (R,), or None
        From the result's eigenvalue table (in the deck's units), or None without one.
    """

    subcase: int
    grids: np.ndarray
    data: np.ndarray
    omega_squared: np.ndarray
    mode_numbers: np.ndarray
    generalized_mass: np.ndarray | None


def _numbers(text: str, count: int, path: Path, line: int, what: str) -> list[float]:
    """`count` finite numbers of a printed line; a CaseError naming the file and the line otherwise."""
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        values = None
    if values is None or len(values) != count or not np.isfinite(values).all():
        raise CaseError(f"[nastran] results = {str(path)!r}, line {line}: a malformed {what} ({count} finite numbers "
                        f"expected): {text.strip()!r}")
    return values


class _Reader:
    """One pass over the F06's lines, gathering eigenvalue tables and eigenvector blocks by subcase."""

    def __init__(self, path: Path):
        self.path = path
        self.subcase = 1
        self.tables: dict[int, dict[int, tuple[float, float]]] = {}  # subcase -> mode -> (eigenvalue, mass)
        self.vectors: dict[int, dict[int, dict]] = {}                 # subcase -> mode -> block
        self.state, self.block, self.last_eigenvalue, self.table_rows = None, None, None, 0

    def error(self, line: int, message: str):
        return CaseError(f"[nastran] results = {str(self.path)!r}, line {line}: {message}")

    def feed(self, number: int, text: str) -> None:
        if self.state == "vectors" and self._vector_row(number, text):
            return
        if self.state == "values" and self._value_row(number, text):
            return
        self.state = None
        match = SUBCASE.search(text)
        if match:
            self.subcase = int(match.group(1))
        match = EIGENVALUE.search(text)
        if match:
            self.last_eigenvalue = (number, match.group(1))
        if VECTOR_TITLE in text:
            self._vector_title(number, text)
        elif VALUE_TITLE in text:
            self.state, self.table_rows = "values", 0
            self.tables.setdefault(self.subcase, {})

    def _vector_title(self, number: int, text: str) -> None:
        tail = text.split(VECTOR_TITLE, 1)[1].split()
        if len(tail) != 1 or not tail[0].isdigit():
            raise self.error(number, f"an eigenvector title without a mode number: {text.strip()!r}")
        mode = int(tail[0])
        block = self.vectors.setdefault(self.subcase, {}).setdefault(
            mode, {"mode": mode, "line": number, "eigenvalue": None, "grids": [], "rows": [], "seen": set()})
        if self.last_eigenvalue and self.last_eigenvalue[0] >= number - 1:  # on the title's line or the one above
            block["eigenvalue"] = _numbers(self.last_eigenvalue[1], 1, self.path, self.last_eigenvalue[0],
                                           "EIGENVALUE")[0]
        self.state, self.block = "vectors", block

    def _vector_row(self, number: int, text: str) -> bool:
        if not text.strip() or "POINT ID." in text:
            return True
        if not text[:1].isspace():
            return False
        match = POINT_ROW.match(text)
        if not match:
            return False
        nid, kind = int(match.group(1)), match.group(2)
        if kind not in POINT_TYPES:
            raise self.error(number, f"point {nid} of type {kind!r} (G, S or E expected)")
        if kind != "G":
            return True
        values = _numbers(match.group(3) or "", 6, self.path, number, "eigenvector row")
        if nid in self.block["seen"]:
            raise self.error(number, f"GRID {nid} printed twice in eigenvector {self.block['mode']}")
        self.block["seen"].add(nid)
        self.block["grids"].append(nid)
        self.block["rows"].append(values)
        return True

    def _value_row(self, number: int, text: str) -> bool:
        if not text.strip():
            return True
        if not text[:1].isspace():
            return False
        if not NUMBER_ROW.match(text):
            return not self.table_rows  # the column headings above the rows; after them, the table's end
        self.table_rows += 1
        mode, _, eigenvalue, _, _, mass, _ = _numbers(text, 7, self.path, number, "eigenvalue table row")
        self.tables[self.subcase][int(mode)] = (eigenvalue, mass)
        return True


def _read(path: Path, key: str) -> "_Reader":
    """One pass of _Reader over the F06 named by [nastran] `key`."""
    if not path.is_file():
        raise CaseError(f"[nastran] {key} = {str(path)!r}: no such file")
    reader = _Reader(path)
    with open(path, encoding="latin-1") as lines:
        for number, text in enumerate(lines, start=1):
            reader.feed(number, text.rstrip("\n"))
    return reader


def read_f06_eigenvalues(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The first subcase's "R E A L   E I G E N V A L U E S" table of an F06 (no eigenvectors needed).

    Parameters
    ----------
    path : str or Path
        The F06.

    Returns
    -------
    modes : ndarray of int
    omega_squared : ndarray
        The eigenvalues [rad^2/s^2].
    generalized_mass : ndarray
        In the deck's units.

    Raises
    ------
    CaseError
        If the file is missing or prints no real eigenvalue table.
    """
    path = Path(path)
    reader = _read(path, "reference")
    if not reader.tables:
        raise CaseError(f"[nastran] reference = {str(path)!r} prints no \"{VALUE_TITLE}\" table")
    table = reader.tables[min(reader.tables)]
    modes = np.array(sorted(table), int)
    return modes, np.array([table[m][0] for m in modes]), np.array([table[m][1] for m in modes])


def read_f06_modes(path: str | Path, subcase: int | None = None) -> ResultModes:
    """The printed real modes of an F06's first subcase with eigenvectors (or the named one).

    Parameters
    ----------
    path : str or Path
        The F06.
    subcase : int, optional
        The subcase to read (None: the first with printed real eigenvectors).

    Returns
    -------
    ResultModes

    Raises
    ------
    CaseError
        If the file is missing, a malformed block (naming the line), no real eigenvectors, modes printed
        at different grids, a mode without an eigenvalue.
    """
    path = Path(path)
    reader = _read(path, "results")
    found = [s for s in reader.vectors if subcase is None or s == subcase]
    if not found:
        which = f" for subcase {subcase}" if subcase is not None else ""
        raise CaseError(f"[nastran] results = {str(path)!r} prints no real eigenvectors{which} (\"{VECTOR_TITLE}\" "
                        f"blocks of a SOL 103 or 145 run with DISPLACEMENT or VECTOR output; subcases with "
                        f"them: {sorted(reader.vectors) or 'none'})")
    case = found[0]
    blocks = reader.vectors[case]
    modes = sorted(blocks)
    first = blocks[modes[0]]
    for mode in modes:
        if not blocks[mode]["grids"]:
            raise CaseError(f"[nastran] results = {str(path)!r}, line {blocks[mode]['line']}: eigenvector {mode} "
                            "prints no GRID rows")
        if blocks[mode]["grids"] != first["grids"]:
            raise CaseError(f"[nastran] results = {str(path)!r}, line {blocks[mode]['line']}: eigenvector {mode} is "
                            f"printed at other grids than eigenvector {modes[0]}")
    table = reader.tables.get(case, {})
    omega2 = []
    for mode in modes:
        value = blocks[mode]["eigenvalue"]
        if value is None and mode in table:
            value = table[mode][0]
        if value is None:
            raise CaseError(f"[nastran] results = {str(path)!r}, line {blocks[mode]['line']}: eigenvector {mode} "
                            "has no EIGENVALUE line and the subcase's eigenvalue table does not list it")
        omega2.append(value)
    masses = np.array([table[m][1] for m in modes]) if all(m in table for m in modes) else None
    data = np.array([blocks[m]["rows"] for m in modes], float)
    return ResultModes(case, np.array(first["grids"], int), data, np.array(omega2), np.array(modes), masses)
