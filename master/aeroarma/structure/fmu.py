"""structure.fmu of a case: the modal structure's data file and the labels of its variables."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..enums import HOLDS
from ..fmi.build import FmuSpec, build_fmu, coordinate_labels
from .actuators import Actuators

__all__ = ["structure_fmu"]


def structure_fmu(M, C, K, dt: float, hold: str, coordinates, out_dir: Path, model_name: str,
                  actuators: "Actuators | None" = None) -> Path:
    """structure.fmu of M q'' + C q' + K q = P f + Bc delta_cmd (P = I and no command without actuators)."""
    n = len(M)
    units, text = coordinate_labels(coordinates, ("f", "q", "qdot", "q0", "qdot0"))
    text["hold"] = "how the force varies over a step: zoh (constant) or foh (extrapolated line)"
    records = dict(N=n, M=M, C=C, K=K, hold=HOLDS[hold])
    if actuators is None:
        records.update(nc=0, force_input=np.eye(n))
    else:
        records.update(nc=actuators.count, force_input=actuators.force_input, command_input=actuators.command_input,
                       commanded=actuators.commanded + 1, stroke=actuators.stroke, rate_limit=actuators.rate_limit)
        for j in range(actuators.count):
            name = coordinates[actuators.commanded[j]][0]
            units[f"delta_cmd[{j + 1}]"] = coordinates[actuators.commanded[j]][1]
            text[f"delta_cmd[{j + 1}]"] = f"commanded {name} (clipped to the stroke {actuators.stroke[j]:g})"
        text["stroke_limit_steps"] = "steps on which a command or a position was clipped to an actuator's stroke"
        text["rate_limit_steps"] = "steps on which an actuator's rate was clipped to its limit"
    spec = FmuSpec("structure", records, dt, f"{model_name} structure",
                   "Modal structure M q'' + C q' + K q = P f + Bc delta_cmd, exact discrete state space",
                   units, text)
    return build_fmu(spec, out_dir)
