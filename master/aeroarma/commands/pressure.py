"""`aeroarma pressure`: the unsteady surface pressure of the case's modes in harmonic motion through
the CFD solver, the first harmonic of Cp per unit generalized coordinate.

Results (docs/results.md): harmonic_pressure.json, surface_cp_harmonic.csv, on a half wing
surface_cp_harmonic_sections.csv (true span sections), surface_harmonic.vtu, cp_harmonic.png.
"""

from __future__ import annotations

import csv
import logging
import math
import time
from pathlib import Path

import numpy as np

from ..atomic import atomic_open, write_json
from ..case import Case, load_case
from ..errors import CaseError
from .logs import print_closing, run_folder
from .steady import write_surface_vtu

__all__ = ["HELP", "run_pressure", "main"]

log = logging.getLogger(__name__)

PERIODICITY = 0.01  # the largest change of the harmonic between the last two periods taken as periodic

HELP = """\
The unsteady surface pressure of a CFD case's modes: from the converged steady flow (as cfd.fmu
starts), each mode in turn moves as q = A sin(2 pi f t) through the Euler solver's dual time steps
(the case's inner iterations, the limiter frozen), and the last of --cycles periods gives the first
harmonic of Cp per unit complex amplitude of q: the real part in phase with the displacement, the
imaginary part with the velocity (the quantity oscillating-wing tests plot), and the generalized
forces' harmonic. A is the case's [training] amplitude (its linear range) unless --amplitude says.
Writes to OUT: harmonic_pressure.json, surface_cp_harmonic.csv, on a half wing
surface_cp_harmonic_sections.csv (true span sections against the local x/c, upper and lower
surfaces apart), surface_harmonic.vtu, cp_harmonic.png, run.json, run.log."""


def _modes(case: Case, asked) -> list[int]:
    count = len(case["training"]["amplitude"])
    if not asked:
        return list(range(count))
    bad = [m for m in asked if not 1 <= m <= count]
    if bad:
        raise CaseError(f"--mode {' '.join(map(str, bad))}: {case.path} has modes 1 to {count}")
    return [m - 1 for m in dict.fromkeys(asked)]


def check_arguments(case: Case, args) -> None:
    """Refuse what cannot run, before any folder is touched."""
    if case["aerodynamics"]["unit"] != "cfd":
        raise CaseError(f"{case.path}: `aeroarma pressure` needs [aerodynamics] unit = \"cfd\" (this case's is "
                        f"{case['aerodynamics']['unit']!r})")
    if not (math.isfinite(args.frequency) and args.frequency > 0):
        raise CaseError(f"--frequency {args.frequency}: must be a finite number of Hz > 0")
    if args.amplitude is not None and not (math.isfinite(args.amplitude) and args.amplitude > 0):
        raise CaseError(f"--amplitude {args.amplitude}: must be finite and > 0")
    if args.cycles < 2 or args.steps_per_cycle < 8:
        raise CaseError(f"--cycles {args.cycles} must be >= 2 and --steps-per-cycle {args.steps_per_cycle} >= 8")
    _modes(case, args.mode)


def _reference_semichord(case: Case, length_scale: float) -> float:
    """[m]: half the reference chord of the [geometry] (a half wing's root chord, a 2D section's unit
    chord) in metres, `length_scale` metres to a mesh length."""
    from ..geometry.kinds import geometry_kind
    geometry = case["geometry"]
    return 0.5 * geometry_kind(geometry["kind"]).reference(geometry)["chord"] * length_scale


def run_pressure(case: Case, out_dir: Path, frequency_hz: float, modes=None, amplitude: float | None = None,
                 steps_per_cycle: int = 64, cycles: int = 3) -> dict:
    """The harmonic pressure of `modes` (1-based; all by default); return harmonic_pressure.json's content."""
    from ..aero.cfd import inner_controls, steady_flow
    from ..aero.cfd_wall import cfd_wall
    from ..aeroelastic.model import make_model
    from ..cfd.harmonic import harmonic_pressure
    start = time.perf_counter()
    out_dir = Path(out_dir)
    model = make_model(case)
    solver, steady = steady_flow(case)
    steady_state = solver.state
    phi, dnormal, length_scale = cfd_wall(model.structure, solver)
    a = case["flow"]["speed_of_sound"]
    semichord = _reference_semichord(case, length_scale)
    results, notes = [], {}
    for mode in _modes(case, modes):
        solver.state = steady_state
        size = amplitude if amplitude is not None else case["training"]["amplitude"][mode]
        total = cycles * steps_per_cycle

        def progress(k, total, report, mode=mode):
            if k % steps_per_cycle == 0 or k == total:
                log.info("mode %d: step %d of %d (period %d), %d inner iterations", mode + 1, k, total,
                         k // steps_per_cycle, report.iterations)
        t0 = time.perf_counter()
        result = harmonic_pressure(solver, phi, dnormal, mode=mode, amplitude=size, frequency_hz=frequency_hz,
                                   speed_of_sound=a, length_scale=length_scale, steps_per_cycle=steps_per_cycle,
                                   cycles=cycles, controls=inner_controls(case), progress=progress)
        log.info("%r (%.1f s)", result, time.perf_counter() - t0)
        if result.periodicity > PERIODICITY:
            notes[f"mode {mode + 1}"] = (f"the last two periods' harmonics differ by {100 * result.periodicity:.1f}% "
                                         f"of the largest: not yet periodic, raise --cycles")
            log.warning("%s", notes[f"mode {mode + 1}"])
        results.append((result, time.perf_counter() - t0, total))
        # what is finished is on disk: a later mode's failure loses no finished one
        summary = _summary(case, solver, steady, results, notes, frequency_hz, steps_per_cycle, cycles, length_scale,
                           semichord, time.perf_counter() - start)
        _write_tables(solver, case, results, out_dir)
        write_json(out_dir / "harmonic_pressure.json", summary)
    return summary


def _summary(case: Case, solver, steady: dict, results, notes: dict, frequency_hz: float, steps_per_cycle: int,
             cycles: int, length_scale: float, semichord: float, seconds: float) -> dict:
    """harmonic_pressure.json's content for the modes finished so far."""
    flow = case["flow"]
    a, speed = flow["speed_of_sound"], flow["mach"] * flow["speed_of_sound"]
    force_scale = a**2 * length_scale ** (solver.mesh.dim - 1)  # fa / rho, SI, of the solver's forces
    return {
        "case": case.name, "mach": flow["mach"], "speed_of_sound": a, "velocity": speed,
        "frequency_hz": frequency_hz, "reduced_frequency": 2 * math.pi * frequency_hz * semichord / speed,
        "reference_semichord": semichord, "steps_per_cycle": steps_per_cycle, "cycles": cycles,
        "dt": 1.0 / (frequency_hz * steps_per_cycle), "steady_flow": steady,
        "modes": [{"mode": r.mode + 1, "amplitude": r.amplitude, "periodicity": r.periodicity,
                   "inner_iterations_per_step": r.inner_iterations, "steps": steps, "seconds": seconds,
                   "generalized_force_per_density": {"real": (force_scale * r.force.real).tolist(),
                                                     "imag": (force_scale * r.force.imag).tolist()}}
                  for r, seconds, steps in results],
        "notes": dict(notes), "timing_s": {"total": seconds},
    }


def _write_tables(solver, case: Case, results, out_dir: Path) -> None:
    from ..cfd.steady import surface_table
    from ..plots import steady as plots
    mesh, dim = solver.mesh, solver.mesh.dim
    names = [f"mode{r.mode + 1}_{part}" for r, _, _ in results for part in ("re", "im")]
    columns = np.column_stack([getattr(r.cp, part) for r, _, _ in results for part in ("real", "imag")])
    table = surface_table(solver, columns)
    with atomic_open(out_dir / "surface_cp_harmonic.csv", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["x", "y"] + (["z"] if dim == 3 else []) + names + ["upper"])
        writer.writerows([[f"{v:.9g}" for v in row[:-1]] + [int(row[-1])] for row in table])
    write_surface_vtu(mesh, out_dir / "surface_harmonic.vtu",
                      {f"Cp1 mode {r.mode + 1} {part}": getattr(r.cp, part) for r, _, _ in results
                       for part in ("real", "imag")})
    from ..geometry.kinds import geometry_kind
    planform = geometry_kind(case["geometry"]["kind"]).planform(case["geometry"])
    if dim == 3 and planform is not None:
        from ..cfd.sections import planform_sections
        per_mode = [(r.mode + 1, planform_sections(mesh, planform, r.cp.real),
                     planform_sections(mesh, planform, r.cp.imag)) for r, _, _ in results]
        with atomic_open(out_dir / "surface_cp_harmonic_sections.csv", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["mode", "y", "span_fraction", "side", "x_over_c", "cp_re", "cp_im", "magnitude",
                             "phase_deg"])
            for mode, real, imag in per_mode:
                for (fraction, re_sides), (_, im_sides) in zip(real, imag):
                    for re_side, im_side in zip(re_sides, im_sides):
                        for xc, re, im in zip(re_side.x_over_c, re_side.values, im_side.values):
                            writer.writerow([mode, f"{re_side.station:.9g}", f"{fraction:g}", re_side.side,
                                             f"{xc:.9g}", f"{re:.9g}", f"{im:.9g}", f"{math.hypot(re, im):.9g}",
                                             f"{math.degrees(math.atan2(im, re)):.6g}"])
        plots.harmonic_sections(per_mode, solver.config, out_dir / "cp_harmonic.png")
    else:
        plots.harmonic_section(table, [r.mode + 1 for r, _, _ in results], solver.config, out_dir / "cp_harmonic.png")


def main(args) -> int:
    """`aeroarma pressure CASE --out DIR --frequency HZ [--mode K ...] [--amplitude A] [--cycles N] [--steps-per-cycle N]`."""
    case = load_case(args.case)
    check_arguments(case, args)
    with run_folder(args, "pressure", case.path) as run:
        result = run_pressure(case, run.path, args.frequency, args.mode, args.amplitude, args.steps_per_cycle,
                              args.cycles)
    print(f"\nfirst harmonic of Cp at {result['frequency_hz']:g} Hz (k = {result['reduced_frequency']:.4g} on the "
          f"semichord {result['reference_semichord']:g} m), {result['cycles']} periods of {result['steps_per_cycle']} steps")
    for m in result["modes"]:
        print(f"mode {m['mode']}: amplitude {m['amplitude']:g}, periodic to {m['periodicity']:.2e}, "
              f"{m['inner_iterations_per_step']:.1f} inner iterations a step, {m['seconds']:.0f} s")
    print_closing(result, args.out, "harmonic_pressure.json")
    return 0
