"""The surrogate scaled in velocity through cfd.fmu: TM at U' = 0.85 U against
the surrogate identified at U and scaled, at three densities, with the same comparison at U itself
as the baseline (the surrogate's own error), in the same run.

1. models/typical_section_cfd at its (M, U = M a, dt): steady flow and identification (k-fold).
2. The case at a' = 0.85 a (the same Mach number, U' = 0.85 U) with dt' = dt / 0.85: its steady flow
   and TM through cfd.fmu at the densities (impulse responses, damping by the matrix pencil).
3. The surrogate identified in 1, scaled to U' (forces x 0.85^2, step dt'): the damping of the
   least-damped roots of G_sa at the same densities; and the same at U against TM at U.

    OMP_NUM_THREADS=1 .venv/bin/python bench/velocity_scaling_cfd.py [--densities 0.35 0.45 0.55]
"""

from __future__ import annotations

import argparse
import copy
import os
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

from aeroarma.aeroelastic import coupled  # noqa: E402
from aeroarma.aeroelastic.model import build_model  # noqa: E402
from aeroarma.aeroelastic.sweep import model_sweep  # noqa: E402
from aeroarma.aeroelastic.training import identify, steady_force  # noqa: E402
from aeroarma.aeroelastic.velocity import VelocityScaledSurrogate  # noqa: E402
from aeroarma.case import load_case  # noqa: E402
from aeroarma.fmi.cosim import CoSimUnit  # noqa: E402

RATIO = 0.85


def tm_damping(case, folder, densities):
    """TM through cfd.fmu at the densities: the least-damped damping ratio and frequency of each."""
    model = build_model(case, folder)
    with CoSimUnit(model.fmus["cfd"]) as aero:
        aero.initialize(rho=case["flow"]["training_density"])
        f0, _, _ = steady_force(model, aero, "steady")
    sweep = model_sweep(model, model.fmus["cfd"], "tm", steady_force=f0 / case["flow"]["training_density"])
    rows = {}
    for point in sweep.run(densities):
        modes = point.modes
        rows[point.density] = (modes.damping_ratio.tolist(), modes.frequency_hz.tolist())
        print(f"   TM rho {point.density:g}: damping {np.round(modes.damping_ratio, 6).tolist()}, "
              f"{np.round(modes.frequency_hz, 4).tolist()} Hz", flush=True)
    return model, rows


def surrogate_damping(surrogate, velocity, densities, free):
    rows = {}
    for rho in densities:
        z = np.linalg.eigvals(surrogate.matrix(rho, velocity))
        frequency, damping = coupled.structural_roots(z, surrogate.step(velocity), free)
        rows[rho] = (damping.tolist(), frequency.tolist())
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--densities", type=float, nargs="+", default=[0.35, 0.45, 0.55])
    args = parser.parse_args(argv)
    case = load_case(ROOT / "models" / "typical_section_cfd")
    flow = case["flow"]
    velocity = flow["mach"] * flow["speed_of_sound"]
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        print(f"1. identification at U = {velocity:.2f} m/s, dt = {case['time']['dt']:g} s", flush=True)
        model = build_model(case, folder / "U")
        ident = identify(model, folder / "U")
        print(f"   na = {ident['chosen']['na']}, nb = {ident['chosen']['nb']}, held-out NRMSE "
              f"{ident['chosen']['evaluation_nrmse']:.3e}", flush=True)
        surrogate = VelocityScaledSurrogate(model.M, model.C, model.K, ident["model"], velocity, model.dt, model.hold,
                                            model.force_input)
        sections = copy.deepcopy(case.sections)
        sections["flow"]["speed_of_sound"] = RATIO * flow["speed_of_sound"]
        sections["time"]["dt"] = case["time"]["dt"] / RATIO
        slower = replace(case, name=f"{case.name}_U{RATIO:g}", sections=sections)
        results = {}
        for label, run_case, u in (("U' = 0.85 U", slower, RATIO * velocity), ("U", case, velocity)):
            print(f"2. TM at {label} = {u:.2f} m/s, dt = {run_case['time']['dt']:.6g} s", flush=True)
            _, tm = tm_damping(run_case, folder / label.replace("'", "p").replace(" ", ""), args.densities)
            results[label] = (tm, surrogate_damping(surrogate, u, args.densities, model.free))
    print(f"\nleast damping ratio, TM against the surrogate identified at U (scaled to U'), {time.perf_counter() - start:.0f} s:")
    for label, (tm, arma) in results.items():
        print(f"  {label}:")
        for rho in args.densities:
            d_tm, d_arma = min(tm[rho][0]), min(arma[rho][0])
            f_tm = tm[rho][1][int(np.argmin(tm[rho][0]))]
            f_arma = arma[rho][1][int(np.argmin(arma[rho][0]))]
            print(f"    rho {rho:g}: TM {d_tm:+.6f} ({f_tm:.4f} Hz), ARMA {d_arma:+.6f} ({f_arma:.4f} Hz): "
                  f"difference {d_arma - d_tm:+.2e} ({100 * (d_arma - d_tm) / abs(d_tm):+.2f}%), frequency "
                  f"{100 * (f_arma / f_tm - 1):+.3f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
