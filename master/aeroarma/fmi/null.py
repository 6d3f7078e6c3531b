"""null.fmu: a unit that does no work, the floor of the master-overhead benchmark."""

from __future__ import annotations

from pathlib import Path

from .build import FmuSpec, build_fmu

__all__ = ["null_fmu"]


def null_fmu(n: int, role: str, out_dir: Path) -> Path:
    """A unit that does no work with the structure's ("structure") or an aero unit's ("aero") variables."""
    spec = FmuSpec("null", dict(N=n, role={"structure": 0, "aero": 1}[role]), 1e-3, f"null {role}",
                   "does no work: the floor of the master-overhead benchmark")
    return build_fmu(spec, out_dir)
