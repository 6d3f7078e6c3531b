"""`aeroarma ase`: flutter suppression with a control surface, designed on G_sa, verified through FMI.

    step 0-4  as `aeroarma flutter`: structure.fmu with the flap's actuator, piston.fmu, the ARMA
              surrogate trained with the flap excited too (its B_i carry the control columns)
    step 5    open loop: flutter density (exact, ARMA G_sa, TM matrix)
    step 6    design: LQG on the ARMA G_sa at design_density_factor x the open-loop flutter density;
              margins at the plant input; controller.fmu
    step 7    closed loop: flutter density by the matrices (ARMA and TM) and by impulse responses
              through the FMUs (structure + ARMA or the case's aerodynamic unit + controller); root loci
    step 8    the paper's Fig. 7: at response_density_factor x the open-loop flutter density, the
              response without control and with the control switched on at switch_on_time (TM)

Results (docs/results.md): ase.json, ase_sweep.csv, ase_time_history.csv, PNGs, fmus/, run.log.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np

from ..aeroelastic import coupled
from ..aeroelastic.model import Model
from ..aeroelastic.sweep import damping_crossing, model_sweep
from ..ase import design as ase
from ..ase.procedure import (require_flap, check_windows, closed_loop_flutter, disturbance, envelope_report, finite_or_none, least_damping,
                             prepare, time_history)
from ..case import Case
from ..plots import ase as ase_plots

from ..case import load_case
from .logs import run_folder
from ..atomic import write_csv, write_json

__all__ = ["HELP", "run_ase", "main"]

log = logging.getLogger(__name__)

HELP = """\
Aeroservoelasticity on a case with a control surface ([flap], [actuator], [control]): the paper's
procedure with the flap excited in training too, the open-loop flutter density, an LQG law designed
on the ARMA G_sa (python-control) at [control] design_density_factor x the open-loop flutter
density, its gain and phase margins at the plant input, controller.fmu, the closed-loop flutter
density by the matrices (ARMA and TM) and by impulse responses through the FMUs, and the paper's
Fig. 7: the response above the open-loop flutter density with the control switched on at
[control] switch_on_time. Writes to OUT: ase.json, ase_sweep.csv, ase_time_history.csv, the PNG
plots, identification.json, training.csv, fmus/, run.log."""



def run_ase(case: Case, out_dir: Path, tm: bool | None = None) -> dict:
    """Steps 0-8; returns the ase.json content.

    Parameters
    ----------
    case : a validated case with a [flap]; out_dir : the run's folder.
    tm : run the closed-loop sweep and the Fig. 7 runs through the case's aerodynamic unit (TM);
        without, the Fig. 7 runs go through arma.fmu. None: the unit's default.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    prepared = prepare(case, out_dir)
    config = case["control"]
    model, law, plant = prepared.model, prepared.law, prepared.plant
    open_arma = prepared.open_loop["arma"]
    arma_A, B_arma, Cy_arma = prepared.plants["arma"]
    margins = ase.margins(plant, law)
    lower, upper = ase.gain_limits(plant, law)
    phase_limit = ase.phase_limit(plant, law)
    log.info("step 6: %r; %r; by eigenvalues: gain limits %.4g .. %.4g, phase limit %.2f deg", law, margins, lower,
             upper, phase_limit)

    # step 7: closed loop, by the matrices and through the FMUs
    wide = np.linspace(0.02, config["max_density_factor"], config["density_points"]) * open_arma.density
    notes = {}
    closed = {}
    for label, (A_of, B, Cy) in prepared.plants.items():
        try:
            closed[label] = closed_loop_flutter(A_of, B, Cy, law, wide, model.dt, f"{label}: closed loop").density
        except ValueError as reason:
            closed[label], notes[label] = None, str(reason)
            log.warning("closed loop %s: %s", label, reason)
    cosim_densities = np.linspace(open_arma.density, wide[-1], 6)
    sweep_rows, cosim = [], {}
    tm = model.unit.time_march_by_default if tm is None else tm
    sweeps = [("arma_response", model.fmus["arma"])] + ([("tm", model.fmus[model.aero_unit])] if tm else [])
    if not tm:
        cosim["tm"], notes["tm"] = None, f"not run: no time marching through {model.aero_unit}.fmu (--no-tm)"
    for label, fmu in sweeps:
        # from the disturbance of the Fig. 7 run, small enough that the actuator stays linear
        sweep = model_sweep(model, fmu, label, model.fmus["controller"], config["measurements"], 2 * model.free,
                            impulse=disturbance(model, config))
        damping = []
        for point in sweep.run(cosim_densities):
            rho, modes = point.density, point.modes
            damping.append(modes.damping_ratio.tolist())
            sweep_rows.append([label, rho] + modes.frequency_hz.tolist() + modes.damping_ratio.tolist())
            log.info("closed loop %s: rho = %.4g, damping %s", label, rho, np.round(modes.damping_ratio, 5).tolist())
        try:
            cosim[label] = damping_crossing(sweep, cosim_densities, np.array(damping), True).density
        except RuntimeError as reason:
            cosim[label], notes[label] = None, str(reason)
        if sweep.limited():  # expected past flutter, where a response grows until the flap saturates
            log.info("%s: the actuator reached a limit at densities %s; damping fitted before it", label,
                     np.round(sweep.limited(), 5).tolist())
    write_csv(out_dir / "ase_sweep.csv", ["method", "density"] + [f"frequency{i + 1}_hz" for i in range(2 * model.free)]
                + [f"damping{i + 1}" for i in range(2 * model.free)], sweep_rows)

    locus_densities = np.linspace(0.0, wide[-1], case["sweep"]["locus_points"])
    locus_open = coupled.root_locus(arma_A, locus_densities)
    locus_closed = coupled.root_locus(lambda r: ase.closed_loop_matrix(arma_A(r), B_arma, Cy_arma, law),
                                      locus_densities)
    damping_curves = {"open loop (ARMA G_sa)": [least_damping(z, model.dt) for z in locus_open],
                      "closed loop (ARMA G_sa)": [least_damping(z, model.dt) for z in locus_closed]}

    # step 8: Fig. 7 (structure + the aerodynamic unit, or arma.fmu without TM, + controller)
    rho_response = config["response_density_factor"] * open_arma.density
    fig7, fig7_label = (model.fmus[model.aero_unit], "tm") if tm else (model.fmus["arma"], "arma")
    uncontrolled, _ = time_history(model, fig7, rho_response, config, False, f"{fig7_label}-open")
    controlled, limits = time_history(model, fig7, rho_response, config, True, f"{fig7_label}-closed")
    envelope = envelope_report(controlled, config["switch_on_time"], model.free)
    log.info("step 8: rho = %.4g: envelope x%.3g before the switch-on, x%.3g after; flap |beta| <= %.4g rad, "
             "|beta'| <= %.4g rad/s; limit steps %s", rho_response, envelope["growth_before_switch_on"],
             envelope["decay_after_switch_on"], limits["max_deflection"], limits["max_rate"],
             {k: limits[k] for k in ("stroke_limit_steps", "rate_limit_steps")})
    _write_history(out_dir / "ase_time_history.csv", model, uncontrolled, controlled)

    result = {
        "case": case.name, "dt": model.dt, "hold": model.hold,
        "open_loop_flutter_density": open_arma.density,
        "closed_loop_flutter_density": closed["arma"],
        "gain_margin_db": finite_or_none(margins.gain_margin_db),
        "phase_margin_deg": finite_or_none(margins.phase_margin_deg),
        "switch_on_time": config["switch_on_time"],
        "design_density": plant.density,
        "open_loop": {**{k: p.density for k, p in prepared.open_loop.items()}, "frequency_hz": open_arma.frequency_hz},
        "closed_loop": {"arma": closed["arma"], "tm_matrix": closed["tm_matrix"], **cosim},
        "closed_loop_ratio": closed["arma"] / open_arma.density if closed["arma"] else None,
        "margins": {"upper_gain_margin_db": finite_or_none(margins.upper_gain_margin_db),
                    "lower_gain_margin_db": finite_or_none(margins.lower_gain_margin_db),
                    "crossover_hz": margins.crossover_hz, "phase_crossover_hz": margins.phase_crossover_hz,
                    "gain_limits_by_eigenvalues": [finite_or_none(lower), finite_or_none(upper)],
                    "phase_limit_by_eigenvalues_deg": finite_or_none(phase_limit)},
        "response": {"density": rho_response, "aerodynamics": fig7_label, **envelope, **limits},
        "time_marched": tm,
        "law": {"states": law.A.shape[0], "measurements": config["measurements"], "method": "LQG (dlqr + dlqe)"},
        "notes": notes,
        "fmus": {k: str(v.relative_to(out_dir)) for k, v in model.fmus.items()},
    }
    write_json(out_dir / "ase.json", result)
    labels = [f"{c[0]} [{c[1]}]" for c in model.coordinates]
    ase_plots.switch_on_history(uncontrolled, controlled, config["switch_on_time"], rho_response, labels,
                            out_dir / "ase_time_history.png")
    ase_plots.root_locus_pair(locus_densities, locus_open, locus_closed, out_dir / "ase_root_locus.png")
    ase_plots.damping_open_closed(locus_densities, damping_curves, open_arma.density, closed["arma"],
                              out_dir / "ase_damping_vs_density.png")
    result["timing_s"] = {"total": time.perf_counter() - start}
    write_json(out_dir / "ase.json", result)
    return result


def _write_history(path: Path, model: Model, uncontrolled, controlled) -> None:
    names = [c[0] for c in model.coordinates]
    header = (["t_s"] + [f"open_{n}" for n in names] + [f"closed_{n}" for n in names] + ["closed_delta_cmd"])
    rows = ([f"{t:.9g}"] + [f"{v:.12g}" for v in a] + [f"{v:.12g}" for v in b] + [f"{u[0]:.12g}"]
            for t, a, b, u in zip(controlled.t, uncontrolled.q, controlled.q, controlled.u))
    write_csv(path, header, rows)


def main(args) -> int:
    """`aeroarma ase CASE --out DIR [--tm | --no-tm]`."""
    case = load_case(args.case)
    require_flap(case)
    check_windows(case["control"], source=case.path)
    with run_folder(args, 'ase', case.path) as run:
        result = run_ase(case, run.path, tm=args.tm)
    closed = result["closed_loop"]

    def shown(value):
        return "none in range" if value is None else f"{value:.6g}"

    print(f"\nflutter density [kg/m^3]: open loop {result['open_loop_flutter_density']:.6g} | closed loop "
          f"ARMA {shown(closed['arma'])}, TM matrix {shown(closed['tm_matrix'])}, TM through the FMUs "
          f"{shown(closed.get('tm'))}")
    print(f"margins at rho = {result['design_density']:.4g}: gain {result['gain_margin_db']:.2f} dB, "
          f"phase {result['phase_margin_deg']:.1f} deg")
    response = result["response"]
    print(f"at rho = {response['density']:.4g}: envelope x{response['growth_before_switch_on']:.3g} before the "
          f"switch-on at {result['switch_on_time']:g} s, x{response['decay_after_switch_on']:.3g} after; flap "
          f"{response['max_deflection']:.4g} of {response['stroke']:.4g} rad, rate {response['max_rate']:.4g} of "
          f"{response['rate_limit']:.4g} rad/s")
    for method, reason in result["notes"].items():
        print(f"  {method}: {reason}")
    print(f"results in {args.out}/ase.json; total {result['timing_s']['total']:.1f} s")
    return 0
