"""Eigenvectors given in cylindrical and spherical CD systems read back in the basic system: decks
whose grids' modes are pure radial, tangential (polar, azimuthal) and axial unit motions in a
CORD2C, CORD1C, CORD2S, CORD1S of known axes, against the local unit vectors written out by hand."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyNastran")

from aeroarma.errors import CaseError  # noqa: E402
from aeroarma.structure.nastran.files import read_modes  # noqa: E402
from aeroarma.structure.nastran.frames import to_basic  # noqa: E402
from aeroarma.structure.nastran.op2_writer import write_eigenvector_op2  # noqa: E402

# the curvilinear system: origin (1, 2, 3), its z axis along basic x, its x axis along basic y (so its
# y axis is basic z): i = (0, 1, 0), j = (0, 0, 1), k = (1, 0, 0)
ORIGIN = np.array([1.0, 2.0, 3.0])
I, J, K = np.eye(3)[[1, 2, 0]]
SYSTEMS = {  # A (origin), B (on z), C (in the x-z plane, along +x): as points, or as GRIDs 91-93
    "CORD2C": "CORD2C,5,0,1.,2.,3.,2.,2.,3.,\n,1.,3.,3.",
    "CORD1C": "CORD1C,5,91,92,93\nGRID,91,,1.,2.,3.\nGRID,92,,2.,2.,3.\nGRID,93,,1.,3.,3.",
    "CORD2S": "CORD2S,5,0,1.,2.,3.,2.,2.,3.,\n,1.,3.,3.",
    "CORD1S": "CORD1S,5,91,92,93\nGRID,91,,1.,2.,3.\nGRID,92,,2.,2.,3.\nGRID,93,,1.,3.,3.",
}


def deck(tmp_path: Path, card: str, grids: list[tuple[int, int, tuple]]) -> Path:
    """A SOL 103 deck with the system and GRIDs (id, CP, x1 x2 x3), every one with CD 5."""
    lines = ["SOL 103", "CEND", "SUBCASE 1", "  METHOD = 1", "BEGIN BULK", "EIGRL,1,,,3,,,,MASS",
             SYSTEMS[card]]
    lines += [f"GRID,{nid},{cp},{float(x)!r},{float(y)!r},{float(z)!r},5" for nid, cp, (x, y, z) in grids]
    path = tmp_path / "frames.bdf"
    path.write_text("\n".join(lines + ["ENDDATA"]) + "\n")
    return path


def read_back(tmp_path, card, grids, local):
    """Write `local` (modes, grids, 6) in CD 5 to an OP2 and read both files; the modes' shapes."""
    bdf = deck(tmp_path, card, grids)
    write_eigenvector_op2(tmp_path / "frames.op2", [g[0] for g in grids], local, [1.0, 4.0, 9.0][:len(local)])
    return read_modes(bdf, tmp_path / "frames.op2", "m-kg-s")


def unit_modes(count: int, grids: int) -> np.ndarray:
    """Mode k: unit translation along local axis k and unit rotation about it, at every grid."""
    local = np.zeros((count, grids, 6))
    for k in range(count):
        local[k, :, k] = local[k, :, 3 + k] = 1.0
    return local


@pytest.mark.parametrize("card", ["CORD2C", "CORD1C"])
def test_cylindrical_radial_tangential_axial(tmp_path, card):
    # (r, theta [deg], z) of each grid; grids 1-3 placed in the system itself (CP 5), grid 4 in basic
    rtz = [(2.0, 30.0, 0.5), (1.5, 135.0, -1.0), (3.0, -60.0, 2.0)]
    grids = [(n + 1, 5, p) for n, p in enumerate(rtz)]
    theta4 = np.arctan2(-0.7, 0.4)                  # grid 4: local (x, y, z) = (0.4, -0.7, 0.25)
    grids.append((4, 0, tuple(ORIGIN + 0.4 * I - 0.7 * J + 0.25 * K)))
    thetas = np.radians([t for _, t, _ in rtz] + [np.degrees(theta4)])
    modes = read_back(tmp_path, card, grids, unit_modes(3, 4))
    radial = np.cos(thetas)[:, None] * I + np.sin(thetas)[:, None] * J
    tangential = -np.sin(thetas)[:, None] * I + np.cos(thetas)[:, None] * J
    for k, expected in enumerate([radial, tangential, np.tile(K, (4, 1))]):
        np.testing.assert_allclose(modes.shapes[:, k, :3], expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(modes.shapes[:, k, 3:], expected, rtol=0, atol=1e-12)
    positions = [ORIGIN + r * (np.cos(np.radians(t)) * I + np.sin(np.radians(t)) * J) + z * K for r, t, z in rtz]
    np.testing.assert_allclose(modes.positions[:3], positions, rtol=0, atol=1e-12)


@pytest.mark.parametrize("card", ["CORD2S", "CORD1S"])
def test_spherical_radial_polar_azimuthal(tmp_path, card):
    # (r, theta from the system's z [deg], phi about z from its x-z plane [deg])
    rtp = [(2.0, 40.0, 30.0), (1.0, 120.0, -100.0), (2.5, 90.0, 200.0)]
    grids = [(n + 1, 5, p) for n, p in enumerate(rtp)]
    modes = read_back(tmp_path, card, grids, unit_modes(3, 3))
    t, p = (np.radians([g[k] for g in rtp])[:, None] for k in (1, 2))
    radial = np.sin(t) * np.cos(p) * I + np.sin(t) * np.sin(p) * J + np.cos(t) * K
    polar = np.cos(t) * np.cos(p) * I + np.cos(t) * np.sin(p) * J - np.sin(t) * K
    azimuthal = -np.sin(p) * I + np.cos(p) * J
    for k, expected in enumerate([radial, polar, azimuthal]):
        np.testing.assert_allclose(modes.shapes[:, k, :3], expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(modes.shapes[:, k, 3:], expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(modes.positions, ORIGIN + np.array([r for r, _, _ in rtp])[:, None] * radial,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(modes.frequencies_hz, np.sqrt([1.0, 4.0, 9.0]) / (2 * np.pi), rtol=1e-7)


def test_a_general_system_is_refused_by_name():
    """CORD3G (pyNastran 1.4.1 reads none from a deck: a stand-in deck object carries one)."""
    from types import SimpleNamespace
    bdf = SimpleNamespace(nodes={1: SimpleNamespace(cd=0), 2: SimpleNamespace(cd=6)},
                          coords={6: SimpleNamespace(type="CORD3G")})
    with pytest.raises(CaseError, match=r"'deck.bdf': GRID 2 gives its output in CD 6 \(CORD3G\)"):
        to_basic(bdf, np.array([1, 2]), np.zeros((2, 3)), np.zeros((1, 2, 6)), Path("deck.bdf"))
