"""Iterations to converge 8 orders, implicit against explicit (forward Euler, local time steps at
CFL 0.9), with the first-order scheme, where explicit stepping is stable: the wedge at M 2 and NACA
0012 transonic. Prints a table (docs/benchmarks.md).

    python bench/cfd_explicit_vs_implicit.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "master"))

from aeroarma.cfd.solver import CflRamp, SolverConfig, EulerSolver, run  # noqa: E402
from aeroarma.cfd.steady import build_mesh  # noqa: E402
from aeroarma.case import load_steady_case  # noqa: E402


def main() -> None:
    print("| case | nodes | explicit steps | explicit [s] | implicit iterations | implicit [s] | ratio of iterations |")
    print("|---|---|---|---|---|---|---|")
    for folder in ("wedge_m2", "naca0012_transonic"):
        case = load_steady_case(ROOT / "models" / folder)
        mesh = build_mesh(case["geometry"])
        flow = case["flow"]
        runs = {}
        for explicit, ramp, cap in ((True, CflRamp(0.9, 0.9, 1.0), 200000), (False, CflRamp(5, 1000, 1.3), 5000)):
            solver = EulerSolver(mesh, SolverConfig(mach=flow["mach"], alpha_deg=flow["alpha_deg"], order=1))
            t = time.perf_counter()
            history = run(solver, cap, ramp, orders=8, explicit=explicit)
            runs[explicit] = (len(history.residuals), time.perf_counter() - t, history.stopped)
        (ne, te, se), (ni, ti, si) = runs[True], runs[False]
        print(f"| {folder} | {len(mesh.points)} | {ne} ({se}) | {te:.1f} | {ni} ({si}) | {ti:.1f} | {ne / ni:.0f} |",
              flush=True)


if __name__ == "__main__":
    main()
