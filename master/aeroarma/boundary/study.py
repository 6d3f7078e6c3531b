"""The flutter boundary over Mach as one study: the Mach points run as executor tasks, a finished
point's identification kept in its folder (point.json beside its fmus/) so that a rerun into the same
folder evaluates its surrogate again instead of identifying it again, and boundary.json's content
(the points, the experiment beside them, the notes) as each point arrives.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Callable

from ..aero.arma import read_arma
from ..atomic import write_json
from ..case import Case
from ..errors import FmuError
from ..executors import SerialExecutor
from .procedure import BoundaryTask, boundary_point, point_fingerprint, point_folder

__all__ = ["boundary_study", "boundary_result"]

log = logging.getLogger(__name__)


def _finished(folder: Path, fingerprint: str) -> dict | None:
    """A Mach point identified by an earlier run of the same case (point.json and fmus/arma.fmu), or None."""
    path = folder / "point.json"
    try:
        saved = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if saved.get("fingerprint") != fingerprint or not (folder / "fmus" / "arma.fmu").is_file():
        return None
    try:  # a damaged kept arma.fmu is identified again rather than loaded (a bus error, or a wrong model)
        read_arma(folder / "fmus" / "arma.fmu")
    except FmuError as error:
        log.warning("%s: the kept identification is not used: %s", path, error)
        return None
    return saved.get("point")


def boundary_result(case: Case, points: dict, notes: dict) -> dict:
    """boundary.json's content (docs/results.md) of the points so far.

    Parameters
    ----------
    case : Case
        The case (its [boundary] section: the reference and the experiment).
    points : dict
        Mach number -> the point (boundary.procedure.boundary_point's).
    notes : dict
        Why a Mach point has no result ("M2.2" -> the error).

    Returns
    -------
    dict
        The case, the points in Mach order, the experiment and the comparison with it, the notes.
    """
    boundary = case["boundary"]
    experiment = None
    if boundary["experiment_mach"] is not None:
        experiment = {"mach": boundary["experiment_mach"], "source": boundary["experiment_source"],
                      "flutter_speed_index": boundary["experiment_flutter_speed_index"],
                      "frequency_ratio": boundary["experiment_frequency_ratio"]}
    return {"case": case.name, "aerodynamics": case["aerodynamics"]["unit"],
            "reference": {k: boundary[k] for k in ("semichord", "torsion_frequency_hz", "mass", "volume",
                                                   "measured_frequencies_hz")},
            "points": [points[m] for m in sorted(points)], "experiment": experiment,
            "comparison": _comparison([points[m] for m in sorted(points)], experiment), "notes": notes}


def _comparison(points: list, experiment: dict | None) -> list:
    """Per point at a Mach number of the experiment: V_f and w_f / w_alpha beside the experiment's,
    and the relative differences (ours / theirs - 1)."""
    if experiment is None:
        return []
    rows = []
    for point in points:
        if point["mach"] not in experiment["mach"]:
            continue
        i = experiment["mach"].index(point["mach"])
        row = {"mach": point["mach"]}
        for key in ("flutter_speed_index", "frequency_ratio"):
            theirs = None if experiment[key] is None else experiment[key][i]
            ours = point[key]
            row[key] = ours
            row[f"experiment_{key}"] = theirs
            row[f"{key}_difference"] = None if ours is None or theirs is None else ours / theirs - 1
        rows.append(row)
    return rows


def _save(folder: Path, case: Case, mach: float, point: dict) -> None:
    folder.mkdir(exist_ok=True)
    write_json(folder / "point.json", {"fingerprint": point_fingerprint(case, mach), "point": point})


def boundary_study(case: Case, out_dir: Path, machs, executor=None, tm: bool | None = None,
                   on_result: Callable[[dict], None] | None = None) -> dict:
    """The boundary's points at `machs`, the identifications of an earlier run into out_dir kept.

    Parameters
    ----------
    case : Case
        A validated case with a [boundary] section.
    out_dir : str or Path
        The run's folder: each Mach point's files and point.json in out_dir/points/mach_<M>/.
    machs : sequence of float
        The Mach numbers (of [boundary] mach).
    executor : Executor, optional
        Where the points run (serial in this process by default).
    tm : bool, optional
        The time-marched check at each Mach number; None: the aerodynamic unit's default.
    on_result : callable, optional
        Called with boundary.json's content so far (`boundary_result`) whenever a point is added, so
        that what is finished can be written as it arrives.

    Returns
    -------
    dict
        boundary.json's content, with ``timing_s``.
    """
    start = time.perf_counter()
    out_dir = Path(out_dir)
    root = out_dir / "points"
    root.mkdir(parents=True, exist_ok=True)
    report = on_result or (lambda result: None)
    points, notes, todo = {}, {}, []
    for mach in machs:
        folder = point_folder(root, mach)
        kept = _finished(folder, point_fingerprint(case, mach))
        if kept is None:
            todo.append(mach)
            continue
        # the identification is kept; the surrogate's evaluation (seconds, no CFD) follows the case as it is
        log.info("boundary M %g: the identification kept from %s", mach, folder / "point.json")
        points[mach] = boundary_point(case, mach, folder, kept["identification"], tm, kept.get("tm"))
        _save(folder, case, mach, points[mach])
    if points:
        report(boundary_result(case, points, notes))
    for mach, point in (executor or SerialExecutor()).map(BoundaryTask(case, root, tm), todo):
        if "error" in point:
            notes[f"M{mach:g}"] = point["error"]
            log.warning("boundary M %g: %s", mach, point["error"])
            continue
        # the point's own folder holds its FMUs where the worker saw OUT; a worker elsewhere kept them
        _save(point_folder(root, mach), case, mach, point)
        points[mach] = point
        report(boundary_result(case, points, notes))  # what is finished is on disk as it arrives
    result = boundary_result(case, points, notes)
    result["timing_s"] = {"total": time.perf_counter() - start}
    return result
