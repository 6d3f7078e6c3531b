"""Progress bars on stderr, at most every REFRESH seconds and at the end: of the long runs (every
run through cfd.fmu: steps done, the unit's inner iterations per step, the time left) and of a
sweep's points on an executor (done, running, left)."""

from __future__ import annotations

import sys
import time

__all__ = ["REFRESH", "WIDTH", "ProgressBar", "progress_bar", "PointsBar"]

REFRESH = 2.0  # s
WIDTH = 24


class ProgressBar:
    """Callable as progress(done, total) at each step of a run.

    The inner iterations are the unit's CoSimUnit.work, which run_driven and run_coupled tally
    before they call the bar.

    Parameters
    ----------
    label : str
        What runs, the bar's first words.
    unit : CoSimUnit, optional
        The CFD unit whose ``work["inner_iterations"]`` the bar reports per step; None for none.
    stream : file object, optional
        Where the bar is written (stderr by default).
    """

    def __init__(self, label: str, unit=None, stream=None):
        self.label, self.unit, self.stream = label, unit, stream or sys.stderr
        self.start = self.shown = time.perf_counter()
        self.inner = 0
        self.inner_before = unit.work["inner_iterations"] if unit is not None else 0
        self.first: int | None = None  # the steps done before this bar's first call (a resumed run)

    def __repr__(self):
        return f"ProgressBar({self.label!r})"

    def __call__(self, done: int, total: int) -> None:
        if self.first is None:
            self.first = done - 1
        if self.unit is not None:
            self.inner = self.unit.work["inner_iterations"] - self.inner_before
        now = time.perf_counter()
        if now - self.shown < REFRESH and done < total:
            return
        self.shown = now
        elapsed = now - self.start
        run = done - self.first  # steps this bar has seen
        left = elapsed / run * (total - done)
        filled = int(WIDTH * done / total) if total else WIDTH
        inner = f", {self.inner / run:.1f} inner iterations/step" if self.unit is not None else ""
        self.stream.write(f"\r{self.label}: [{'#' * filled}{'.' * (WIDTH - filled)}] {done}/{total} steps{inner}, "
                          f"{elapsed:.0f} s, {left:.0f} s left" + ("\n" if done >= total else ""))
        self.stream.flush()


def progress_bar(label: str, unit) -> ProgressBar | None:
    """A bar for a run of `unit` if it is a CFD unit (it reports inner iterations), else None.

    Parameters
    ----------
    label : str
        What runs, the bar's first words.
    unit : CoSimUnit
        The aerodynamic unit of the run.

    Returns
    -------
    ProgressBar or None
    """
    return ProgressBar(label, unit) if "inner_iterations" in unit.variables else None


class PointsBar:
    """Callable as bar(done, running) as the points of a sweep finish on an executor's workers.

    Parameters
    ----------
    label : str
        The sweep, the bar's first words.
    total : int
        The number of points.
    stream : file object, optional
        Where the bar is written (stderr by default).
    """

    def __init__(self, label: str, total: int, stream=None):
        self.label, self.total, self.stream = label, total, stream or sys.stderr
        self.start = time.perf_counter()

    def __repr__(self):
        return f"PointsBar({self.label!r}, {self.total} points)"

    def __call__(self, done: int, running: int) -> None:
        elapsed = time.perf_counter() - self.start
        filled = int(WIDTH * done / self.total) if self.total else WIDTH
        left = self.total - done - running
        self.stream.write(f"\r{self.label} points: [{'#' * filled}{'.' * (WIDTH - filled)}] {done} done, {running} "
                          f"running, {left} left, {elapsed:.0f} s" + ("\n" if done >= self.total else ""))
        self.stream.flush()
