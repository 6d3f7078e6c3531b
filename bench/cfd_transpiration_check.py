"""Steady transpiration against geometry: a 0.5 deg nose-up pitch applied by turning the
wall normals (steady.pitch_by_transpiration, the mesh unmoved) against the free stream at 0.5 deg
on the same mesh (the same as a mesh at that incidence), at M 2 (models/naca0012_m2's mesh) and
M 0.5 (models/naca0012_transonic's mesh), for NACA 0012, 0006 and 0003, and at M 2 for biconvex
sections of the same thicknesses (sharp noses: attached shocks, no entropy layer). Printed: the
ratios of the lift and quarter-chord moment changes, and the centre of pressure of the change
(x/c = 0.25 - dCM / dCL) of each. Each solution converged 10 orders.

    python bench/cfd_transpiration_check.py
"""

from __future__ import annotations

from aeroarma.cfd.solver import CflRamp, EulerSolver, SolverConfig, run
from aeroarma.cfd.steady import build_mesh, pitch_by_transpiration, wall_forces
from aeroarma.case import load_steady_case

PITCH = 0.5  # deg


def changes(case_dir: str, mach: float, section: dict) -> tuple[int, tuple, tuple]:
    mesh = build_mesh(dict(load_steady_case(case_dir)["geometry"], **section))

    def solve(alpha, transpired=False):
        solver = EulerSolver(mesh, SolverConfig(mach=mach, alpha_deg=alpha))
        if transpired:
            pitch_by_transpiration(solver, PITCH)
        history = run(solver, 4000, CflRamp(2, 200, 1.15), orders=10, floor=1e-13)
        if history.stopped != "converged":
            raise RuntimeError(f"{section} at M {mach}: {history.stopped}")
        forces = wall_forces(solver)
        return forces.CL, forces.CM

    base, geometric, transpired = solve(0.0), solve(PITCH), solve(0.0, True)
    return (len(mesh.points), tuple(g - b for g, b in zip(geometric, base)),
            tuple(t - b for t, b in zip(transpired, base)))


def main() -> None:
    print("| Mach | section | nodes | dCL geometry | dCL transpiration | ratio | dCM geometry | dCM transpiration | "
          "ratio | x_cp geometry | x_cp transpiration |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    runs = [("models/naca0012_m2", 2.0, f"NACA 00{t:02d}", dict(airfoil=f"NACA 00{t:02d}")) for t in (12, 6, 3)]
    runs += [("models/naca0012_transonic", 0.5, f"NACA 00{t:02d}", dict(airfoil=f"NACA 00{t:02d}")) for t in (12, 6, 3)]
    runs += [("models/biconvex_m2", 2.0, f"biconvex {t}%", dict(thickness=t / 100)) for t in (12, 6, 3)]
    for case_dir, mach, name, section in runs:
        nodes, geometric, transpired = changes(case_dir, mach, section)
        x_cp = [0.25 - m / l for l, m in (geometric, transpired)]
        print(f"| {mach:g} | {name} | {nodes} | {geometric[0]:.5f} | {transpired[0]:.5f} | "
              f"{transpired[0] / geometric[0]:.4f} | {geometric[1]:.6f} | {transpired[1]:.6f} | "
              f"{transpired[1] / geometric[1]:.3f} | {x_cp[0]:.4f} | {x_cp[1]:.4f} |", flush=True)


if __name__ == "__main__":
    main()
