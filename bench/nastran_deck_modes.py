"""NASTRAN decks solved here against NASTRAN's own answers, mode by mode: the table of
docs/validation_nastran.md ("Modes solved from the deck").

    python bench/nastran_deck_modes.py [--markdown]

For each public deck (models/pt145, models/bah_plane, models/nastran_plate_2mode and the references
of models/nastran_decks) the deck is solved by structure.nastran.deck_model and each mode's frequency
and generalized mass are printed beside NASTRAN's (its F06's real eigenvalue table or its OP2), with
the relative differences and the solve's wall time.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "master"))

from pyNastran.bdf.bdf import BDF  # noqa: E402

from aeroarma.structure.nastran.deck_model import solve_deck_modes  # noqa: E402
from aeroarma.structure.rigid_modes import rigid_mode_count  # noqa: E402
from aeroarma.structure.nastran.files import read_reference  # noqa: E402

MODELS = Path(__file__).resolve().parents[1] / "models"
DECKS = [  # name, deck, reference, NASTRAN
    ("pt145", MODELS / "pt145" / "pt145.bdf", MODELS / "pt145" / "pt145.f06", "MSC (PT145 test problem)"),
    ("bah_plane", MODELS / "bah_plane" / "bah_plane.bdf", MODELS / "bah_plane" / "bah_plane.f06", "MSC 2005"),
    ("nastran_plate_2mode", MODELS / "nastran_plate_2mode" / "0012_flutter.bdf",
     MODELS / "nastran_plate_2mode" / "0012_flutter.f06", "MSC 2005r2"),
    ("beam_modes", MODELS / "nastran_decks" / "beam_modes" / "beam_modes.dat",
     MODELS / "nastran_decks" / "beam_modes" / "beam_modes.f06", "Simcenter 2019"),
    ("sdof_crod", MODELS / "nastran_decks" / "sdof_crod" / "sdof_crod.bdf",
     MODELS / "nastran_decks" / "sdof_crod" / "sdof_crod_2014.op2", "MSC 2014"),
    ("plate_py", MODELS / "nastran_decks" / "plate_py" / "plate_py.dat",
     MODELS / "nastran_decks" / "plate_py" / "plate_py.op2", "NX 10.3"),
]


def reference_modes(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """NASTRAN's eigenvalues and generalized masses (None where the file has none)."""
    _, eigenvalues, masses = read_reference(path)
    return eigenvalues, masses


def hz(omega_squared) -> np.ndarray:
    return np.sqrt(np.clip(omega_squared, 0.0, None)) / (2 * np.pi)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--markdown", action="store_true", help="print markdown tables")
    args = parser.parse_args(argv)
    for name, deck, reference, version in DECKS:
        model = BDF(debug=None)
        model.read_bdf(str(deck), xref=True, punch=False)
        start = time.perf_counter()
        solution = solve_deck_modes(model, deck)
        seconds = time.perf_counter() - start
        theirs, their_mass = reference_modes(reference)
        count = min(len(theirs), len(solution.modes.omega_squared))
        ours, our_mass = solution.modes.omega_squared[:count], solution.modes.generalized_mass[:count]
        print(f"\n{name} ({deck.name} against {reference.name}, {version}): {solution.free_dofs} free DOFs, "
              f"{solution.analysis_dofs} with mass, solved in {seconds:.2f} s")
        if args.markdown:
            print("\n| mode | NASTRAN [Hz] | here [Hz] | difference | NASTRAN's mass | here | difference |")
            print("|---|---|---|---|---|---|---|")
        rigid_count = rigid_mode_count(np.sort(theirs[:count]))
        for k in range(count):
            f_theirs, f_ours = hz(theirs[k]), hz(ours[k])
            rigid = k < rigid_count
            df = "rigid" if rigid else f"{f_ours / f_theirs - 1:+.2e}"
            m_theirs = their_mass[k] if their_mass is not None and k < len(their_mass) else np.nan
            dm = f"{our_mass[k] / m_theirs - 1:+.2e}" if np.isfinite(m_theirs) else "-"
            cells = [str(k + 1), f"{f_theirs:.6g}", f"{f_ours:.6g}", df, f"{m_theirs:.6g}", f"{our_mass[k]:.6g}", dm]
            print("| " + " | ".join(cells) + " |" if args.markdown else "  ".join(f"{c:>12}" for c in cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
