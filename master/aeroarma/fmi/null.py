"""null.fmu: a unit that does no work, the floor of the master-overhead benchmark."""

from __future__ import annotations

from pathlib import Path

from .build import FmuSpec, build_fmu, coordinate_labels, modal_coordinates

__all__ = ["null_fmu"]


def null_fmu(n: int, role: str, out_dir: Path) -> Path:
    """A unit that does no work with the structure's ("structure") or an aero unit's ("aero") variables.

    Parameters
    ----------
    n : int
        The number of coordinates.
    role : {"structure", "aero"}
        Whose variables it has.
    out_dir : Path
        The folder of the .fmu.

    Returns
    -------
    Path
        out_dir/null.fmu.
    """
    # no case: the units of modal coordinates, and rho's
    fields = ("f", "q", "qdot") if role == "structure" else ("q", "qdot", "fa")
    si_units, text = coordinate_labels(modal_coordinates(n), fields)
    si_units["rho"], text["rho"] = "kg/m3", "free-stream density"
    spec = FmuSpec("null", dict(N=n, role={"structure": 0, "aero": 1}[role]), 1e-3, f"null {role}",
                   "does no work: the floor of the master-overhead benchmark", si_units, text)
    return build_fmu(spec, out_dir)
