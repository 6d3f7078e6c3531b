"""Surface values on true span sections of a 3D wing: the wall's triangles
sliced by the plane y = station, each side apart, against the local chord fraction x/c.

Gathering the wall nodes of a span band and joining them in global x zig-zags on a swept wing
(neighbouring nodes of a band sit at different local chord fractions); the slice interpolates the
nodal values linearly along the triangles' edges that cross the plane, which is what the solver's
piecewise-linear field is there."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SPAN_STATIONS", "SpanSection", "span_section", "wall_triangles", "planform_sections"]

SPAN_STATIONS = (0.1, 0.5, 0.9)  # span fractions of a half wing's pressure sections


@dataclass(frozen=True)
class SpanSection:
    """One side of a span station: chord fraction x/c (increasing), x, z [mesh units] and the values.

    Parameters
    ----------
    station : float
        y of the section [mesh units].
    side : str
        "upper" or "lower".
    x_over_c : ndarray
        The local chord fraction of each point, increasing.
    x : ndarray
        Their x [mesh units].
    z : ndarray
        Their z [mesh units].
    values : ndarray
        The nodal field there, interpolated along the triangles' edges.
    """

    station: float
    side: str
    x_over_c: np.ndarray
    x: np.ndarray
    z: np.ndarray
    values: np.ndarray

    def __repr__(self) -> str:
        return f"SpanSection(y = {self.station:g}, {self.side}, {len(self.x_over_c)} points)"


def wall_triangles(mesh) -> np.ndarray:
    """The wall's surface triangles (node indices) of a 3D mesh.

    Parameters
    ----------
    mesh : cfd.solver.Mesh
        The mesh (its faces of the boundaries whose kind is "wall").

    Returns
    -------
    ndarray of int, shape (nt, 3)
    """
    walls = [tag for name, tag in mesh.tags.items() if mesh.kinds.get(name) == "wall"]
    return mesh.faces[np.isin(mesh.face_tags, walls)]


def _crossings(points: np.ndarray, triangles: np.ndarray, values: np.ndarray, station: float):
    """Per triangle crossing the plane: the two points where its edges cross it, and the values there."""
    y = points[triangles, 1] - station  # (nt, 3)
    # a vertex exactly on the plane counts as above it, so each crossing edge is counted once
    above = y >= 0
    crossing = above.any(axis=1) & ~above.all(axis=1)
    tri, yt = triangles[crossing], y[crossing]
    ends, vals = [], []
    for a, b in ((0, 1), (1, 2), (2, 0)):
        cut = (yt[:, a] >= 0) != (yt[:, b] >= 0)
        t = np.where(cut, yt[:, a] / np.where(cut, yt[:, a] - yt[:, b], 1.0), np.nan)
        pa, pb = points[tri[:, a]], points[tri[:, b]]
        ends.append(pa + t[:, None] * (pb - pa))
        vals.append(values[tri[:, a]] + t * (values[tri[:, b]] - values[tri[:, a]]))
    ends, vals = np.stack(ends, axis=1), np.stack(vals, axis=1)  # (k, 3 edges, ...), two of them cut
    keep = ~np.isnan(vals)
    return ends[keep].reshape(-1, 2, 3), vals[keep].reshape(-1, 2)


def span_section(points, triangles, values, station: float, leading_edge: float, chord: float,
                 decimals: int = 12) -> tuple[SpanSection, SpanSection]:
    """The upper and lower sides of the wall's values on the plane y = station.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        The nodes.
    triangles : array_like of int, shape (nt, 3)
        The wall's surface triangles.
    values : array_like, shape (n,)
        A nodal field (Cp).
    station : float
        y of the section.
    leading_edge : float
        The planform's x of the leading edge at the station, for x/c.
    chord : float
        The chord there, for x/c.
    decimals : int, optional
        Crossings equal when rounded to this many decimals are one point (an edge shared by two
        triangles).

    Returns
    -------
    upper, lower : SpanSection
        The points where triangle edges cross the plane (each once), split by the side of the chord
        line (z > 0 upper; the points on z = 0, to 1e-9 of the thickness, on both), in increasing x/c.

    Raises
    ------
    ValueError
        If the plane does not cut the surface (a station outside the wing).
    """
    points, values = np.asarray(points, float), np.asarray(values, float)
    ends, vals = _crossings(points, np.asarray(triangles), values, station)
    if not len(ends):
        raise ValueError(f"the plane y = {station:g} does not cut the wall (y from {points[:, 1].min():g} to "
                         f"{points[:, 1].max():g})")
    xyz, v = ends.reshape(-1, 3), vals.ravel()
    # an edge shared by two triangles gives its crossing twice: keep it once
    _, unique = np.unique(np.round(xyz, decimals), axis=0, return_index=True)
    xyz, v = xyz[unique], v[unique]
    xi = (xyz[:, 0] - leading_edge) / chord
    thickness = np.abs(xyz[:, 2]).max()
    on_chord = np.abs(xyz[:, 2]) <= 1e-9 * max(thickness, 1e-300)
    sides = []
    for side, mask in (("upper", (xyz[:, 2] > 0) | on_chord), ("lower", (xyz[:, 2] < 0) | on_chord)):
        order = np.argsort(xi[mask], kind="stable")
        sides.append(SpanSection(float(station), side, xi[mask][order], xyz[mask, 0][order], xyz[mask, 2][order],
                                 v[mask][order]))
    return sides[0], sides[1]


def planform_sections(mesh, planform, values, stations=SPAN_STATIONS) -> list:
    """A nodal field of a half wing of `planform` on true span sections at `stations`.

    Parameters
    ----------
    mesh : cfd.solver.Mesh
        The half wing's 3D mesh.
    planform : geometry.planform.Planform
        Its planform (in the mesh's units).
    values : array_like, shape (n,)
        A nodal field (Cp).
    stations : sequence of float, optional
        Span fractions.

    Returns
    -------
    list of (float, (SpanSection, SpanSection))
        [(fraction, (upper, lower))] per station.

    Raises
    ------
    ValueError
        If a station's plane does not cut the wall.
    """
    triangles = wall_triangles(mesh)
    sections = []
    for fraction in stations:
        y = fraction * planform.semispan
        sections.append((fraction, span_section(mesh.points, triangles, values, y, float(planform.leading_edge(y)),
                                                float(planform.chord(y)))))
    return sections
