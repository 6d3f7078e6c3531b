"""Pre-flight checks of a flutter case: what `flutter` would fail on, found before any computation.

Each check names the file, the section, the key and the value, and the figure it was compared
with. Run by `case.load_case` (so `aeroarma check` finds them) and again by a run whose --dt
differs from the case's. Limits and their reasons are in docs/cases.md ("Checks before a run").
"""

from __future__ import annotations

import math

import numpy as np

from . import defaults
from .enums import MULTISTEP_PATTERNS
from .errors import CaseError
from .identification.arx import contiguous_folds, excitation_outside, fewest_folds
from .identification.signals import configured_signals

__all__ = ["preflight", "training_steps", "memory_estimate", "check_time_step", "fold_count"]

GiB = 1024.0**3
MAX_STEPS = 10**9  # of any one run: beyond, the arrays do not fit and the run would take weeks


def steps_of(duration: float, dt: float, what: str, source: str, dt_key: str) -> int:
    """round(duration / dt), refused (naming `what`) when it is not a finite number of steps below MAX_STEPS."""
    ratio = duration / dt
    if not math.isfinite(ratio) or ratio > MAX_STEPS:
        raise CaseError(f"{source}: {what} = {duration:g} s is {ratio:.3g} steps of {dt_key} = {dt:g} s, more than "
                        f"{MAX_STEPS:.0e}")
    return round(ratio)


def training_steps(config: dict, n: int, dt: float, source: str = "", dt_key: str = "[time] dt",
                   name: str = "training") -> int:
    """Samples over the runs of a [training] or [evaluation] signal (as identification.signals builds them)."""
    base = max(1, steps_of(config["base_duration"], dt, f"[{name}] base_duration", source, dt_key))
    tail = steps_of(config["tail_duration"], dt, f"[{name}] tail_duration", source, dt_key)
    pattern = sum(MULTISTEP_PATTERNS[config["pattern"]]) * base
    if config["arrangement"] == "per_mode":
        return n * (pattern + tail)
    return (2 * n - 1) * pattern + tail  # staggered; uncorrelated lasts as long


def memory_estimate(sections: dict, n: int, dt: float, source: str = "", dt_key: str = "[time] dt") -> dict[str, float]:
    """Bytes the run's largest arrays take: the training and evaluation signals and responses, the
    ARX regression, the impulse responses a sweep keeps (each density, each refinement) and, with a
    [control], the closed-loop responses."""
    ident, sweep = sections["identification"], sections["sweep"]
    train = training_steps(sections["training"], n, dt, source, dt_key, "training")
    evaluation = 0 if sections["evaluation"] is None else training_steps(sections["evaluation"], n, dt, source, dt_key,
                                                                         "evaluation")
    unknowns = n * (max(ident["na"]) + max(ident["nb"]))
    steps = steps_of(sweep["duration"], dt, "[sweep] duration", source, dt_key)
    points = 2 * (len(sweep["densities"]) + (defaults.REFINE_EVALUATIONS if sweep["refine"] else 0))
    estimate = {"training and evaluation signals": 8.0 * 3 * n * (train + evaluation),
                "ARX regression": 8.0 * train * unknowns * 2,
                "impulse responses": 8.0 * (1 + 3 * n) * steps * points}
    if "control" in sections:
        control = steps_of(sections["control"]["response_duration"], dt, "[control] response_duration", source, dt_key)
        estimate["closed-loop responses"] = 8.0 * (2 + 3 * n) * (2 * control + steps * 12)
    return estimate


def fold_count(training: dict, ident: dict, n: int, dt: float, source: str = "", dt_key: str = "[time] dt") -> int:
    """The folds of evaluation = "kfold": [identification] folds, or the fewest from
    defaults.MIN_FOLDS that pass the check below.

    Every fold's fit must see each coordinate excited: at least defaults.MIN_FOLD_EXCITATION of each
    input's energy (sum of q^2) outside every fold. A staggered multistep excites one mode at a
    time, so too few folds would leave a mode's whole multistep out of a fit, whose coefficients
    of that mode are then undetermined.
    """
    runs = configured_signals(training, n, dt)
    samples = sum(len(q) for q in runs)
    k = ident["folds"]
    if k is None:
        k = fewest_folds(runs, defaults.MIN_FOLD_EXCITATION, defaults.MIN_FOLDS)
        if k is None:
            raise CaseError(f"{source}: [identification] evaluation = \"kfold\": no number of folds from "
                            f"{defaults.MIN_FOLDS} leaves every fold's fit {defaults.MIN_FOLD_EXCITATION:.0%} of each "
                            f"coordinate's training excitation ({samples} samples); lengthen the training or use "
                            f"evaluation = \"separate\"")
        return k
    if k > samples // 2:
        raise CaseError(f"{source}: [identification] folds = {k} is more than half the {samples} training samples "
                        f"at {dt_key} = {dt:g} s")
    outside = excitation_outside(runs, contiguous_folds([len(q) for q in runs], k))
    fold, coordinate = np.unravel_index(np.argmin(outside), outside.shape)
    if outside[fold, coordinate] < defaults.MIN_FOLD_EXCITATION:
        raise CaseError(f"{source}: [identification] folds = {k}: fold {fold + 1} holds "
                        f"{1 - outside[fold, coordinate]:.0%} of coordinate {coordinate + 1}'s training excitation, "
                        f"so the fit without it sees less than {defaults.MIN_FOLD_EXCITATION:.0%} of it; raise folds "
                        f"(or leave it out: the fewest that pass are chosen), or use [training] arrangement = "
                        f"\"uncorrelated\" (every mode excited throughout)")
    return k


def check_time_step(frequencies_hz, dt: float, source: str, key: str = "[time] dt") -> list[str]:
    """The step must resolve the fastest kept mode: an error below MIN_STEPS_PER_CYCLE steps a
    cycle, a warning below WARN_STEPS_PER_CYCLE; returns the warnings."""
    fastest = float(np.max(frequencies_hz))
    per_cycle = 1.0 / (fastest * dt)
    if per_cycle < defaults.MIN_STEPS_PER_CYCLE:
        raise CaseError(f"{source}: {key} = {dt:g} s gives {per_cycle:.2f} steps a cycle of the fastest mode "
                        f"({fastest:.4g} Hz); at least {defaults.MIN_STEPS_PER_CYCLE} are needed "
                        f"(about {defaults.WARN_STEPS_PER_CYCLE} for the surrogate and the hold)")
    if per_cycle < defaults.WARN_STEPS_PER_CYCLE:
        return [f"dt = {dt:g} s gives only {per_cycle:.1f} steps a cycle of the fastest kept mode ({fastest:.4g} Hz): "
                f"the ARMA surrogate and the hold need about {defaults.WARN_STEPS_PER_CYCLE} or more; lower [time] dt"]
    return []


def preflight(sections: dict, source: str, kind, dt: float | None = None) -> list[str]:
    """Every check of a flutter case that needs no computation; returns the warnings.

    Parameters
    ----------
    sections : the validated sections.
    source : the case file, for messages.
    kind : the case's structural model (structure.base.StructuralModelKind).
    dt : the run's step, if it overrides [time] dt.
    """
    dt_key = "[time] dt" if dt is None else "--dt"
    dt = sections["time"]["dt"] if dt is None else dt
    n = kind.coordinate_count(sections)
    free = n - kind.commanded_count(sections)
    warnings: list[str] = []
    sweep, ident = sections["sweep"], sections["identification"]
    if not any(sweep["impulse"]):
        raise CaseError(f"{source}: [sweep] impulse = {sweep['impulse']} is all zero: the responses would be zero "
                        "and have no damping to measure")
    # the damping estimator needs samples, and cycles of the slowest mode where that is known
    samples = steps_of(sweep["duration"], dt, "[sweep] duration", source, dt_key) - defaults.FREE_RESPONSE_START
    needed = defaults.MIN_SWEEP_SAMPLES_PER_MODE * free
    if samples < needed:
        raise CaseError(f"{source}: [sweep] duration = {sweep['duration']:g} s is {max(samples, 0)} free-response "
                        f"samples at {dt_key} = {dt:g} s; the damping estimate of {free} modes needs at least "
                        f"{needed} ({defaults.MIN_SWEEP_SAMPLES_PER_MODE} a mode)")
    frequencies = kind.natural_frequencies_hz(sections)
    if frequencies is not None:
        warnings += check_time_step(frequencies, dt, source, dt_key)
        slowest = float(np.min(frequencies))
        cycles = sweep["duration"] * slowest
        if cycles < defaults.MIN_SWEEP_CYCLES:
            raise CaseError(f"{source}: [sweep] duration = {sweep['duration']:g} s is {cycles:.2f} cycles of the "
                            f"slowest mode ({slowest:.4g} Hz); the damping estimate needs at least "
                            f"{defaults.MIN_SWEEP_CYCLES}")
    if ident["evaluation"] != "separate" and sections["evaluation"] is not None:
        warnings.append(f"[evaluation] is not used: [identification] evaluation = {ident['evaluation']!r} needs no "
                        "separate run (the section is the signal of evaluation = \"separate\")")
    for name in ("training", "evaluation"):
        if sections[name] is None:
            continue
        if sections[name]["base_duration"] < dt * (1 - 1e-9):
            raise CaseError(f"{source}: [{name}] base_duration = {sections[name]['base_duration']:g} s is shorter than "
                            f"the step {dt_key} = {dt:g} s: a multistep needs at least one step a unit")
    # least squares needs more training samples than unknowns
    unknowns = n * (max(ident["na"]) + max(ident["nb"]))
    train = training_steps(sections["training"], n, dt, source, dt_key)
    if train < 2 * unknowns:
        raise CaseError(f"{source}: [training] gives {train} samples at {dt_key} = {dt:g} s, fewer than twice the "
                        f"{unknowns} unknowns of the largest ARX order (na = {max(ident['na'])}, nb = "
                        f"{max(ident['nb'])}, N = {n}): lengthen base_duration or tail_duration, or lower the orders")
    if ident["evaluation"] == "kfold":
        fold_count(sections["training"], ident, n, dt, source, dt_key)
    parts = memory_estimate(sections, n, dt, source, dt_key)
    total = sum(parts.values())
    if total > defaults.MEMORY_LIMIT_GIB * GiB or not math.isfinite(total):
        detail = ", ".join(f"{name} {size / GiB:.3g} GiB" for name, size in parts.items())
        raise CaseError(f"{source}: the run would need about {total / GiB:.3g} GiB ({detail}) at {dt_key} = {dt:g} s, "
                        f"over the limit of {defaults.MEMORY_LIMIT_GIB:g} GiB: shorten [sweep] duration or the "
                        f"training, or raise dt")
    return warnings
