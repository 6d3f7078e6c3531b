"""`aeroarma modes`: the modes of a case's structural model and their files (what its registry
entry's modes_output writes: a plate wing's FE modes, NASTRAN's modes read).

DIR/modes.json (documented in docs/results.md), DIR/modes.vtu (the plate mesh with thickness and the
w, bx, by of every mode, for ParaView), DIR/surface_modes.vtu (the surface points with the displacement
and normal change of the selected modes) and DIR/modes.png (the first modes over the planform).
"""

from __future__ import annotations

from pathlib import Path

from ..case import load_case
from ..errors import CaseError
from ..plots.modes import plot_modes
from ..structure.base import structural_model, structural_models
from .run_context import run_folder
from ..atomic import write_json

__all__ = ["HELP", "run_modes", "main"]

HELP = """\
Build the plate model of a [structure] model = 'plate_wing' case (MITC4, clamped root), find its
lowest [modes] count modes by shift-invert Lanczos, carry the kept ones to the aerodynamic surface
points, and write modes.json, modes.vtu, surface_modes.vtu and modes.png."""


def modes_output(case):
    """What `modes` writes of the case's model (its registry entry's modes_output); CaseError for a
    model without modes to report."""
    model = case["structure"]["model"]
    output = getattr(structural_model(model), "modes_output", None)
    if output is None:
        having = [name for name, kind in structural_models().items() if getattr(kind, "modes_output", None)]
        raise CaseError(f"{case.path}: `modes` needs [structure] model = {' or '.join(map(repr, having))} (a model "
                        f"with modes to report); this case is {model!r}")
    return output


def run_modes(case, out: Path) -> dict:
    """Build the case's structure; write modes.json, the VTU files and modes.png."""
    output = modes_output(case)
    structure = structural_model(case["structure"]["model"]).build(case)
    out.mkdir(parents=True, exist_ok=True)
    report = output.report(structure)
    write_json(out / "modes.json", report, indent=None)
    output.write_files(structure, out)
    plot_modes(output.grid(structure), out / "modes.png")
    return report


def main(args) -> int:
    """`aeroarma modes CASE --out DIR`."""
    case = load_case(args.case)
    modes_output(case)
    with run_folder(args, 'modes', case.path) as run:
        report = run_modes(case, run.path)
    print("frequencies [Hz]: " + ", ".join(f"{f:.3f}" for f in report["frequencies_hz"]))
    if "orthonormality_error" in report:  # FE modes computed here (NASTRAN's are read)
        print(f"kept modes {report['selection']}; M-orthonormal to {report['orthonormality_error']:.1e}, "
              f"largest eigen-residual {max(report['residual']):.1e}")
    else:
        print(f"kept modes {report['selection']} of {report['files']['results']}")
    reference = report.get("reference")
    if reference:  # a deck solved here beside NASTRAN's own answer
        print(f"NASTRAN ({reference['file']}):")
        for k, (theirs, difference) in enumerate(zip(reference["frequencies_hz"], reference["frequency_difference"])):
            here = report["frequencies_hz"][k]
            versus = "rigid" if difference is None else f"{difference:+.2e}"
            print(f"  mode {k + 1:3d}  NASTRAN {theirs:12.6g} Hz  here {here:12.6g} Hz  {versus}")
    print(f"results in {args.out}/modes.json, modes.vtu, surface_modes.vtu, modes.png")
    return 0
