"""Steady transpiration against geometry (issue 5): a 0.5 deg nose-up pitch applied by turning the
wall normals (steady.pitch_by_transpiration, the mesh unmoved) against the free stream at 0.5 deg
on the same mesh (the same as a mesh at that incidence), at M 2 (models/naca0012_m2's mesh) and
M 0.5 (models/naca0012_transonic's mesh), for NACA 0012, 0006 and 0003: the ratios of the lift and
moment changes (moment about the quarter chord). Each solution converged 10 orders.

    python bench/cfd_transpiration_check.py
"""

from __future__ import annotations

from aeroarma.cfd import CflRamp, EulerSolver, SolverConfig, run
from aeroarma.steady import build_mesh, load_steady_case, pitch_by_transpiration, wall_forces

PITCH = 0.5  # deg


def changes(case_dir: str, mach: float, airfoil: str) -> tuple[int, tuple, tuple]:
    geometry = dict(load_steady_case(case_dir)["geometry"], airfoil=airfoil)
    mesh = build_mesh(geometry)

    def solve(alpha, transpired=False):
        solver = EulerSolver(mesh, SolverConfig(mach=mach, alpha_deg=alpha))
        if transpired:
            pitch_by_transpiration(solver, PITCH)
        history = run(solver, 4000, CflRamp(2, 200, 1.15), orders=10, floor=1e-13)
        if history.stopped != "converged":
            raise RuntimeError(f"{airfoil} at M {mach}: {history.stopped}")
        forces = wall_forces(solver)
        return forces.CL, forces.CM

    base, geometric, transpired = solve(0.0), solve(PITCH), solve(0.0, True)
    return (len(mesh.points), tuple(g - b for g, b in zip(geometric, base)),
            tuple(t - b for t, b in zip(transpired, base)))


def main() -> None:
    print("| Mach | section | nodes | dCL geometry | dCL transpiration | ratio | dCM geometry | dCM transpiration | ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    for case_dir, mach in (("models/naca0012_m2", 2.0), ("models/naca0012_transonic", 0.5)):
        for airfoil in ("NACA 0012", "NACA 0006", "NACA 0003"):
            nodes, geometric, transpired = changes(case_dir, mach, airfoil)
            print(f"| {mach:g} | {airfoil} | {nodes} | {geometric[0]:.5f} | {transpired[0]:.5f} | "
                  f"{transpired[0] / geometric[0]:.4f} | {geometric[1]:.6f} | {transpired[1]:.6f} | "
                  f"{transpired[1] / geometric[1]:.3f} |", flush=True)


if __name__ == "__main__":
    main()
