"""Speed and memory of the steady Euler solver, printed as a table.

For a 2D airfoil mesh of about 20k nodes and the 3D half wing at about 35k nodes, with 1 and 2
threads (OMP_NUM_THREADS, each in a fresh process): microseconds per node for one full second-order
residual (gradients, limiter, fluxes, boundaries) and for one implicit iteration (residual,
Jacobian, 4 symmetric Gauss-Seidel sweeps, update); the 2-thread speed-up; the solver's memory per
node (the solver's arrays by their sizes, the dual mesh included; and, as a check, the growth of
the resident memory while the solver is built and run, which the allocator's reuse of the freed
mesh-generation memory can hide).

    python bench/cfd_performance.py
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

SWEEPS = 4  # symmetric Gauss-Seidel sweeps per implicit iteration, the solver default (2 halves the cost of an
# iteration but needs more of them: NACA 0012 transonic reached 7.5 orders in 2000 against 8 in 1122)

WORKER = r"""
import json, resource, sys, time
import numpy as np
from aeroarma.cfd import mesh as cfd_mesh
from aeroarma.cfd.solver import EulerSolver, SolverConfig, CflRamp, run
from aeroarma.geometry.airfoils import airfoil_thickness
from aeroarma.geometry.planform import Planform

def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20

kind = sys.argv[1]
thickness = airfoil_thickness("NACA 0012")
if kind == "2d":
    mesh = cfd_mesh.airfoil(thickness, 401, 0.0022, 0.0008, 0.0008, 25.0, 2.0, 1.08)
    config = SolverConfig(mach=0.8, alpha_deg=1.25, venkatakrishnan_k=20.0, sweeps=int(sys.argv[2]))
else:
    mesh = cfd_mesh.half_wing(Planform(1.0089, 1.0089, 2.0178, 0.0), thickness, 61, 0.021, 0.0105, 2.0, 0.6, 1.25)
    config = SolverConfig(mach=2.0, alpha_deg=1.0, entropy_fix=0.25, sweeps=int(sys.argv[2]))
before = rss_mb()
solver = EulerSolver(mesh, config)
run(solver, 30, CflRamp(2, 50, 1.15))  # a developed flow, so the limiter works
after = rss_mb()
n = len(mesh.points)
def best(f, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter(); f(); times.append(time.perf_counter() - t)
    return min(times)
residual = best(solver.residual, 10)
state = solver.state
def iteration():
    solver.iterate(50.0)
implicit = best(iteration, 5)
solver.state = state
print(json.dumps(dict(nodes=n, residual_us=residual / n * 1e6, implicit_us=implicit / n * 1e6,
                      memory_kb_per_node=solver.memory_bytes / 1024 / n, rss_kb_per_node=(after - before) * 1024 / n)))
"""


def measure(kind: str, threads: int) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-c", WORKER, kind, str(SWEEPS)], check=True, env=env, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    print("| mesh | nodes | threads | residual [us/node] | implicit iteration [us/node] | memory [KB/node] | "
          "resident memory growth [KB/node] |")
    print("|---|---|---|---|---|---|---|")
    for kind, name in (("2d", "2D NACA 0012"), ("3d", "3D half wing")):
        results = {t: measure(kind, t) for t in (1, 2)}
        for t, r in results.items():
            print(f"| {name} | {r['nodes']} | {t} | {r['residual_us']:.3f} | {r['implicit_us']:.3f} | "
                  f"{r['memory_kb_per_node']:.2f} | {r['rss_kb_per_node']:.2f} |")
        print(f"| {name} | | speed-up | {results[1]['residual_us'] / results[2]['residual_us']:.2f} | "
              f"{results[1]['implicit_us'] / results[2]['implicit_us']:.2f} | | |")


if __name__ == "__main__":
    main()
