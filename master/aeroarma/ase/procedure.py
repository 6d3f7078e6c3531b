"""The closed-loop procedure of `aeroarma ase` (commands/ase.py): steps 0-8 as library functions."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np




from ..aeroelastic.model import Model, build_model
from ..aeroelastic.sweep import model_sweep
from ..aeroelastic.training import identify
from ..aeroelastic import coupled
from ..case import Case
from ..errors import CaseError
from .. import defaults
from . import design as ase
from .controller import controller_fmu

__all__ = ["ENVELOPE_WINDOW", "design", "closed_loop_flutter", "window_peak", "envelope_report",
           "time_history", "disturbance", "check_windows", "finite_or_none", "least_damping", "Design",
           "prepare"]

log = logging.getLogger(__name__)

ENVELOPE_WINDOW = defaults.ENVELOPE_WINDOW


def _plant_matrices(model: Model, structure: coupled.DiscreteStructure, aero: coupled.AeroStateSpace,
                    measurements: str):
    """A(rho), B and Cy of G_sa with the command input."""
    B = coupled.coupled_input(structure, aero)
    Cy = ase.measurement_matrix(model.n, B.shape[0], measurements)
    return (lambda rho: coupled.coupled_matrix(structure, aero, rho)), B, Cy


def _state_weight(model: Model, size: int) -> np.ndarray:
    """Q: twice the strain and kinetic energy of the free coordinates, x_s' [[K, 0], [0, M]] x_s."""
    n, free = model.n, model.free
    Q = np.zeros((size, size))
    Q[:free, :free] = model.K[:free, :free]
    Q[n:n + free, n:n + free] = model.M[:free, :free]
    return Q


def design(model: Model, structure, plant_matrices, config: dict,
           open_loop_density: float) -> tuple[ase.ControlLaw, ase.Plant]:
    """The LQG law on a G_sa (plant_matrices: A(rho), B, Cy) at the design density."""
    A_of, B, Cy = plant_matrices
    rho = config["design_density_factor"] * open_loop_density
    plant = ase.Plant(A_of(rho), B, Cy, model.dt, rho)
    disturbance = np.zeros((B.shape[0], model.free))
    disturbance[: 2 * model.n] = structure.H0[:, : model.free]  # forces on the free coordinates
    law = ase.design_lqg(plant, _state_weight(model, B.shape[0]), config["control_weight"], disturbance,
                         config["force_noise"], config["input_noise"], config["measurement_noise"])
    return law, plant


def closed_loop_flutter(A_of, B, Cy, law: ase.ControlLaw, grid, dt: float, method: str) -> coupled.FlutterPoint:
    return coupled.discrete_flutter(lambda r: ase.closed_loop_matrix(A_of(r), B, Cy, law), grid, dt, method)


def window_peak(t: np.ndarray, q: np.ndarray, start: float, end: float) -> float:
    """The largest |q_i| / max_t |q_i| over start <= t < end (each coordinate on its own scale)."""
    scale = np.abs(q).max(axis=0)
    scale[scale == 0] = 1.0
    inside = (t >= start) & (t < end)
    return float((np.abs(q[inside]) / scale).max())


def envelope_report(response, t_on: float, free: int, window: float = ENVELOPE_WINDOW) -> dict:
    """Growth of the response's envelope before the switch-on and its decay after it."""
    t, q = response.t, response.q[:, :free]
    end = t[-1] + (t[1] - t[0])
    before = window_peak(t, q, t_on - window, t_on) / window_peak(t, q, window, 2 * window)
    after = window_peak(t, q, end - window, end) / window_peak(t, q, t_on, t_on + window)
    return {"growth_before_switch_on": before, "decay_after_switch_on": after, "window_s": window}


def time_history(model: Model, aero_fmu: Path, rho: float, config: dict, enabled: bool,
                 label: str) -> tuple[object, dict]:
    """structure + aerodynamic unit + controller from the disturbance impulse; the actuator's record."""
    run = model_sweep(model, aero_fmu, label, model.fmus["controller"], config["measurements"],
                      impulse=disturbance(model, config), duration=config["response_duration"], enable=enabled,
                      switch_on_time=config["switch_on_time"])
    point = run.point(rho, fit=False)
    response = point.response
    stroke_steps, rate_steps = point.limit_steps
    flap = model.actuators.commanded[0]
    limits = dict(stroke_limit_steps=stroke_steps, rate_limit_steps=rate_steps,
                  max_deflection=float(np.abs(response.q[:, flap]).max()),
                  max_rate=float(np.abs(response.qdot[:, flap]).max()),
                  stroke=float(model.actuators.stroke[0]), rate_limit=float(model.actuators.rate_limit[0]))
    # how many times larger the disturbance could be before a limit is reached (linear while none is hit)
    limits["limit_margin"] = min(limits["stroke"] / max(limits["max_deflection"], 1e-300),
                                 limits["rate_limit"] / max(limits["max_rate"], 1e-300))
    return response, limits


def disturbance(model: Model, config: dict) -> list[float]:
    """The generalized impulse of the closed-loop runs: [control] disturbance, else [sweep] impulse."""
    return config["disturbance"] or model.case["sweep"]["impulse"]


def check_windows(config: dict, window: float = ENVELOPE_WINDOW) -> None:
    """The envelope windows must fit: two before the switch-on, one after it."""
    t_on, duration = config["switch_on_time"], config["response_duration"]
    if not 2 * window <= t_on <= duration - window:
        raise ValueError(f"[control] switch_on_time = {t_on:g} s must lie in [{2 * window:g}, {duration - window:g}] s "
                         f"(response_duration = {duration:g} s): the envelope is compared over {window:g} s windows "
                         "before and after it")


def finite_or_none(value):
    """JSON has no infinity: a limit that does not exist is null."""
    return float(value) if value is not None and np.isfinite(value) else None


def least_damping(z: np.ndarray, dt: float) -> float:
    """The smallest damping ratio among the oscillatory roots of a discrete system."""
    return float(coupled.structural_roots(z, dt, len(z))[1].min())


@dataclass
class Design:
    """Steps 0-6: the model, its matrices, the open-loop flutter points, the law and its plant."""

    model: Model
    structure: coupled.DiscreteStructure
    plants: dict  # "arma", "tm_matrix" -> (A(rho), B, Cy)
    open_loop: dict  # "arma", "tm_matrix", "exact" -> FlutterPoint
    law: ase.ControlLaw
    plant: ase.Plant


def require_flap(case: Case) -> None:
    """`aeroarma ase` needs a control surface; a CaseError naming what to add otherwise."""
    if "flap" not in case.sections:
        raise CaseError(f"{case.path}: aeroarma ase needs a control surface: add a [flap] section "
                         "(and [actuator], [control]; see docs/cases.md)")


def prepare(case: Case, out_dir: Path) -> Design:
    """Steps 0-6 of `aeroarma ase` (writes the FMUs, identification.json and training.csv)."""
    require_flap(case)
    config = case["control"]
    check_windows(config)
    model = build_model(case, out_dir)
    ident = identify(model, out_dir)
    structure = coupled.discretize_structure(model.M, model.C, model.K, model.dt, model.hold, model.force_input,
                                             model.command_input)
    arma = coupled.AeroStateSpace.from_arx(*ident["model"].state_space())
    if model.exact_aero is None:
        raise ValueError(f"{case.path}: aeroarma ase compares with the structure's closed-form aerodynamics, which "
                         f"[structure] model = {case['structure']['model']!r} does not have")
    E, D = model.exact_aero
    tm = coupled.AeroStateSpace.quasi_steady(E, D)
    plants = {label: _plant_matrices(model, structure, aero, config["measurements"])
              for label, aero in (("arma", arma), ("tm_matrix", tm))}

    # step 5: open loop
    densities = np.asarray(case["sweep"]["densities"])
    grid = np.linspace(densities[0], densities[-1], defaults.MATRIX_GRID_POINTS)
    open_loop = {
        "arma": coupled.discrete_flutter(plants["arma"][0], grid, model.dt, "arma: roots of G_sa, open loop"),
        "tm_matrix": coupled.discrete_flutter(plants["tm_matrix"][0], grid, model.dt, "tm: matrix, open loop"),
        "exact": coupled.continuous_flutter(
            lambda r: coupled.continuous_matrix(model.M, model.C, model.K, E, D, r, model.force_input), grid)}
    log.info("step 5: open-loop flutter density %.6g (ARMA), %.6g (TM), %.6g (exact) kg/m^3",
             *(open_loop[k].density for k in ("arma", "tm_matrix", "exact")))

    # step 6: design on the ARMA G_sa
    law, plant = design(model, structure, plants["arma"], config, open_loop["arma"].density)
    coordinates = model.coordinates  # y = [q; qdot] (or q) of every coordinate, u = each flap's delta_cmd
    measured = [(c[0], c[1]) for c in coordinates] + (
        [(f"rate of {c[0]}", c[2]) for c in coordinates] if config["measurements"] == "q_qdot" else [])
    commanded = None if model.actuators is None else [(f"commanded {coordinates[j][0]}", coordinates[j][1])
                                                        for j in model.actuators.commanded]
    model.fmus["controller"] = controller_fmu(law.A, law.B, law.C, law.D, model.dt, out_dir / "fmus", case.name,
                                                    E=law.E, measured=measured, commanded=commanded)
    return Design(model, structure, plants, open_loop, law, plant)
