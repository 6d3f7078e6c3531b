"""arma.fmu: the identified ARX surrogate as an aerodynamic unit (DESIGN.md, ARMA)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..fmi.build import FmuSpec, build_fmu, coordinate_labels
from ..identification.arx import ArxModel

__all__ = ["arma_fmu", "arma_records", "RHO_TEXT"]

RHO_TEXT = "free-stream density (the forces scale with it)"


def arma_records(model: ArxModel, f0, rho_hat: float, dt: float) -> dict:
    """The ARX surrogate's records of a unit's data file (fmus/arma/readme.md): N, na, nb, A, B, f0,
    rho_hat [kg/m^3] and dt [s]."""
    return dict(N=model.n_out, na=model.na, nb=model.nb, A=np.asarray(model.A).ravel(),
                B=np.asarray(model.B).ravel(), f0=np.asarray(f0, float), rho_hat=rho_hat, dt=dt)


def arma_fmu(model: ArxModel, f0, rho_hat: float, dt: float, coordinates, out_dir: Path, model_name: str) -> Path:
    """arma.fmu of an identified ARX model, its steady force f0 and training density rho_hat [kg/m^3],
    tied to the step dt [s] it was identified with, in out_dir."""
    units, text = coordinate_labels(coordinates, ("q", "qdot", "fa"))
    units["rho"] = "kg/m3"
    text["rho"] = RHO_TEXT
    spec = FmuSpec("arma", arma_records(model, f0, rho_hat, dt), dt, f"{model_name} ARMA surrogate",
                   f"ARX surrogate (na={model.na}, nb={model.nb}) identified at rho = {rho_hat:g} kg/m^3",
                   units, text, variable_step=False)
    return build_fmu(spec, out_dir)
