"""controller.fmu: a generic discrete linear control law (fmus/controller)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..fmi.build import FmuSpec, build_fmu

__all__ = ["controller_fmu"]


def controller_fmu(A, B, C, D, dt: float, out_dir: Path, model_name: str, E=None) -> Path:
    """A discrete linear controller x+ = A x + B y + E u, u = C x + D y (generic: any law the master
    designs; u in the update is the command issued, zero while off; E = 0 by default)."""
    A, B, C, D = (np.atleast_2d(np.asarray(m, float)) for m in (A, B, C, D))
    nx, ny, nu = A.shape[0], D.shape[1], D.shape[0]
    E = np.zeros((nx, nu)) if E is None else np.asarray(E, float)
    records = dict(nx=nx, ny=ny, nu=nu, dt=dt, A=A.ravel(), B=B.reshape(nx, ny).ravel(), C=C.reshape(nu, nx).ravel(),
                   D=D.ravel(), E=E.reshape(nx, nu).ravel())
    spec = FmuSpec("controller", records, dt, f"{model_name} controller",
                   f"Discrete linear controller ({nx} states, {ny} measurements, {nu} commands)",
                   {"switch_on_time": "s"}, {"enable": "1: the law acts, 0: the command is 0",
                                             "switch_on_time": "the command is 0 before this time"},
                   variable_step=False)
    return build_fmu(spec, out_dir)  # switch_on_time is a parameter: set it at initialization
