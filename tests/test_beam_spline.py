"""structure.beam_spline: a stick's modes on surface points, against exact rigid motions and the
stick's own finite elements between the grids the spline uses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from aeroarma.structure.beam_spline import axis_order, beam_spline_modes


def test_rigid_motions_carry_exactly():
    """u = c + w x x, r = w at a wavy stick: every surface point moves as c + w x p, every normal
    turns as w x n (round-off)."""
    rng = np.random.default_rng(3)
    x = np.c_[np.zeros(7), np.linspace(0, 4, 7), np.zeros(7)] + rng.normal(0, 0.02, (7, 3))
    c, w = rng.normal(size=(2, 3))
    shapes = np.concatenate([c + np.cross(w, x), np.tile(w, (7, 1))], axis=1)[:, None, :]
    points = rng.uniform([-1, -1, -0.2], [2, 5, 0.2], (80, 3))
    normal = rng.normal(size=(80, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    on = beam_spline_modes(x[::-1], shapes[::-1], dict(points=points, normal=normal, area=np.ones(80)))
    np.testing.assert_allclose(on.phi[:, 0], c + np.cross(w, points), atol=1e-13)
    np.testing.assert_allclose(on.dnormal[:, 0], np.cross(w, normal), atol=1e-14)


def test_between_grids_it_is_the_beam(tmp_path):
    """A cantilever of 20 CBARs solved from its deck; the spline through every other grid gives the
    skipped grids' bending deflection of the first two modes within 2e-4 of the largest (the
    Hermite cubic of the grids' deflections and slopes, the beam element's own shape)."""
    pytest.importorskip("pyNastran")
    from pyNastran.bdf.bdf import BDF
    from aeroarma.structure.nastran.deck_model import solve_deck_modes
    lines = [f"GRID,{k + 1},,0.,{k * 0.1},0.,,1256" for k in range(21)]  # bending in y-z: T3 and R1
    lines += [f"CBAR,{k + 1},1,{k + 1},{k + 2},1.,0.,0." for k in range(20)]
    lines += ["PBAR,1,1,1e-3,2e-7,2e-7,1e-7", "MAT1,1,7e10,2.6e10,,2700.", "PARAM,COUPMASS,1", "SPC1,1,123456,1",
              "EIGRL,1,,,2"]
    path = tmp_path / "stick.bdf"
    path.write_text("SOL 103\nCEND\nSPC = 1\nMETHOD = 1\nBEGIN BULK\n" + "\n".join(lines) + "\nENDDATA\n")
    model = BDF(debug=None)
    model.read_bdf(str(path), xref=True, punch=False)
    modes = solve_deck_modes(model, path).modes
    positions = np.c_[np.zeros(21), np.arange(21) * 0.1, np.zeros(21)]
    shapes = np.moveaxis(modes.data, 0, 1)                       # (grids, modes, 6); CD = basic
    used, skipped = np.arange(0, 21, 2), np.arange(1, 21, 2)
    on = beam_spline_modes(positions[used], shapes[used], dict(points=positions[skipped],
                                                               normal=np.tile([0, 0, 1.0], (10, 1)), area=np.ones(10)))
    error = np.abs(on.phi[:, :, 2] - shapes[skipped, :, 2]).max(axis=0) / np.abs(shapes[:, :, 2]).max(axis=0)
    assert error.max() < 2e-4, error  # 3e-6 and 1e-4: the cubic's h^4 error


def test_order_and_refusals():
    x = np.array([[0, 2.0, 0], [0, 0, 0], [0, 1.0, 0]])
    assert axis_order(x).tolist() in ([1, 2, 0], [0, 2, 1])
    surface = dict(points=np.zeros((1, 3)), normal=np.array([[0, 0, 1.0]]), area=np.ones(1))
    with pytest.raises(ValueError, match="at least 2 grids"):
        beam_spline_modes(x[:1], np.zeros((1, 1, 6)), surface)
    with pytest.raises(ValueError, match="two spline grids at one position"):
        beam_spline_modes(np.array([x[0], x[0]]), np.zeros((2, 1, 6)), surface)
