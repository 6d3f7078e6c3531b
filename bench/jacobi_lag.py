"""What a generic Jacobi master does to the default case's structure.fmu + arma.fmu loop, and what it
does to aeroelastic.fmu.

A Jacobi master (libcosim's default, most generic tools') steps every unit on the others' outputs
of the previous step: arma.fmu's direct feedthrough then sees q one step late, a lag in the loop
that shifts the coupled roots. aeroelastic.fmu couples the two inside by the exact order and has no
feedthrough, so the same master steps it exactly. This bench runs the default case (`aeroarma
flutter`), then from the impulse [1, 1] at densities 0.3 to 0.8 kg/m^3 (the flutter density is 0.82):

- the pair in the project's order (run_coupled, Gauss-Seidel: docs/design.md, exact) and in the Jacobi
  order (run_coupled(order="jacobi"));
- the run's aeroelastic.ssp in libcosim (CosimExecution.from_ssp_file, its default fixed-step
  algorithm; the impulse through an override of structure.f over the first step);
- the run's aeroelastic.fmu in libcosim (the impulse through f_ext),

and prints max |q| over the last 0.2 s of a 2 s response (and its ratio to the max over 0.1-0.3 s:
> 1 grows), and the largest difference of each libcosim run from the run_coupled order it matches.
A 2 s window hides slow growth, so it then prints the growth rate of the pair in either order over
60 s (the slope of log max |q| over 0.5 s windows from 10 s to 60 s, 1/s) at densities from 0.001
to 0.8 kg/m^3 and the density from which the Jacobi order grows (bisection on that rate, to 1%; a
20 s window put that onset near 0.02 kg/m^3: the slowest mode's growth shows only once the faster
modes have decayed).

    .venv/bin/python bench/jacobi_lag.py
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "master"))
sys.path.insert(0, str(ROOT / "tests"))  # the libcosim master of the tests (tests/masters.py)

from aeroarma.fmi.cosim import CoSimUnit, run_coupled  # noqa: E402
from masters import STEPS, by_libcosim, record, samples, variables  # noqa: E402
from libcosimpy.CosimEnums import CosimVariableType  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimManipulator import CosimManipulator  # noqa: E402

DT, IMPULSE = 1e-3, np.array([1.0, 1.0])


LONG_STEPS = 60000  # 60 s: rates of a few thousandths per second need that long a window


def pair(structure_fmu, arma_fmu, rho, order, steps=STEPS) -> np.ndarray:
    with CoSimUnit(structure_fmu) as s, CoSimUnit(arma_fmu) as a:
        s.initialize()
        a.initialize(rho=rho)
        return run_coupled(s, a, steps, DT, IMPULSE[None, :] / DT, order=order).q


def growth_rate(q) -> float:
    """The slope of log max |q| over 0.5 s windows from 10 s on (1/s): the slowest mode's rate."""
    window = round(0.5 / DT)
    envelope = np.abs(q[: len(q) // window * window]).reshape(-1, window, q.shape[1]).max(axis=(1, 2))
    t = (np.arange(len(envelope)) + 0.5) * window * DT
    late = t >= 10.0
    return float(np.polyfit(t[late], np.log(envelope[late]), 1)[0])


def ssp_in_libcosim(ssp, rho) -> np.ndarray:
    """The SSP's two units in libcosim from the impulse: structure.f overridden over the first step
    (at rest arma's fa is 0 there, so f = fa + impulse / dt), then its connection restored."""
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(ssp))
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    s, a = index["structure"], index["arma"]
    vs, va = variables(execution, s), variables(execution, a)
    assert execution.real_initial_value(a, va["rho"], rho)
    names = ["q[1]", "q[2]"]
    observer = record(execution, s, vs, names)
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    forces = [vs["f[1]"], vs["f[2]"]]
    assert override.slave_real_values(s, forces, list(IMPULSE / DT))
    assert execution.step(1)
    assert override.reset_variables(s, CosimVariableType.REAL, forces)
    assert execution.step(STEPS - 1)
    return samples(observer, s, vs, names)


def fmu_in_libcosim(fmu, rho) -> np.ndarray:
    impulse = {f"f_ext[{i + 1}]": np.r_[IMPULSE[i] / DT, np.zeros(STEPS - 1)] for i in range(2)}
    return by_libcosim(fmu, 2, DT, rho, impulse)["q"]


def growth(q) -> str:
    last, early = float(np.abs(q[-200:]).max()), float(np.abs(q[100:300]).max())
    return f"{last:9.3g} (x{last / early:7.3g})"


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        run = subprocess.run([str(ROOT / ".venv/bin/aeroarma"), "flutter", str(ROOT / "models/typical_section"),
                              "--out", str(out)], capture_output=True, text=True)
        if run.returncode:
            sys.exit(f"aeroarma flutter failed: {run.stderr}")
        structure_fmu, arma_fmu = out / "fmus/structure.fmu", out / "fmus/arma.fmu"
        print("models/typical_section, impulse [1, 1], 2 s at dt = 1 ms: max |q| over the last 0.2 s (and its ratio")
        print("to the max over 0.1-0.3 s: > 1 grows); in brackets the largest difference from the run_coupled order")
        print("the libcosim run equals, relative to max |q|")
        print("rho      project's order      Jacobi order         SSP in libcosim                "
              "aeroelastic.fmu in libcosim")
        for rho in (0.3, 0.4, 0.5, 0.6, 0.7, 0.8):
            exact, jacobi = pair(structure_fmu, arma_fmu, rho, "gauss-seidel"), pair(structure_fmu, arma_fmu, rho,
                                                                                     "jacobi")
            ssp, fmu = ssp_in_libcosim(out / "aeroelastic.ssp", rho), fmu_in_libcosim(out / "fmus/aeroelastic.fmu", rho)
            ssp_error = np.abs(ssp - jacobi).max() / np.abs(jacobi).max()
            fmu_error = np.abs(fmu - exact).max() / np.abs(exact).max()
            print(f"{rho:4.2f}  {growth(exact)}  {growth(jacobi)}  {growth(ssp)} [{ssp_error:7.2g}]  "
                  f"{growth(fmu)} [{fmu_error:7.2g}]")
        print("\ngrowth rate over 60 s [1/s] (< 0 decays)")
        print("rho      project's order   Jacobi order")
        jacobi_rates = {}
        for rho in (0.001, 0.003, 0.01, 0.02, 0.05, 0.1, 0.3, 0.5, 0.8):
            rates = [growth_rate(pair(structure_fmu, arma_fmu, rho, order, LONG_STEPS)) for order in ("gauss-seidel", "jacobi")]
            jacobi_rates[rho] = rates[1]
            print(f"{rho:5.3f}  {rates[0]:+14.4f}  {rates[1]:+13.4f}")
        decaying = [rho for rho, rate in jacobi_rates.items() if rate < 0]
        growing = [rho for rho, rate in jacobi_rates.items() if rate > 0 and (not decaying or rho > max(decaying))]
        if decaying and growing:  # the onset, by bisection on the rate between the scan's two densities
            low, high = max(decaying), min(growing)
            while high - low > 0.01 * low:
                mid = 0.5 * (low + high)
                if growth_rate(pair(structure_fmu, arma_fmu, mid, "jacobi", LONG_STEPS)) > 0:
                    high = mid
                else:
                    low = mid
            print(f"the Jacobi order grows from {0.5 * (low + high):.4f} kg/m^3 (between {low:.4f} and {high:.4f})")


if __name__ == "__main__":
    main()
