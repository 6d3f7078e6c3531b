"""The unsteady surface pressure of a mode in harmonic motion: the first harmonic of Cp per unit
generalized coordinate, the quantity oscillating-wing tests plot; `harmonic_modes` marches several
modes in turn and `harmonic_summary` is harmonic_pressure.json's content.

The wall moves as q_mode(t) = A sin(w t) (the other coordinates at rest) from the steady flow, with
dual time steps of exactly 1 / (f steps_per_cycle); after `cycles` periods the last one's samples give
Cp(t) = Re(C e^{i w t}) per unit complex amplitude of q = Re(q_hat e^{i w t}), so Re C is in phase
with the displacement and Im C with the velocity. One whole period of samples removes the mean
exactly; the change of C from the period before tells how periodic the response has become."""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from .solver import EulerSolver, pressure_coefficient
from .unsteady import InnerControls, ModalWall, TimeMarching

__all__ = ["PERIODICITY", "HarmonicPressure", "first_harmonic", "harmonic_pressure", "harmonic_modes", "harmonic_summary"]

log = logging.getLogger(__name__)

PERIODICITY = 0.01  # the largest change of the harmonic between the last two periods taken as periodic


@dataclass(frozen=True)
class HarmonicPressure:
    """The first harmonic of one mode's harmonic motion, per unit complex amplitude of q.

    Parameters
    ----------
    mode : int
        The 0-based coordinate that moved.
    frequency_hz : float
        The motion's frequency f [Hz].
    amplitude : float
        A of q = A sin(2 pi f t), in the coordinate's unit.
    steps_per_cycle : int
        The physical steps of a period.
    cycles : int
        The periods marched.
    cp : ndarray of complex, shape (nodes,)
        The first harmonic of Cp at the mesh's nodes per unit complex amplitude of q (zero off the
        wall).
    force : ndarray of complex, shape (N,)
        The generalized forces' first harmonic per unit complex amplitude of q, in the solver's units
        (fa_k = sum over the wall of (p - p_inf) n0 . phi_k).
    periodicity : float
        max |C_last - C_before| / max |C_last| of Cp over the wall: the change of the harmonic
        between the last two periods.
    inner_iterations : float
        The mean inner iterations of a physical step.
    """

    mode: int                 # 0-based coordinate
    frequency_hz: float
    amplitude: float          # A of q = A sin(w t)
    steps_per_cycle: int
    cycles: int
    cp: np.ndarray
    force: np.ndarray
    periodicity: float        # max |C_last - C_before| / max |C_last| over the wall
    inner_iterations: float   # per physical step, mean

    def __repr__(self) -> str:
        return (f"HarmonicPressure(mode {self.mode + 1} at {self.frequency_hz:g} Hz, amplitude {self.amplitude:g}, "
                f"{self.cycles} cycles of {self.steps_per_cycle} steps, periodic to {self.periodicity:.2e})")


def first_harmonic(samples: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """(2 / n) sum_k samples_k e^{-i phase_k} over samples that span exactly one period.

    Parameters
    ----------
    samples : array_like, shape (n, ...)
        The samples of one period, the first axis in time.
    phase : array_like, shape (n,)
        Each sample's phase omega t_k [rad].

    Returns
    -------
    ndarray of complex, shape samples.shape[1:]
        C such that the samples' first harmonic is Re(C e^{i phase}).
    """
    weights = np.exp(-1j * np.asarray(phase))
    return 2.0 / len(phase) * np.tensordot(weights, np.asarray(samples), axes=(0, 0))


def harmonic_pressure(solver: EulerSolver, phi: np.ndarray, dnormal: np.ndarray, *, mode: int, amplitude: float,
                      frequency_hz: float, speed_of_sound: float, length_scale: float, steps_per_cycle: int = 64,
                      cycles: int = 3, controls: InnerControls = InnerControls(), progress=None) -> HarmonicPressure:
    """March the converged `solver` with mode `mode` in harmonic motion; return its first harmonic.

    Parameters
    ----------
    solver : EulerSolver
        A converged steady flow (its limiter frozen, as cfd.fmu's); it is marched in place.
    phi : ndarray, shape (entries, N, dim)
        The modal displacements per boundary entry [m per unit q].
    dnormal : ndarray, shape (entries, N, dim)
        The modal normal changes per boundary entry [per unit q].
    mode : int
        The 0-based coordinate that moves, as q = A sin(2 pi f t).
    amplitude : float
        A, in the coordinate's unit.
    frequency_hz : float
        f [Hz].
    speed_of_sound : float
        The free stream's speed of sound a [m/s]: the solver's unit of speed.
    length_scale : float
        The metres of one mesh length.
    steps_per_cycle : int, optional
        The physical steps of a period (>= 8).
    cycles : int, optional
        The periods marched (>= 2); the last gives the harmonic, the one before its periodicity.
    controls : InnerControls, optional
        The inner iterations of a step.
    progress : callable, optional
        Called as progress(step, total, report) after each physical step, report a StepReport.

    Returns
    -------
    HarmonicPressure

    Raises
    ------
    ValueError
        For a mode out of range, a non-positive amplitude or frequency, fewer than 2 cycles or 8
        steps a cycle (the values named).
    """
    phi, dnormal = np.ascontiguousarray(phi, float), np.ascontiguousarray(dnormal, float)
    modes = phi.shape[1]
    if not 0 <= mode < modes:
        raise ValueError(f"mode {mode + 1}: the wall has modes 1 to {modes}")
    for name, value in (("amplitude", amplitude), ("frequency_hz", frequency_hz)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r} must be finite and > 0")
    if cycles < 2 or steps_per_cycle < 8:
        raise ValueError(f"cycles = {cycles} must be >= 2 and steps_per_cycle = {steps_per_cycle} >= 8")
    wall, flow = ModalWall(solver, phi, dnormal), TimeMarching(solver)
    omega, h = 2 * math.pi * frequency_hz, 1.0 / (frequency_hz * steps_per_cycle)
    total = cycles * steps_per_cycle
    nodes = np.unique(solver.boundary.node[solver.wall_entries()])
    cp, force, iterations = [], [], 0
    q, qdot = np.zeros(modes), np.zeros(modes)
    for k in range(1, total + 1):
        t = k * h
        q[mode], qdot[mode] = amplitude * math.sin(omega * t), amplitude * omega * math.cos(omega * t)
        wall.apply(q, qdot, velocity_scale=1.0 / speed_of_sound)
        report = flow.step(h * speed_of_sound / length_scale, controls)
        iterations += report.iterations
        if k > total - 2 * steps_per_cycle:  # the last two periods: the harmonic and its periodicity
            p = solver.primitive()[nodes, -1]
            cp.append(pressure_coefficient(p, solver.config))
            force.append(wall.generalized_forces())
        if progress is not None:
            progress(k, total, report)
    phase = omega * h * np.arange(total - 2 * steps_per_cycle + 1, total + 1)
    per_unit = 1.0 / (-1j * amplitude)  # q = A sin(w t) = Re(-i A e^{i w t})
    last = slice(steps_per_cycle, None)
    cp_last = first_harmonic(np.array(cp)[last], phase[last]) * per_unit
    cp_before = first_harmonic(np.array(cp)[:steps_per_cycle], phase[:steps_per_cycle]) * per_unit
    nodal = np.zeros(len(solver.mesh.points), complex)
    nodal[nodes] = cp_last
    return HarmonicPressure(mode, float(frequency_hz), float(amplitude), steps_per_cycle, cycles, nodal,
                            first_harmonic(np.array(force)[last], phase[last]) * per_unit,
                            float(np.abs(cp_last - cp_before).max() / np.abs(cp_last).max()), iterations / total)


def harmonic_modes(solver: EulerSolver, phi: np.ndarray, dnormal: np.ndarray, modes, amplitudes, *,
                   frequency_hz: float, speed_of_sound: float, length_scale: float, steps_per_cycle: int = 64,
                   cycles: int = 3, controls: InnerControls = InnerControls()):
    """Each of `modes` (0-based) in turn from the solver's present (steady) state, at its amplitude
    of `amplitudes`: yields (HarmonicPressure, seconds, steps, note), the note a warning when the
    last two periods differ by more than PERIODICITY (else None). The solver is restored to the
    steady state before each mode.

    Parameters
    ----------
    solver : EulerSolver
        A converged steady flow, its limiter frozen.
    phi, dnormal : ndarray
        (entries, N, dim) modal shapes per boundary entry, phi in metres per unit q.
    modes, amplitudes : sequence
        The 0-based coordinates that move, and the amplitude of each.
    frequency_hz, speed_of_sound, length_scale : float
        The motion's frequency, the free stream's a [m/s], the metres of one mesh length.
    steps_per_cycle, cycles : int
        The physical steps of a period, and the periods marched.
    controls : InnerControls
        The inner iterations of a step.
    """
    steady_state = solver.state
    total = cycles * steps_per_cycle
    for mode, size in zip(modes, amplitudes):
        solver.state = steady_state

        def progress(k, total, report, mode=mode):
            if k % steps_per_cycle == 0 or k == total:
                log.info("mode %d: step %d of %d (period %d), %d inner iterations", mode + 1, k, total,
                         k // steps_per_cycle, report.iterations)
        t0 = time.perf_counter()
        result = harmonic_pressure(solver, phi, dnormal, mode=mode, amplitude=size, frequency_hz=frequency_hz,
                                   speed_of_sound=speed_of_sound, length_scale=length_scale,
                                   steps_per_cycle=steps_per_cycle, cycles=cycles, controls=controls,
                                   progress=progress)
        log.info("%r (%.1f s)", result, time.perf_counter() - t0)
        note = None
        if result.periodicity > PERIODICITY:
            note = (f"the last two periods' harmonics differ by {100 * result.periodicity:.1f}% of the largest: not "
                    f"yet periodic, raise --cycles")
            log.warning("%s", note)
        yield result, time.perf_counter() - t0, total, note


def harmonic_summary(name: str, flow: dict, solver: EulerSolver, steady: dict, results, notes: dict,
                     frequency_hz: float, steps_per_cycle: int, cycles: int, length_scale: float, semichord: float,
                     seconds: float) -> dict:
    """harmonic_pressure.json's content (docs/results.md) for the modes finished so far: `results`
    as harmonic_modes yields them (without the notes), `flow` the case's [flow], `steady` the
    steady flow's summary, `semichord` [m] the reduced frequency's.

    Parameters
    ----------
    name : str
        The case's name.
    flow : dict
        The case's [flow].
    solver : EulerSolver
        The marched solver (its mesh's dimension).
    steady : dict
        The steady flow's summary (aero.cfd.steady_flow).
    results : list
        (HarmonicPressure, seconds, steps) per finished mode.
    notes : dict
        Warnings by mode.
    frequency_hz : float
        The motion's frequency.
    steps_per_cycle, cycles : int
        The physical steps of a period, and the periods marched.
    length_scale, semichord : float
        The metres of one mesh length, and the reference semichord [m].
    seconds : float
        The time so far.
    """
    a, speed = flow["speed_of_sound"], flow["mach"] * flow["speed_of_sound"]
    force_scale = a**2 * length_scale ** (solver.mesh.dim - 1)  # fa / rho, SI, of the solver's forces
    return {
        "case": name, "mach": flow["mach"], "speed_of_sound": a, "velocity": speed,
        "frequency_hz": frequency_hz, "reduced_frequency": 2 * math.pi * frequency_hz * semichord / speed,
        "reference_semichord": semichord, "steps_per_cycle": steps_per_cycle, "cycles": cycles,
        "dt": 1.0 / (frequency_hz * steps_per_cycle), "steady_flow": steady,
        "modes": [{"mode": r.mode + 1, "amplitude": r.amplitude, "periodicity": r.periodicity,
                   "inner_iterations_per_step": r.inner_iterations, "steps": steps, "seconds": seconds,
                   "generalized_force_per_density": {"real": (force_scale * r.force.real).tolist(),
                                                     "imag": (force_scale * r.force.imag).tolist()}}
                  for r, seconds, steps in results],
        "notes": dict(notes), "timing_s": {"total": seconds},
    }
