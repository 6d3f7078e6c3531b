"""The cost of a moving-mesh step against a transpiration step: cfd.fmu with each wall on the same
mesh, steady flow and inner solver, driven by the same small motion, in one run.

    python bench/moving_wall_cost.py [CASE ...] [--steps N]

Default cases: models/typical_section_cfd (2D, 12k nodes) and models/agard445_flutter (3D, 42k
nodes; its steady flow takes a minute or two). For each, both units are built from one converged
steady solver; then blocks of 5 steps alternate between the two (so that the machine's drifts fall on
both alike), N steps each in all (default 40) of a sum of sines at 1e-4 of each mode's amplitude
scale, after 5 steps of warm-up. Printed per case: the median seconds per step of each wall; the
ratio, the median (and quartiles) over the blocks of a moving block's time over the transpiration
block's just before it (adjacent blocks share the machine's state: its drifts cancel); the residual evaluations of the last step of each block, summed (the same work, or not), and
the moving unit's seconds at initialization (the volume modes' interpolation and the limits).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "master"))

from aeroarma.aero.cfd import cfd_fmu, inner_controls, steady_flow  # noqa: E402
from aeroarma.aero.cfd_wall import cfd_wall  # noqa: E402
from aeroarma.case import load_case  # noqa: E402
from aeroarma.fmi.cosim import CoSimUnit, run_driven  # noqa: E402
from aeroarma.structure.base import structural_model  # noqa: E402

BLOCK = 5


def units_of(case_dir: str, folder: Path):
    case = load_case(case_dir)
    structure = structural_model(case["structure"]["model"]).build(case)
    solver, _ = steady_flow(case)
    phi, dnormal, length_scale = cfd_wall(structure, solver)
    flow = case["flow"]
    fmus = {wall: cfd_fmu(solver, np.ascontiguousarray(phi), np.ascontiguousarray(dnormal),
                          rho=flow["training_density"], speed_of_sound=flow["speed_of_sound"],
                          length_scale=length_scale, dt=case["time"]["dt"], inner=inner_controls(case),
                          coordinates=structure.coordinates, out_dir=folder / wall, model_name=case.name, wall=wall)
            for wall in ("transpiration", "moving")}
    return case, solver, fmus


def measure(case_dir: str, steps: int, folder: Path) -> dict:
    case, solver, fmus = units_of(case_dir, folder)
    dt = case["time"]["dt"]
    amplitude = 1e-4 * np.asarray(case["training"]["amplitude"], float) / max(case["training"]["amplitude"])
    n = len(amplitude)
    t = dt * np.arange(BLOCK + steps)
    q = amplitude * np.sin(2 * np.pi * np.outer(t, 20.0 + 7.0 * np.arange(n)))
    qdot = np.gradient(q, dt, axis=0)
    seconds = {wall: [] for wall in fmus}
    work = {wall: [0, 0] for wall in fmus}
    units, init = {}, {}
    try:
        for wall, fmu in fmus.items():
            units[wall] = CoSimUnit(fmu)
            start = time.perf_counter()
            units[wall].initialize(rho=case["flow"]["training_density"])
            init[wall] = time.perf_counter() - start
            run_driven(units[wall], q[:BLOCK], qdot[:BLOCK], dt)  # warm-up
        for first in range(BLOCK, BLOCK + steps, BLOCK):
            block = slice(first, first + BLOCK)
            for wall, unit in units.items():
                start = time.perf_counter()
                run_driven(unit, q[block], qdot[block], dt, start_time=first * dt)
                seconds[wall].append((time.perf_counter() - start) / BLOCK)
                work[wall][0] += unit.get_integer("inner_iterations")
                work[wall][1] += unit.get_integer("residual_evaluations")
    finally:
        for unit in units.values():
            unit.free()
    median = {wall: statistics.median(s) for wall, s in seconds.items()}
    # each moving block against the transpiration block just before it: the pairs share the machine's
    # state, so their ratios' median and quartiles say what the noise leaves of the ratio
    pairs = np.array(seconds["moving"]) / np.array(seconds["transpiration"])
    quartiles = np.percentile(pairs, [25, 50, 75])
    row = dict(case=case.name, nodes=len(solver.mesh.points), inner_solver=solver.config.inner_solver,
               transpiration=median["transpiration"], moving=median["moving"],
               ratio=float(quartiles[1]), ratio_quartiles=[float(quartiles[0]), float(quartiles[2])],
               init_moving=init["moving"],
               init_transpiration=init["transpiration"],
               inner_last={w: v[0] for w, v in work.items()}, evaluations_last={w: v[1] for w, v in work.items()})
    print(f"| {case.name} | {row['nodes']} | {row['inner_solver']} | {median['transpiration']:.3f} | "
          f"{median['moving']:.3f} | {row['ratio']:.2f} ({quartiles[0]:.2f}-{quartiles[2]:.2f}) | "
          f"{work['transpiration'][1]} / {work['moving'][1]} | "
          f"{init['transpiration']:.1f} / {init['moving']:.1f} |", flush=True)
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("cases", nargs="*", default=["models/typical_section_cfd", "models/agard445_flutter"])
    parser.add_argument("--steps", type=int, default=40, help="steps of each wall (default 40)")
    args = parser.parse_args()
    print("| case | nodes | inner solver | transpiration [s/step] | moving [s/step] | ratio (quartiles) | "
          "residual evaluations, last steps of the blocks (transpiration / moving) | initialization [s] |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as scratch:
        for case_dir in args.cases:
            measure(case_dir, args.steps, Path(scratch) / Path(case_dir).name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
