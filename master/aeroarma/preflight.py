"""Pre-flight checks of a flutter case: what `flutter` would fail on, found before any computation.

Each check names the file, the section, the key and the value, and the figure it was compared
with. Run by `case.load_case` (so `aeroarma check` finds them) and again by a run whose --dt
differs from the case's. Limits and their reasons are in docs/cases.md ("Checks before a run").
"""

from __future__ import annotations

import math
import warnings as python_warnings
from fractions import Fraction
from functools import reduce

import numpy as np

from . import defaults
from .enums import DESIGNED, MULTISTEP_PATTERNS, SIMULTANEOUS_PATTERNS
from .errors import CaseError
from .identification.signals import configured_signals, per_mode_signals, training_signals
from .identification.schema import SIGNAL_KEYS, TRAINING_KEYS
from .identification.simultaneous import simultaneous_steps
from .schema import REQUIRED
from .structure.rigid_modes import rigid_mask

__all__ = ["preflight", "training_steps", "memory_estimate", "check_time_step", "fold_count", "TrainingExcitation",
           "SignalExcitation", "check_designed", "unused_signal_keys",
           "check_sweep", "check_actuator", "check_coupled_roots", "MAX_STEPS", "MAX_GROWTH"]

GiB = 1024.0**3
MAX_STEPS = 10**9  # of any one run: beyond, the arrays do not fit and the run would take weeks
# the most a response may grow over its duration: a float holds up to about 1e308, and an impulse
# response starts far below 1, so beyond this factor it overflows before its end (the run fails)
MAX_GROWTH = 1e250
# the coupled roots are checked at this many of the sweep's densities at most (an eigenvalue
# problem each: microseconds, but a list may be long)
MAX_ROOT_DENSITIES = 200
# k-fold evaluation: the most folds tried for the fewest that see every coordinate (fold_count)
MAX_FOLDS = 1000


def steps_of(duration: float, dt: float, what: str, source: str, dt_key: str) -> int:
    """round(duration / dt), refused (naming `what`) when it is not a finite number of steps below MAX_STEPS."""
    ratio = duration / dt
    if not math.isfinite(ratio) or ratio > MAX_STEPS:
        raise CaseError(f"{source}: {what} = {duration:g} s is {ratio:.3g} steps of {dt_key} = {dt:g} s, more than "
                        f"{MAX_STEPS:.0e}")
    return round(ratio)


def training_steps(config: dict, n: int, dt: float, source: str = "", dt_key: str = "[time] dt",
                   name: str = "training") -> int:
    """Samples over the runs of a [training] or [evaluation] signal (as identification.signals builds them).

    Parameters
    ----------
    config : dict
        The validated [training] or [evaluation] section.
    n : int
        The number of generalized coordinates.
    dt : float
        The time step [s].
    source : str, optional
        The case file, for messages.
    dt_key : str, optional
        What names the step in messages ("[time] dt", or "--dt").
    name : str, optional
        The case section's name, for messages ("training" by default).

    Returns
    -------
    int
        The samples of all the runs together, tails included.

    Raises
    ------
    CaseError
        If a duration is not a finite number of steps below MAX_STEPS.
    """
    base = max(1, steps_of(config["base_duration"], dt, f"[{name}] base_duration", source, dt_key))
    tail = steps_of(config["tail_duration"], dt, f"[{name}] tail_duration", source, dt_key)
    if config["pattern"] == DESIGNED:  # at most: the run stops when its interval meets the bound
        return steps_of(config["max_duration"], dt, f"[{name}] max_duration", source, dt_key)
    if config["pattern"] in SIMULTANEOUS_PATTERNS:  # counted as identification.simultaneous builds them
        return simultaneous_steps(config, n, dt)
    pattern = sum(MULTISTEP_PATTERNS[config["pattern"]]) * base
    if config["arrangement"] == "per_mode":
        return n * (pattern + tail)
    return (2 * n - 1) * pattern + tail  # staggered; uncorrelated lasts as long


def memory_estimate(sections: dict, n: int, dt: float, source: str = "", dt_key: str = "[time] dt") -> dict[str, float]:
    """Bytes the run's largest arrays take.

    They are the training and evaluation signals and responses, the ARX regression, the impulse
    responses a sweep keeps (each density, each refinement) and, with a [control], the closed-loop
    responses.

    Parameters
    ----------
    sections : dict
        The validated sections of the case.
    n : int
        The number of generalized coordinates.
    dt : float
        The time step [s].
    source : str, optional
        The case file, for messages.
    dt_key : str, optional
        What names the step in messages.

    Returns
    -------
    dict of str to float
        Bytes by part (the parts named as above).

    Raises
    ------
    CaseError
        If a duration is not a finite number of steps below MAX_STEPS.
    """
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


class TrainingExcitation:
    """Each coordinate's training excitation (the sum of q^2) up to any sample of the training runs
    taken end to end, known without building the runs' arrays.

    A multistep is constant over each of its units of base_steps samples (so are its staggered
    starts and the blocks of "uncorrelated", whose random orders do not depend on base_steps), and
    a tail is zeros: the runs are built one sample a unit and the tails are lengths only, so that a
    tail_duration of hours costs nothing here. The squares are exact integers (each coordinate's
    values in units of their greatest common square), so the fractions are exact.

    Where one lies within TIE of a threshold (a fold holding half of a coordinate's excitation,
    which happens: 17 folds of models/agard445), the decision is the floating-point sum over the
    runs' arrays (identification.arx.excitation_outside, built then and only then), as it has
    always been taken: the folds chosen, and so the results, do not change.

    Parameters
    ----------
    config : dict
        The validated [training] section.
    n : int
        The number of generalized coordinates.
    dt : float
        The time step [s].
    """

    TIE = 1e-9  # far above the rounding of a sum of squares, far below any real difference

    def __init__(self, config: dict, n: int, dt: float):
        self.config, self.n, self.dt = config, n, dt
        self._built = None  # the runs built, as a SignalExcitation, where a tie needs them
        base = max(1, round(config["base_duration"] / dt))
        tail = round(config["tail_duration"] / dt)
        if config["arrangement"] == "per_mode":
            coarse = per_mode_signals(n, config["pattern"], 1, config["amplitude"])
        else:
            coarse = [training_signals(n, config["pattern"], 1, config["amplitude"], config["arrangement"],
                                       seed=config["seed"])]
        self.base = base
        self.lengths = [len(c) * base + tail for c in coarse]  # the runs' samples
        self.total = sum(self.lengths)
        weights = _square_weights(np.concatenate(coarse), self.total)
        # per run: the cumulative weight at the start of each unit (and its end), and each unit's
        # weight (the tail's row zero), stacked run after run
        rows = np.cumsum([0] + [len(c) + 1 for c in coarse])[:-1]
        split = np.split(weights, np.cumsum([len(c) for c in coarse])[:-1])
        zero = np.zeros((1, n), weights.dtype)
        self.cumulative = np.concatenate([np.concatenate([zero, np.cumsum(w, axis=0)]) for w in split])
        self.unit_weight = np.concatenate([np.concatenate([w, zero]) for w in split])
        self.units = np.array([len(c) for c in coarse])
        self.rows = rows
        self.offsets = np.cumsum([0] + self.lengths)[:-1]
        run_totals = np.array([self.cumulative[r + u] * base for r, u in zip(rows, self.units)])
        self.before = np.concatenate([zero, np.cumsum(run_totals, axis=0)])[:-1]

    def up_to(self, samples: np.ndarray) -> np.ndarray:
        """The excitation of each coordinate before each of `samples`.

        Parameters
        ----------
        samples : array_like of int
            Sample indices over the runs end to end, 0 .. total.

        Returns
        -------
        numpy.ndarray
            Shape (len(samples), n), in the units of the integer weights (or q^2 where they are floats).
        """
        samples = np.asarray(samples, np.int64)
        run = np.clip(np.searchsorted(self.offsets, samples, side="right") - 1, 0, len(self.lengths) - 1)
        local = samples - self.offsets[run]
        unit = np.minimum(local // self.base, self.units[run])
        inside = np.where(unit < self.units[run], local - unit * self.base, 0)
        row = self.rows[run] + unit
        return self.before[run] + self.cumulative[row] * self.base + self.unit_weight[row] * inside[:, None]

    def outside(self, k: int) -> np.ndarray:
        """The fraction of each coordinate's excitation outside each of k contiguous folds.

        The folds are those of the runs end to end (identification.arx.contiguous_folds: the same
        edges).

        Parameters
        ----------
        k : int
            The number of folds.

        Returns
        -------
        numpy.ndarray
            Shape (k, n); 1 for a coordinate never excited.
        """
        edges = np.round(np.arange(k + 1, dtype=np.int64) * self.total / k).astype(np.int64)
        cumulative = self.up_to(edges)
        total, inside = cumulative[-1], np.diff(cumulative, axis=0)
        return np.where(total > 0, (total - inside) / np.where(total > 0, total, 1), 1.0)

    def judged(self, k: int, minimum: float) -> np.ndarray:
        """`outside(k)`, or, near `minimum`, the floating-point fractions of the runs' arrays.

        Where any fraction lies within TIE of `minimum`, the runs are built (once) and the fractions
        taken from them (see the class), by which fold and coordinate pass `minimum`.

        Parameters
        ----------
        k : int
            The number of folds.
        minimum : float
            The threshold the fractions are compared with.

        Returns
        -------
        numpy.ndarray
            Shape (k, n).
        """
        outside = self.outside(k)
        if np.all(np.abs(outside - minimum) > self.TIE):
            return outside
        if self._built is None:
            self._built = SignalExcitation(configured_signals(self.config, self.n, self.dt))
        return self._built.judged(k, minimum)


def _simultaneous_run(config: dict, n: int, dt: float, source: str, name: str) -> np.ndarray:
    """The one run of a simultaneous pattern (a few thousand samples: built, as the run builds it)."""
    try:
        return configured_signals(config, n, dt)[0]
    except ValueError as error:
        raise CaseError(f"{source}: [{name}] pattern = {config['pattern']!r}: {error}") from None


class SignalExcitation:
    """TrainingExcitation's `total`, `lengths` and `judged` from a signal built in full (the
    simultaneous patterns, whose values vary within any unit).

    Parameters
    ----------
    runs : list of numpy.ndarray
        The runs' inputs.
    """

    def __init__(self, runs: list[np.ndarray]):
        self.runs = runs
        self.lengths = [len(r) for r in runs]
        self.total = sum(self.lengths)

    def judged(self, k: int, minimum: float) -> np.ndarray:
        """The fraction of each coordinate's excitation outside each of k contiguous folds.

        Parameters
        ----------
        k : int
            The number of folds.
        minimum : float
            Unused (the fractions are the arrays' own).

        Returns
        -------
        numpy.ndarray
            Shape (k, n).
        """
        from .identification.arx import contiguous_folds, excitation_outside
        return excitation_outside(self.runs, contiguous_folds(self.lengths, k))


def _square_weights(values: np.ndarray, samples: int) -> np.ndarray:
    """values^2 per column as integers in units of the column's greatest common square (a
    multistep's +-a is 1 a sample), where the sums over `samples` samples fit an int64; as floats
    otherwise (distinct amplitudes of many bits)."""
    weights = np.zeros(values.shape, np.int64)
    for c in range(values.shape[1]):
        levels = sorted({abs(float(v)) for v in values[:, c] if v != 0})
        if not levels:
            continue
        squares = [Fraction(v) ** 2 for v in levels]
        scale = reduce(math.lcm, (q.denominator for q in squares))
        integers = [int(q * scale) for q in squares]
        common = reduce(math.gcd, integers)
        integers = [i // common for i in integers]
        if max(integers) * samples >= 2**62:
            return values.astype(float) ** 2
        for level, weight in zip(levels, integers):
            weights[np.abs(values[:, c]) == level, c] = weight
    return weights


def _memory_sources(sections: dict, n: int, dt: float) -> str:
    """The keys behind memory_estimate's parts, with their values and the samples they make."""
    parts = []
    for name in ("training", "evaluation"):
        config = sections[name]
        if config is not None:
            parts.append(f"[{name}] gives {training_steps(config, n, dt, name=name)} samples (base_duration = "
                         f"{config['base_duration']:g} s, tail_duration = {config['tail_duration']:g} s)")
    sweep = sections["sweep"]
    responses = 2 * (len(sweep["densities"]) + (defaults.REFINE_EVALUATIONS if sweep["refine"] else 0))
    parts.append(f"[sweep] about {responses} responses of duration = {sweep['duration']:g} s")
    if "control" in sections:
        parts.append(f"[control] response_duration = {sections['control']['response_duration']:g} s")
    return ", ".join(parts)


def fold_count(training: dict, ident: dict, n: int, dt: float, source: str = "", dt_key: str = "[time] dt") -> int:
    """The folds of evaluation = "kfold": [identification] folds, or the fewest from
    defaults.MIN_FOLDS that pass the check below.

    Every fold's fit must see each coordinate excited: at least defaults.MIN_FOLD_EXCITATION of each
    input's energy (sum of q^2) outside every fold. A staggered multistep excites one mode at a
    time, so too few folds would leave a mode's whole multistep out of a fit, whose coefficients
    of that mode are then undetermined. Computed on TrainingExcitation (no signal is built).

    Parameters
    ----------
    training : dict
        The validated [training] section.
    ident : dict
        The validated [identification] section (its ``folds``, None to choose).
    n : int
        The number of generalized coordinates.
    dt : float
        The time step [s].
    source : str, optional
        The case file, for messages.
    dt_key : str, optional
        What names the step in messages.

    Returns
    -------
    int
        The number of folds.

    Raises
    ------
    CaseError
        If the given folds are more than half the training samples or leave a fold's fit too
        little of a coordinate's excitation, or, folds not given, no number up to MAX_FOLDS passes.
    """
    if training["pattern"] in SIMULTANEOUS_PATTERNS:
        excitation = SignalExcitation([_simultaneous_run(training, n, dt, source, "training")])
    else:
        excitation = TrainingExcitation(training, n, dt)
    samples = excitation.total
    k = ident["folds"]
    if k is None:
        for k in range(defaults.MIN_FOLDS, min(MAX_FOLDS, samples // 2) + 1):
            if excitation.judged(k, defaults.MIN_FOLD_EXCITATION).min() >= defaults.MIN_FOLD_EXCITATION:
                return k
        raise CaseError(f"{source}: [identification] evaluation = \"kfold\": no number of folds from "
                        f"{defaults.MIN_FOLDS} to {min(MAX_FOLDS, samples // 2)} leaves every fold's fit "
                        f"{defaults.MIN_FOLD_EXCITATION:.0%} of each coordinate's training excitation ({samples} "
                        f"samples, {_excited_share(training, n, dt)}); shorten [training] tail_duration, "
                        f"lengthen the multistep, or use evaluation = \"separate\"")
    if k > samples // 2:
        raise CaseError(f"{source}: [identification] folds = {k} is more than half the {samples} training samples "
                        f"at {dt_key} = {dt:g} s")
    outside = excitation.judged(k, defaults.MIN_FOLD_EXCITATION)
    fold, coordinate = np.unravel_index(np.argmin(outside), outside.shape)
    if outside[fold, coordinate] < defaults.MIN_FOLD_EXCITATION:
        raise CaseError(f"{source}: [identification] folds = {k}: fold {fold + 1} holds "
                        f"{1 - outside[fold, coordinate]:.0%} of coordinate {coordinate + 1}'s training excitation, "
                        f"so the fit without it sees less than {defaults.MIN_FOLD_EXCITATION:.0%} of it; raise folds "
                        f"(or leave it out: the fewest that pass are chosen), or use [training] arrangement = "
                        f"\"uncorrelated\" (every mode excited throughout)")
    return k


def _excited_share(training: dict, n: int, dt: float) -> str:
    """How much of the training the multisteps take (the rest is the tail's zeros), for a message."""
    tail = round(training["tail_duration"] / dt) * (n if training["arrangement"] == "per_mode" else 1)
    return f"{tail} of them the tail's zeros" if tail else "no tail"


def check_time_step(frequencies_hz, dt: float, source: str, key: str = "[time] dt") -> list[str]:
    """The step must resolve the fastest kept mode.

    An error below MIN_STEPS_PER_CYCLE steps a cycle, a warning below WARN_STEPS_PER_CYCLE.

    Parameters
    ----------
    frequencies_hz : array_like of float
        The natural frequencies of the kept modes [Hz].
    dt : float
        The time step [s].
    source : str
        The case file, for messages.
    key : str, optional
        What names the step in messages.

    Returns
    -------
    list of str
        The warnings (none or one).

    Raises
    ------
    CaseError
        Below defaults.MIN_STEPS_PER_CYCLE steps a cycle of the fastest mode.
    """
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


def check_sweep(sections: dict, source: str, kind, dt: float, dt_key: str = "[time] dt",
                duration: float | None = None, duration_key: str = "[sweep] duration",
                densities=None, densities_key: str = "[sweep] densities") -> list[str]:
    """The impulse responses of a sweep: long enough for the damping estimate, and computable.

    The matrix pencil needs defaults.MIN_SWEEP_SAMPLES_PER_MODE free-response samples a mode and,
    where the frequencies are known before step 0, defaults.MIN_SWEEP_CYCLES cycles of the slowest
    mode; shorter, it cannot separate the modes (two modes of a 10-sample response are one).
    Then `check_coupled_roots`. Run by `preflight` on [sweep] and by `aeroarma sweep` on its
    --duration and --densities.

    Parameters
    ----------
    sections : dict
        The validated sections of the case.
    source : str
        The case file, for messages.
    kind : StructuralModelKind
        The case's structural model.
    dt : float
        The time step [s].
    dt_key : str, optional
        What names the step in messages.
    duration : float, optional
        The response duration [s] that replaces [sweep] duration; None for the case's.
    duration_key : str, optional
        What names the duration in messages.
    densities : sequence of float, optional
        The densities [kg/m^3] that replace [sweep] densities; None for the case's.
    densities_key : str, optional
        What names the densities in messages.

    Returns
    -------
    list of str
        The warnings (those of `check_coupled_roots`).

    Raises
    ------
    CaseError
        If the response is too short for the damping estimate, or as `check_coupled_roots` raises.
    """
    duration = sections["sweep"]["duration"] if duration is None else duration
    densities = sections["sweep"]["densities"] if densities is None else densities
    free = kind.coordinate_count(sections) - kind.commanded_count(sections)
    samples = steps_of(duration, dt, duration_key, source, dt_key) - defaults.FREE_RESPONSE_START
    needed = defaults.MIN_SWEEP_SAMPLES_PER_MODE * free
    if samples < needed:
        raise CaseError(f"{source}: {duration_key} = {duration:g} s is {max(samples, 0)} free-response samples at "
                        f"{dt_key} = {dt:g} s; the damping estimate of {free} modes needs at least {needed} "
                        f"({defaults.MIN_SWEEP_SAMPLES_PER_MODE} a mode): a duration of "
                        f"{(needed + defaults.FREE_RESPONSE_START) * dt:.3g} s or more")
    frequencies = kind.natural_frequencies_hz(sections)
    # rigid-body modes (structure.rigid_modes) have no cycle of their own: their roots
    # under the aerodynamics are check_coupled_roots' concern; the slowest elastic mode sets this
    elastic = None if frequencies is None else np.asarray(frequencies)[~rigid_mask(frequencies)]
    if elastic is not None and len(elastic) and np.max(elastic) > 0:
        slowest = float(np.min(elastic))
        cycles = duration * slowest
        if cycles < defaults.MIN_SWEEP_CYCLES:
            raise CaseError(f"{source}: {duration_key} = {duration:g} s is {cycles:.2f} cycles of the slowest mode "
                            f"({slowest:.4g} Hz); the damping estimate needs at least {defaults.MIN_SWEEP_CYCLES:g}: "
                            f"a duration of {defaults.MIN_SWEEP_CYCLES / slowest:.3g} s or more")
    return check_coupled_roots(sections, source, kind, dt, dt_key, duration, duration_key, densities, densities_key)


def check_actuator(sections: dict, source: str, dt: float, dt_key: str = "[time] dt") -> None:
    """A flap's actuator follows a command held over each step: it needs
    structure.actuators.MIN_STEPS_PER_CYCLE steps a cycle (Actuators.check_resolved, again at step 0).

    A case without an [actuator] passes.

    Parameters
    ----------
    sections : dict
        The validated sections of the case.
    source : str
        The case file, for messages.
    dt : float
        The time step [s].
    dt_key : str, optional
        What names the step in messages.

    Raises
    ------
    CaseError
        If [actuator] frequency_hz gives fewer steps a cycle than that.
    """
    if "actuator" not in sections:
        return
    from .structure.actuators import MIN_STEPS_PER_CYCLE
    frequency = sections["actuator"]["frequency_hz"]
    steps = 1.0 / (frequency * dt)
    if steps < MIN_STEPS_PER_CYCLE:
        raise CaseError(f"{source}: [actuator] frequency_hz = {frequency:g} Hz gives {steps:.3g} steps a cycle at "
                        f"{dt_key} = {dt:g} s; the actuator follows a command held over each step and needs at least "
                        f"{MIN_STEPS_PER_CYCLE}: frequency_hz at most {1.0 / (MIN_STEPS_PER_CYCLE * dt):.4g} Hz, or "
                        f"{dt_key} at most {1.0 / (MIN_STEPS_PER_CYCLE * frequency):.3g} s")


def _sampled(densities) -> np.ndarray:
    """At most MAX_ROOT_DENSITIES of the densities, evenly by index, both ends kept."""
    densities = np.asarray(densities, float)
    if len(densities) <= MAX_ROOT_DENSITIES:
        return densities
    return densities[np.unique(np.linspace(0, len(densities) - 1, MAX_ROOT_DENSITIES).round().astype(int))]


def _coupled_roots(system, rho: float) -> np.ndarray | None:
    """The roots s [1/s] of M q'' + C q' + K q = rho P (E q + D qdot), or None where they are not
    finite numbers (a structure so light that the forces over its mass overflow)."""
    M, C, K, E, D, P = (np.asarray(x, float) for x in system)
    n = len(M)
    with np.errstate(all="ignore"), python_warnings.catch_warnings():
        python_warnings.simplefilter("ignore")
        try:  # the first-order form of aeroelastic.coupled.continuous_matrix (a layer above this one)
            lower = -np.linalg.solve(M, np.hstack([K - rho * P @ E, C - rho * P @ D]))
        except np.linalg.LinAlgError:
            return None
        A = np.block([[np.zeros((n, n)), np.eye(n)], [lower]])
        if not np.all(np.isfinite(A)):
            return None
        roots = np.linalg.eigvals(A)
    return roots if np.all(np.isfinite(roots)) else None


def _growth(system, rho: float) -> float:
    """The largest real part of the coupled roots at rho (inf where they are not finite)."""
    roots = _coupled_roots(system, rho)
    return math.inf if roots is None else float(roots.real.max())


def _flutter_below(system, rho: float) -> float | None:
    """The density of zero growth below rho, where the growth is positive, by bisection (to 1e-6
    relative: a message's figure); None if it is not negative near zero density either."""
    lo, hi = 1e-6 * rho, rho
    if not _growth(system, lo) < 0:
        return None
    while hi - lo > 1e-6 * hi:
        middle = 0.5 * (lo + hi)
        lo, hi = (middle, hi) if _growth(system, middle) < 0 else (lo, middle)
    return hi


def _root_text(root: complex) -> str:
    """A root in a reader's terms: its frequency and damping ratio, or its time constant."""
    magnitude = abs(root)
    if abs(root.imag) > 1e-9 * magnitude:
        return f"a root of {abs(root.imag) / (2 * math.pi):.4g} Hz and damping ratio {-root.real / magnitude:.3g}"
    return f"a non-oscillatory root of time constant {1 / magnitude:.3g} s"


def check_coupled_roots(sections: dict, source: str, kind, dt: float, dt_key: str, duration: float,
                        duration_key: str, densities, densities_key: str) -> list[str]:
    """With piston theory and a structure whose matrices are known before step 0 (the typical
    section: StructuralModelKind.closed_form_system), the roots of the coupled system at the
    sweep's densities, as the run will meet them.

    Each root must be resolved by the step: defaults.MIN_STEPS_PER_CYCLE steps a cycle of |s| (the
    aerodynamic forces reach the structure a step behind its motion, so a faster root is not
    followed and the co-simulation diverges: a typical section much lighter than the air it moves does
    that). And the fastest-growing root (past flutter) must grow less than MAX_GROWTH over the
    response, which otherwise overflows. Both are refused with the density, the root and what to
    change; the structural model may add what the density means for it (its `density_note`, and
    `flutter_note` for what sets where it flutters). At most MAX_ROOT_DENSITIES of the densities
    are checked, evenly by index.

    Parameters
    ----------
    sections : dict
        The validated sections of the case.
    source : str
        The case file, for messages.
    kind : StructuralModelKind
        The case's structural model.
    dt : float
        The time step [s].
    dt_key : str
        What names the step in messages.
    duration : float
        The response duration [s].
    duration_key : str
        What names the duration in messages.
    densities : sequence of float
        The sweep's densities [kg/m^3], increasing.
    densities_key : str
        What names the densities in messages.

    Returns
    -------
    list of str
        Warnings: a sweep past flutter from its first density, or short of it at its last, finds
        no crossing (a result, not an error: the run reports it too). Empty where the check does
        not apply (another aerodynamic unit, or no closed-form structure).

    Raises
    ------
    CaseError
        If at a density the roots are not finite, the fastest is not resolved by the step, or the
        fastest-growing one overflows over the duration.
    """
    from .aero.base import aero_unit
    system_of = getattr(kind, "closed_form_system", None)
    if system_of is None or not aero_unit(sections["aerodynamics"]["unit"]).closed_form:
        return []
    system = system_of(sections)
    note = getattr(kind, "density_note", lambda sections, rho: "")
    flutter_note = getattr(kind, "flutter_note", lambda sections, rho: "")
    sampled = _sampled(densities)
    growth = {}
    for rho in sampled:
        roots = _coupled_roots(system, float(rho))
        where = f"{source}: at {densities_key} {rho:g} kg/m^3"
        if roots is None:
            raise CaseError(f"{where} the structure with piston theory has roots beyond floating point: no step "
                            f"resolves them{note(sections, rho)}")
        fastest = roots[np.argmax(np.abs(roots))]
        per_cycle = 2 * math.pi / (abs(fastest) * dt)
        if per_cycle < defaults.MIN_STEPS_PER_CYCLE:
            raise CaseError(f"{where} the structure with piston theory has {_root_text(fastest)} (|s| = "
                            f"{abs(fastest):.3g} rad/s): {dt_key} = {dt:g} s gives {per_cycle:.3g} steps a cycle of "
                            f"it, and the co-simulation, whose forces lag the motion by a step, needs at least "
                            f"{defaults.MIN_STEPS_PER_CYCLE}: {dt_key} at most "
                            f"{2 * math.pi / (defaults.MIN_STEPS_PER_CYCLE * abs(fastest)):.3g} s, or lower densities"
                            f"{note(sections, rho)}")
        growing = roots[np.argmax(roots.real)]
        growth[rho] = growing
        if growing.real * duration > math.log(MAX_GROWTH):
            raise CaseError(f"{where} the structure with piston theory is past flutter: "
                            f"{_root_text(growing)} grows by 10^{growing.real * duration / math.log(10):.0f} over "
                            f"{duration_key} = {duration:g} s, and the response overflows floating point (a growth "
                            f"of {MAX_GROWTH:.0e} at most): {duration_key} at most "
                            f"{math.log(MAX_GROWTH) / growing.real:.3g} s, or lower densities")
    first, last = growth[sampled[0]], growth[sampled[-1]]
    if first.real > 0:
        onset = _flutter_below(system, float(sampled[0]))
        lower = "lower" if onset is None else f"below {onset:.4g} kg/m^3, where piston theory flutters,"
        return [f"at the lowest of {densities_key}, {sampled[0]:g} kg/m^3, the structure with piston theory is past "
                f"flutter already ({_root_text(first)} grows): the sweep finds no zero-damping crossing; start "
                f"the densities {lower} to find it{flutter_note(sections, sampled[0])}"]
    if last.real < 0:
        return [f"up to the last of {densities_key}, {sampled[-1]:g} kg/m^3, no root of the structure with piston "
                f"theory grows (the least damped is {_root_text(last)}): the sweep finds no flutter; raise the "
                f"densities to find it{flutter_note(sections, sampled[-1])}"]
    return []


def preflight(sections: dict, source: str, kind, dt: float | None = None) -> list[str]:
    """Every check of a flutter case that needs no expensive computation (at most a few small
    eigenvalue problems; no multistep is built, whatever the durations, and a simultaneous signal only
    after its length has passed the memory check); returns the warnings.

    The same function runs in `aeroarma check` (case.load_case) and before every run, so that
    check refuses what the run would refuse up front.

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
    warnings: list[str] = []
    sweep, ident = sections["sweep"], sections["identification"]
    if not any(sweep["impulse"]):
        raise CaseError(f"{source}: [sweep] impulse = {sweep['impulse']} is all zero: the responses would be zero "
                        "and have no damping to measure")
    frequencies = kind.natural_frequencies_hz(sections)
    if frequencies is not None:
        warnings += check_time_step(frequencies, dt, source, dt_key)
    check_actuator(sections, source, dt, dt_key)
    if ident["evaluation"] != "separate" and sections["evaluation"] is not None:
        warnings.append(f"[evaluation] is not used: [identification] evaluation = {ident['evaluation']!r} needs no "
                        "separate run (the [evaluation] section is the signal of evaluation = \"separate\")")
    for name in ("training", "evaluation"):
        if sections[name] is None:
            continue
        if sections[name]["base_duration"] < dt * (1 - 1e-9):
            raise CaseError(f"{source}: [{name}] base_duration = {sections[name]['base_duration']:g} s is shorter than "
                            f"the step {dt_key} = {dt:g} s: a multistep needs at least one step a unit")
    # least squares needs more training samples than unknowns
    unknowns = n * (max(ident["na"]) + max(ident["nb"]))
    check_designed(sections, n, dt, unknowns, source, dt_key)
    train = training_steps(sections["training"], n, dt, source, dt_key)
    if train < 2 * unknowns:
        raise CaseError(f"{source}: [training] gives {train} samples at {dt_key} = {dt:g} s, fewer than twice the "
                        f"{unknowns} unknowns of the largest ARX order (na = {max(ident['na'])}, nb = "
                        f"{max(ident['nb'])}, N = {n}): lengthen base_duration or tail_duration, or lower the orders")
    # the memory before anything that grows with the durations (the folds' excitation does not,
    # but a run too large to hold is refused for that first)
    parts = memory_estimate(sections, n, dt, source, dt_key)
    total = sum(parts.values())
    if total > defaults.MEMORY_LIMIT_GIB * GiB or not math.isfinite(total):
        detail = ", ".join(f"{name} {size / GiB:.3g} GiB" for name, size in parts.items())
        raise CaseError(f"{source}: the run would need about {total / GiB:.3g} GiB ({detail}) at {dt_key} = {dt:g} s, "
                        f"over the limit of {defaults.MEMORY_LIMIT_GIB:g} GiB: {_memory_sources(sections, n, dt)}; "
                        f"shorten them, or raise dt")
    warnings += check_sweep(sections, source, kind, dt, dt_key)
    warnings += unused_signal_keys(sections["training"], source)
    for name in ("training", "evaluation"):  # a simultaneous signal's band and harmonics, as it is built
        if sections[name] is not None and sections[name]["pattern"] in SIMULTANEOUS_PATTERNS:
            _simultaneous_run(sections[name], n, dt, source, name)
    if ident["evaluation"] == "kfold" and sections["training"]["pattern"] != DESIGNED:
        fold_count(sections["training"], ident, n, dt, source, dt_key)  # a designed run's are counted as it ends
    return warnings


def unused_signal_keys(training: dict, source: str) -> list[str]:
    """A warning for each [training] key given a value its pattern does not read.

    Parameters
    ----------
    training : dict
        The validated [training] section (defaults filled in: a key at its default is not reported).
    source : str
        The case file, for messages.

    Returns
    -------
    list of str
    """
    pattern = training["pattern"]
    kind = "multistep" if pattern in MULTISTEP_PATTERNS else pattern
    optional = {key: default for key, (_, default, _) in TRAINING_KEYS.items() if default is not REQUIRED}
    return [f"{source}: [training] {key} = {training[key]!r} is not used by pattern = {pattern!r}"
            for key, default in optional.items()
            if key != "pattern" and key not in SIGNAL_KEYS[kind] and training.get(key, default) != default]


def check_designed(sections: dict, n: int, dt: float, unknowns: int, source: str, dt_key: str) -> None:
    """pattern = "designed" is for [training] only, needs max_duration, and its first evaluation
    (at twice the largest order's unknowns) must fit in it; a multisine needs band_hz.

    Parameters
    ----------
    sections : dict
        The validated sections.
    n : int
        The number of generalized coordinates.
    dt : float
        The time step [s].
    unknowns : int
        The largest ARX order's unknowns per output.
    source, dt_key : str
        For messages.

    Raises
    ------
    CaseError
        Naming the key and the numbers.
    """
    evaluation = sections["evaluation"]
    if evaluation is not None and evaluation["pattern"] == DESIGNED:
        raise CaseError(f"{source}: [evaluation] pattern = \"designed\": the designed signal is chosen from the training "
                        "run's own fits; give the held-out run a fixed pattern")
    training = sections["training"]
    if training["pattern"] == "multisine" and training["band_hz"] is None:
        raise CaseError(f"{source}: [training] pattern = \"multisine\" needs band_hz, the band's upper edge [Hz]")
    if training["pattern"] != DESIGNED:
        return
    if training["max_duration"] is None:
        raise CaseError(f"{source}: [training] pattern = \"designed\" needs max_duration [s], the longest the run "
                        "may grow if its interval never meets interval_bound")
    longest = steps_of(training["max_duration"], dt, "[training] max_duration", source, dt_key)
    if longest < 2 * unknowns:
        raise CaseError(f"{source}: [training] max_duration = {training['max_duration']:g} s holds {longest} samples "
                        f"at {dt_key} = {dt:g} s, fewer than twice the {unknowns} unknowns of the largest ARX order: "
                        f"the interval could never be evaluated; lengthen max_duration")
    folds = sections["identification"]["folds"]
    if folds is not None and folds > unknowns:  # the first evaluation has 2 x unknowns samples
        raise CaseError(f"{source}: [identification] folds = {folds} is more than half the {2 * unknowns} samples at "
                        f"which the designed run is first evaluated (twice the largest order's {unknowns} unknowns): "
                        f"lower folds or leave it out")
