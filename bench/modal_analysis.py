"""Wall time and peak memory of the FE modal analysis (10 modes) of the AGARD 445.6 plate at about
1k, 10k and 50k degrees of freedom (the target: 50k DOF in at most 20 s). Each size runs in a
fresh process, so its peak resident memory is its own; assembly (C++ elements + scipy COO->CSR) and
the eigen-solution (ARPACK shift-invert, SuperLU) are timed apart.
"""

import subprocess
import sys

CHILD = r"""
import resource, sys, time
import numpy as np
from aeroarma.structure.plate_wing.plate import Material, assemble, clamped_dofs, solve_modes
from aeroarma.geometry.airfoils import airfoil_thickness
from aeroarma.geometry.planform import Planform
from aeroarma.structure.plate_wing.mesh import wing_mesh
nx, ny = int(sys.argv[1]), int(sys.argv[2])
planform = Planform(0.5587, 0.3682, 0.762, 45.0)
t0 = time.perf_counter()
mesh = wing_mesh(planform, airfoil_thickness("NACA 65A004"), nx, ny, np.radians(46.85))
K, M = assemble(mesh, Material(3.151e9, 0.4162e9, 0.4392e9, 0.4392e9, 0.4392e9, 0.31, 381.98))
t1 = time.perf_counter()
modes = solve_modes(K, M, clamped_dofs(mesh), 10)
t2 = time.perf_counter()
dofs = 3 * int((~mesh.clamped).sum())
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"{dofs} {t1 - t0:.3f} {t2 - t1:.3f} {peak:.0f} {modes.frequencies_hz[0]:.4f}")
"""


def main():
    print("| free DOFs | mesh | assembly [s] | eigen-solution [s] | total [s] | peak memory [MiB] | f1 [Hz] |")
    print("|---|---|---|---|---|---|---|")
    for nx, ny in ((12, 24), (40, 80), (90, 180)):
        out = subprocess.run([sys.executable, "-c", CHILD, str(nx), str(ny)], capture_output=True, text=True,
                             check=True).stdout.split()
        dofs, assembly, solve, peak, f1 = int(out[0]), float(out[1]), float(out[2]), out[3], out[4]
        print(f"| {dofs} | {nx} x {ny} | {assembly:.2f} | {solve:.2f} | {assembly + solve:.2f} | {peak} | {f1} |")


if __name__ == "__main__":
    main()
