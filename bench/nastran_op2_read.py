"""Reading a 100k-grid SOL 103 result through `[structure] model = "nastran"`'s reader (the
target: under 10 s).

Builds, in a temporary folder, a deck of GRIDS grids on a flat rectangle (every other grid with its
output in a rotated rectangular CD system, or with --cylindrical a cylindrical one; EIGRL with
NORM = MASS) and an OP2 of MODES real
eigenvectors at them (random single-precision components, as NASTRAN writes them) with pyNastran
1.4.1's OP2 writer (structure.nastran.op2_writer: its modal table is marked as a displacement table,
code 1, and would read back as displacements; the eigenvector code 7 is set there). It checks that
the file reads back as real eigenvectors with the frequencies written (to single precision) and the
components written, exactly. Then it times structure.nastran.files.read_modes (the case's code
path) beside pyNastran's bare read_bdf and read_op2 of the same files, each the best of REPEAT:

    OMP_NUM_THREADS=1 python bench/nastran_op2_read.py [--grids 100000] [--modes 4] [--repeat 3] [--cylindrical]
"""

from __future__ import annotations

import argparse
import logging
import tempfile
import time
from pathlib import Path

import numpy as np

from aeroarma.structure.nastran.files import read_modes
from aeroarma.structure.nastran.op2_writer import write_eigenvector_op2

ROTATED_CD = 1              # the system the odd grids give their output in


def write_deck(path: Path, grids: int, card: str = "CORD2R") -> None:
    """A SOL 103 deck: grids on a 1000 x (grids / 1000) grid of 1 cm spacing, odd ones with CD 1 (a
    CORD2R or CORD2C whose z axis is basic z turned 30 degrees about x)."""
    columns = 1000
    ids = np.arange(1, grids + 1)
    x, y = (ids - 1) % columns * 0.01, (ids - 1) // columns * 0.01
    lines = ["SOL 103", "CEND", "SUBCASE 1", "  METHOD = 1", "  DISP = ALL", "BEGIN BULK",
             "EIGRL,1,,,4,,,,MASS",
             # z turned 30 degrees about x: origin, a point on z, a point in the x-z plane
             f"{card},{ROTATED_CD},0,0.,0.,0.,0.,{-np.sin(np.pi / 6):.16f},{np.cos(np.pi / 6):.16f},",
             ",1.,0.,0."]
    lines += [f"GRID,{i},,{xi:.2f},{yi:.2f},0.,{ROTATED_CD if i % 2 else ''}" for i, xi, yi in zip(ids, x, y)]
    lines.append("ENDDATA")
    path.write_text("\n".join(lines) + "\n")


def write_op2(path: Path, grids: int, frequencies_hz: np.ndarray, seed: int = 0) -> np.ndarray:
    """Random real eigenvectors at GRIDs 1..grids (subcase 1); returns them as written (float32)."""
    data = np.random.default_rng(seed).standard_normal((len(frequencies_hz), grids, 6))
    return write_eigenvector_op2(path, np.arange(1, grids + 1), data, (2 * np.pi * frequencies_hz) ** 2)


def best_time(function, repeat: int):
    """The smallest wall time of `repeat` calls [s] and the last call's result."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return min(times), result


def check_read_back(path: Path, data: np.ndarray, frequencies_hz: np.ndarray) -> None:
    """The OP2 reads back as real eigenvectors with the written components and eigenvalues."""
    from pyNastran.op2.op2 import OP2
    op2 = OP2(debug=None)
    op2.read_op2(str(path), build_dataframe=False)
    tables = [t for t in op2.eigenvectors.values() if type(t).__name__ == "RealEigenvectorArray"]
    assert len(tables) == 1 and not op2.displacements, "the OP2 does not read back as real eigenvectors"
    np.testing.assert_array_equal(tables[0].data, data)
    omega2 = np.float32((2 * np.pi * frequencies_hz) ** 2)
    np.testing.assert_array_equal(np.float32(tables[0].eigns), omega2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, default=100_000)
    parser.add_argument("--modes", type=int, default=4)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--cylindrical", action="store_true", help="CD 1 a CORD2C (default: a CORD2R)")
    args = parser.parse_args()
    logging.getLogger("pyNastran").setLevel(logging.ERROR)
    from pyNastran.bdf.bdf import BDF
    from pyNastran.op2.op2 import OP2
    frequencies = np.linspace(1.5, 12.0, args.modes)
    with tempfile.TemporaryDirectory() as folder:
        deck, result = Path(folder) / "big.bdf", Path(folder) / "big.op2"
        write_deck(deck, args.grids, "CORD2C" if args.cylindrical else "CORD2R")
        data = write_op2(result, args.grids, frequencies)
        check_read_back(result, data, frequencies)

        def bare_bdf():
            model = BDF(debug=None)
            model.read_bdf(str(deck), xref=True, punch=False)
            return model

        def bare_op2():
            model = OP2(debug=None)
            model.read_op2(str(result), build_dataframe=False, skip_undefined_matrices=True)
            return model

        t_bdf, _ = best_time(bare_bdf, args.repeat)
        t_op2, _ = best_time(bare_op2, args.repeat)
        t_read, modes = best_time(lambda: read_modes(deck, result, "m-kg-s"), args.repeat)
        assert modes.shapes.shape == (args.grids, args.modes, 6)
        np.testing.assert_allclose(modes.frequencies_hz, frequencies, rtol=1e-6)  # float32 eigenvalues
        written = np.moveaxis(data, 0, 1).astype(float)                # (grids, modes, 6)
        np.testing.assert_array_equal(modes.shapes[1::2], written[1::2])  # even ids: CD 0
        c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
        axes = np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])    # CD 1's x, y, z in the basic system
        for part in (slice(0, 3), slice(3, 6)):
            turned, local = modes.shapes[::2, :, part], written[::2, :, part]
            if args.cylindrical:  # the axial component along the system's z; the lengths kept
                np.testing.assert_allclose(turned @ axes[2], local[..., 2], atol=1e-12)
                np.testing.assert_allclose(np.linalg.norm(turned, axis=-1), np.linalg.norm(local, axis=-1),
                                           rtol=1e-12)
            else:
                np.testing.assert_allclose(turned, local @ axes, atol=1e-12)
        print(f"grids {args.grids} (odd ones with CD 1, a {'CORD2C' if args.cylindrical else 'CORD2R'}), "
              f"modes {args.modes}, BDF {deck.stat().st_size / 1e6:.1f} MB, "
              f"OP2 {result.stat().st_size / 1e6:.1f} MB (best of {args.repeat})")
        print(f"pyNastran read_bdf (xref) {t_bdf:.2f} s, read_op2 {t_op2:.3f} s")
        print(f"read_modes (the case's reader: both files, CD to basic, SI) {t_read:.2f} s "
              f"({'under' if t_read < 10 else 'NOT under'} the 10 s target)")


if __name__ == "__main__":
    main()
