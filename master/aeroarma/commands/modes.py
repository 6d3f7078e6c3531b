"""`aeroarma modes`: the FE modal analysis of a plate-wing case and its files.

DIR/modes.json (documented in docs/results.md), DIR/modes.vtu (the plate mesh with thickness and the
w, bx, by of every mode, for ParaView), DIR/surface_modes.vtu (the surface points with the displacement
and normal change of the selected modes) and DIR/modes.png (the first modes over the planform).
"""

from __future__ import annotations

from pathlib import Path

from ..case import load_case
from ..errors import CaseError
from ..plots.modes import plot_modes
from ..structure.base import structural_model
from ..structure.modes_files import modes_report, write_vtu
from .logs import run_folder
from ..atomic import write_json

__all__ = ["HELP", "run_modes", "main"]

HELP = """\
Build the plate model of a [structure] model = 'plate_wing' case (MITC4, clamped root), find its
lowest [modes] count modes by shift-invert Lanczos, carry the kept ones to the aerodynamic surface
points, and write modes.json, modes.vtu, surface_modes.vtu and modes.png."""


def require_fe_model(case) -> None:
    """`modes` needs a structural model with finite-element modes (its registry entry says so)."""
    if not getattr(structural_model(case["structure"]["model"]), "finite_elements", False) and \
            case["structure"]["model"] != "nastran":
        raise CaseError(f"{case.path}: `modes` needs [structure] model = 'plate_wing' (an FE model) or 'nastran'; this case is "
                        f"{case['structure']['model']!r}")


def run_modes(case, out: Path) -> dict:
    """Build the case's FE model and modes; write modes.json, the VTU files and modes.png."""
    require_fe_model(case)
    wing = structural_model(case["structure"]["model"]).build(case)
    out.mkdir(parents=True, exist_ok=True)
    if case["structure"]["model"] == "nastran":  # the modes read, not computed
        from ..structure.nastran_output import nastran_modes_report, write_nastran_modes
        report = nastran_modes_report(wing)
        write_json(out / "modes.json", report, indent=None)
        write_nastran_modes(wing, out)
        return report
    report = modes_report(wing)
    write_json(out / "modes.json", report, indent=None)
    write_vtu(wing, out)
    plot_modes(wing, out / "modes.png")
    return report


def main(args) -> int:
    """`aeroarma modes CASE --out DIR`."""
    case = load_case(args.case)
    require_fe_model(case)
    with run_folder(args, 'modes', case.path) as run:
        report = run_modes(case, run.path)
    print("frequencies [Hz]: " + ", ".join(f"{f:.3f}" for f in report["frequencies_hz"]))
    if "orthonormality_error" in report:  # FE modes computed here (NASTRAN's are read)
        print(f"kept modes {report['selection']}; M-orthonormal to {report['orthonormality_error']:.1e}, "
              f"largest eigen-residual {max(report['residual']):.1e}")
    else:
        print(f"kept modes {report['selection']} of {report['files']['results']}")
    print(f"results in {args.out}/modes.json, modes.vtu, surface_modes.vtu, modes.png")
    return 0
