"""The two eigensolvers of decks solved here, timed against each other on one plate in the same run:
structure_core's dense solver and ARPACK on structure_core's sparse K and M
(structure.nastran.sparse_modes), on the free 2 x 1 plate of pyNastran's plate_py (t = 0.125 in,
steel, MID3) meshed n x n/2, ten modes.

    python bench/nastran_solver_scaling.py [--sizes 20 30 40 80]

Prints, per mesh: the DOFs with mass, each solver's wall time (the dense one only up to 2,600 DOFs
with mass), their largest frequency difference and the fourth elastic frequency.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "master"))

from pyNastran.bdf.bdf import BDF  # noqa: E402

from aeroarma.structure.nastran.deck_model import solve_deck_modes  # noqa: E402


def plate_deck(folder: Path, n: int) -> Path:
    """plate_py's plate as an n x n/2 CQUAD4 deck, free, EIGRL of ten modes."""
    nx, ny = n, n // 2
    node = lambda i, j: 1 + i + (nx + 1) * j  # noqa: E731
    lines = ["SOL 103", "CEND", "METHOD = 1", "BEGIN BULK"]
    lines += [f"GRID,{node(i, j)},,{2.0 * i / nx},{1.0 * j / ny},0." for j in range(ny + 1) for i in range(nx + 1)]
    lines += [f"CQUAD4,{1 + i + nx * j},1,{node(i, j)},{node(i + 1, j)},{node(i + 1, j + 1)},{node(i, j + 1)}"
              for j in range(ny) for i in range(nx)]
    lines += ["PSHELL,1,1,0.125,1,,1", "MAT1,1,2.9e7,,0.32,7.3315e-4", "EIGRL,1,,,10", "ENDDATA"]
    path = folder / f"plate_{n}.bdf"
    path.write_text("\n".join(lines) + "\n")
    return path


def timed(path: Path, dense_limit: int):
    model = BDF(debug=None)
    model.read_bdf(str(path), xref=True, punch=False)
    start = time.perf_counter()
    solution = solve_deck_modes(model, path, dense_limit=dense_limit)
    return solution, time.perf_counter() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[20, 30, 40, 80], help="chordwise elements n")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        for n in args.sizes:
            path = plate_deck(Path(folder), n)
            sparse, t_sparse = timed(path, 0)
            line = f"n {n:3d}: {sparse.analysis_dofs:6d} DOFs with mass; ARPACK {t_sparse:6.2f} s"
            if sparse.analysis_dofs <= 2600:
                dense, t_dense = timed(path, 10**9)
                f, g = dense.modes.omega_squared[6:], sparse.modes.omega_squared[6:]
                line += (f"; dense {t_dense:6.2f} s ({t_dense / t_sparse:5.1f} x); largest difference "
                         f"{np.abs(g / f - 1).max():.1e}")
            line += f"; fourth elastic mode {np.sqrt(sparse.modes.omega_squared[9]) / (2 * np.pi):.2f} Hz"
            print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
