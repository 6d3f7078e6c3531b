"""The two inner solvers of cfd_core side by side: block Gauss-Seidel sweeps on the
first-order Jacobian ("gauss_seidel", the defect correction) against Newton-Krylov ("newton_krylov":
FGMRES on the second-order residual's Jacobian, preconditioned by the sweeps on the upwind
first-order Jacobian), each in a fresh process with the same OMP_NUM_THREADS.

1. Unsteady steps (Newton-Krylov with either preconditioner): the 2D section of models/typical_section_cfd (12k nodes) and the 3D half wing of
   bench/cfd_performance.py (33k nodes), from the converged steady flow, a harmonic pitch of 0.004
   rad at 17 Hz with the case's step (0.34 flow times), the case's inner tolerance 1e-2, timed over
   steps 6-25: seconds, inner and FGMRES iterations and residual evaluations per step, and the
   largest difference of the generalized forces from a run to tolerance 1e-6 (Newton-Krylov's, for
   every row: the inner solve's own error), as a fraction of the largest force.
2. The steady NACA 0012 at M 0.8, alpha 1.25 deg on the 22.9k-node mesh of bench/cfd_performance.py,
   8 orders from the free stream (the limiter frozen at 3): seconds, iterations, residual evaluations.

    python bench/cfd_inner_solvers.py [threads]      (default 1)
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

UNSTEADY = r"""
import dataclasses, json, math, sys, time
import numpy as np
from aeroarma.cfd import mesh as cfd_mesh
from aeroarma.case import load_case
from aeroarma.cfd.solver import EulerSolver, SolverConfig, CflRamp, run
from aeroarma.aero.cfd import steady_flow
from aeroarma.cfd.unsteady import InnerControls, ModalWall, TimeMarching, section_shapes
from aeroarma.geometry.airfoils import airfoil_thickness
from aeroarma.geometry.planform import Planform

kind, inner_solver, preconditioner = sys.argv[1], sys.argv[2], sys.argv[3]
if kind == "2d":
    steady, _ = steady_flow(load_case("models/typical_section_cfd"))
    phi, dnormal = section_shapes(steady, (0.4, 0.0))
    pitch = 1
else:
    mesh = cfd_mesh.half_wing(Planform(1.0089, 1.0089, 2.0178, 0.0), airfoil_thickness("NACA 0012"), 61, 0.021,
                              0.0105, 2.0, 0.6, 1.25)
    steady = EulerSolver(mesh, SolverConfig(mach=2.0, entropy_fix=0.25))
    run(steady, 400, CflRamp(2, 50, 1.15), orders=8.0)
    b = steady.boundary  # nose up about the mid-chord line (x aft, z up)
    arm = mesh.points[b.node] - np.array([0.5, 0.0, 0.0])
    unit_normal = b.normal / np.linalg.norm(b.normal, axis=1, keepdims=True)
    phi = np.zeros((len(b.node), 1, 3)); dnormal = np.zeros_like(phi)
    phi[:, 0] = np.c_[arm[:, 2], np.zeros(len(arm)), -arm[:, 0]]
    dnormal[:, 0] = np.c_[unit_normal[:, 2], np.zeros(len(arm)), -unit_normal[:, 0]]
    pitch = 0
t0 = time.perf_counter()
for _ in range(20):
    steady.residual()
residual_seconds = (time.perf_counter() - t0) / 20

def march(tolerance, max_iterations, inner_solver, preconditioner):
    solver = EulerSolver(steady.mesh, dataclasses.replace(steady.config, inner_solver=inner_solver,
                                                          krylov_preconditioner=preconditioner))
    solver.state, solver.limiter = steady.state, steady.limiter
    wall, flow = ModalWall(solver, phi, dnormal), TimeMarching(solver)
    dt, omega, amplitude = 0.34, 2 * math.pi * 17 / 340.29, 0.004
    rows, forces = [], []
    for n in range(1, 26):
        q, qdot = np.zeros(phi.shape[1]), np.zeros(phi.shape[1])
        q[pitch], qdot[pitch] = amplitude * math.sin(omega * n * dt), amplitude * omega * math.cos(omega * n * dt)
        start = time.perf_counter()
        wall.apply(q, qdot)
        r = flow.step(dt, InnerControls(tolerance=tolerance, max_iterations=max_iterations))
        rows.append((time.perf_counter() - start, r.iterations, r.linear_iterations, r.residual_evaluations))
        forces.append(wall.generalized_forces())
    return np.array(rows[5:]).mean(axis=0), np.array(forces)

(seconds, inner, linear, evaluations), forces = march(1e-2, 30, inner_solver, preconditioner)
_, reference = march(1e-6, 50, "newton_krylov", "upwind")  # one reference for all: Newton's is the quick one
print(json.dumps(dict(nodes=len(steady.mesh.points), seconds=seconds, inner=inner, linear=linear,
                      evaluations=evaluations, residual_seconds=residual_seconds,
                      error=float(np.abs(forces - reference).max() / np.abs(reference).max()))))
"""

STEADY = r"""
import json, sys, time
from aeroarma.cfd import mesh as cfd_mesh
from aeroarma.cfd.solver import EulerSolver, SolverConfig, CflRamp, run
from aeroarma.geometry.airfoils import airfoil_thickness
mesh = cfd_mesh.airfoil(airfoil_thickness("NACA 0012"), 401, 0.0022, 0.0008, 0.0008, 25.0, 2.0, 1.08)
solver = EulerSolver(mesh, SolverConfig(mach=0.8, alpha_deg=1.25, inner_solver=sys.argv[1]))
start = time.perf_counter()
history = run(solver, 4000, CflRamp(2.0, 100.0, 1.1), orders=8.0)
print(json.dumps(dict(nodes=len(mesh.points), seconds=time.perf_counter() - start, iterations=len(history.residuals),
                      frozen_at=history.frozen_at, stopped=history.stopped, drop=history.drop,
                      evaluations=solver.residual_evaluations, linear=solver.linear_iterations)))
"""


def measure(script: str, threads: int, *args: str) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-c", script, *args], check=True, env=env, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    solvers = ("gauss_seidel", "newton_krylov")
    variants = (("gauss_seidel", "upwind"), ("newton_krylov", "upwind"), ("newton_krylov", "rusanov"))
    print(f"Unsteady steps, {threads} thread(s):\n")
    print("| mesh | nodes | inner solver (preconditioner) | seconds per step | inner iterations | FGMRES iterations | "
          "residual evaluations | step / residual time | force error (tol 1e-2 vs 1e-6) | time ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for kind, name in (("2d", "2D NACA 0012 section"), ("3d", "3D half wing")):
        results = {v: measure(UNSTEADY, threads, kind, *v) for v in variants}
        for (s, p), r in results.items():
            ratio = r["seconds"] / results["gauss_seidel", "upwind"]["seconds"]
            label = s if s == "gauss_seidel" else f"{s} ({p})"
            print(f"| {name} | {r['nodes']} | {label} | {r['seconds']:.3f} | {r['inner']:.1f} | {r['linear']:.1f} | "
                  f"{r['evaluations']:.1f} | {r['seconds'] / r['residual_seconds']:.1f} | {r['error']:.1e} | "
                  f"{ratio:.2f} |", flush=True)
    print(f"\nSteady NACA 0012, M 0.8, alpha 1.25 deg, 8 orders, {threads} thread(s):\n")
    print("| inner solver | nodes | seconds | iterations | limiter frozen at | residual evaluations | "
          "FGMRES iterations | stopped | time ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    results = {s: measure(STEADY, threads, s) for s in solvers}
    for s, r in results.items():
        print(f"| {s} | {r['nodes']} | {r['seconds']:.1f} | {r['iterations']} | {r['frozen_at']} | "
              f"{r['evaluations']} | {r['linear']} | {r['stopped']} ({r['drop']:.1f} orders) | "
              f"{r['seconds'] / results['gauss_seidel']['seconds']:.2f} |", flush=True)


if __name__ == "__main__":
    main()
