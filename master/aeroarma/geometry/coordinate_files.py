"""Airfoil sections read from coordinate files (Selig and Lednicer .dat formats).

Selig: a name line, then one "x y" row per point from the trailing edge over the upper surface to
the leading edge and back over the lower surface. Lednicer: a name line, a line with the upper and
lower point counts ("17.  17."), then the upper surface from the leading to the trailing edge, then
the lower surface the same way. Either ordering is accepted: a Selig loop run the other way round
(over the lower surface first), Lednicer blocks run trailing edge to leading edge or lower block
first; the reader detects it and normalizes (docs/decisions.md, "Airfoil coordinate files").

The normalized section: the trailing edge is the midpoint of the two trailing-edge points, the
leading edge the point of the surface (a cubic spline through the points, in chord-length
parameter) farthest from it; the chord line joins them, and the section is moved, turned and scaled
so that the leading edge is at (0, 0) and the trailing edge at (1, 0).

Numbers are separated by blanks (or commas); blank lines are skipped. A malformed file is refused by
`SectionFileError` (a CaseError) naming the file, the line and the value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from ..errors import CaseError

__all__ = ["FILE_PREFIX", "MIN_SURFACE_POINTS", "CLOSURE_LENGTH", "SectionFileError", "Section", "read_section",
           "is_section_file", "section_file_path", "cosine_stations", "resolved"]

FILE_PREFIX = "file:"  # [geometry] airfoil = "file:sections/naca65a004.dat"
MIN_SURFACE_POINTS = 5  # data points per surface, the leading edge included
SHARP_GAP = 1e-10  # a trailing-edge gap / chord at most this is a closed (sharp) trailing edge
CLOSURE_LENGTH = 0.05  # chord fraction over which an open trailing edge is closed


class SectionFileError(CaseError):
    """A coordinate file that cannot be read as an airfoil; the message names the file, line and value."""


@dataclass(frozen=True)
class Row:
    """A coordinate row of the file: its 1-based line number and the point as written."""

    line: int
    x: float
    y: float


def is_section_file(airfoil: str) -> bool:
    """Whether an [geometry] airfoil value names a coordinate file ("file:PATH") rather than a formula.

    Parameters
    ----------
    airfoil : str
        The [geometry] airfoil value.

    Returns
    -------
    bool
    """
    return airfoil.startswith(FILE_PREFIX)


def section_file_path(airfoil: str, folder: Path | str | None) -> Path:
    """The file of an airfoil value "file:PATH": PATH relative to the case folder (absolute or ~ as given).

    Parameters
    ----------
    airfoil : str
        The [geometry] airfoil value, "file:PATH".
    folder : str or Path or None
        The case folder; needed for a relative PATH.

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        If PATH is relative and no folder is given.
    """
    path = Path(airfoil[len(FILE_PREFIX):].strip()).expanduser()
    if not path.is_absolute():
        if folder is None:
            raise ValueError(f"airfoil {airfoil!r} is relative to the case folder, and no case folder was given")
        path = Path(folder) / path
    return path


def cosine_stations(count: int) -> np.ndarray:
    """count chord fractions from 0 to 1, cosine-spaced (fine at both edges): the stations of every
    airfoil outline the meshes take (mesh.airfoil_points, Section.closed_points).

    Parameters
    ----------
    count : int
        The number of stations, both ends included.

    Returns
    -------
    numpy.ndarray, shape (count,)
    """
    return 0.5 * (1 - np.cos(np.linspace(0.0, math.pi, count)))


def _numbers(text: str) -> list[float] | None:
    """The numbers of a line, or None when a token is not a number."""
    try:
        return [float(token) for token in text.replace(",", " ").split()]
    except ValueError:
        return None


def _rows(path: Path, lines: list[tuple[int, str]]) -> list[Row]:
    """The "x y" rows of the numbered non-blank lines: two finite numbers each."""
    rows = []
    for line, text in lines:
        values = _numbers(text)
        if values is None or len(values) != 2:
            raise SectionFileError(f"{path}: line {line}: {text.strip()!r} is not a coordinate row (two numbers x y)")
        if not all(math.isfinite(v) for v in values):
            raise SectionFileError(f"{path}: line {line}: {text.strip()!r} is not finite")
        rows.append(Row(line, *values))
    return rows


def _loop_area(rows: list[Row]) -> float:
    """Twice the signed area of the polygon of the rows (> 0: counter-clockwise)."""
    x, y = np.array([r.x for r in rows]), np.array([r.y for r in rows])
    return float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _lednicer_loop(path: Path, counts: list[float], count_line: int, rows: list[Row]) -> list[Row]:
    """The Selig loop of a Lednicer file: the first block TE -> LE, then the second LE -> TE (without
    the repeated leading-edge point)."""
    n_first, n_second = int(counts[0]), int(counts[1])
    if len(rows) != n_first + n_second:
        found = f"{len(rows)} (lines {rows[0].line}-{rows[-1].line})" if rows else "none"
        raise SectionFileError(f"{path}: line {count_line}: the counts {n_first} and {n_second} announce "
                               f"{n_first + n_second} coordinate rows, the file has {found}")
    first, second = rows[:n_first], rows[n_first:]
    # each block from the leading edge (the lower x) to the trailing edge
    blocks = [block if block[0].x <= block[-1].x else block[::-1] for block in (first, second)]
    if (blocks[0][0].x, blocks[0][0].y) == (blocks[1][0].x, blocks[1][0].y):
        blocks[1] = blocks[1][1:]  # the leading edge is written in both blocks
    return blocks[0][::-1] + blocks[1]


def _parse(path: Path) -> tuple[str, str, list[Row]]:
    """The name line, the format and the points as a Selig loop (in the file's order)."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SectionFileError(f"{path}: the airfoil coordinate file does not exist") from None
    except IsADirectoryError:
        raise SectionFileError(f"{path}: is a folder, not an airfoil coordinate file") from None
    except UnicodeDecodeError as error:
        raise SectionFileError(f"{path}: not UTF-8 text (byte {error.start})") from None
    except OSError as error:
        raise SectionFileError(f"{path}: cannot be read: {error.strerror}") from None
    lines = [(number, line) for number, line in enumerate(text.splitlines(), start=1) if line.strip()]
    if len(lines) < 2:
        raise SectionFileError(f"{path}: {len(lines)} non-blank line(s): a name line and coordinate rows expected")
    (name_line, name), (second_line, second) = lines[0], lines[1]
    if (values := _numbers(name)) is not None and len(values) == 2:
        raise SectionFileError(f"{path}: line {name_line}: {name.strip()!r} is a coordinate row: the file must start "
                               f"with the section's name")
    counts = _numbers(second)
    # a Lednicer count line: two whole numbers >= 2 (a Selig first row is the trailing edge, y ~ 0)
    if counts is not None and len(counts) == 2 and all(c >= 2 and c == int(c) for c in counts):
        if min(counts) < MIN_SURFACE_POINTS:
            raise SectionFileError(f"{path}: line {second_line}: {second.strip()!r}: a surface needs at least "
                                   f"{MIN_SURFACE_POINTS} points")
        return name.strip(), "lednicer", _lednicer_loop(path, counts, second_line, _rows(path, lines[2:]))
    return name.strip(), "selig", _rows(path, lines[1:])


def _check_points(path: Path, loop: list[Row]) -> None:
    """Enough points, none repeated (but the first as the last: a sharp trailing edge)."""
    if len(loop) < 2 * MIN_SURFACE_POINTS - 1:
        lines = f" (lines {loop[0].line}-{loop[-1].line})" if loop else ""
        raise SectionFileError(f"{path}: {len(loop)} points{lines}: a section needs at least "
                               f"{2 * MIN_SURFACE_POINTS - 1} ({MIN_SURFACE_POINTS} per surface, the leading edge "
                               f"shared)")
    seen: dict[tuple[float, float], Row] = {}
    for k, row in enumerate(loop):
        key = (row.x, row.y)
        if key in seen and not (k == len(loop) - 1 and seen[key] is loop[0]):
            raise SectionFileError(f"{path}: line {row.line}: the point ({row.x}, {row.y}) repeats line "
                                   f"{seen[key].line}'s")
        seen.setdefault(key, row)


def _crossing(path: Path, loop: list[Row], points: np.ndarray) -> None:
    """No two segments of the outline (the trailing-edge base included) cross or touch."""
    closed = np.vstack([points, points[:1]])
    a, b = closed[:-1], closed[1:]
    n = len(a)

    def orientation(p, q, r):
        """The side of the line p -> q that r is on: +1 left, -1 right, 0 on it."""
        u, v = q - p, r - p
        return np.sign(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])

    i, j = np.triu_indices(n, k=2)
    keep = ~((i == 0) & (j == n - 1))  # the first and last segments share the first point
    i, j = i[keep], j[keep]
    if np.array_equal(points[0], points[-1]):
        # a sharp trailing edge: the base segment has zero length, its neighbours share its point
        keep = ~((j == n - 1) | ((i == 0) & (j == n - 2)))
        i, j = i[keep], j[keep]
    d1, d2 = orientation(a[i], b[i], a[j]), orientation(a[i], b[i], b[j])
    d3, d4 = orientation(a[j], b[j], a[i]), orientation(a[j], b[j], b[i])
    cross = (d1 * d2 <= 0) & (d3 * d4 <= 0) & ~((d1 == 0) & (d2 == 0))
    # collinear pairs: crossing only when they overlap
    collinear = (d1 == 0) & (d2 == 0)
    if np.any(collinear):
        lo_i, hi_i = np.minimum(a[i], b[i]), np.maximum(a[i], b[i])
        lo_j, hi_j = np.minimum(a[j], b[j]), np.maximum(a[j], b[j])
        overlap = np.all((lo_i <= hi_j) & (lo_j <= hi_i), axis=1)
        cross |= collinear & overlap
    if np.any(cross):
        k = int(np.argmax(cross))
        first, second = i[k], j[k]

        def segment(s):
            end = loop[(s + 1) % len(loop)]
            return f"lines {loop[s].line}-{end.line} ({loop[s].x}, {loop[s].y})-({end.x}, {end.y})"
        raise SectionFileError(f"{path}: the outline crosses itself: the segment of {segment(first)} meets that of "
                               f"{segment(second)}")


def _chord_parameter(points: np.ndarray) -> np.ndarray:
    """Cumulative chord length along the points (the spline parameter)."""
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])


def _leading_edge(path: Path, loop: list[Row], spline: CubicSpline, s: np.ndarray, points: np.ndarray,
                  trailing_edge: np.ndarray) -> float:
    """The parameter of the spline point farthest from the trailing edge (d|r - r_te|^2/ds = 0)."""
    k = int(np.argmax(np.hypot(*(points - trailing_edge).T)))
    if k in (0, len(points) - 1):
        row = loop[k]
        raise SectionFileError(f"{path}: line {row.line}: the point ({row.x}, {row.y}), farthest from the trailing "
                               f"edge, is an end of the outline: the rows must run from the trailing edge round the "
                               f"leading edge and back")

    def slope(t):
        return float(np.dot(spline(t) - trailing_edge, spline(t, 1)))

    lo, hi = s[k - 1], s[k + 1]
    if slope(lo) * slope(hi) > 0:  # the data point is the farthest to round-off
        return float(s[k])
    return float(brentq(slope, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps))


def _check_monotone(path: Path, loop: list[Row], x: np.ndarray, s: np.ndarray, s_le: float) -> None:
    """x/c rises from the leading edge to the trailing edge along both surfaces (data points)."""
    for side, index in (("upper", np.flatnonzero(s < s_le)[::-1]), ("lower", np.flatnonzero(s > s_le))):
        if len(index) < MIN_SURFACE_POINTS - 1:
            raise SectionFileError(f"{path}: the {side} surface has {len(index) + 1} points (the leading edge "
                                   f"included): at least {MIN_SURFACE_POINTS}")
        steps = np.diff(x[index])
        if np.any(steps <= 0):
            step = int(np.argmax(steps <= 0))
            row, previous = loop[index[step + 1]], loop[index[step]]
            raise SectionFileError(f"{path}: line {row.line}: x = {row.x} after x = {previous.x} on line "
                                   f"{previous.line}: the {side} surface must run monotonically in x from the "
                                   f"leading edge to the trailing edge")


@dataclass(frozen=True)
class Section:
    """A normalized section (leading edge at (0, 0), trailing edge midpoint at (1, 0)).

    Parameters
    ----------
    path : Path
        The coordinate file.
    name : str
        Its name line.
    format : str
        "selig" or "lednicer".
    points : numpy.ndarray, shape (n, 2)
        The file's points in the normalized frame, a Selig loop (trailing edge, upper surface,
        leading edge, lower surface, trailing edge).
    trailing_edge_gap : float
        The distance between the two trailing-edge points / chord (0: sharp).
    leading_edge_parameter : float
        The spline parameter (chord length along the normalized points) of the leading edge.
    """

    path: Path
    name: str
    format: str
    points: np.ndarray
    trailing_edge_gap: float
    leading_edge_parameter: float

    @property
    def spline(self) -> CubicSpline:
        """The outline: a not-a-knot cubic spline of (x, y) in the cumulative chord length."""
        return CubicSpline(_chord_parameter(self.points), self.points, axis=0)

    def surface(self, stations: np.ndarray, side: str) -> np.ndarray:
        """y/c of the upper or lower surface at the chord fractions `stations` (0 .. 1), on the spline.

        Each station inside the chord is the spline's point where x(s) equals it between the leading
        edge and that surface's trailing-edge point (scipy's PPoly.solve); 0 is the leading edge and 1
        the surface's trailing-edge point (whose x/c is 1 but for a base not normal to the chord).

        Parameters
        ----------
        stations : array_like
            Chord fractions, any shape.
        side : {"upper", "lower"}
            The surface (anything but "upper" is the lower one).

        Returns
        -------
        numpy.ndarray
            y/c, shaped like `stations`.
        """
        spline, s = self.spline, _chord_parameter(self.points)
        s_le = self.leading_edge_parameter
        end = s[0] if side == "upper" else s[-1]
        lo, hi = min(s_le, end), max(s_le, end)
        x_of_s = CubicSpline(s, self.points[:, 0])
        stations = np.asarray(stations, dtype=float)
        parameters = np.empty(stations.size)
        for k, station in enumerate(stations.ravel()):
            roots = x_of_s.solve(station, extrapolate=False) if 0.0 < station < 1.0 else np.array([])
            roots = roots[(roots > lo) & (roots < hi)]
            parameters[k] = roots[0] if len(roots) else (s_le if station <= 0.5 else end)
        return spline(parameters)[:, 1].reshape(stations.shape)

    def thickness(self, stations) -> np.ndarray:
        """Full thickness / chord, upper minus lower y/c at the chord fractions.

        Any shape; the file's open trailing edge is kept, as naca65a_thickness keeps the table's: a
        plate's thickness.

        Parameters
        ----------
        stations : array_like
            Chord fractions.

        Returns
        -------
        numpy.ndarray
            Shaped like `stations`.
        """
        return self.surface(stations, "upper") - self.surface(stations, "lower")

    def closed_surface(self, stations: np.ndarray, side: str, smooth_closure: bool = True) -> np.ndarray:
        """y/c of a surface at the chord fractions `stations` with the trailing-edge rule applied.

        The rule (docs/decisions.md): an open trailing edge is closed smoothly over the last
        CLOSURE_LENGTH of chord, y(x) - y(1) u^3 with u = (x - (1 - CLOSURE_LENGTH)) / CLOSURE_LENGTH
        (zero ahead of it, continuous in value, slope and curvature where it starts), so that the
        section ahead of the last 5% is the file's.

        Parameters
        ----------
        stations : numpy.ndarray
            Chord fractions; y/c at a station of exactly 1 is 0.
        side : {"upper", "lower"}
            The surface.
        smooth_closure : bool, optional
            True (the default) for the smooth closure; False closes the trailing-edge point only (the
            half wing's cap, as for the formula sections).

        Returns
        -------
        numpy.ndarray
            Shaped like `stations`.
        """
        y = self.surface(stations, side)
        end = self.surface(np.array([1.0]), side)[0]
        if smooth_closure:
            u = np.clip((np.asarray(stations) - (1.0 - CLOSURE_LENGTH)) / CLOSURE_LENGTH, 0.0, 1.0)
            y = y - end * u**3
        y[np.asarray(stations) == 1.0] = 0.0  # closed exactly, not to round-off
        return y

    def closed_points(self, count: int, smooth_closure: bool = True) -> np.ndarray:
        """The closed section as airfoil_points gives a formula's.

        The upper surface from the trailing edge to the leading edge at `count` cosine-spaced chord
        fractions, then the lower one back (without its leading- and trailing-edge points); the
        trailing edge at (1, 0).

        Parameters
        ----------
        count : int
            Stations per surface, both ends included.
        smooth_closure : bool, optional
            As for `closed_surface`.

        Returns
        -------
        numpy.ndarray, shape (2 count - 2, 2)
        """
        x = cosine_stations(count)
        upper, lower = (self.closed_surface(x, side, smooth_closure) for side in ("upper", "lower"))
        return np.vstack([np.c_[x[::-1], upper[::-1]], np.c_[x[1:-1], lower[1:-1]]])


def read_section(path: Path | str) -> Section:
    """Read and check a Selig or Lednicer coordinate file; normalize the section.

    Parameters
    ----------
    path : str or Path
        The coordinate file (UTF-8 text).

    Returns
    -------
    Section

    Raises
    ------
    SectionFileError
        A missing or unreadable file, no name line, too few points, a row that is not two finite
        numbers, Lednicer counts that do not match the rows, a repeated point, a self-crossing
        outline, rows that start at the leading edge, a surface not monotone in x: naming the file,
        the line and the value.
    """
    path = Path(path)
    name, file_format, loop = _parse(path)
    _check_points(path, loop)
    raw = np.array([(r.x, r.y) for r in loop])
    if _loop_area(loop) < 0:  # clockwise: the lower surface first
        loop, raw = loop[::-1], raw[::-1]
    _crossing(path, loop, raw)
    trailing_edge = 0.5 * (raw[0] + raw[-1])
    s = _chord_parameter(raw)
    spline = CubicSpline(s, raw, axis=0)
    s_le = _leading_edge(path, loop, spline, s, raw, trailing_edge)
    leading_edge = spline(s_le)
    if trailing_edge[0] < leading_edge[0]:  # the ends are at the front: the rows start at the leading edge
        raise SectionFileError(f"{path}: line {loop[0].line}: the outline starts and ends at x = {loop[0].x}, ahead "
                               f"of the point farthest from it (x = {leading_edge[0]:.6g}): the rows must start and "
                               f"end at the trailing edge")
    chord_vector = trailing_edge - leading_edge
    chord = float(np.hypot(*chord_vector))
    cos, sin = chord_vector / chord
    shifted = raw - leading_edge
    points = np.c_[cos * shifted[:, 0] + sin * shifted[:, 1], -sin * shifted[:, 0] + cos * shifted[:, 1]] / chord
    _check_monotone(path, loop, points[:, 0], s, s_le)
    gap = float(np.hypot(*(raw[0] - raw[-1]))) / chord
    return Section(path, name, file_format, points, 0.0 if gap <= SHARP_GAP else gap, s_le / chord)


def resolved(airfoil: str, source: str) -> str:
    """An airfoil value with a coordinate file's path made absolute against the folder of `source`.

    Parameters
    ----------
    airfoil : str
        The [geometry] airfoil value; a formula name is returned as it is.
    source : str or Path
        The case file.

    Returns
    -------
    str
    """
    if not is_section_file(airfoil):
        return airfoil
    return FILE_PREFIX + str(section_file_path(airfoil, Path(source).parent).resolve())
