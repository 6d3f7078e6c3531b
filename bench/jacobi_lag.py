"""What a generic Jacobi master does to the default case's structure.fmu + arma.fmu loop.

A Jacobi master (libcosim's default, most generic tools') steps every unit on the others' outputs
of the previous step: arma.fmu's direct feedthrough then sees q one step late, a lag in the loop
that shifts the coupled roots. This bench runs the default case (`aeroarma flutter`), then the
pair from the same impulse at densities 0.3 to 0.7 kg/m^3 (the flutter density is 0.82) by the
project's Gauss-Seidel order (DESIGN.md, exact) and by the Jacobi order, and prints max |q| over the
last 0.2 s of a 2 s response, and the Jacobi loop's flutter density from its impulse responses.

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

from aeroarma.fmi.cosim import CoSimUnit, run_coupled  # noqa: E402

DT, STEPS, IMPULSE = 1e-3, 2000, np.array([1.0, 1.0])


def peaks(structure_fmu, arma_fmu, rho, order):
    """max |q| over the last 0.2 s, and its ratio to the max over 0.1-0.3 s (> 1: growing)."""
    with CoSimUnit(structure_fmu) as s, CoSimUnit(arma_fmu) as a:
        s.initialize()
        a.initialize(rho=rho)
        response = run_coupled(s, a, STEPS, DT, IMPULSE[None, :] / DT, order=order)
    last, early = float(np.abs(response.q[-200:]).max()), float(np.abs(response.q[100:300]).max())
    return last, last / early


def main():
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        run = subprocess.run([str(ROOT / ".venv/bin/aeroarma"), "flutter", str(ROOT / "models/typical_section"),
                              "--out", str(out)], capture_output=True, text=True)
        if run.returncode:
            sys.exit(f"aeroarma flutter failed: {run.stderr}")
        structure_fmu, arma_fmu = out / "fmus/structure.fmu", out / "fmus/arma.fmu"
        print("models/typical_section, structure.fmu + arma.fmu, impulse [1, 1], 2 s at dt = 1 ms")
        print("max |q| over the last 0.2 s (and its ratio to the max over 0.1-0.3 s: > 1 grows)")
        print("rho [kg/m^3]   Gauss-Seidel (the project's, exact)   Jacobi (a generic master, one-step lag)")
        for rho in (0.3, 0.4, 0.5, 0.6, 0.7, 0.8):
            (gs, gs_ratio), (jacobi, jacobi_ratio) = (peaks(structure_fmu, arma_fmu, rho, order)
                                                      for order in ("gauss-seidel", "jacobi"))
            print(f"{rho:12.2f}   {gs:12.3g} (x{gs_ratio:8.3g})            {jacobi:12.3g} (x{jacobi_ratio:.3g})")


if __name__ == "__main__":
    main()
