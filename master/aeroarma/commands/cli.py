"""The `aeroarma` command line: the parser and the dispatch to the commands (one module each)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..enums import HOLDS
from ..errors import CaseError, FmuError

__all__ = ["DESCRIPTION", "main"]

DESCRIPTION = """\
CFD-based aeroelastic analysis by the ARMA system-identification method of Gupta & Bach (2007),
with the structure, the aerodynamics and the identified surrogate as FMI 2.0 co-simulation units.
A case is a folder models/<case>/ with a case.toml (see docs/cases.md); a steady CFD case has a
[geometry] section and no [structure], and runs with `aeroarma steady`."""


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
    from . import ase, check, flutter, modes, steady
    parser = argparse.ArgumentParser(prog="aeroarma", description=DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    flutter_command = _case_command(commands, "flutter", "the whole ARMA flutter procedure and the TM reference",
                                    flutter.HELP, "models/typical_section", flutter.main)
    flutter_command.add_argument("--dt", type=float, help="override [time] dt of the case, in seconds")
    flutter_command.add_argument("--hold", choices=tuple(HOLDS), help="override [time] hold: zoh (the paper's "
                                 "zero-order hold) or foh (first-order hold, second order in dt)")
    _case_command(commands, "ase", "flutter suppression: control law on G_sa, closed loop through FMI", ase.HELP,
                  "models/typical_section_flap (it needs a [flap] section)", ase.main)
    steady_command = _case_command(commands, "steady", "steady Euler solution of a [geometry] case", steady.HELP,
                                   "models/naca0012_transonic", steady.main)
    steady_command.add_argument("--alpha", type=float, help="override [flow] alpha_deg, in degrees")
    _case_command(commands, "modes", "finite-element modal analysis of a plate wing", modes.HELP, "models/agard445",
                  modes.main)
    check_command = commands.add_parser("check", help="validate a case file and exit", description=check.HELP)
    check_command.add_argument("case", type=Path)
    check_command.set_defaults(run=check.main)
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
