"""The typical section's flutter density through cfd.fmu with each wall, for sections of several
thicknesses at Mach 2, against linear supersonic theory: what share of the thick sections'
discrepancy the transpiration wall carries.

    python bench/wall_thickness_study.py [--tm] [--json FILE] [--out DIR]

Sections: models/typical_section_cfd (NACA 0012, the blunt nose), its 3% biconvex variant and
models/typical_section_biconvex12_cfd (12% biconvex, sharp edges). For each, `aeroarma flutter`'s
study with [aerodynamics] wall = "transpiration" and "moving" (the ARMA surrogate's flutter density,
and TM's with --tm), and the flutter density of first-order linear supersonic theory
(cfd.linear_theory, thin: thickness is outside it; first order in the frequency, k about 0.07 here)
for the same structure, with piston theory's beside it. Printed: a markdown table (each density,
the moving wall against the transpiration wall, each against linear theory) and the seconds of each
run. The sweep's densities are 0.3 to 1.0 kg/m^3 for every section (the case's range is the NACA
0012's; the thin sections flutter near linear theory's density). About 15 minutes on 2 cores (40 minutes with --tm).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "master"))

from aeroarma.aeroelastic import coupled  # noqa: E402
from aeroarma.aeroelastic.flutter import flutter_study  # noqa: E402
from aeroarma.aeroelastic.model import make_model  # noqa: E402
from aeroarma.case import load_case  # noqa: E402
from aeroarma.cfd.linear_theory import section_forces_first_order  # noqa: E402

SECTIONS = [
    ("NACA 0012", "models/typical_section_cfd", {}),
    ("biconvex 3%", "models/typical_section_biconvex12_cfd", {"thickness": 0.03}),
    ("biconvex 12%", "models/typical_section_biconvex12_cfd", {}),
]


def linear_theory_matrices(case) -> tuple[np.ndarray, np.ndarray]:
    """fa = rho (E q + D qdot) of first-order linear theory for the case's typical section (SI)."""
    section, flow = case["typical_section"], case["flow"]
    b, a = section["semichord"], section["elastic_axis"]
    speed = flow["mach"] * flow["speed_of_sound"]

    def forces(omega, coordinate):
        unit = [0.0, 0.0]
        unit[coordinate] = 1.0
        return section_forces_first_order(flow["mach"], 2 * b, (1 + a) * b, omega, unit[0], unit[1], speed=speed)

    E = np.array([forces(0.0, j).real for j in range(2)]).T
    D = np.array([((forces(1.0, j) - forces(0.0, j)) / 1j).real for j in range(2)]).T
    return E, D


def linear_theory_flutter(case) -> float:
    model = make_model(case)
    E, D = linear_theory_matrices(case)
    grid = np.linspace(1e-3, 10 * max(case["sweep"]["densities"]), 4000)
    return coupled.continuous_flutter(lambda r: coupled.continuous_matrix(model.M, model.C, model.K, E, D, r),
                                      grid).density


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tm", action="store_true", help="also time-march through cfd.fmu (TM's flutter density)")
    parser.add_argument("--json", type=Path, help="write the rows to this file")
    parser.add_argument("--out", type=Path, help="keep the runs' folders here (default: a temporary folder)")
    args = parser.parse_args()
    rows = []
    print("| section | wall | ARMA flutter density [kg/m^3] | TM | linear theory | piston theory | ARMA vs linear theory | "
          "moving vs transpiration | seconds |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as scratch:
        base = args.out or Path(scratch)
        for name, case_dir, geometry in SECTIONS:
            by_wall = {}
            for wall in ("transpiration", "moving"):
                case = load_case(case_dir)
                case["geometry"].update(geometry)
                case["aerodynamics"]["wall"] = wall
                # the thin sections flutter near linear theory's density, above the NACA 0012's range
                case["sweep"]["densities"] = [float(r) for r in np.linspace(0.3, 1.0, 8)]
                theory = linear_theory_flutter(case)
                start = time.perf_counter()
                study = flutter_study(case, base / f"{name.replace(' ', '_').replace('%', '')}_{wall}", tm=args.tm)
                seconds = time.perf_counter() - start
                density = study.result["flutter_density"]
                by_wall[wall] = density["arma"]
                row = dict(section=name, wall=wall, arma=density["arma"], tm=density.get("tm"), linear_theory=theory,
                           piston_theory=density.get("piston_theory"), seconds=seconds)
                rows.append(row)
                if density["arma"] is None:
                    print(f"| {name} | {wall} | no flutter in the densities | | {theory:.4f} | | | | {seconds:.0f} |")
                    continue
                versus = (density["arma"] - theory) / theory
                walls = (by_wall["moving"] / by_wall["transpiration"] - 1) if wall == "moving" and by_wall.get(
                    "transpiration") else math.nan
                tm = f"{row['tm']:.4f}" if row["tm"] else "-"
                piston = f"{row['piston_theory']:.4f}" if row["piston_theory"] else "-"
                print(f"| {name} | {wall} | {density['arma']:.4f} | {tm} | {theory:.4f} | {piston} | {versus:+.2%} | "
                      f"{'' if math.isnan(walls) else f'{walls:+.2%}'} | {seconds:.0f} |", flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
