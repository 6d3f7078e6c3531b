"""structure.fmu of a case: the modal structure's data file and the labels of its variables."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..enums import HOLDS
from ..fmi.build import FmuSpec, build_fmu, coordinate_labels
from .actuators import Actuators

__all__ = ["structure_fmu", "structure_records", "actuator_labels", "HOLD_TEXT"]

HOLD_TEXT = "how the force varies over a step: zoh (constant) or foh (extrapolated line)"


def structure_records(M, C, K, hold: str, actuators: "Actuators | None" = None) -> dict:
    """The modal structure's records of a unit's data file (fmus/structure/readme.md).

    N, M, C, K, hold and the actuators' records: nc, force_input, and with nc >= 1 command_input,
    commanded (1-based), stroke and rate_limit. Without actuators nc = 0 and force_input is the identity.

    Parameters
    ----------
    M : array_like, shape (N, N)
        Generalized mass.
    C : array_like, shape (N, N)
        Generalized damping.
    K : array_like, shape (N, N)
        Generalized stiffness.
    hold : str
        How the force varies over a step, a key of enums.HOLDS ("zoh" or "foh").
    actuators : Actuators, optional
        The commanded coordinates' actuators, or None.

    Returns
    -------
    dict
        Record name -> value.

    Raises
    ------
    KeyError
        If `hold` is not a key of enums.HOLDS.
    """
    n = len(M)
    records = dict(N=n, M=M, C=C, K=K, hold=HOLDS[hold])
    if actuators is None:
        records.update(nc=0, force_input=np.eye(n))
    else:
        records.update(nc=actuators.count, force_input=actuators.force_input, command_input=actuators.command_input,
                       commanded=actuators.commanded + 1, stroke=actuators.stroke, rate_limit=actuators.rate_limit)
    return records


def actuator_labels(coordinates, actuators: "Actuators | None") -> tuple[dict[str, str], dict[str, str]]:
    """Units and descriptions of delta_cmd[j], stroke_limit_steps and rate_limit_steps.

    Parameters
    ----------
    coordinates : sequence of tuple
        Per coordinate: (label, q unit, qdot unit, force unit, description).
    actuators : Actuators or None
        The commanded coordinates' actuators.

    Returns
    -------
    si_units, descriptions : dict
        Variable name -> unit, and -> text (both empty without actuators; stroke_limit_steps and
        rate_limit_steps have a description only).
    """
    si_units, text = {}, {}
    if actuators is None:
        return si_units, text
    for j in range(actuators.count):
        name = coordinates[actuators.commanded[j]][0]
        si_units[f"delta_cmd[{j + 1}]"] = coordinates[actuators.commanded[j]][1]
        text[f"delta_cmd[{j + 1}]"] = f"commanded {name} (clipped to the stroke {actuators.stroke[j]:g})"
    text["stroke_limit_steps"] = "steps on which a command or a position was clipped to an actuator's stroke"
    text["rate_limit_steps"] = "steps on which an actuator's rate was clipped to its limit"
    return si_units, text


def structure_fmu(M, C, K, dt: float, hold: str, coordinates, out_dir: Path, model_name: str,
                  actuators: "Actuators | None" = None) -> Path:
    """structure.fmu of M q'' + C q' + K q = P f + Bc delta_cmd (P = I and no command without actuators).

    Parameters
    ----------
    M : array_like, shape (N, N)
        Generalized mass.
    C : array_like, shape (N, N)
        Generalized damping.
    K : array_like, shape (N, N)
        Generalized stiffness.
    dt : float
        The FMU's step size [s].
    hold : str
        How the force varies over a step, a key of enums.HOLDS ("zoh" or "foh").
    coordinates : sequence of tuple
        Per coordinate: (label, q unit, qdot unit, force unit, description).
    out_dir : Path
        The folder of the .fmu (created if missing).
    model_name : str
        The case's name, in the FMU's model name.
    actuators : Actuators, optional
        The commanded coordinates' actuators, or None.

    Returns
    -------
    Path
        The written structure.fmu.
    """
    si_units, text = coordinate_labels(coordinates, ("f", "q", "qdot", "q0", "qdot0"))
    text["hold"] = HOLD_TEXT
    command_si_units, command_text = actuator_labels(coordinates, actuators)
    si_units.update(command_si_units)
    text.update(command_text)
    spec = FmuSpec("structure", structure_records(M, C, K, hold, actuators), dt, f"{model_name} structure",
                   "Modal structure M q'' + C q' + K q = P f + Bc delta_cmd, exact discrete state space",
                   si_units, text)
    return build_fmu(spec, out_dir)
