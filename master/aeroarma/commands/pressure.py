"""`aeroarma pressure`: the unsteady surface pressure of the case's modes in harmonic motion through
the CFD solver, the first harmonic of Cp per unit generalized coordinate.

Results (docs/results.md): harmonic_pressure.json, surface_cp_harmonic.csv, on a half wing
surface_cp_harmonic_sections.csv (true span sections), surface_harmonic.vtu, cp_harmonic.png.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

from ..aeroelastic.pressure import PressureStudy, pressure_modes, pressure_study
from ..atomic import write_json
from ..case import Case, load_case
from ..errors import CaseError
from .run_context import print_closing, run_folder

__all__ = ["HELP", "write_pressure", "main"]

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
    pressure_modes(case, args.mode)


def write_pressure(study: PressureStudy, case: Case, out_dir: Path) -> dict:
    """The files of the modes finished so far (docs/results.md): surface_cp_harmonic.csv,
    surface_harmonic.vtu, on a half wing surface_cp_harmonic_sections.csv, cp_harmonic.png and
    harmonic_pressure.json; return harmonic_pressure.json's content."""
    from ..cfd.files import write_harmonic_files
    table, per_mode = write_harmonic_files(study.solver, case["geometry"], study.results, out_dir)
    _plot(study.solver, table, per_mode, study.results, out_dir)
    write_json(out_dir / "harmonic_pressure.json", study.summary)
    return study.summary


def _plot(solver, table, per_mode, results, out_dir: Path) -> None:
    """cp_harmonic.png: the first harmonic on the airfoil section (2D), or on a half wing's span sections."""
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
        out_dir = Path(run.path)
        study = pressure_study(case, args.frequency, args.mode, args.amplitude, args.steps_per_cycle, args.cycles,
                               on_mode=lambda so_far: write_pressure(so_far, case, out_dir))
        result = study.summary
    print(f"\nfirst harmonic of Cp at {result['frequency_hz']:g} Hz (k = {result['reduced_frequency']:.4g} on the "
          f"semichord {result['reference_semichord']:g} m), {result['cycles']} periods of {result['steps_per_cycle']} steps")
    for m in result["modes"]:
        print(f"mode {m['mode']}: amplitude {m['amplitude']:g}, periodic to {m['periodicity']:.2e}, "
              f"{m['inner_iterations_per_step']:.1f} inner iterations a step, {m['seconds']:.0f} s")
    print_closing(result, args.out, "harmonic_pressure.json")
    return 0
