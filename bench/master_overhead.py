"""Master overhead: microseconds per co-simulation step of structure.fmu + arma.fmu (N = 3).

Measured in one run, against two baselines on the same machine at the same moment:
  floor   the bare FMI calls one step needs (fmi2GetReal, fmi2SetReal x 2, fmi2GetReal, fmi2DoStep x 2
          through the ctypes functions fmpy loaded, on preallocated buffers), on null.fmu units that
          do no work; nothing recorded.
  master  aeroarma.fmi.cosim.run_coupled on the real units, recording q, qdot, fa every step.
  master on null units, to separate the master's own Python cost from the units' work.
Target: master / floor <= 1.5. Each figure is the best of REPEATS runs (noise only adds).
"""

import ctypes
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))
from conftest import random_arx, random_structure  # noqa: E402

from aeroarma.aero.arma import arma_fmu  # noqa: E402
from aeroarma.structure.base import modal_coordinates  # noqa: E402
from aeroarma.fmi.null import null_fmu  # noqa: E402
from aeroarma.structure.fmu import structure_fmu  # noqa: E402
from aeroarma.fmi.cosim import CoSimUnit, run_coupled  # noqa: E402

N, STEPS, REPEATS, DT = 3, 100_000, 3, 1e-3


def floor(structure: CoSimUnit, aero: CoSimUnit) -> float:
    vr_state, vr_in = structure.array_vrs(("q", "qdot"), N), aero.array_vrs(("q", "qdot"), N)
    vr_fa, vr_f = aero.array_vrs("fa", N), structure.array_vrs("f", N)
    state, fa = (ctypes.c_double * (2 * N))(), (ctypes.c_double * N)()
    cs, ca = structure.component, aero.component
    s_get, s_set, s_step = structure.dll.fmi2GetReal, structure.dll.fmi2SetReal, structure.dll.fmi2DoStep
    a_get, a_set, a_step = aero.dll.fmi2GetReal, aero.dll.fmi2SetReal, aero.dll.fmi2DoStep
    start = time.perf_counter()
    for k in range(STEPS):
        t = k * DT
        s_get(cs, vr_state, 2 * N, state)
        a_set(ca, vr_in, 2 * N, state)
        a_get(ca, vr_fa, N, fa)
        s_set(cs, vr_f, N, fa)
        s_step(cs, t, DT, 1)
        a_step(ca, t, DT, 1)
    return (time.perf_counter() - start) / STEPS


def timed_master(structure_path, aero_path, **parameters) -> float:
    with CoSimUnit(structure_path) as s, CoSimUnit(aero_path) as a:
        s.initialize(**parameters)
        a.initialize(rho=0.5)
        start = time.perf_counter()
        run_coupled(s, a, STEPS, DT)
        return (time.perf_counter() - start) / STEPS


def main():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        M, C, K = random_structure(N, seed=1)
        structure = structure_fmu(M, C, K, DT, "foh", modal_coordinates(N), tmp / "s", "bench")
        arma = arma_fmu(random_arx(N, 3, 3, seed=2), np.zeros(N), 0.9, DT, modal_coordinates(N),
                                  tmp / "a", "bench")
        null_s, null_a = null_fmu(N, "structure", tmp / "ns"), null_fmu(N, "aero", tmp / "na")
        floors, masters, master_nulls = [], [], []
        for _ in range(REPEATS):
            with CoSimUnit(null_s) as s, CoSimUnit(null_a) as a:
                s.initialize()
                a.initialize()
                floors.append(floor(s, a))
            masters.append(timed_master(structure, arma, q0=[0.01, 0.0, 0.0]))
            master_nulls.append(timed_master(null_s, null_a))
    f, m, mn = min(floors), min(masters), min(master_nulls)
    print(f"structure.fmu + arma.fmu, N = {N}, {STEPS} steps, best of {REPEATS}")
    print(f"  floor (bare FMI calls, null units):   {1e6 * f:7.2f} us/step")
    print(f"  master, null units:                   {1e6 * mn:7.2f} us/step   ratio {mn / f:.2f}")
    print(f"  master, structure.fmu + arma.fmu:     {1e6 * m:7.2f} us/step   ratio {m / f:.2f}  (target <= 1.5)")


if __name__ == "__main__":
    main()
