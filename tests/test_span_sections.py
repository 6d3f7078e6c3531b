"""Span sections of a 3D wing's surface (issue 18, part 7): the wall's triangles sliced at a span
station, against a swept, tapered wing surface built here with known fields."""

from __future__ import annotations

import numpy as np
import pytest

from aeroarma.cfd.sections import span_section
from aeroarma.geometry.planform import Planform

PLANFORM = Planform(0.558, 0.368, 0.762, 45.0)  # AGARD 445.6's planform [m]


def _wing_surface(chordwise: int = 60, spanwise: int = 24):
    """Upper and lower surfaces of the planform with a 4% symmetric section, as triangles, and the
    local chord fraction and span fraction of every node."""
    xi = 0.5 * (1 - np.cos(np.pi * np.arange(chordwise + 1) / chordwise))
    eta = np.linspace(0.0, 1.0, spanwise + 1)
    thickness = 0.2 * (0.2969 * np.sqrt(xi) - 0.1260 * xi - 0.3516 * xi ** 2 + 0.2843 * xi ** 3 - 0.1036 * xi ** 4)
    thickness[-1] = 0.0
    points, chord_fraction, span_fraction, triangles = [], [], [], []
    for sign in (1.0, -1.0):
        base = len(points)
        for j, e in enumerate(eta):
            x, y = PLANFORM.point(xi, e)
            z = sign * PLANFORM.chord(y) * thickness
            points.extend(np.c_[x, np.full_like(x, y), z])
            chord_fraction.extend(xi)
            span_fraction.extend(np.full_like(xi, e))
        n = len(xi)
        for j in range(spanwise):
            for i in range(chordwise):
                a, b, c, d = base + j * n + i, base + j * n + i + 1, base + (j + 1) * n + i + 1, base + (j + 1) * n + i
                triangles += [(a, b, c), (a, c, d)]
    return np.array(points), np.array(triangles), np.array(chord_fraction), np.array(span_fraction)


@pytest.mark.parametrize("fraction", [0.1, 0.5, 0.9])
def test_a_linear_field_is_cut_exactly(fraction):
    points, triangles, _, _ = _wing_surface()
    field = 2.0 * points[:, 0] - 3.0 * points[:, 1] + 5.0 * points[:, 2]
    y = fraction * PLANFORM.semispan
    for side in span_section(points, triangles, field, y, PLANFORM.leading_edge(y), PLANFORM.chord(y)):
        assert np.allclose(side.values, 2.0 * side.x - 3.0 * y + 5.0 * side.z, rtol=0, atol=1e-12)
        assert side.x_over_c[0] == pytest.approx(0.0, abs=1e-12) and side.x_over_c[-1] == pytest.approx(1.0, abs=1e-12)
        assert np.all(np.diff(side.x_over_c) >= 0)


def test_a_field_of_the_local_chord_fraction_is_smooth_along_the_cut_where_a_band_zig_zags():
    """A pressure-like field that depends on the local x/c only: the cut at 47% span follows it to
    the surface's interpolation error; the nodes of a 5% span band joined in global x (the old plot)
    jump by far more between neighbours."""
    points, triangles, xi, eta = _wing_surface()
    field = -np.cos(np.pi * xi) * np.exp(-3 * xi)  # a suction peak at the leading edge
    y = 0.47 * PLANFORM.semispan  # between two spanwise grid lines: the cut interpolates
    upper, lower = span_section(points, triangles, field, y, PLANFORM.leading_edge(y), PLANFORM.chord(y))
    for side in (upper, lower):
        exact = -np.cos(np.pi * side.x_over_c) * np.exp(-3 * side.x_over_c)
        assert np.abs(side.values - exact).max() < 2e-3  # measured 2.5e-4
    # between grid lines the plane crosses each quad's spanwise edge (61) and diagonal (60) once
    assert len(upper.x_over_c) == len(lower.x_over_c) == 121
    band = (np.abs(points[:, 1] - y) < 0.05 * PLANFORM.semispan) & (points[:, 2] >= 0)
    order = np.argsort(points[band, 0])
    jumps = np.abs(np.diff(field[band][order])).max()
    # measured: the band's neighbours jump by up to 0.23, the cut's by up to 0.036
    assert jumps > 5 * np.abs(np.diff(upper.values)).max()


def test_a_station_outside_the_wing_is_refused():
    points, triangles, _, _ = _wing_surface(8, 4)
    with pytest.raises(ValueError, match=r"the plane y = 2 does not cut the wall \(y from 0 to 0.762\)"):
        span_section(points, triangles, points[:, 0], 2.0, 0.0, 1.0)


def test_the_steady_command_writes_a_half_wing_s_span_sections(tmp_path):
    """models/cantilever_wing_steady (M 2, alpha 0, a symmetric section): three stations, each side
    from the leading to the trailing edge, and at alpha 0 the two sides alike (the unstructured
    mesh is not symmetric: they agree to its resolution)."""
    import csv
    from aeroarma.commands.cli import main
    out = tmp_path / "out"
    assert main(["steady", "models/cantilever_wing_steady", "--out", str(out)]) == 0
    with open(out / "surface_cp_sections.csv") as f:
        rows = list(csv.DictReader(f))
    assert {r["span_fraction"] for r in rows} == {"0.1", "0.5", "0.9"}
    for fraction in ("0.1", "0.5", "0.9"):
        sides = {}
        for side in ("upper", "lower"):
            picked = [r for r in rows if r["span_fraction"] == fraction and r["side"] == side]
            xi, cp = np.array([float(r["x_over_c"]) for r in picked]), np.array([float(r["cp"]) for r in picked])
            assert xi.min() < 0.01 and xi.max() > 0.99 and np.all(np.diff(xi) >= 0)
            sides[side] = (xi, cp)
        # aft of the nose (the coarse test mesh's wall size is 6% of the chord: there the sides
        # differ by up to 0.095 in Cp at 5% chord); measured up to 0.018 from 30% chord
        xi = np.linspace(0.3, 0.95, 14)
        upper, lower = (np.interp(xi, *sides[s]) for s in ("upper", "lower"))
        assert np.abs(upper - lower).max() < 0.03
        # the bow shock's compression at the nose, expansion along the chord (supersonic, t/c 12%)
        assert sides["upper"][1][:3].max() > 0.2 and np.interp(0.9, *sides["upper"]) < 0.0
    assert (out / "cp.png").stat().st_size > 10_000
