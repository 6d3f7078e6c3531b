"""Identify once, sweep many (`aeroarma sweep`): the surrogate of a finished flutter run swept again
over other densities, another hold or another response length, with no CFD and no training.

What it needs of the run is in its folder: run.json (the case file and its hash), flutter.json (the
step and hold) and fmus/arma.fmu (the identified ARX model, f0 and rho_hat in its data file). The
structure is rebuilt from the case, which must be unchanged since the run.
"""

from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..aero.arma import read_arma
from ..case import MAX_DENSITY, load_case
from ..errors import CaseError, FmuError
from ..identification.arx import ArxModel
from ..runs import case_hash, folder_status
from ..structure.fmu import structure_fmu
from . import coupled
from .flutter import arma_intervals, response_sweep, surrogate_matrices
from .model import make_model

__all__ = ["parse_densities", "finished_run", "surrogate_of", "Resweep", "resweep"]

MAX_POINTS = 1000


def parse_densities(text: str) -> np.ndarray:
    """Densities from "LO:HI:N" (N evenly spaced, ends included) or "r1,r2,...", checked.

    Parameters
    ----------
    text : str
        The --densities value.

    Returns
    -------
    numpy.ndarray
        At least two, strictly increasing, each in (0, MAX_DENSITY] kg/m^3.

    Raises
    ------
    CaseError
        Naming the text and what is wrong with it.
    """
    try:
        if ":" in text:
            lo, hi, n = text.split(":")
            lo, hi, n = float(lo), float(hi), int(n)
        else:
            values = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise CaseError(f"--densities {text!r}: give LO:HI:N (for example 0.3:0.6:13) or a list r1,r2,...") from None
    if ":" in text:
        if not 2 <= n <= MAX_POINTS:
            raise CaseError(f"--densities {text}: N = {n} must be in [2, {MAX_POINTS}]")
        values = np.linspace(lo, hi, n)
    if not (np.all(np.isfinite(values)) and np.all(values > 0) and np.all(values <= MAX_DENSITY)):
        raise CaseError(f"--densities {text}: every density must be finite and in (0, {MAX_DENSITY:g}] kg/m^3")
    if len(values) < 2 or np.any(np.diff(values) <= 0):
        raise CaseError(f"--densities {text}: at least two, strictly increasing")
    return values


def finished_run(run_dir: Path):
    """The case and flutter.json of a finished `aeroarma flutter` run folder.

    Parameters
    ----------
    run_dir : str or Path
        The run folder.

    Returns
    -------
    case : Case
        The run's case, loaded again (a relative path tried from here and from the run's parent).
    result : dict
        flutter.json's content.

    Raises
    ------
    CaseError
        If the folder is not a finished flutter run's, its case file is missing or has changed since
        the run, or its fmus/arma.fmu is damaged (aero.arma.read_arma), naming the file and the defect.
    """
    run_dir = Path(run_dir)
    try:
        manifest = json.loads((run_dir / "run.json").read_text())
    except (OSError, ValueError) as error:
        raise CaseError(f"{run_dir}: not a finished `aeroarma flutter` run folder ({error})") from None
    if not isinstance(manifest, dict):
        raise CaseError(f"{run_dir}/run.json: not an aeroarma manifest (a JSON {type(manifest).__name__})")
    if manifest.get("command") != "flutter" or manifest.get("status") != "finished":
        state = folder_status(run_dir)  # a dead run's "running" told as killed
        last = state.last_finished
        hint = f" (its last finished run is in {last}: sweep that)" if last not in (None, run_dir) else ""
        raise CaseError(f"{run_dir}: its run.json says `aeroarma {manifest.get('command')}`, status "
                        f"{state.status}: a sweep needs a finished flutter run{hint}")
    try:
        result = json.loads((run_dir / "flutter.json").read_text())
    except (OSError, ValueError) as error:
        raise CaseError(f"{run_dir}: not a finished `aeroarma flutter` run folder ({error})") from None
    case_path = Path(manifest["case"])
    if not case_path.is_absolute():  # relative to where the run was started, which may not be here
        candidates = [Path.cwd() / case_path, run_dir.parent / case_path]
        case_path = next((c for c in candidates if c.exists()), case_path)
    if not case_path.exists() or case_hash(case_path) != manifest.get("case_sha256"):
        raise CaseError(f"{run_dir}: the run's case file {manifest['case']} is missing or has changed since the run "
                        "(its sha256 differs): the FMUs were built from the old one; rerun `aeroarma flutter`")
    # the one FMU a sweep loads from the run (structure.fmu is built again): a damaged one is refused
    # here, before the sweep's folder is opened, not met as a bus error when its library is loaded
    try:
        surrogate_of(run_dir / "fmus" / "arma.fmu")
    except FmuError as error:  # a damaged file in the folder the command line names: bad input, exit 2
        raise CaseError(str(error)) from None
    return load_case(case_path), result


def surrogate_of(arma_fmu: Path) -> tuple[ArxModel, np.ndarray, float, float]:
    """The ARX model, f0, rho_hat and dt of an arma.fmu built here (from its data file).

    Parameters
    ----------
    arma_fmu : str or Path
        The arma.fmu.

    Returns
    -------
    model : ArxModel
    f0 : numpy.ndarray
        The steady force at the training density.
    rho_hat : float
        The training density [kg/m^3].
    dt : float
        The step [s] it was identified at.

    Raises
    ------
    FmuError
        Naming the file and the record, if the FMU or its records do not check (aero.arma.read_arma).
    """
    return read_arma(arma_fmu)


@dataclass
class Resweep:
    """sweep.json's content (`result`) and the root locus of G_sa it shows.

    Parameters
    ----------
    result : dict
        sweep.json's content.
    locus_densities : numpy.ndarray
        The root locus's densities [kg/m^3].
    locus : numpy.ndarray
        The eigenvalues of G_sa at each.
    """

    result: dict
    locus_densities: np.ndarray
    locus: np.ndarray


def resweep(run_dir: Path, out_dir: Path, densities, hold: str | None = None, duration: float | None = None,
            refine: bool | None = None, on_row: Callable[[list], None] | None = None, executor=None) -> Resweep:
    """The surrogate of a finished run swept again (structure.fmu + the run's arma.fmu).

    Parameters
    ----------
    run_dir : str or Path
        The finished flutter run.
    out_dir : str or Path
        This sweep's folder (fmus/ is written there).
    densities : array_like
        The new densities [kg/m^3].
    hold : str, optional
        Overrides the run's hold.
    duration : float, optional
        Overrides the case's [sweep] duration [s].
    refine : bool, optional
        Overrides the case's [sweep] refine.
    on_row : callable, optional
        Called with each sweep row as it finishes.
    executor : Executor, optional
        Where the points run (serial by default).

    Returns
    -------
    Resweep

    Raises
    ------
    CaseError
        As `finished_run` raises, or if arma.fmu's step differs from flutter.json's.
    """
    start = time.perf_counter()
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    case, earlier = finished_run(run_dir)
    arx, f0, rho_hat, dt = surrogate_of(run_dir / "fmus" / "arma.fmu")
    if not math.isclose(dt, earlier["dt"], rel_tol=1e-12):
        raise CaseError(f"{run_dir}: arma.fmu was identified with dt = {dt:g} s but flutter.json says {earlier['dt']:g} s")
    model = make_model(case, dt=dt, hold=hold or earlier["hold"])
    model.fmus["structure"] = structure_fmu(model.M, model.C, model.K, model.dt, model.hold, model.coordinates,
                                            out_dir / "fmus", case.name, model.actuators)
    model.fmus["arma"] = Path(shutil.copy2(run_dir / "fmus" / "arma.fmu", out_dir / "fmus" / "arma.fmu"))
    sweep_config = case["sweep"]
    densities = np.asarray(densities, float)
    refine = sweep_config["refine"] if refine is None else refine
    notes: dict[str, str] = {}
    swept = response_sweep(model, model.fmus["arma"], "arma", densities, np.asarray(f0) / rho_hat, refine, notes,
                           "arma_response", on_row, duration, executor=executor)
    structure = coupled.discretize_structure(model.M, model.C, model.K, model.dt, model.hold, model.force_input)
    matrices = surrogate_matrices(model, structure, arx, densities, sweep_config["locus_points"], notes)
    # the run's identification and training.csv give the interval of this sweep's crossing (no unit run)
    ident = {**json.loads((run_dir / "identification.json").read_text()), "model": arx}
    intervals = arma_intervals(structure, ident, run_dir, matrices.flutter[0])
    result = {
        "case": case.name, "run": str(run_dir), "aerodynamics": "arma", "dt": model.dt, "hold": model.hold,
        "duration": sweep_config["duration"] if duration is None else duration, "refine": refine, "training_density": rho_hat,
        "flutter_density": {"arma": matrices.flutter[0], "arma_response": swept.crossing[0]},
        "flutter_frequency_hz": {"arma": matrices.flutter[1], "arma_response": swept.crossing[1]},
        "run_flutter_density": earlier["flutter_density"],
        "notes": notes, "densities": densities.tolist(),
        "damping": {"arma": swept.damping, "arma_matrix": matrices.damping},
        "frequency_hz": {"arma": swept.frequency, "arma_matrix": matrices.frequency},
        "fmus": {k: str(v.relative_to(out_dir)) for k, v in model.fmus.items()},
        "steps": {"arma": swept.steps}, "timing_s": {"sweep": time.perf_counter() - start},
        **intervals,
    }
    return Resweep(result, matrices.locus_densities, matrices.locus)
