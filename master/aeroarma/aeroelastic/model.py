"""Step 0 of the procedure: a case's model (the structure, its actuators, the step) and its FMUs."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import defaults
from ..aero.base import AeroUnit, aero_unit
from ..aero.piston import exact_aero
from . import rigid_body
from ..case import Case
from ..preflight import check_time_step, preflight
from ..structure.actuators import Actuators
from ..structure.base import ModalStructure, structural_model
from ..structure.fmu import structure_fmu

__all__ = ["Model", "make_model", "build_model"]

log = logging.getLogger(__name__)


@dataclass
class Model:
    """What every stage needs from the case: the modal structure (structure.base.ModalStructure), its
    matrices and coordinates, the exact aerodynamic matrices, the step and the FMUs.

    With actuators, M, C, K include their rows (M q'' + C q' + K q = P f + Bc delta_cmd).

    Parameters
    ----------
    case : Case
        The validated case.
    structure : ModalStructure
        The built structure.
    M, C, K : numpy.ndarray, shape (N, N)
        The generalized mass, damping and stiffness matrices (the actuators' rows included).
    coordinates : tuple
        The structure's generalized coordinates (their labels).
    exact_aero : tuple of (numpy.ndarray, numpy.ndarray) or None
        (E, D) of the closed-form aerodynamics fa = rho (E q + D qdot); None if the structure has no
        closed form.
    dt : float
        The step [s].
    hold : str
        "zoh" or "foh".
    actuators : Actuators, optional
        The flap's actuator, None without one.
    fmus : dict of str to Path, optional
        The FMUs built ("structure", "piston", the case's unit, "arma"), filled by build_model and
        the identification.
    aero_unit : str, optional
        The registered unit of steps 1a, 2 and TM (aero.base).
    build_work : dict, optional
        What building a unit cost (cfd: its steady flow), by unit.
    """

    case: Case
    structure: ModalStructure
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    coordinates: tuple
    exact_aero: tuple[np.ndarray, np.ndarray] | None
    dt: float
    hold: str
    actuators: Actuators | None = None
    fmus: dict[str, Path] = field(default_factory=dict)
    aero_unit: str = defaults.COMPARISON_UNIT  # the registered unit of steps 1a, 2 and TM (aero.base)
    build_work: dict[str, dict] = field(default_factory=dict)  # what building a unit cost (cfd: its steady flow)

    @property
    def unit(self) -> AeroUnit:
        """The registered aerodynamic unit of steps 1a and 2 and of the TM reference."""
        return aero_unit(self.aero_unit)

    @property
    def n(self) -> int:
        return len(self.M)

    @property
    def free(self) -> int:
        """Coordinates that forces move (the first ``free``; commanded ones follow)."""
        return self.n if self.actuators is None else self.actuators.free

    @property
    def neutral_rate(self) -> float:
        """|s| [1/s] below which a root is a free body's neutral motion (aeroelastic.rigid_body);
        0 without rigid-body modes."""
        return rigid_body.neutral_rate(self.M, self.K)

    @property
    def translations(self) -> int:
        """Rigid coordinates that translate the surface uniformly: neutral roots, not modes."""
        return rigid_body.translation_count(self.structure, self.M, self.K)

    @property
    def force_input(self) -> np.ndarray:
        return np.eye(self.n) if self.actuators is None else self.actuators.force_input

    @property
    def command_input(self) -> np.ndarray | None:
        return None if self.actuators is None else self.actuators.command_input


def make_model(case: Case, dt: float | None = None, hold: str | None = None) -> Model:
    """Step 0 without the FMUs: the structure, its actuators, the step and the hold, checked.

    The step is checked against the fastest kept mode here where the structural model does not
    know its frequencies before it is built; the warnings are logged.

    Parameters
    ----------
    case : Case
        A validated case (case.load_case).
    dt : float, optional
        Overrides the case's [time] dt [s] (the case's pre-flight checks then run again).
    hold : str, optional
        Overrides the case's [time] hold.

    Returns
    -------
    Model
        Without FMUs.

    Raises
    ------
    CaseError
        If the step does not resolve the fastest mode (preflight.check_time_step) or fails another
        pre-flight check at an overriding dt.
    ValueError
        If the step does not resolve the actuator (Actuators.check_resolved).
    """
    kind = structural_model(case["structure"]["model"])
    structure = kind.build(case)
    M, C, K = structure.matrices()
    flow = case["flow"]
    exact = exact_aero(structure, flow["mach"], flow["speed_of_sound"])
    actuators = None
    if "actuator" in case.sections:
        a = case["actuator"]
        actuators = Actuators(len(M), a["frequency_hz"], a["damping_ratio"], a["stroke"], a["rate_limit"])
        M, C, K = actuators.augment(M, C, K)
    model = Model(case, structure, M, C, K, structure.coordinates, exact, dt or case["time"]["dt"],
                  hold or case["time"]["hold"], actuators, aero_unit=case["aerodynamics"]["unit"])
    if actuators is not None:
        actuators.check_resolved(model.dt)
    # the surrogate learns qdot through the BDF2 difference of q: the step must resolve the fastest
    # kept mode (checked up front where the frequencies are known before step 0, here otherwise)
    source = str(case.path)
    warnings = list(case.warnings)
    if model.dt != case["time"]["dt"]:
        warnings = preflight(case.sections, source, kind, model.dt)
    if kind.natural_frequencies_hz(case.sections) is None:
        free = slice(0, model.free)  # an actuator is resolved by its own check
        frequencies = np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(M[free, free], K[free, free])))) / (2 * np.pi)
        warnings += check_time_step(frequencies, model.dt, source, "[time] dt" if dt is None else "--dt")
    for warning in warnings:
        log.warning("%s", warning)
    return model


def build_model(case: Case, out_dir: Path, dt: float | None = None, hold: str | None = None) -> Model:
    """Step 0 (and step 1 for a unit that needs a steady flow): the model (`make_model`),
    structure.fmu, piston.fmu (the comparison every run has) and the case's aerodynamic unit's FMU,
    in out_dir/fmus.

    Parameters
    ----------
    case : Case
        A validated case (case.load_case).
    out_dir : str or Path
        The run's folder.
    dt : float, optional
        Overrides the case's [time] dt [s].
    hold : str, optional
        Overrides the case's [time] hold.

    Returns
    -------
    Model
        With fmus["structure"], fmus["piston"] and the case's unit's.
    """
    model = make_model(case, dt, hold)
    M, C, K, actuators = model.M, model.C, model.K, model.actuators
    model.fmus["structure"] = structure_fmu(M, C, K, model.dt, model.hold, model.coordinates, Path(out_dir) / "fmus",
                                            case.name, actuators)
    # piston theory, the comparison every run has, then the case's unit (once if they are the same)
    for name in dict.fromkeys((defaults.COMPARISON_UNIT, model.aero_unit)):
        model.fmus[name] = aero_unit(name).build_fmu(model, out_dir)
    return model
