"""aeroelastic.fmu in a larger simulation: a wing (or section) flying through a "1 - cosine" vertical
gust, modelled as an external generalized force, with the tip deflection plotted.

The gust is a vertical air velocity w_g(t) = (U_g / 2) (1 - cos(2 pi t / T)) over T = L / V (gust
length L at the flight speed V = Mach a_inf), uniform over the structure (no penetration delay). In
first-order piston theory (the aerodynamics of piston.fmu, docs/design.md) the surface's normal velocity
relative to the air gains -w_g (z . n0), so the gust adds to each generalized force

    f_ext,k(t) = rho a_inf w_g(t) sum_p A_p (z . n0_p)(n0_p . phi_k,p)

over the wetted surface's points p (the case's piston quadrature: areas A_p, normals n0_p, mode
shapes phi_k,p). This is the gust generator of the larger simulation; aeroelastic.fmu is the wing,
run here by fmpy's own master with f_ext as its input. (With a surrogate identified from the CFD
unit, the piston-theory gust is an approximation of the gust loads, not the CFD's.)

    .venv/bin/aeroarma flutter models/cantilever_wing --out results/cantilever_wing
    .venv/bin/python examples/gust_response.py results/cantilever_wing [--density 0.5] [--gust 1.0]
        [--length 20] [--duration 0.5] [--plot gust_response.png]

Prints the largest deflection of each physical output and writes the plot of the deflections (and
twists) against time beside the gust.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import read_model_description, simulate_fmu  # noqa: E402

from aeroarma.aeroelastic.model import make_model  # noqa: E402
from aeroarma.aero.piston import piston_surface  # noqa: E402
from aeroarma.case import load_case  # noqa: E402


def gust_velocity(t: np.ndarray, amplitude: float, period: float) -> np.ndarray:
    """w_g(t) [m/s] of a 1 - cosine gust of peak `amplitude` lasting `period` [s] from t = 0."""
    return np.where(t <= period, 0.5 * amplitude * (1.0 - np.cos(2.0 * np.pi * t / period)), 0.0)


def gust_forces(model, density: float) -> np.ndarray:
    """sum_p rho a_inf A_p (z . n0_p)(n0_p . phi_k,p): the generalized force per unit upward gust velocity."""
    surface = piston_surface(model.structure, model.case)
    normal_shape = np.einsum("pc,pkc->pk", surface["normal"], surface["phi"])  # n0 . phi_k
    return density * model.case["flow"]["speed_of_sound"] * (surface["area"] * surface["normal"][:, 2]) @ normal_shape


def main(argv=None) -> np.ndarray:
    """Run the example (arguments as the command line's); return fmpy's result: time and the physical outputs."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run", type=Path, help="a finished `aeroarma flutter` (or `ase`) output folder")
    parser.add_argument("--density", type=float, help="kg/m^3 (default: the training density)")
    parser.add_argument("--gust", type=float, default=1.0, help="peak gust velocity U_g [m/s] (1)")
    parser.add_argument("--length", type=float, default=20.0, help="gust length L [m] (20)")
    parser.add_argument("--duration", type=float, default=0.5, help="simulated time [s] (0.5)")
    parser.add_argument("--plot", type=Path, default=Path("gust_response.png"))
    args = parser.parse_args(argv)

    case = load_case(json.loads((args.run / "run.json").read_text())["case"])
    model = make_model(case)  # the structure of the run's case (its FMUs are the run's)
    fmu = args.run / "fmus" / "aeroelastic.fmu"
    flow = case["flow"]
    density = args.density or flow["training_density"]
    speed = flow["mach"] * flow["speed_of_sound"]
    period = args.length / speed
    steps = int(round(args.duration / model.dt))
    t = model.dt * np.arange(steps)
    w = gust_velocity(t, args.gust, period)
    forces = np.outer(w, gust_forces(model, density))  # (steps, N)

    signals = np.zeros(steps, dtype=[("time", float)] + [(f"f_ext[{i + 1}]", float) for i in range(model.n)])
    signals["time"] = t
    for i in range(model.n):
        signals[f"f_ext[{i + 1}]"] = forces[:, i]
    physical = [v for v in read_model_description(str(fmu)).modelVariables
                if v.causality == "output" and "." in v.name]
    result = simulate_fmu(str(fmu), stop_time=t[-1], output_interval=model.dt, input=signals,
                          start_values={"rho": density}, output=[v.name for v in physical])

    print(f"{case.name}: 1 - cosine gust U_g = {args.gust:g} m/s, L = {args.length:g} m ({1e3 * period:.3g} ms at "
          f"V = {speed:.4g} m/s), rho = {density:g} kg/m^3, {steps} steps of {model.dt:g} s")
    for v in physical:
        peak = np.abs(result[v.name]).max()
        when = result["time"][np.argmax(np.abs(result[v.name]))]
        print(f"  max |{v.name}| = {peak:.4g} {v.unit} at t = {when:.4g} s")

    quantities = sorted({v.name.split(".")[-1] for v in physical})
    figure, axes = plt.subplots(len(quantities) + 1, 1, sharex=True, figsize=(7, 2.4 * (len(quantities) + 1)))
    axes[0].plot(t, w, "k")
    axes[0].set_ylabel("gust w_g [m/s]")
    for ax, quantity in zip(axes[1:], quantities):
        for v in physical:
            if v.name.endswith("." + quantity):
                ax.plot(result["time"], result[v.name], label=v.name.rsplit(".", 1)[0])
        unit = next(v.unit for v in physical if v.name.endswith("." + quantity))
        ax.set_ylabel(f"{quantity} [{unit}]")
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{case.name}: aeroelastic.fmu in a 1 - cosine gust, rho = {density:g} kg/m^3", fontsize=10)
    figure.tight_layout()
    figure.savefig(args.plot, dpi=120)
    print(f"plot: {args.plot}")
    return result


if __name__ == "__main__":
    main()
