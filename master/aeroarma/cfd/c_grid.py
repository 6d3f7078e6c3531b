"""A structured C-grid about an airfoil, of quadrilaterals or triangles: the layout of the Turbulence Modeling Resource's
airfoil grids, for viscous flow.

Why not gmsh's boundary layer: around a sharp trailing edge its layers end in a fan whose cells (the
first layer's height against the wall's spacing, ratios of 500) the second-order reconstruction
cannot start from (docs/decisions.md, "Viscous flow"). A C-grid carries the layers on past the
trailing edge along the wake cut, so the trailing edge is an ordinary node of four cells.

The grid lines leave the wall along straight rays of geometric spacing, first interval
`wall_spacing`, to a far field of radius farfield_chords about the trailing edge (a half circle
ahead of it, straight lines above and below the wake, and an outflow line across the wake's end).
A ray leaves along the wall's normal where that turns forward or straight up; where the aft surface
faces downstream its ray is held at right angles to the chord line, as the wake's rays are, so that
no two rays cross (a surface's normals near a sharp trailing edge turn back against the wake's).
The wake's nodes grow geometrically from the trailing edge's spacing, and the first interval off the
cut grows with them (the cells' aspect ratio of the trailing edge kept down the wake). Away from the
wall each line bends from its ray to an end spread along the far field (_spread_ends), so that the
parallel rays behind the wall do not carry the trailing edge's spacing out to the far field.
"""

from __future__ import annotations

import numpy as np

from .flat_plate import progression_ratio
from .mesh import rcm, section_points
from .solver import Mesh

__all__ = ["airfoil_c_grid"]

BEND_LENGTH = 0.5  # [chords] the lines follow their rays within about this of the wall


def airfoil_c_grid(section, surface_points: int = 129, wake_nodes: int = 49, normal_nodes: int = 97,
                   wall_spacing: float = 4e-6, farfield_chords: float = 500.0, cells: str = "quadrilaterals") -> Mesh:
    """A C-grid about an airfoil of unit chord (leading edge at 0, trailing edge at 1).

    Parameters
    ----------
    section : callable or geometry.coordinate_files.Section
        The section (mesh.section_points), closed sharp at the trailing edge.
    surface_points : int, optional
        Nodes per surface, both edges included (cosine-spaced: fine at both edges).
    wake_nodes : int, optional
        Nodes along the wake cut, the trailing edge included, to the outflow.
    normal_nodes : int, optional
        Nodes on each grid line from the wall (or the cut) to the far field.
    wall_spacing : float, optional
        The first interval off the wall [chords] (y+ about 1 wants about 4e-6 at Re 6e6).
    farfield_chords : float, optional
        The far field's distance from the trailing edge [chords].
    cells : str, optional
        "quadrilaterals" (the grid's own cells) or "triangles" (each cut along its shorter
        diagonal). The wall's flat triangles have diagonal edges whose dual faces face across the
        layers between nodes side by side along the wall, so that the upwind dissipation acts on
        the variation along the wall through a face of the cell's length: on the NACA 0012 at
        alpha 10 and a first interval of 1e-4 chords, Euler's lift falls to 0.44-0.69 of
        the quadrilaterals' (least squares, Green-Gauss; docs/decisions.md, "Viscous flow").

    Returns
    -------
    Mesh
        2D quadrilaterals or triangles, boundaries "wall" and "farfield", renumbered by reverse
        Cuthill-McKee.

    Raises
    ------
    ValueError
        If a count is too small, a length not positive or `cells` not one of the two, naming it,
        or if grid lines cross (a section whose rays do: the cells fold over) or a quadrilateral is
        not convex.
    """
    for name, value, least in (("surface_points", surface_points, 11), ("wake_nodes", wake_nodes, 3),
                               ("normal_nodes", normal_nodes, 3)):
        if not (isinstance(value, (int, np.integer)) and value >= least):
            raise ValueError(f"airfoil_c_grid: {name} = {value} must be an integer >= {least}")
    if cells not in ("quadrilaterals", "triangles"):
        raise ValueError(f"airfoil_c_grid: cells = {cells!r} must be 'quadrilaterals' or 'triangles'")
    if not (0 < wall_spacing < 0.01 and farfield_chords >= 2):
        raise ValueError(f"airfoil_c_grid: wall_spacing = {wall_spacing} must be in (0, 0.01) chords and "
                         f"farfield_chords = {farfield_chords} >= 2")
    wall, wake = _c_curve(section, surface_points, wake_nodes, farfield_chords)
    curve = np.vstack([wake[::-1], wall, wake])  # the lower cut, the wall from TE to TE, the upper cut
    n_cut = len(wake) + 1                         # a cut's nodes, the trailing edge's included
    rays = _ray_directions(curve, n_cut)
    lengths = _ray_lengths(curve, rays, farfield_chords)
    along = np.diff(wake[:, 0], prepend=1.0)      # the wake's spacing, growing from the wall's last
    growth = np.r_[1.0, along / along[0]]         # by the cut's node, the trailing edge first
    first = np.full(len(curve), wall_spacing)
    first[:n_cut] = wall_spacing * growth[::-1]
    first[-n_cut:] = wall_spacing * growth
    ends = _spread_ends(curve + rays * lengths[:, None], farfield_chords)
    grid = np.empty((len(curve), normal_nodes, 2))
    for i, (p, d, length, h, end) in enumerate(zip(curve, rays, lengths, first, ends)):
        # (a first interval above the even one gives ratio 1: even steps, scaled to the length below)
        ratio = progression_ratio(length, normal_nodes - 1, min(h, length / (normal_nodes - 1)))
        steps = h * ratio ** np.arange(normal_nodes - 1)
        s = np.concatenate([[0.0], np.cumsum(steps)])
        s *= length / s[-1]  # the progression's sum is the length to the root's tolerance: exactly so
        # the ray within a fraction of a chord of the wall, then the straight line to the spread end
        bend = -np.expm1(-s / BEND_LENGTH)
        grid[i] = p + np.outer((1.0 - bend) * s, d) + np.outer(bend * s / length, end - p)
    return _cells(grid, n_cut, len(wall), cells)


def _c_curve(section, surface_points: int, wake_nodes: int, farfield: float):
    """The wall from the trailing edge under the lower surface, round the leading edge and over the
    upper one back to the trailing edge (both ends the trailing edge), and the wake cut from the
    node after the trailing edge to the outflow, its spacing growing from the wall's last."""
    outline = section_points(section, surface_points)  # TE, upper to LE, lower (without TE)
    upper = outline[:surface_points]                      # TE -> LE
    lower = np.vstack([outline[surface_points - 1:], outline[:1]])  # LE -> TE
    wall = np.vstack([lower[::-1], upper[::-1][1:]])      # TE -> lower -> LE -> upper -> TE
    h = np.linalg.norm(upper[1] - upper[0])
    ratio = progression_ratio(farfield, wake_nodes - 1, h)
    x = 1.0 + np.cumsum(h * ratio ** np.arange(wake_nodes - 1))
    x[-1] = 1.0 + farfield
    return wall, np.c_[x, np.zeros_like(x)]


def _ray_directions(curve: np.ndarray, n_cut: int) -> np.ndarray:
    """Unit directions off the curve into the flow: the normal (the curve runs clockwise about the
    airfoil, so the flow is on its left), its downstream component removed (see the module's note);
    straight down and up off the cut's two sides."""
    tangent = np.gradient(curve, axis=0)
    normal = np.c_[-tangent[:, 1], tangent[:, 0]]
    normal[:, 0] = np.minimum(normal[:, 0], 0.0)
    normal[:n_cut], normal[-n_cut:] = [0.0, -1.0], [0.0, 1.0]
    return normal / np.linalg.norm(normal, axis=1)[:, None]


def _ray_lengths(curve: np.ndarray, rays: np.ndarray, R: float) -> np.ndarray:
    """Distance along each ray to the far field: the half circle of radius R about the trailing edge
    ahead of it (x < 1), the lines y = +-R behind it."""
    p = curve - [1.0, 0.0]
    # circle: |p + t d| = R, the positive root
    b = np.einsum("ij,ij->i", p, rays)
    t_circle = -b + np.sqrt(b * b - (np.einsum("ij,ij->i", p, p) - R * R))
    t_line = (R - np.abs(p[:, 1])) / np.maximum(np.abs(rays[:, 1]), 1e-300)
    behind = p[:, 0] + t_circle * rays[:, 0] > 0.0
    return np.where(behind, t_line, t_circle)


def _spread_ends(ends: np.ndarray, R: float, spread: float = 0.5) -> np.ndarray:
    """The rays' ends moved along the far field halfway to an even spacing: the rays behind the wall
    are parallel, and ending where they start they would carry the trailing edge's spacing (1e-4 of a
    chord) out to the far field in cells of aspect ratio 1e5."""
    x, y = ends[:, 0] - 1.0, ends[:, 1]
    lower, upper = (x >= 0) & (y < 0), (x >= 0) & (y > 0)
    arc = (-0.5 * np.pi - np.arctan2(y, x)) % (2 * np.pi)
    t = np.where(lower, R - x, np.where(upper, R + np.pi * R + x, R + R * np.clip(arc, 0.0, np.pi)))
    total = (2.0 + np.pi) * R
    t = (1.0 - spread) * t + spread * np.linspace(0.0, total, len(t))
    points = np.empty_like(ends)
    on_lower, on_upper = t <= R, t >= R + np.pi * R
    points[on_lower] = np.c_[1.0 + R - t[on_lower], np.full(on_lower.sum(), -R)]
    points[on_upper] = np.c_[1.0 + t[on_upper] - R - np.pi * R, np.full(on_upper.sum(), R)]
    front = ~(on_lower | on_upper)
    angle = -0.5 * np.pi - (t[front] - R) / R
    points[front] = np.c_[1.0 + R * np.cos(angle), R * np.sin(angle)]
    return points


def _cells(grid: np.ndarray, n_cut: int, n_wall: int, cells: str) -> Mesh:
    """The grid's quadrilaterals, or those cut along their shorter diagonal; the cut's two sides one
    set of nodes; the wall's and the far field's edges (the outer line and the two outflow lines)."""
    ni, nj = grid.shape[:2]
    index = np.arange(ni * nj).reshape(ni, nj)
    index[ni - n_cut:, 0] = index[:n_cut, 0][::-1]  # the upper cut's nodes are the lower cut's
    quads = np.stack([index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]], axis=-1).reshape(-1, 4)
    flat = grid.reshape(-1, 2)
    elements = quads
    if cells == "triangles":
        d02 = np.linalg.norm(flat[quads[:, 0]] - flat[quads[:, 2]], axis=1)
        d13 = np.linalg.norm(flat[quads[:, 1]] - flat[quads[:, 3]], axis=1)
        short02 = (d02 <= d13)[:, None]
        elements = np.vstack([np.where(short02, quads[:, [0, 1, 2]], quads[:, [0, 1, 3]]),
                              np.where(short02, quads[:, [0, 2, 3]], quads[:, [1, 2, 3]])])
    # in grid order every cell is anticlockwise: each corner turns left (a quadrilateral: convex)
    bad = np.zeros(len(elements), bool)
    n = elements.shape[1]
    for k in range(n):  # (a triangle's three corners are one test; a quadrilateral's four are convexity)
        a, b, c = (flat[elements[:, (k + j) % n]] for j in range(3))
        bad |= np.cross(b - a, c - a) <= 0
    folded = np.flatnonzero(bad)
    if len(folded):
        raise ValueError(f"airfoil_c_grid: {len(folded)} cells fold over or are not convex (crossing grid lines), "
                         f"the first at {flat[elements[folded[0]]].mean(axis=0)}: the section's rays cross")
    wall_i = np.arange(n_cut - 1, n_cut - 1 + n_wall - 1)
    wall = np.c_[index[wall_i, 0], index[wall_i + 1, 0]]
    outer = np.vstack([np.c_[index[:-1, -1], index[1:, -1]],
                       np.c_[index[0, :-1], index[0, 1:]], np.c_[index[-1, :-1], index[-1, 1:]]])
    used = np.unique(index)  # the upper cut's own row is not among them
    lookup = np.zeros(ni * nj, dtype=np.int64)
    lookup[used] = np.arange(len(used))
    mesh = Mesh(flat[used], lookup[elements], lookup[np.vstack([wall, outer])],
                np.r_[np.zeros(len(wall), int), np.ones(len(outer), int)],
                {"wall": 0, "farfield": 1}, {"wall": "wall", "farfield": "farfield"})
    return rcm(mesh)
