"""The TM sweep of models/typical_section_cfd on Dask workers against serial, and on
paper the wall time of a seven-Mach flutter boundary of a 3D wing on 16, 64 and 256 workers.

1. Build the case's FMUs (steady flow included) and f0 (the unit's steady output), as `flutter` does.
2. The TM sweep through cfd.fmu at the case's six densities, without the refinement: serially in
   this process (one OpenMP thread), then on a LocalCluster of `--workers` processes (one thread
   each), in the same run; the speed-up is the ratio of the two wall times, and both sweeps'
   damping must be equal bit for bit. Then (the machine's ceiling) the same points on a plain
   process pool of as many processes, without Dask: what two busy cores of this machine give.
3. From the measured time of a point (seconds per CFD step) and the measured 3D step time (given,
   or docs/benchmarks.md's), the wall time of a boundary of 7 Mach numbers x (identification +
   6 densities + refinement rounds of 2) on W workers, on the critical path of its task graph.

    OMP_NUM_THREADS=1 .venv/bin/python bench/dask_sweep.py [--workers 2] [--densities 6] [--duration 1.0]

On a machine with other work running the speed-up is meaningless: run it alone.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import math
import multiprocessing
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before the solver's OpenMP runtime loads

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

from aeroarma.aeroelastic.model import build_model  # noqa: E402
from aeroarma.aeroelastic.sweep import model_sweep  # noqa: E402
from aeroarma.aeroelastic.training import steady_force  # noqa: E402
from aeroarma.case import load_case  # noqa: E402
from aeroarma.executors import make_executor  # noqa: E402
from aeroarma.fmi.cosim import CoSimUnit  # noqa: E402

# docs/benchmarks.md, "Inner solvers, second pass": a Newton-Krylov unsteady step of the 33k-node
# 3D half wing on one thread
STEP_3D_S = 0.697


def sweep_times(model, f0, densities, duration, executor):
    """(wall time, {density: (least damping, seconds)}) of the TM sweep on an executor."""
    sweep = model_sweep(model, model.fmus["cfd"], "tm", steady_force=f0 / model.case["flow"]["training_density"],
                        duration=duration, executor=executor)
    start = time.perf_counter()
    points = {}
    for point in sweep.run(densities):
        points[point.density] = float(point.modes.damping_ratio.min())
        print(f"  rho {point.density:.4g}: least damping {points[point.density]:+.6f} at "
              f"{time.perf_counter() - start:.1f} s", flush=True)
    return time.perf_counter() - start, points


def pool_time(model, f0, densities, duration, workers):
    """Wall time of the same points on a plain process pool (spawned, one OpenMP thread each)."""
    sweep = model_sweep(model, model.fmus["cfd"], "tm", steady_force=f0 / model.case["flow"]["training_density"],
                        duration=duration)
    from aeroarma.aeroelastic.sweep import PointTask
    task = PointTask(sweep.units, sweep.config, show_progress=False)
    start = time.perf_counter()
    with concurrent.futures.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        list(pool.map(task, densities))
    return time.perf_counter() - start


def boundary_on_paper(step_s: float, steps_identification: int, steps_point: int, rounds: int, workers: int,
                      machs: int = 7, densities: int = 6, per_round: int = 2) -> float:
    """Wall time [s] of a boundary's task graph on `workers` single-thread workers: the Mach numbers'
    identifications side by side, then their densities' points, then the refinement's rounds (each
    round's points of every Mach side by side); each wave takes ceil(tasks / workers) task times."""
    waves = (math.ceil(machs / workers) * steps_identification
             + math.ceil(machs * densities / workers) * steps_point
             + rounds * math.ceil(machs * per_round / workers) * steps_point + steps_point)  # + the final point
    return waves * step_s


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--densities", type=int, default=6, help="the first N of the case's densities")
    parser.add_argument("--duration", type=float, help="[s] of each response (default: the case's)")
    parser.add_argument("--step-3d", type=float, default=STEP_3D_S, help="[s] a 3D CFD step on one thread")
    args = parser.parse_args(argv)
    case = load_case(ROOT / "models" / "typical_section_cfd")
    densities = case["sweep"]["densities"][: args.densities]
    with tempfile.TemporaryDirectory() as folder:
        print(f"1. the FMUs of {case.name} (steady flow), OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}", flush=True)
        model = build_model(case, Path(folder))
        with CoSimUnit(model.fmus["cfd"]) as aero:
            aero.initialize(rho=case["flow"]["training_density"])
            f0, _, _ = steady_force(model, aero, "steady")
        duration = args.duration or case["sweep"]["duration"]
        steps = int(round(duration / model.dt))
        print(f"2. TM sweep, {len(densities)} densities x {steps} CFD steps, serial:", flush=True)
        serial, serial_points = sweep_times(model, f0, densities, duration, make_executor())
        print(f"   on {args.workers} workers:", flush=True)
        with make_executor(workers=args.workers) as executor:
            parallel, parallel_points = sweep_times(model, f0, densities, duration, executor)
        print(f"   on a plain pool of {args.workers} processes (no Dask):", flush=True)
        pool = pool_time(model, f0, densities, duration, args.workers)
    same = serial_points == parallel_points
    print(f"\nserial {serial:.1f} s, {args.workers} workers {parallel:.1f} s: speed-up {serial / parallel:.2f} "
          f"(damping bit for bit the same: {same})")
    print(f"plain pool {pool:.1f} s: speed-up {serial / pool:.2f} (the machine's ceiling); Dask against it "
          f"{pool / parallel:.3f}")
    step_2d = serial / (len(densities) * steps)
    print(f"a 2D point: {step_2d * steps:.1f} s ({step_2d * 1e3:.1f} ms a CFD step, one thread)")
    # the boundary on paper: per Mach an identification of 310 CFD steps (models/typical_section_cfd's
    # k-fold training), 1000-step points, 3 refinement rounds (the default case's)
    print(f"\n3. a seven-Mach boundary of a 3D wing ({args.step_3d} s a step), identification 310 steps, "
          f"points 1000 steps, 3 rounds of 2:")
    serial_boundary = boundary_on_paper(args.step_3d, 310, 1000, 3, 1)
    for workers in (1, 16, 64, 256):
        wall = boundary_on_paper(args.step_3d, 310, 1000, 3, workers)
        print(f"   {workers:4d} workers: {wall / 3600:7.2f} h (speed-up {serial_boundary / wall:5.1f})")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
