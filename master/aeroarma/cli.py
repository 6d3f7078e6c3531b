"""The `aeroarma` command."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from .case import CaseError, load_case
from .cosim import FmuError

DESCRIPTION = """\
CFD-based aeroelastic analysis by the ARMA system-identification method of Gupta & Bach (2007),
with the structure, the aerodynamics and the identified surrogate as FMI 2.0 co-simulation units.
A case is a folder models/<case>/ with a case.toml (see docs/cases.md); a steady CFD case has a
[geometry] section and no [structure], and runs with `aeroarma steady`."""

FLUTTER_HELP = """\
Run the paper's procedure on a case: build structure.fmu and the aerodynamic unit, the clamped run
(f0), training on a multistep input, least-squares ARX fits over (na, nb) ranked on a held-out
response, arma.fmu, impulse responses over the densities with structure.fmu + arma.fmu (ARMA) and
with structure.fmu + the aerodynamic unit (TM), damping by the matrix pencil, the flutter density
(exact, TM, ARMA) and the root locus of G_sa. With [aerodynamics] unit = "cfd" the aerodynamic unit
is cfd.fmu, the unsteady Euler solver on the case's [geometry] (steady flow first, progress bars on
every CFD run, training checkpoints in OUT/checkpoints/ that a rerun into the same OUT resumes
from): a long run (models/typical_section_cfd: about an hour on one core). Writes to OUT:
flutter.json, sweep.csv, identification.json, training.csv, root_locus.csv, PNG plots, fmus/,
run.log (and cfd_steady.json)."""


def _configure_logging(out: Path | None, verbose: bool) -> None:
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stdout)]
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        handlers.append(logging.FileHandler(out / "run.log", mode="w"))
    logging.basicConfig(level=logging.DEBUG if verbose else logging.INFO, handlers=handlers, force=True,
                        format="%(asctime)s %(levelname)s %(message)s", datefmt="%H:%M:%S")
    logging.getLogger("matplotlib").setLevel(logging.WARNING)


def _flutter(args) -> int:
    from .flutter import run_flutter
    case = load_case(args.case)
    _configure_logging(args.out, args.verbose)
    result = run_flutter(case, args.out, dt=args.dt, hold=args.hold)
    rho, error = result["flutter_density"], result["relative_error"]

    def shown(method):
        if rho[method] is None:
            return "none in range"
        return f"{rho[method]:.6g}" + (f" ({100 * error[method]:+.3f}%)" if method in error else "")

    if result["aerodynamics"] == "cfd":  # TM through cfd.fmu is the reference
        print(f"\nflutter density [kg/m^3]: TM (CFD) {shown('tm')} | ARMA {shown('arma')} | "
              f"piston theory {shown('piston_theory')}")
    else:
        print(f"\nflutter density [kg/m^3]: exact {shown('exact')} | TM {shown('tm')} | ARMA {shown('arma')}")
    for method, reason in result["notes"].items():
        print(f"  {method}: {reason}")
    print(f"results in {args.out}/flutter.json; total {result['timing_s']['total']:.1f} s")
    return 0


ASE_HELP = """\
Aeroservoelasticity on a case with a control surface ([flap], [actuator], [control]): the paper's
procedure with the flap excited in training too, the open-loop flutter density, an LQG law designed
on the ARMA G_sa (python-control) at [control] design_density_factor x the open-loop flutter
density, its gain and phase margins at the plant input, controller.fmu, the closed-loop flutter
density by the matrices (ARMA and TM) and by impulse responses through the FMUs, and the paper's
Fig. 7: the response above the open-loop flutter density with the control switched on at
[control] switch_on_time. Writes to OUT: ase.json, ase_sweep.csv, ase_time_history.csv, the PNG
plots, identification.json, training.csv, fmus/, run.log."""


def _ase(args) -> int:
    from .ase_run import run_ase
    case = load_case(args.case)
    _configure_logging(args.out, args.verbose)
    result = run_ase(case, args.out)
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


def _steady(args) -> int:
    from .steady import load_steady_case, run_steady
    case = load_steady_case(args.case)
    _configure_logging(args.out, args.verbose)
    result = run_steady(case, args.out, alpha_deg=args.alpha)
    print(f"\n{result['stopped']} after {result['iterations']} iterations, residual drop "
          f"{result['residual_drop']:.2f} orders")
    print(f"CL {result['CL']:.5f}  CD {result['CD']:.6f}  CM {result['CM']:.5f}")
    if result.get("upper_shock_x") is not None or result.get("lower_shock_x") is not None:
        print(f"shocks at x/c: upper {result.get('upper_shock_x')}, lower {result.get('lower_shock_x')}")
    print(f"results in {args.out}/steady.json; total {result['timing_s']['total']:.1f} s")
    return 0 if result["stopped"] in ("converged", "iteration limit") else 3


def _modes(args) -> int:
    from .modes_output import run_modes
    case = load_case(args.case)
    _configure_logging(args.out, args.verbose)
    report = run_modes(case, args.out)
    print("frequencies [Hz]: " + ", ".join(f"{f:.3f}" for f in report["frequencies_hz"]))
    print(f"kept modes {report['selection']}; M-orthonormal to {report['orthonormality_error']:.1e}, "
          f"largest eigen-residual {max(report['residual']):.1e}")
    print(f"results in {args.out}/modes.json, modes.vtu, surface_modes.vtu, modes.png")
    return 0


def _check(args) -> int:
    from .case import read_toml
    from .steady import load_steady_case
    raw = read_toml(args.case)[1]
    steady = "geometry" in raw and "structure" not in raw  # a flutter case with CFD has a [geometry] too
    case = load_steady_case(args.case) if steady else load_case(args.case)
    print(f"{case.path}: valid")
    return 0


STEADY_HELP = """\
Mesh the case's geometry with gmsh (physical groups wall / farfield / symmetry), solve the steady
Euler equations (edge-based finite volumes on the median dual, Roe or HLLC fluxes, MUSCL with
Venkatakrishnan's limiter, implicit local time stepping) and write steady.json (CL, CD, CM,
residual drop, iterations), surface_cp.csv, convergence.csv, volume.vtu and surface.vtu (Mach, Cp,
density), convergence.png and cp.png. Progress every 20 iterations."""

MODES_HELP = """\
Build the plate model of a [structure] model = 'plate_wing' case (MITC4, clamped root), find its
lowest [modes] count modes by shift-invert Lanczos, carry the kept ones to the aerodynamic surface
points, and write modes.json, modes.vtu, surface_modes.vtu and modes.png."""


def _case_command(commands, name: str, summary: str, description: str, example: str, run):
    """A command on a case folder with --out and -v."""
    command = commands.add_parser(name, help=summary, description=description,
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
    command.add_argument("case", type=Path, help=f"case folder (or its case.toml), e.g. {example}")
    command.add_argument("--out", type=Path, required=True, help="output folder (created; files overwritten)")
    command.add_argument("-v", "--verbose", action="store_true", help="debug messages, the FMUs' included")
    command.set_defaults(run=run)
    return command


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="aeroarma", description=DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    flutter = _case_command(commands, "flutter", "the whole ARMA flutter procedure and the TM reference",
                            FLUTTER_HELP, "models/typical_section", _flutter)
    flutter.add_argument("--dt", type=float, help="override [time] dt of the case, in seconds")
    flutter.add_argument("--hold", choices=("zoh", "foh"), help="override [time] hold: zoh (the paper's "
                         "zero-order hold) or foh (first-order hold, second order in dt)")
    _case_command(commands, "ase", "flutter suppression: control law on G_sa, closed loop through FMI", ASE_HELP,
                  "models/typical_section_flap (it needs a [flap] section)", _ase)
    steady = _case_command(commands, "steady", "steady Euler solution of a [geometry] case", STEADY_HELP,
                           "models/naca0012_transonic", _steady)
    steady.add_argument("--alpha", type=float, help="override [flow] alpha_deg, in degrees")
    _case_command(commands, "modes", "finite-element modal analysis of a plate wing", MODES_HELP, "models/agard445",
                  _modes)
    check = commands.add_parser("check", help="validate a case file and exit",
                                description="Validate a case file: every key, type and value.")
    check.add_argument("case", type=Path)
    check.set_defaults(run=_check)
    args = parser.parse_args(argv)
    if getattr(args, "dt", None) is not None and not args.dt > 0:
        parser.error(f"--dt must be positive, got {args.dt}")
    try:
        return args.run(args)
    except (CaseError, FmuError, RuntimeError, ValueError) as error:  # CfdError is a RuntimeError
        print(f"aeroarma: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
