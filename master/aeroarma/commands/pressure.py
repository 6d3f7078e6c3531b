"""`aeroarma pressure`: the unsteady surface pressure of the case's modes in harmonic motion through
the CFD solver, the first harmonic of Cp per unit generalized coordinate.

Results (docs/results.md): harmonic_pressure.json, surface_cp_harmonic.csv, on a half wing
surface_cp_harmonic_sections.csv (true span sections), surface_harmonic.vtu, cp_harmonic.png.
"""

from __future__ import annotations

import logging
import math
import time
from pathlib import Path

from ..atomic import write_json
from ..case import Case, load_case
from ..errors import CaseError
from .run_context import print_closing, run_folder

__all__ = ["HELP", "run_pressure", "main"]

log = logging.getLogger(__name__)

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
    from ..aero.base import aero_unit, aero_units
    unit = case["aerodynamics"]["unit"]
    if not aero_unit(unit).surface_pressure:
        having = " or ".join(f'"{name}"' for name, entry in aero_units().items() if entry.surface_pressure)
        raise CaseError(f"{case.path}: `aeroarma pressure` needs [aerodynamics] unit = {having} (this case's is "
                        f"{unit!r})")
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
    """The harmonic pressure of `modes` (1-based; all by default), written as each mode finishes (a
    later mode's failure loses no finished one); return harmonic_pressure.json's content."""
    from ..aero.cfd import inner_controls, steady_flow
    from ..aero.cfd_wall import cfd_wall
    from ..aeroelastic.model import make_model
    from ..cfd.files import write_harmonic_files
    from ..cfd.harmonic import harmonic_modes, harmonic_summary
    start = time.perf_counter()
    out_dir = Path(out_dir)
    model = make_model(case)
    solver, steady = steady_flow(case)
    phi, dnormal, length_scale = cfd_wall(model.structure, solver)
    semichord = _reference_semichord(case, length_scale)
    chosen = _modes(case, modes)
    sizes = [amplitude if amplitude is not None else case["training"]["amplitude"][mode] for mode in chosen]
    results, notes = [], {}
    for result, seconds, steps, note in harmonic_modes(
            solver, phi, dnormal, chosen, sizes, frequency_hz=frequency_hz, speed_of_sound=case["flow"]["speed_of_sound"],
            length_scale=length_scale, steps_per_cycle=steps_per_cycle, cycles=cycles, controls=inner_controls(case)):
        if note is not None:
            notes[f"mode {result.mode + 1}"] = note
        results.append((result, seconds, steps))
        summary = harmonic_summary(case.name, case["flow"], solver, steady, results, notes, frequency_hz,
                                   steps_per_cycle, cycles, length_scale, semichord, time.perf_counter() - start)
        table, per_mode = write_harmonic_files(solver, case["geometry"], results, out_dir)
        _plot(solver, table, per_mode, results, out_dir)
        write_json(out_dir / "harmonic_pressure.json", summary)
    return summary


def _plot(solver, table, per_mode, results, out_dir: Path) -> None:
    """cp_harmonic.png: the first harmonic on the section, or on a half wing's span sections."""
    from ..plots import steady as plots
    if per_mode is not None:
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
