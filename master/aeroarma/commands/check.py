"""`aeroarma check`: validate a case file (a flutter case or a steady one) and exit."""

from __future__ import annotations

from ..aero.base import aero_unit
from ..case import load_case, load_steady_case, read_toml

__all__ = ["HELP", "main"]

HELP = ("Validate a case file: every key, type and value, the checks across sections and the pre-flight "
        "checks every run makes before it starts (the same functions: what a run would refuse up front, check "
        "refuses with the same line). No signal and no FMU is built: an answer within seconds. A case with "
        "[aerodynamics] wall = \"moving\" is also meshed, and each coordinate's amplitude limit (the largest |q| "
        "that keeps every cell positive) is printed, with a warning for a training amplitude above half of it "
        "(an error at the limit).")


def main(args) -> int:
    """`aeroarma check CASE`: 0 and "valid" (with any warnings), or the first problem (exit 2)."""
    raw = read_toml(args.case)[1]
    steady = "geometry" in raw and "structure" not in raw  # a flutter case with CFD has a [geometry] too
    case = load_steady_case(args.case) if steady else load_case(args.case)
    for warning in getattr(case, "warnings", ()):
        print(f"{case.path}: warning: {warning}")
    unit = None if steady else aero_unit(case["aerodynamics"]["unit"])
    if unit and unit.mesh_check:  # a moving mesh's limits: the mesh is made (seconds in 2D)
        for line in unit.mesh_check(case):
            print(f"{case.path}: {line}")
    print(f"{case.path}: valid")
    return 0
