"""Compare a flutter run of models/nastran_plate_2mode with NASTRAN's SOL 145 answers.

Reads the F06 flutter summaries with pyNastran's reader (pyNastran.f06.parse_flutter), finds where
each mode's damping g crosses zero (linear interpolation between the two summary points that bracket
it, in velocity, density and frequency), and prints them beside the run's flutter.json when one is
given:

    python bench/nastran_flutter_compare.py [RUN_DIR] [--f06 models/nastran_plate_2mode/0012_flutter.f06 ...]
"""

from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path

import numpy as np

CASE = Path(__file__).resolve().parents[1] / "models" / "nastran_plate_2mode"
DEFAULT_F06 = [CASE / "0012_flutter.f06", CASE / "0012_flutter2.f06"]
# the columns of FlutterResponse.results
KFREQ, DENSITY, MACH, VELOCITY, DAMPING, FREQUENCY = 0, 2, 3, 4, 5, 6


def crossings(f06: Path) -> list[dict]:
    """Every zero-damping crossing (stable to unstable) of every mode of every subcase of an F06."""
    from pyNastran.f06.parse_flutter import make_flutter_response
    logging.getLogger("pyNastran").setLevel(logging.ERROR)
    found = []
    for subcase, response in make_flutter_response(str(f06), f06_units="si", out_units="si").items():
        for mode, rows in enumerate(response.results, start=1):
            g = rows[:, DAMPING]
            for i in np.flatnonzero((g[:-1] < 0) & (g[1:] >= 0)):
                t = -g[i] / (g[i + 1] - g[i])
                value = lambda column: float(rows[i, column] + t * (rows[i + 1, column] - rows[i, column]))
                found.append(dict(f06=f06.name, subcase=int(subcase), mode=mode, velocity=value(VELOCITY),
                                  density=value(DENSITY), frequency_hz=value(FREQUENCY), mach=value(MACH)))
    return found


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", nargs="?", type=Path, help="a finished run's folder (its flutter.json)")
    parser.add_argument("--f06", nargs="+", type=Path, default=DEFAULT_F06)
    args = parser.parse_args(argv)
    references = [c for f06 in args.f06 for c in crossings(f06)]
    for c in references:
        print(f"{c['f06']}: mode {c['mode']} g = 0 at V = {c['velocity']:.3f} m/s, rho = {c['density']:.5f} kg/m^3, "
              f"f = {c['frequency_hz']:.4f} Hz (Mach {c['mach']:g})")
    if args.run:
        result = json.loads((args.run / "flutter.json").read_text())
        rho, frequency = result["flutter_density"]["arma"], result["flutter_frequency_hz"]["arma"]
        case = json.loads((args.run / "run.json").read_text()) if (args.run / "run.json").exists() else {}
        print(f"run: ARMA flutter density {rho:.5f} kg/m^3 at {frequency:.4f} Hz ({case.get('case', args.run)})")
        for c in references:
            print(f"  against {c['f06']}: density {100 * (rho / c['density'] - 1):+.2f}%, "
                  f"frequency {100 * (frequency / c['frequency_hz'] - 1):+.2f}%")


if __name__ == "__main__":
    main()
