"""controller.fmu: a generic discrete linear control law (fmus/controller)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..fmi.build import FmuSpec, build_fmu

__all__ = ["controller_fmu"]


def controller_fmu(A, B, C, D, dt: float, out_dir: Path, model_name: str, E=None, measured=None,
                   commanded=None) -> Path:
    """A discrete linear controller x+ = A x + B y + E u, u = C x + D y (generic: any law the master
    designs; u in the update is the command issued, zero while off; E = 0 by default).

    Parameters
    ----------
    A, B, C, D : array_like
        The law's matrices, (nx, nx), (nx, ny), (nu, nx) and (nu, ny).
    dt : float
        The controller's step [s].
    out_dir : Path
        The folder of the .fmu.
    model_name : str
        The case's name; modelDescription.xml's model name is "<model_name> controller".
    E : array_like, shape (nx, nu), optional
        The issued command's input to the update (zero by default).
    measured, commanded : sequence of (str, str), optional
        (what, SI unit) of each y[i] and u[j], if known; else y[i] and u[j] get the unit "1" and a
        description saying that the law's units are those of its design.

    Returns
    -------
    Path
        The controller.fmu built.

    Raises
    ------
    ValueError
        If `measured` or `commanded` has not one label per measurement or command.
    """
    A, B, C, D = (np.atleast_2d(np.asarray(m, float)) for m in (A, B, C, D))
    nx, ny, nu = A.shape[0], D.shape[1], D.shape[0]
    E = np.zeros((nx, nu)) if E is None else np.asarray(E, float)
    records = dict(nx=nx, ny=ny, nu=nu, dt=dt, A=A.ravel(), B=B.reshape(nx, ny).ravel(), C=C.reshape(nu, nx).ravel(),
                   D=D.ravel(), E=E.reshape(nx, nu).ravel())
    si_units, text = {"switch_on_time": "s"}, {"enable": "1: the law acts, 0: the command is 0",
                                            "switch_on_time": "the command is 0 before this time"}
    for name, count, labels, role in (("y", ny, measured, "measurement"), ("u", nu, commanded, "command")):
        if labels is not None and len(labels) != count:
            raise ValueError(f"controller: {len(labels)} labels for its {count} {role}s {name}")
        for i in range(count):
            what, si_unit = labels[i] if labels is not None else (None, "1")
            si_units[f"{name}[{i + 1}]"] = si_unit
            text[f"{name}[{i + 1}]"] = (f"{role} {i + 1}: {what}" if what else
                                        f"{role} {i + 1}, in the unit the law was designed for")
    spec = FmuSpec("controller", records, dt, f"{model_name} controller",
                   f"Discrete linear controller ({nx} states, {ny} measurements, {nu} commands)",
                   si_units, text, variable_step=False)
    return build_fmu(spec, out_dir)  # switch_on_time is a parameter: set it at initialization
