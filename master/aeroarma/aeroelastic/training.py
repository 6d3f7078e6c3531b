"""Steps 1a to 4 of the procedure: the clamped run (f0), training and evaluation runs of the
aerodynamic unit, the least-squares ARX fits over (na, nb), and arma.fmu from the best order.

Each stage writes what it has as soon as it has it (training.csv, identification.json), and long
driven runs checkpoint (a unit that asks for it), so a failure later loses no finished work.
"""

from __future__ import annotations

import csv
import logging
from pathlib import Path

import numpy as np

from .. import defaults
from ..aero.arma import arma_fmu
from ..fmi.cosim import Checkpoint, CoSimUnit, run_driven
from ..identification.arx import search_orders
from ..identification.signals import bdf2_velocity, per_mode_signals, training_signals
from ..progress import progress_bar
from .model import Model
from ..atomic import atomic_open, write_json

__all__ = ["identify", "drive_runs"]

log = logging.getLogger(__name__)


def _signals(config: dict, n: int, dt: float) -> list[np.ndarray]:
    """The configured multistep runs, with durations in seconds, so that a change of dt keeps the
    experiment (the same input in time) and only refines its sampling."""
    base_steps, tail_steps = round(config["base_duration"] / dt), round(config["tail_duration"] / dt)
    if base_steps < 1:
        raise ValueError(f"base_duration = {config['base_duration']:g} s is shorter than the step dt = {dt:g} s")
    if config["arrangement"] == "per_mode":
        return per_mode_signals(n, config["pattern"], base_steps, config["amplitude"], tail_steps)
    return [training_signals(n, config["pattern"], base_steps, config["amplitude"], config["arrangement"],
                             tail_steps=tail_steps, seed=config["seed"])]


def drive_runs(model: Model, aero: CoSimUnit, config: dict, rho: float, label: str,
               checkpoints: Path | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """Run the aerodynamic unit on the configured multistep signals.

    Parameters
    ----------
    model : the case's model; aero : its aerodynamic unit, instantiated.
    config : a [training] or [evaluation] section; rho : the density of the runs; label : names
        the progress bars and checkpoint files.
    checkpoints : a folder; with one, and a unit that asks for it (AeroUnit.checkpoint_every), each
        run saves the unit's state every so many steps and resumes from the last one it finds (a
        killed run restarts where it was).

    Returns
    -------
    list of (q, fa)
        The prescribed displacements and the unit's forces of each run, (steps, N) each.
    """
    runs = []
    every = model.unit.checkpoint_every(model.case)
    for r, q in enumerate(_signals(config, model.n, model.dt)):
        aero.reset()
        aero.initialize(rho=rho)
        checkpoint = None
        if checkpoints is not None and every:
            checkpoint = Checkpoint(checkpoints / f"{label}_{r}.npz", every)
        runs.append((q, run_driven(aero, q, bdf2_velocity(q, model.dt), model.dt,
                                   progress=progress_bar(f"{label} {r + 1}", aero), checkpoint=checkpoint)))
    return runs


def identify(model: Model, out_dir: Path) -> dict:
    """Steps 1a to 4: f0, training, fits, evaluation; writes arma.fmu and identification.json.

    Parameters
    ----------
    model : the case's model (aeroelastic.model.build_model), its aerodynamic unit's FMU built.
    out_dir : the run's folder: training.csv, identification.json, fmus/arma.fmu, checkpoints/.

    Returns
    -------
    dict
        identification.json's content, plus "model" (the chosen ArxModel) and "evaluation" (the
        held-out response and the model's prediction of it).

    Raises
    ------
    RuntimeError
        If no order reproduces the held-out response within [identification] max_nrmse.
    """
    flow, ident = model.case["flow"], model.case["identification"]
    rho_hat = flow["training_density"]
    checkpoints = out_dir / "checkpoints"
    with CoSimUnit(model.fmus[model.aero_unit], "training") as aero:
        aero.initialize(rho=rho_hat)
        clamped = run_driven(aero, np.zeros((defaults.CLAMPED_STEPS, model.n)), np.zeros((defaults.CLAMPED_STEPS, model.n)), model.dt,
                             progress=progress_bar("step 1a", aero))
        f0 = clamped[-1]
        flatness = float(np.abs(clamped - f0).max() / max(np.abs(f0).max(), 1e-300)) if np.any(f0) else 0.0
        log.info("step 1a: clamped run of %d steps, f0 = %s, variation %.2e", defaults.CLAMPED_STEPS, f0, flatness)
        training = drive_runs(model, aero, model.case["training"], rho_hat, "training", checkpoints)
        evaluation = drive_runs(model, aero, model.case["evaluation"], rho_hat, "evaluation", checkpoints)
    training_scaled = [(q, (fa - f0) / rho_hat) for q, fa in training]
    held_out = [(q, (fa - f0) / rho_hat) for q, fa in evaluation]
    _write_runs(out_dir / "training.csv", training, model.dt)
    log.info("step 2: training %s (%d steps), evaluation %s (%d steps)", model.case["training"]["pattern"],
             sum(len(q) for q, _ in training), model.case["evaluation"]["pattern"], sum(len(q) for q, _ in evaluation))

    candidates = search_orders(training_scaled, held_out, ident["na"], ident["nb"])
    best = candidates[0]
    report = dict(
        training_density=rho_hat, f0=f0.tolist(), clamped_variation=flatness, dt=model.dt,
        aero_steps=defaults.CLAMPED_STEPS + sum(len(q) for q, _ in training + evaluation),
        chosen=dict(na=best.na, nb=best.nb, evaluation_nrmse=best.evaluation_nrmse,
                    condition_number=best.fit.condition_number, rank=best.fit.rank,
                    residual_rms=best.fit.residual_rms.tolist()),
        candidates=[dict(na=c.na, nb=c.nb, evaluation_nrmse=c.evaluation_nrmse, stable=c.stable,
                         condition_number=c.fit.condition_number, rank=c.fit.rank) for c in candidates])
    write_json(out_dir / "identification.json", report)
    log.info("steps 3-4: best order na=%d nb=%d, held-out NRMSE %.3e (%d candidates)", best.na, best.nb,
             best.evaluation_nrmse, len(candidates))
    if not best.stable or best.evaluation_nrmse > ident["max_nrmse"]:
        raise RuntimeError(f"no ARX order reproduces the held-out response: best na={best.na}, nb={best.nb} has "
                           f"NRMSE {best.evaluation_nrmse:.3g} > max_nrmse {ident['max_nrmse']:g} "
                           f"(see {out_dir / 'identification.json'})")
    model.fmus["arma"] = arma_fmu(best.fit.model, f0, rho_hat, model.dt, model.coordinates,
                                        out_dir / "fmus", model.case.name)
    report["model"] = best.fit.model
    report["evaluation"] = (held_out[0][1], best.fit.model.simulate(held_out[0][0]))
    return report


def _write_runs(path: Path, runs, dt: float) -> None:
    with atomic_open(path, newline="") as f:
        writer = csv.writer(f)
        n = runs[0][0].shape[1]
        writer.writerow(["run", "t_s"] + [f"q{i + 1}" for i in range(n)] + [f"fa{i + 1}" for i in range(n)])
        for r, (q, fa) in enumerate(runs):
            for k in range(len(q)):
                writer.writerow([r, f"{k * dt:.9g}"] + [f"{v:.12g}" for v in q[k]] + [f"{v:.12g}" for v in fa[k]])
