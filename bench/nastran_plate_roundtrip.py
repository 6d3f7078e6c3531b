"""What stands between a plate case's modes written as BDF + OP2 (pyNastran 1.4.1's writers) and a
bit-for-bit equal flutter result when they are read back as `[structure] model = "nastran"`,
measured on models/agard445 (or CASE):

A. the GRIDs of the plate's nodes written by pyNastran's BDF writer (large field, double) and read
   back: the positions' largest error;
B. the kept modes' w (as T3) and eigenvalues written by pyNastran's OP2 writer
   (structure.nastran.op2_writer) and read back by read_modes: the largest errors (single precision);
C. a double-precision table (size 8) through the same writer: whether it reads back;
D. the plate's generalized M and K (phi' M phi, phi' K phi of the computed modes) against the
   diagonal ones a NASTRAN result carries (unit masses, K = diag(omega^2));
E. the plate's piston surface (both faces of the airfoil, z = +-t/2, normals leaning with the
   thickness slope) against the CAERO1 boxes read_modes gives (flat, z = 0, normals +-z).

    OMP_NUM_THREADS=1 python bench/nastran_plate_roundtrip.py [CASE]
"""

from __future__ import annotations

import argparse
import logging
import tempfile
from pathlib import Path

import numpy as np

from aeroarma.case import load_case
from aeroarma.structure.nastran.files import read_modes
from aeroarma.structure.nastran.op2_writer import write_eigenvector_op2
from aeroarma.structure.plate_wing import build_wing_modes, kept_deflections

ROOT = Path(__file__).resolve().parents[1]


def write_plate_deck(path: Path, nodes: np.ndarray) -> None:
    """GRIDs 1..n at the plate's (x, y, 0) and EIGRL NORM = MASS, by pyNastran's BDF writer."""
    from pyNastran.bdf.bdf import BDF
    from pyNastran.bdf.case_control_deck import CaseControlDeck
    deck = BDF(debug=None)
    deck.sol = 103
    deck.case_control_deck = CaseControlDeck(["SUBCASE 1", "  METHOD = 1", "  DISP = ALL"])
    for nid, (x, y) in enumerate(nodes, start=1):
        deck.add_grid(nid, [float(x), float(y), 0.0])
    deck.add_eigrl(1, nd=1, norm="MASS")
    deck.write_bdf(str(path), size=16, is_double=True)


def double_precision_table(path: Path) -> str:
    """A size-8 (float64) eigenvector table through pyNastran's writer: what reading it gives."""
    import warnings
    from pyNastran.op2.op2 import OP2
    from pyNastran.op2.tables.oug.oug_eigenvectors import RealEigenvectorArray
    data = np.random.default_rng(0).standard_normal((1, 3, 6))
    table = RealEigenvectorArray.add_modal_case("OUGV1", np.column_stack([[1, 2, 3], [1, 1, 1]]), data, 1,
                                                np.array([1]), np.array([4.0]), np.array([2.0]), is_sort1=True,
                                                is_msc=False)
    table.table_code = table.data_code["table_code"] = 7
    table.size = table.data_code["size"] = 8
    op2 = OP2(debug=None)
    op2.set_mode("nx")
    op2.eigenvectors[1] = table
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        op2.write_op2(str(path), post=-1, endian=b"<", nastran_format="nx")
    try:
        back = OP2(debug=None)
        back.read_op2(str(path), build_dataframe=False)
    except Exception as error:  # what pyNastran raises on the file its writer wrote
        return f"does not read back: {type(error).__name__}: {error}"
    tables = list(back.eigenvectors.values())
    same = bool(tables) and np.array_equal(tables[0].data, data)
    return f"reads back, components {'bitwise equal' if same else 'NOT equal'}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case", nargs="?", default=str(ROOT / "models" / "agard445"))
    args = parser.parse_args()
    logging.getLogger("pyNastran").setLevel(logging.ERROR)
    wing = build_wing_modes(load_case(args.case))
    selection = wing.selection
    w = kept_deflections(wing.modes, selection)                     # (nodes, kept)
    omega2 = wing.modes.omega_squared[selection]
    with tempfile.TemporaryDirectory() as folder:
        deck, result = Path(folder) / "plate.bdf", Path(folder) / "plate.op2"
        write_plate_deck(deck, wing.mesh.nodes)
        data = np.zeros((len(selection), len(w), 6))
        data[:, :, 2] = w.T
        write_eigenvector_op2(result, np.arange(1, len(w) + 1), data, omega2)
        back = read_modes(deck, result, "m-kg-s")
        position_error = np.abs(back.positions[:, :2] - wing.mesh.nodes).max()
        t3_error = np.abs(back.shapes[:, :, 2] - w).max(axis=0) / np.abs(w).max(axis=0)
        omega2_error = np.abs(back.omega_squared / omega2 - 1)
        print(f"{args.case}: {len(w)} nodes, kept modes {(selection + 1).tolist()}")
        print(f"A. positions through the BDF (size 16, double): largest error {position_error:.3g} m, "
              f"bitwise {'equal' if np.array_equal(back.positions[:, :2], wing.mesh.nodes) else 'NOT equal'}")
        print(f"B. w through the OP2: largest error / largest |w| per mode {np.array2string(t3_error, precision=3)}; "
              f"eigenvalues' relative errors {np.array2string(omega2_error, precision=3)}; bitwise "
              f"{'equal' if np.array_equal(back.shapes[:, :, 2], w) else 'NOT equal'}")
        print(f"C. a double-precision (size 8) table through pyNastran's OP2 writer: "
              f"{double_precision_table(Path(folder) / 'double.op2')}")
    M, _, K = wing.matrices()
    print(f"D. plate M - I: largest {np.abs(M - np.eye(len(M))).max():.3g}; plate K - diag(omega^2): largest "
          f"{np.abs(K - np.diag(omega2)).max() / omega2.max():.3g} of the largest omega^2 (off the diagonal "
          f"{np.abs(K - np.diag(np.diag(K))).max():.3g}); a NASTRAN result carries diagonal M and K only")
    s = wing.surface
    tilt = np.degrees(np.arccos(np.clip(np.abs(s.normal[:, 2]), 0, 1)))
    print(f"E. plate piston surface: {len(s.area)} points, |z| up to {np.abs(s.points[:, 2]).max():.4g} m, normals "
          f"leaning up to {tilt.max():.3g} deg from +-z; CAERO1 boxes: z = 0, normals +-z")


if __name__ == "__main__":
    main()
