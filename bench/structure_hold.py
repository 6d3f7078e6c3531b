"""Cost of a structure.fmu step with the first-order hold against the zero-order hold.

Times fmi2DoStep alone (inputs set once) for N = 3 and N = 30 modes, and, for scale, one step of
piston.fmu's feedthrough (the cheapest aerodynamic unit: a CFD step costs many orders more).
Best of REPEATS runs of STEPS steps.
"""

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))
from conftest import random_structure  # noqa: E402

from aeroarma.structure.base import modal_coordinates  # noqa: E402
from aeroarma.structure.fmu import structure_fmu  # noqa: E402
from aeroarma.fmi.cosim import CoSimUnit  # noqa: E402

STEPS, REPEATS, DT = 100_000, 3, 1e-3


def step_time(fmu: Path) -> float:
    best = float("inf")
    for _ in range(REPEATS):
        with CoSimUnit(fmu) as unit:
            unit.initialize()
            unit.set(f=[1.0] * unit.count("f"))
            step, c = unit.dll.fmi2DoStep, unit.component
            start = time.perf_counter()
            for k in range(STEPS):
                step(c, k * DT, DT, 1)
            best = min(best, (time.perf_counter() - start) / STEPS)
    return best


def main():
    with tempfile.TemporaryDirectory() as tmp:
        for n in (3, 30):
            M, C, K = random_structure(n, seed=1)
            times = {hold: step_time(structure_fmu(M, C, K, DT, hold, modal_coordinates(n),
                                                         Path(tmp) / f"{hold}{n}", "bench"))
                     for hold in ("zoh", "foh")}
            print(f"N = {n:2d}: fmi2DoStep zoh {1e6 * times['zoh']:.2f} us, foh {1e6 * times['foh']:.2f} us, "
                  f"ratio {times['foh'] / times['zoh']:.2f}")


if __name__ == "__main__":
    main()
