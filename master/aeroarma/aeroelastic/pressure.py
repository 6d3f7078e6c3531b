"""The unsteady surface pressure of a CFD case's modes in harmonic motion (`aeroarma pressure`,
commands/pressure.py) as one library call: the case's structure (step 0) and steady flow, the CFD
wall of its modes, each chosen mode marched in turn by cfd.harmonic.harmonic_modes, and
harmonic_pressure.json's content after each mode.

It sits above cfd/ because it needs the case's structure (aeroelastic.model.make_model, with its
pre-flight checks) and the CFD wall of its modes (aero.cfd_wall); the per-mode march and the
summary are cfd.harmonic's, the data files cfd.files'.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

from ..case import Case
from ..errors import CaseError
from .model import make_model

__all__ = ["PressureStudy", "pressure_modes", "reference_semichord", "pressure_study"]


@dataclass(frozen=True)
class PressureStudy:
    """The harmonic pressure of the modes finished so far.

    Parameters
    ----------
    solver : cfd.solver.EulerSolver
        The marched solver (its mesh and wall for the files and plots).
    results : list of tuple
        (cfd.harmonic.HarmonicPressure, seconds, steps) per finished mode, in the order marched.
    summary : dict
        harmonic_pressure.json's content (cfd.harmonic.harmonic_summary) of those modes.
    """

    solver: object
    results: list
    summary: dict


def pressure_modes(case: Case, asked=None) -> list[int]:
    """The 0-based modes to march: those of `asked` (1-based, repeats dropped), or all the case's.

    Parameters
    ----------
    case : Case
        A validated case (its [training] amplitude has one entry per mode).
    asked : sequence of int, optional
        1-based mode numbers; None or empty: every mode.

    Returns
    -------
    list of int
        0-based coordinates, in the order asked.

    Raises
    ------
    CaseError
        If a mode is not one of the case's.
    """
    count = len(case["training"]["amplitude"])
    if not asked:
        return list(range(count))
    bad = [m for m in asked if not 1 <= m <= count]
    if bad:
        raise CaseError(f"--mode {' '.join(map(str, bad))}: {case.path} has modes 1 to {count}")
    return [m - 1 for m in dict.fromkeys(asked)]


def reference_semichord(case: Case, length_scale: float) -> float:
    """Half the reference chord of the case's [geometry] in metres (a half wing's root chord, a 2D
    airfoil section's unit chord), the reduced frequency's length.

    Parameters
    ----------
    case : Case
        A validated CFD case.
    length_scale : float
        The metres of one mesh length.

    Returns
    -------
    float
        The semichord [m].
    """
    from ..geometry.kinds import geometry_kind
    geometry = case["geometry"]
    return 0.5 * geometry_kind(geometry["kind"]).reference(geometry)["chord"] * length_scale


def pressure_study(case: Case, frequency_hz: float, modes=None, amplitude: float | None = None,
                   steps_per_cycle: int = 64, cycles: int = 3,
                   on_mode: Callable[[PressureStudy], None] | None = None) -> PressureStudy:
    """The first harmonic of Cp of `modes` in harmonic motion from the case's steady flow.

    Each mode in turn moves as q = A sin(2 pi f t) from the converged steady flow through the
    solver's dual time steps (the case's inner iterations, the limiter frozen); the last of `cycles`
    periods gives the harmonic per unit complex amplitude of q (cfd.harmonic).

    Parameters
    ----------
    case : Case
        A validated case whose aerodynamic unit gives a surface pressure (cfd).
    frequency_hz : float
        The motion's frequency f.
    modes : sequence of int, optional
        1-based modes (pressure_modes); all by default.
    amplitude : float, optional
        A of every mode; by default each mode's [training] amplitude.
    steps_per_cycle : int
        The physical steps of a period.
    cycles : int
        The periods marched.
    on_mode : callable, optional
        Called with the PressureStudy so far as each mode finishes (so that a caller writes a
        finished mode's files before a later mode can fail).

    Returns
    -------
    PressureStudy
        Every mode's harmonic and harmonic_pressure.json's content.

    Raises
    ------
    CaseError
        If a mode is not the case's, the case fails make_model's pre-flight checks, or its
        [aerodynamics] wall is "moving" (the harmonic march drives the transpiration wall).
    RuntimeError
        If the steady flow does not converge (aero.cfd.steady_flow).
    """
    if case["aerodynamics"]["wall"] != "transpiration":
        raise CaseError(f"{case.path}: [aerodynamics] wall = {case['aerodynamics']['wall']!r}: `aeroarma pressure` "
                        f"marches the transpiration wall only (its surface pressure on a moving mesh is not built yet): "
                        f"set wall = \"transpiration\" for it")
    from ..aero.cfd import inner_controls, steady_flow
    from ..aero.cfd_wall import cfd_wall
    from ..cfd.harmonic import harmonic_modes, harmonic_summary  # the solver's modules load its native library
    start = time.perf_counter()
    model = make_model(case)
    solver, steady = steady_flow(case)
    phi, dnormal, length_scale = cfd_wall(model.structure, solver)
    semichord = reference_semichord(case, length_scale)
    chosen = pressure_modes(case, modes)
    sizes = [amplitude if amplitude is not None else case["training"]["amplitude"][mode] for mode in chosen]
    results, notes = [], {}
    study = PressureStudy(solver, [], harmonic_summary(case.name, case["flow"], solver, steady, [], notes,
                                                       frequency_hz, steps_per_cycle, cycles, length_scale,
                                                       semichord, time.perf_counter() - start))
    for result, seconds, steps, note in harmonic_modes(
            solver, phi, dnormal, chosen, sizes, frequency_hz=frequency_hz, speed_of_sound=case["flow"]["speed_of_sound"],
            length_scale=length_scale, steps_per_cycle=steps_per_cycle, cycles=cycles, controls=inner_controls(case)):
        if note is not None:
            notes[f"mode {result.mode + 1}"] = note
        results.append((result, seconds, steps))
        summary = harmonic_summary(case.name, case["flow"], solver, steady, results, notes, frequency_hz,
                                   steps_per_cycle, cycles, length_scale, semichord, time.perf_counter() - start)
        study = PressureStudy(solver, list(results), summary)
        if on_mode is not None:
            on_mode(study)
    return study
