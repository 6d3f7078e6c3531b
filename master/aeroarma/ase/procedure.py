"""The closed-loop procedure of `aeroarma ase` (commands/ase.py): steps 0-8 as library functions."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np




from ..aeroelastic.export import export_system
from ..aeroelastic.model import Model, build_model
from ..aeroelastic.sweep import damping_crossing, model_sweep
from ..aeroelastic.training import identify
from ..aeroelastic import coupled
from ..case import Case
from ..errors import CaseError
from .schema import check_windows
from .. import defaults
from . import design as ase
from .controller import controller_fmu
from .uncertainty import loop_intervals

__all__ = ["ENVELOPE_WINDOW", "design", "closed_loop_flutter", "window_peak", "envelope_report",
           "time_history", "disturbance", "check_windows", "finite_or_none", "least_damping", "Design",
           "prepare", "require_flap", "AseStudy", "ase_study"]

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
    """The LQG law on a G_sa at the design density.

    The design density is [control] design_density_factor times the open-loop flutter density; the
    state weight is twice the free coordinates' strain and kinetic energy, the disturbance forces
    enter where the structure's forces on the free coordinates do.

    Parameters
    ----------
    model : Model
        The case's model.
    structure : DiscreteStructure
        The discrete structure (its H0).
    plant_matrices : tuple
        (A(rho), B, Cy) of G_sa with the command input.
    config : dict
        The [control] section.
    open_loop_density : float
        The open-loop flutter density [kg/m^3].

    Returns
    -------
    law : ControlLaw
    plant : Plant
        The plant it was designed on.

    Raises
    ------
    ValueError
        If the design gives non-finite matrices.
    """
    A_of, B, Cy = plant_matrices
    rho = config["design_density_factor"] * open_loop_density
    plant = ase.Plant(A_of(rho), B, Cy, model.dt, rho)
    disturbance = np.zeros((B.shape[0], model.free))
    disturbance[: 2 * model.n] = structure.H0[:, : model.free]  # forces on the free coordinates
    law = ase.design_lqg(plant, _state_weight(model, B.shape[0]), config["control_weight"], disturbance,
                         config["force_noise"], config["input_noise"], config["measurement_noise"])
    return law, plant


def closed_loop_flutter(A_of, B, Cy, law: ase.ControlLaw, grid, dt: float, method: str,
                        neutral_rate: float = 0.0) -> coupled.FlutterPoint:
    """The first density of `grid` at which the closed loop of G_sa(rho) with `law` loses stability.

    Parameters
    ----------
    A_of : callable
        rho -> G_sa.
    B, Cy : numpy.ndarray
        The command input and the measurement matrix.
    law : ControlLaw
        The law.
    grid : array_like
        The densities scanned [kg/m^3], increasing.
    dt : float
        The step [s].
    method : str
        The FlutterPoint's method.
    neutral_rate : float, optional
        Roots slower than it [1/s] are a free body's neutral motions (aeroelastic.rigid_body).

    Returns
    -------
    FlutterPoint

    Raises
    ------
    ValueError
        Unstable at the grid's first density, or stable up to its last.
    """
    return coupled.discrete_flutter(lambda r: ase.closed_loop_matrix(A_of(r), B, Cy, law), grid, dt, method,
                                    neutral_rate)


def window_peak(t: np.ndarray, q: np.ndarray, start: float, end: float) -> float:
    """The largest |q_i| / max_t |q_i| over start <= t < end (each coordinate on its own scale).

    Parameters
    ----------
    t : numpy.ndarray
        The times [s].
    q : numpy.ndarray, shape (len(t), n)
        The response.
    start, end : float
        The window [s].

    Returns
    -------
    float
    """
    scale = np.abs(q).max(axis=0)
    scale[scale == 0] = 1.0
    inside = (t >= start) & (t < end)
    return float((np.abs(q[inside]) / scale).max())


def envelope_report(response, t_on: float, free: int, window: float = ENVELOPE_WINDOW) -> dict:
    """Growth of the response's envelope before the switch-on and its decay after it.

    Parameters
    ----------
    response : Response
        The controlled response.
    t_on : float
        The controller's switch-on time [s].
    free : int
        The free coordinates compared (the first ones).
    window : float, optional
        The windows' length [s] (ENVELOPE_WINDOW).

    Returns
    -------
    dict
        growth_before_switch_on (the peak just before t_on over that of [window, 2 window]),
        decay_after_switch_on (the peak of the last window over that just after t_on), window_s.
    """
    t, q = response.t, response.q[:, :free]
    end = t[-1] + (t[1] - t[0])
    before = window_peak(t, q, t_on - window, t_on) / window_peak(t, q, window, 2 * window)
    after = window_peak(t, q, end - window, end) / window_peak(t, q, t_on, t_on + window)
    return {"growth_before_switch_on": before, "decay_after_switch_on": after, "window_s": window}


def time_history(model: Model, aero_fmu: Path, rho: float, config: dict, enabled: bool,
                 label: str) -> tuple[object, dict]:
    """structure + aerodynamic unit + controller from the disturbance impulse; the actuator's record.

    Parameters
    ----------
    model : Model
        The case's model, with its controller.fmu.
    aero_fmu : Path
        The aerodynamic unit's FMU.
    rho : float
        The density [kg/m^3].
    config : dict
        The [control] section.
    enabled : bool
        Whether the controller acts.
    label : str
        Names the run's instances.

    Returns
    -------
    response : Response
    limits : dict
        The steps at the stroke and rate limits, the flap's largest deflection [rad] and rate
        [rad/s], its stroke and rate limit, and limit_margin: how many times larger the disturbance
        could be before a limit is reached.
    """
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
    """The generalized impulse of the closed-loop runs: [control] disturbance, else [sweep] impulse.

    Parameters
    ----------
    model : Model
        The case's model.
    config : dict
        The [control] section.

    Returns
    -------
    list of float
    """
    return config["disturbance"] or model.case["sweep"]["impulse"]


def finite_or_none(value):
    """JSON has no infinity: a limit that does not exist is null.

    Parameters
    ----------
    value : float or None
        A number.

    Returns
    -------
    float or None
        `value`, or None where it is None or not finite.
    """
    return float(value) if value is not None and np.isfinite(value) else None


def least_damping(z: np.ndarray, dt: float) -> float:
    """The smallest damping ratio among the oscillatory roots of a discrete system.

    Parameters
    ----------
    z : numpy.ndarray
        The discrete system's eigenvalues.
    dt : float
        The step [s].

    Returns
    -------
    float
        NaN if the system has no oscillatory root (a gap in the damping curves, not an error).
    """
    damping = coupled.structural_roots(z, dt, len(z))[1]
    return float(damping.min()) if len(damping) else float("nan")


@dataclass
class Design:
    """Steps 0-6: the model, its matrices, the open-loop flutter points, the law and its plant.

    Parameters
    ----------
    model : Model
        The case's model.
    structure : DiscreteStructure
        The discrete structure with its command input.
    plants : dict
        "arma", "tm_matrix" -> (A(rho), B, Cy).
    open_loop : dict
        "arma", "tm_matrix", "exact" -> FlutterPoint.
    law : ControlLaw
        The law designed on the ARMA G_sa.
    plant : Plant
        The plant it was designed on.
    ident : dict
        training.identify's report.
    """

    model: Model
    structure: coupled.DiscreteStructure
    plants: dict  # "arma", "tm_matrix" -> (A(rho), B, Cy)
    open_loop: dict  # "arma", "tm_matrix", "exact" -> FlutterPoint
    law: ase.ControlLaw
    plant: ase.Plant
    ident: dict  # training.identify's report


def require_flap(case: Case) -> None:
    """`aeroarma ase` needs a control surface; a CaseError naming what to add otherwise.

    Parameters
    ----------
    case : Case
        The case.

    Raises
    ------
    CaseError
        If the case has no [flap].
    """
    if "flap" not in case.sections:
        raise CaseError(f"{case.path}: aeroarma ase needs a control surface: add a [flap] section "
                         "(and [actuator], [control]; see docs/cases.md)")


def prepare(case: Case, out_dir: Path) -> Design:
    """Steps 0-6 of `aeroarma ase` (writes the FMUs, identification.json and training.csv).

    Parameters
    ----------
    case : Case
        A validated case with a [flap].
    out_dir : Path
        The run's folder.

    Returns
    -------
    Design

    Raises
    ------
    CaseError
        If the case has no [flap], its [control] windows do not fit, or its structure has no
        closed-form aerodynamics.
    ValueError
        If an open-loop flutter search finds no crossing in the sweep's densities.
    """
    require_flap(case)
    config = case["control"]
    check_windows(config)
    model = build_model(case, out_dir)
    ident = identify(model, out_dir)
    structure = coupled.discretize_structure(model.M, model.C, model.K, model.dt, model.hold, model.force_input,
                                             model.command_input)
    arma = coupled.AeroStateSpace.from_arx(*ident["model"].state_space())
    if model.exact_aero is None:
        raise CaseError(f"{case.path}: aeroarma ase compares with the structure's closed-form aerodynamics, which "
                         f"[structure] model = {case['structure']['model']!r} does not have")
    E, D = model.exact_aero
    tm = coupled.AeroStateSpace.quasi_steady(E, D)
    plants = {label: _plant_matrices(model, structure, aero, config["measurements"])
              for label, aero in (("arma", arma), ("tm_matrix", tm))}

    # step 5: open loop
    densities = np.asarray(case["sweep"]["densities"])
    grid = np.linspace(densities[0], densities[-1], defaults.MATRIX_GRID_POINTS)
    open_loop = {
        "arma": coupled.discrete_flutter(plants["arma"][0], grid, model.dt, "arma: roots of G_sa, open loop",
                                         model.neutral_rate),
        "tm_matrix": coupled.discrete_flutter(plants["tm_matrix"][0], grid, model.dt, "tm: matrix, open loop",
                                              model.neutral_rate),
        "exact": coupled.continuous_flutter(
            lambda r: coupled.continuous_matrix(model.M, model.C, model.K, E, D, r, model.force_input), grid,
            neutral_rate=model.neutral_rate)}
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
    export_system(model, ident, out_dir, model.fmus["controller"])  # aeroelastic.fmu and .ssp, for other tools
    return Design(model, structure, plants, open_loop, law, plant, ident)


@dataclass
class AseStudy:
    """ase.json's content (`result`), the model, the closed-loop sweep's rows, the Fig. 7 responses
    without and with control, and the root loci and least damping of G_sa open and closed.

    Parameters
    ----------
    result : dict
        ase.json's content.
    model : Model
        The case's model.
    sweep_rows : list
        The closed-loop sweep's rows (method, density, frequencies, damping ratios).
    uncontrolled, controlled : Response
        The Fig. 7 responses without and with control.
    locus_densities : numpy.ndarray
        The root loci's densities [kg/m^3].
    locus_open, locus_closed : numpy.ndarray
        The eigenvalues of G_sa open and closed at each.
    damping_curves : dict
        Their least damping ratio at each, by label.
    """

    result: dict
    model: Model
    sweep_rows: list
    uncontrolled: object
    controlled: object
    locus_densities: np.ndarray
    locus_open: np.ndarray
    locus_closed: np.ndarray
    damping_curves: dict

    def __repr__(self) -> str:
        r = self.result
        return (f"AseStudy({r['case']}, open loop {r['open_loop_flutter_density']:.6g}, closed loop "
                f"{r['closed_loop_flutter_density']})")


def ase_study(case: Case, out_dir: Path, tm: bool | None = None, executor=None) -> AseStudy:
    """Steps 0-8 of `aeroarma ase`.

    Parameters
    ----------
    case : Case
        A validated case with a [flap].
    out_dir : str or Path
        The run's folder (the FMUs, training.csv and identification.json go there as the steps
        finish).
    tm : bool, optional
        Run the closed-loop sweep and the Fig. 7 runs through the case's aerodynamic unit (TM);
        without, the Fig. 7 runs go through arma.fmu. None: the unit's default.
    executor : Executor, optional
        Where the closed-loop sweeps' points run (executors/; serial by default).

    Returns
    -------
    AseStudy
        ase.json's content and what ase_sweep.csv, ase_time_history.csv and the plots show.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    prepared = prepare(case, out_dir)
    config = case["control"]
    model, law, plant = prepared.model, prepared.law, prepared.plant
    open_arma = prepared.open_loop["arma"]
    arma_A, B_arma, Cy_arma = prepared.plants["arma"]
    margins = ase.margins(plant, law)
    lower, upper = ase.gain_limits(plant, law)
    phase_limit = ase.phase_limit(plant, law)
    log.info("step 6: %r; %r; by eigenvalues: gain limits %.4g .. %.4g, phase limit %.2f deg", law, margins, lower,
             upper, phase_limit)

    # step 7: closed loop, by the matrices and through the FMUs
    wide = np.linspace(0.02, config["max_density_factor"], config["density_points"]) * open_arma.density
    notes = {}
    closed = {}
    for label, (A_of, B, Cy) in prepared.plants.items():
        try:
            closed[label] = closed_loop_flutter(A_of, B, Cy, law, wide, model.dt, f"{label}: closed loop",
                                                 model.neutral_rate).density
        except ValueError as reason:
            closed[label], notes[label] = None, str(reason)
            log.warning("closed loop %s: %s", label, reason)
    intervals, interval_notes = loop_intervals(prepared.structure, Cy_arma, law, prepared.ident, out_dir,
                                               open_arma.density, closed["arma"], model.dt)
    notes.update(interval_notes)
    cosim_densities = np.linspace(open_arma.density, wide[-1], 6)
    sweep_rows, cosim = [], {}
    tm = model.unit.time_march_by_default if tm is None else tm
    sweeps = [("arma_response", model.fmus["arma"])] + ([("tm", model.fmus[model.aero_unit])] if tm else [])
    if not tm:
        cosim["tm"], notes["tm"] = None, f"not run: no time marching through {model.aero_unit}.fmu (--no-tm)"
    for label, fmu in sweeps:
        # from the disturbance of the Fig. 7 run, small enough that the actuator stays linear
        sweep = model_sweep(model, fmu, label, model.fmus["controller"], config["measurements"], 2 * model.free,
                            impulse=disturbance(model, config), executor=executor)
        for point in sweep.run(cosim_densities):  # as they finish (any order on workers)
            log.info("closed loop %s: rho = %.4g, damping %s", label, point.density,
                     np.round(point.modes.damping_ratio, 5).tolist())
        damping = []
        for rho in cosim_densities:
            modes = sweep.points[float(rho)].modes
            damping.append(modes.damping_ratio.tolist())
            sweep_rows.append([label, float(rho)] + modes.frequency_hz.tolist() + modes.damping_ratio.tolist())
        try:
            cosim[label] = damping_crossing(sweep, cosim_densities, np.array(damping), True).density
        except RuntimeError as reason:
            cosim[label], notes[label] = None, str(reason)
        if sweep.limited():  # expected past flutter, where a response grows until the flap saturates
            log.info("%s: the actuator reached a limit at densities %s; damping fitted before it", label,
                     np.round(sweep.limited(), 5).tolist())

    locus_densities = np.linspace(0.0, wide[-1], case["sweep"]["locus_points"])
    locus_open = coupled.root_locus(arma_A, locus_densities)
    locus_closed = coupled.root_locus(lambda r: ase.closed_loop_matrix(arma_A(r), B_arma, Cy_arma, law),
                                      locus_densities)
    damping_curves = {"open loop (ARMA G_sa)": [least_damping(z, model.dt) for z in locus_open],
                      "closed loop (ARMA G_sa)": [least_damping(z, model.dt) for z in locus_closed]}

    # step 8: Fig. 7 (structure + the aerodynamic unit, or arma.fmu without TM, + controller)
    rho_response = config["response_density_factor"] * open_arma.density
    fig7, fig7_label = (model.fmus[model.aero_unit], "tm") if tm else (model.fmus["arma"], "arma")
    if not tm:
        notes["response"] = "the Fig. 7 runs are structure + arma.fmu + controller (--no-tm)"
    uncontrolled, _ = time_history(model, fig7, rho_response, config, False, f"{fig7_label}-open")
    controlled, limits = time_history(model, fig7, rho_response, config, True, f"{fig7_label}-closed")
    envelope = envelope_report(controlled, config["switch_on_time"], model.free)
    log.info("step 8: rho = %.4g: envelope x%.3g before the switch-on, x%.3g after; flap |beta| <= %.4g rad, "
             "|beta'| <= %.4g rad/s; limit steps %s", rho_response, envelope["growth_before_switch_on"],
             envelope["decay_after_switch_on"], limits["max_deflection"], limits["max_rate"],
             {k: limits[k] for k in ("stroke_limit_steps", "rate_limit_steps")})

    result = {
        "case": case.name, "dt": model.dt, "hold": model.hold,
        "open_loop_flutter_density": open_arma.density,
        "closed_loop_flutter_density": closed["arma"],
        "gain_margin_db": finite_or_none(margins.gain_margin_db),
        "phase_margin_deg": finite_or_none(margins.phase_margin_deg),
        "switch_on_time": config["switch_on_time"],
        "design_density": plant.density,
        "open_loop": {**{k: p.density for k, p in prepared.open_loop.items()}, "frequency_hz": open_arma.frequency_hz},
        "closed_loop": {"arma": closed["arma"], "tm_matrix": closed["tm_matrix"], **cosim},
        "closed_loop_ratio": closed["arma"] / open_arma.density if closed["arma"] else None,
        "margins": {"upper_gain_margin_db": finite_or_none(margins.upper_gain_margin_db),
                    "lower_gain_margin_db": finite_or_none(margins.lower_gain_margin_db),
                    "crossover_hz": margins.crossover_hz, "phase_crossover_hz": margins.phase_crossover_hz,
                    "gain_limits_by_eigenvalues": [finite_or_none(lower), finite_or_none(upper)],
                    "phase_limit_by_eigenvalues_deg": finite_or_none(phase_limit)},
        "response": {"density": rho_response, **envelope, **limits},
        "law": {"states": law.A.shape[0], "measurements": config["measurements"], "method": "LQG (dlqr + dlqe)"},
        "notes": notes,
        "fmus": {k: str(v.relative_to(out_dir)) for k, v in model.fmus.items()},
        **intervals,
    }
    return AseStudy(result, model, sweep_rows, uncontrolled, controlled, locus_densities, locus_open, locus_closed,
                    damping_curves)
