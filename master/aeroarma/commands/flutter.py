"""`aeroarma flutter`: the whole procedure on a case, with its results written to one folder.

Results (documented in docs/results.md): flutter.json, sweep.csv, identification.json,
training.csv, root_locus.csv, the PNG plots and the FMUs that were used (fmus/).
"""

from __future__ import annotations

import csv
import logging
import time
from pathlib import Path

import numpy as np

from ..aeroelastic import coupled

from ..plots import flutter as plots
from ..case import Case
from .. import defaults
from ..aeroelastic.model import build_model
from ..aeroelastic.sweep import damping_crossing, model_sweep
from ..aeroelastic.training import identify

from ..case import load_case
from .logs import run_folder
from ..atomic import atomic_open, write_csv, write_json

__all__ = ["HELP", "run_flutter", "main"]

log = logging.getLogger(__name__)

HELP = """\
Run the paper's procedure on a case: build structure.fmu and the aerodynamic unit, the clamped run
(f0), training on a multistep input, least-squares ARX fits over (na, nb) ranked on a held-out
response, arma.fmu, impulse responses over the densities with structure.fmu + arma.fmu (ARMA) and
with structure.fmu + the aerodynamic unit (TM), damping by the matrix pencil, the flutter density
(exact, TM, ARMA) and the root locus of G_sa. With [aerodynamics] unit = "cfd" the aerodynamic unit
is cfd.fmu, the unsteady Euler solver on the case's [geometry] (steady flow first, progress bars on
every CFD run, training checkpoints in OUT/checkpoints/ that a rerun into the same OUT resumes
from). A CFD case does not time-march unless --tm asks: the surrogate's answer takes minutes, the
TM reference through cfd.fmu about an hour on models/typical_section_cfd. Writes to OUT:
flutter.json, sweep.csv, identification.json, training.csv, root_locus.csv, PNG plots, fmus/,
run.json, run.log (and cfd_steady.json)."""


def _attempt(search, notes: dict, key: str) -> tuple[float | None, float | None]:
    """(density, frequency) of a flutter search, or (None, None) with the reason kept in notes: no
    flutter inside the densities is a result, not a failure."""
    try:
        point = search()
    except (ValueError, RuntimeError) as reason:
        notes[key] = str(reason)
        log.warning("%s: %s", key, reason)
        return None, None
    return point.density, point.frequency_hz


def run_flutter(case: Case, out_dir: Path, dt: float | None = None, hold: str | None = None,
                tm: bool | None = None) -> dict:
    """Run steps 0-5 and (tm) the time-marched reference; return the flutter.json content.

    Parameters
    ----------
    case : a validated case; out_dir : the run's folder.
    dt, hold : override [time] dt and hold.
    tm : time-march through the case's aerodynamic unit at the sweep's densities; None: the unit's
        default (AeroUnit.time_march_by_default: piston yes, CFD no).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    timing = {}
    start = time.perf_counter()
    model = build_model(case, out_dir, dt, hold)
    tm = model.unit.time_march_by_default if tm is None else tm
    log.info("step 0: %s, N = %d, dt = %g s, hold %s; FMUs in %s", case.name, model.n, model.dt, model.hold,
             out_dir / "fmus")
    ident = identify(model, out_dir)
    timing["identification"] = time.perf_counter() - start

    # matrices: the exact continuous system, the discrete G_sa of the ARMA model and of TM
    sweep_config, flow = case["sweep"], case["flow"]
    densities = np.asarray(sweep_config["densities"])
    structure = coupled.discretize_structure(model.M, model.C, model.K, model.dt, model.hold, model.force_input)
    arma = coupled.AeroStateSpace.from_arx(*ident["model"].state_space())
    G_sa = lambda rho: coupled.coupled_matrix(structure, arma, rho)  # noqa: E731
    grid = np.linspace(densities[0], densities[-1], defaults.MATRIX_GRID_POINTS)
    # without a closed-form unit (CFD), piston theory is a comparison whose flutter may lie well
    # outside the unit's densities
    piston_grid = grid if model.unit.closed_form else np.linspace(
        densities[0], defaults.COMPARISON_GRID_FACTOR * densities[-1], defaults.COMPARISON_GRID_POINTS)
    notes: dict[str, str] = {}
    if model.exact_aero is None:  # a structure without a closed-form aerodynamic reference
        exact = tm_matrix = (None, None)
        notes["exact"] = notes["tm_matrix"] = f"[structure] model = {case['structure']['model']!r} has no closed-form aerodynamics"
    else:
        E, D = model.exact_aero
        quasi_steady = coupled.AeroStateSpace.quasi_steady(E, D)  # TM's aerodynamics as matrices
        exact = _attempt(lambda: coupled.continuous_flutter(
            lambda r: coupled.continuous_matrix(model.M, model.C, model.K, E, D, r, model.force_input), piston_grid),
            notes, "exact")
        tm_matrix = _attempt(lambda: coupled.discrete_flutter(lambda r: coupled.coupled_matrix(structure, quasi_steady, r),
                                                              piston_grid, model.dt, "tm_matrix"), notes, "tm_matrix")
    arma_roots = _attempt(lambda: coupled.discrete_flutter(G_sa, grid, model.dt, "arma: roots of G_sa"), notes, "arma")
    if exact[0] is not None:
        log.info("exact (continuous) flutter density %.6g kg/m^3 at %.4g Hz", *exact)

    # step 5 and TM: impulse responses at each density, damping by the matrix pencil
    damping, frequency, crossings, histories = {}, {}, {}, {}
    steps = {"identification": ident["aero_steps"]}  # steps of the aerodynamic unit (CFD steps with cfd)
    sweep_csv, sweep_rows = out_dir / "sweep.csv", []
    header = (["method", "density"] + [f"frequency{i + 1}_hz" for i in range(model.free)]
              + [f"damping{i + 1}" for i in range(model.free)])
    sweeps = [("arma", model.fmus["arma"])] + ([("tm", model.fmus[model.aero_unit])] if tm else [])
    if not tm:
        crossings["tm"] = (None, None)
        notes["tm"] = f"not run: no time marching through {model.aero_unit}.fmu (--no-tm, or the unit's default)"
        log.info("TM: %s", notes["tm"])
    for label, fmu in sweeps:
        t0 = time.perf_counter()
        sweep = model_sweep(model, fmu, label, steady_force=np.asarray(ident["f0"]) / flow["training_density"])
        rows_f, rows_d = [], []
        for i, point in enumerate(sweep.run(densities)):
            rho, modes = point.density, point.modes
            rows_f.append(modes.frequency_hz.tolist())
            rows_d.append(modes.damping_ratio.tolist())
            sweep_rows.append([label, rho] + rows_f[-1] + rows_d[-1])
            write_csv(sweep_csv, header, sweep_rows)  # keep what is done if a later density fails
            log.info("%s %d/%d: rho = %.4g, damping %s", label, i + 1, len(densities), rho,
                     np.round(modes.damping_ratio, 5).tolist())
        damping[label], frequency[label] = rows_d, rows_f
        crossings[label] = _attempt(lambda: damping_crossing(sweep, densities, np.array(rows_d),
                                                             sweep_config["refine"]),
                                    notes, "tm" if label == "tm" else "arma_response")
        histories[label] = {float(r): sweep.responses[r] for r in (densities[0], densities[-1])}
        timing[label] = time.perf_counter() - t0
        steps[label] = sweep.steps_run
    matrix_rows = [coupled.structural_roots(np.linalg.eigvals(G_sa(r)), model.dt, model.free) for r in densities]
    frequency["arma_matrix"] = [f.tolist() for f, _ in matrix_rows]
    damping["arma_matrix"] = [d.tolist() for _, d in matrix_rows]

    locus_densities = np.linspace(0.0, densities[-1], sweep_config["locus_points"])
    locus = coupled.root_locus(G_sa, locus_densities)
    _write_locus(out_dir / "root_locus.csv", locus_densities, locus)

    flutter_density = {"exact": exact[0], "tm": crossings["tm"][0], "arma": arma_roots[0],
                       "arma_response": crossings["arma"][0], "tm_matrix": tm_matrix[0]}
    flutter_frequency = {"exact": exact[1], "tm": crossings["tm"][1], "arma": arma_roots[1],
                         "arma_response": crossings["arma"][1], "tm_matrix": tm_matrix[1]}
    # with CFD the piston-theory values are a comparison, not the reference: TM through cfd.fmu is
    reference = "exact"
    if not model.unit.closed_form or model.exact_aero is None:
        reference = "tm" if tm else "none"
        for values in (flutter_density, flutter_frequency):
            values["piston_theory"], values["piston_tm_matrix"] = values.pop("exact"), values.pop("tm_matrix")
    base = flutter_density.get(reference)
    result = {
        "case": case.name, "aerodynamics": model.aero_unit, "reference": reference, "time_marched": tm,
        "dt": model.dt,
        "hold": model.hold, "training_density": flow["training_density"],
        "flutter_density": flutter_density,
        "flutter_frequency_hz": flutter_frequency,
        "relative_error": {k: (v - base) / base for k, v in flutter_density.items()
                           if k != reference and v is not None and base is not None},
        "notes": notes,
        "densities": densities.tolist(), "damping": damping, "frequency_hz": frequency,
        "identification": {k: ident[k] for k in ("chosen", "f0", "training_density")},
        "fmus": {k: str(v.relative_to(out_dir)) for k, v in model.fmus.items()},
        "timing_s": timing,
        "steps": steps,
    }
    write_json(out_dir / "flutter.json", result)
    plots.damping_and_frequency(result, out_dir / "damping_vs_density.png")
    plots.root_locus(locus_densities, locus, out_dir / "root_locus.png", flutter_density["arma"])
    plots.time_histories(histories, out_dir / "time_histories.png", [f"{c[0]} [{c[1]}]" for c in model.coordinates])
    plots.identification(*ident["evaluation"], model.dt, out_dir / "identification.png")
    timing["total"] = time.perf_counter() - start
    write_json(out_dir / "flutter.json", result)
    return result


def _write_locus(path: Path, densities, roots) -> None:
    with atomic_open(path, newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["density", "root", "real", "imag"])
        for rho, row in zip(densities, roots):
            for j, z in enumerate(row):
                writer.writerow([f"{rho:.9g}", j, f"{z.real:.15g}", f"{z.imag:.15g}"])


def main(args) -> int:
    """`aeroarma flutter CASE --out DIR [--dt DT] [--hold H] [--tm | --no-tm]`."""
    case = load_case(args.case, dt=args.dt)  # a --dt is checked before the folder is touched
    with run_folder(args, 'flutter', case.path) as run:
        result = run_flutter(case, run.path, dt=args.dt, hold=args.hold, tm=args.tm)
    rho, error = result["flutter_density"], result["relative_error"]

    def shown(method):
        if method == "tm" and not result["time_marched"]:
            return "not run"
        if rho[method] is None:
            return "none in range"
        return f"{rho[method]:.6g}" + (f" ({100 * error[method]:+.3f}%)" if method in error else "")

    if "piston_theory" in rho:  # a unit without a closed form: TM through it is the reference, if run
        tm = f"TM ({result['aerodynamics']}) {shown('tm')} | " if result["time_marched"] else ""
        print(f"\nflutter density [kg/m^3]: {tm}ARMA {shown('arma')} | piston theory {shown('piston_theory')}")
    else:
        print(f"\nflutter density [kg/m^3]: exact {shown('exact')} | TM {shown('tm')} | ARMA {shown('arma')}")
    for method, reason in result["notes"].items():
        print(f"  {method}: {reason}")
    print(f"results in {args.out}/flutter.json; total {result['timing_s']['total']:.1f} s")
    return 0
