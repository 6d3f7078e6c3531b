"""Seconds per physical step of the unsteady Euler solver (issue 5), printed as a table.

The 2D section of models/typical_section_cfd (its mesh, 12k nodes) and the 3D half wing of
bench/cfd_performance.py (33k nodes), each in a fresh process with OMP_NUM_THREADS 1 and 2: a
harmonic pitch of 0.004 rad at 17 Hz (the section's flutter frequency) with the case's step
(1e-3 s, 0.34 flow times of the chord), the default inner controls (tolerance 1e-2, cap 30),
timed over steps 6-25 from the converged steady flow. The 3D wing pitches rigidly about its
mid-chord line (the transpiration wall needs no modes of a structure to be timed).

    python bench/cfd_unsteady_performance.py
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

WORKER = r"""
import json, math, sys, time
import numpy as np
from aeroarma.cfd import mesh as cfd_mesh
from aeroarma.case import load_case
from aeroarma.cfd.solver import EulerSolver, SolverConfig, CflRamp, run
from aeroarma.aero.cfd import steady_flow
from aeroarma.cfd.unsteady import InnerControls, ModalWall, TimeMarching, section_shapes
from aeroarma.structure.wing import Planform, airfoil_thickness

kind = sys.argv[1]
if kind == "2d":
    solver, _ = steady_flow(load_case("models/typical_section_cfd"))
    phi, dnormal = section_shapes(solver, (0.4, 0.0))
    pitch = 1
else:
    mesh = cfd_mesh.half_wing(Planform(1.0089, 1.0089, 2.0178, 0.0), airfoil_thickness("NACA 0012"), 61, 0.021,
                              0.0105, 2.0, 0.6, 1.25)
    solver = EulerSolver(mesh, SolverConfig(mach=2.0, entropy_fix=0.25))
    run(solver, 400, CflRamp(2, 50, 1.15), orders=8.0)
    b = solver.boundary  # nose up: a rotation by +alpha about the y axis through mid-chord (x aft, z up)
    arm = mesh.points[b.node] - np.array([0.5, 0.0, 0.0])
    unit = b.normal / np.linalg.norm(b.normal, axis=1, keepdims=True)
    phi = np.zeros((len(b.node), 1, 3)); dnormal = np.zeros_like(phi)
    phi[:, 0] = np.c_[arm[:, 2], np.zeros(len(arm)), -arm[:, 0]]
    dnormal[:, 0] = np.c_[unit[:, 2], np.zeros(len(arm)), -unit[:, 0]]
    pitch = 0
wall = ModalWall(solver, phi, dnormal)
flow = TimeMarching(solver)
dt, omega, amplitude = 0.34, 2 * math.pi * 17 / 340.29, 0.004
modes = phi.shape[1]
times, inner = [], []
for n in range(1, 26):
    q, qdot = np.zeros(modes), np.zeros(modes)
    q[pitch], qdot[pitch] = amplitude * math.sin(omega * n * dt), amplitude * omega * math.cos(omega * n * dt)
    start = time.perf_counter()
    wall.apply(q, qdot)
    report = flow.step(dt, InnerControls())
    times.append(time.perf_counter() - start)
    inner.append(report.iterations)
print(json.dumps(dict(nodes=len(solver.mesh.points), seconds=float(np.mean(times[5:])),
                      inner=float(np.mean(inner[5:])))))
"""


def measure(kind: str, threads: int) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-c", WORKER, kind], check=True, env=env, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    print("| mesh | nodes | threads | seconds per step | inner iterations per step | ms per inner iteration |")
    print("|---|---|---|---|---|---|")
    for kind, name in (("2d", "2D NACA 0012 section"), ("3d", "3D half wing")):
        for threads in (1, 2):
            r = measure(kind, threads)
            print(f"| {name} | {r['nodes']} | {threads} | {r['seconds']:.3f} | {r['inner']:.1f} | "
                  f"{1e3 * r['seconds'] / r['inner']:.1f} |", flush=True)


if __name__ == "__main__":
    main()
