"""The designed training run ([training] pattern = "designed", docs/training_signals.md): the
aerodynamic unit driven block by block, each block chosen by D-optimality on the regression so far
(identification.design), until the ARMA flutter density's 95% interval (the delta method of
aeroelastic.uncertainty on the parameters' covariance) is within [training] interval_bound of the
density, or [training] max_duration is reached.

After each block, once the run has twice the unknowns of the largest order: the orders are judged by
k-fold as the identification judges them, the best is fitted, G_sa's flutter density is searched
over the [sweep] densities and its interval computed (no Monte Carlo). Every block is checkpointed
(kept complete until the run ends), so a killed run resumes at the block it was in; the choices are
deterministic, so a rerun chooses the same blocks.
"""

from __future__ import annotations

import hashlib
import logging
import math
import warnings
from pathlib import Path

import numpy as np

from .. import defaults
from ..enums import MULTISTEP_PATTERNS
from ..fmi.cosim import Checkpoint, CoSimUnit, run_driven
from ..identification.arx import (RankDeficientWarning, contiguous_folds, cross_validated_orders, excitation_outside,
                                  fewest_folds, fit_arx)
from ..identification.covariance import arx_covariance, theta_of
from ..identification.design import candidate_blocks, choose_block
from ..identification.signals import bdf2_velocity
from ..progress import progress_bar
from . import coupled
from .uncertainty import Z95, arma_density_matrix, point_uncertainty

__all__ = ["designed_run", "design_folds", "interval_of"]

log = logging.getLogger(__name__)

DESIGN_PREFIX = "training_designed_"  # the blocks' checkpoint files: PREFIX<block>_<hash of the run so far>.npz


def design_folds(q: np.ndarray, ident: dict) -> int | None:
    """The k-fold count of a run's inputs: [identification] folds, or the fewest from defaults.MIN_FOLDS,
    that leave every fold's fit defaults.MIN_FOLD_EXCITATION of each input's excitation (the rule of
    preflight.fold_count, on the signal itself; the given folds are held to it too, as the run grows:
    a count that fails it now may pass after more blocks).

    Parameters
    ----------
    q : ndarray, shape (n, N)
        The run's inputs.
    ident : dict
        The [identification] section.

    Returns
    -------
    int or None
        None if no number of folds passes.
    """
    if ident["folds"] is not None:
        k = ident["folds"]
        if k > len(q) // 2:
            return None
        left = excitation_outside([q], contiguous_folds([len(q)], k)).min()
        return k if left >= defaults.MIN_FOLD_EXCITATION else None
    return fewest_folds([q], defaults.MIN_FOLD_EXCITATION, k_min=defaults.MIN_FOLDS)


def interval_of(structure: coupled.DiscreteStructure, runs: list, ident: dict, densities) -> dict:
    """The best order of the runs (k-fold), its G_sa's flutter density and the relative 95% half-width.

    Parameters
    ----------
    structure : DiscreteStructure
        The case's discrete structure (its step is G_sa's).
    runs : list of (q, fhat)
        The training so far, forces scaled ((fa - f0) / rho_hat).
    ident : dict
        The [identification] section.
    densities : sequence of float
        The [sweep] densities: the flutter search's range.

    Returns
    -------
    dict
        na, nb, held-out NRMSE, flutter_density, half_width (relative), or a "note" saying why there is none
        (no ValueError or LinAlgError of the search or the interval escapes).
    """
    k = design_folds(runs[0][0], ident)
    if k is None:
        return {"note": "no number of folds leaves every fold's fit enough of each mode's excitation yet"}
    try:
        best = cross_validated_orders(runs, contiguous_folds([len(runs[0][0])], k), ident["na"], ident["nb"])[0]
    except ValueError as reason:  # too few rows for a fold's fit at the largest order
        return {"note": str(reason), "folds": k}
    row = {"na": best.na, "nb": best.nb, "held_out_nrmse": best.evaluation_nrmse, "folds": k}
    if not best.stable or not math.isfinite(best.evaluation_nrmse):
        return {**row, "note": "the best order's model is not stable"}
    grid = np.linspace(densities[0], densities[-1], defaults.MATRIX_GRID_POINTS)
    try:
        covariance = arx_covariance(runs, best.na, best.nb).with_centre(theta_of(best.fit.model))
        matrix = arma_density_matrix(structure, covariance)  # G_sa(rho, theta): the search's and the interval's
        density = coupled.discrete_flutter(lambda r: matrix(r, covariance.theta), grid, structure.dt, "arma").density
        point = point_uncertainty(matrix, lambda p: structure.dt, density, covariance, samples=0)
    except (ValueError, np.linalg.LinAlgError) as reason:
        return {**row, "note": str(reason)}
    return {**row, "flutter_density": density, "half_width": Z95 * point.sd / density}


def designed_run(model, aero: CoSimUnit, config: dict, rho: float, f0: np.ndarray,
                 checkpoints: Path | None = None) -> tuple[np.ndarray, np.ndarray, list[dict]]:
    """Drive the initialized unit through the designed signal.

    Parameters
    ----------
    model : Model
        The case's model.
    aero : CoSimUnit
        The aerodynamic unit, initialized at rho and not stepped.
    config : dict
        The [training] section (block_pattern, base_duration, amplitude, candidates, seed,
        interval_bound, max_duration: the last block is cut to end at it).
    rho : float
        rho_hat [kg/m^3].
    f0 : ndarray
        The steady force the forces are scaled about.
    checkpoints : Path, optional
        The blocks' checkpoint folder.

    Returns
    -------
    q : ndarray, shape (n, N)
        The inputs driven.
    fa : ndarray, shape (n, N)
        The unit's forces.
    design : list of dict
        Per block: its end step, the chosen candidate and its log det, and (once evaluated) the
        order, flutter density and relative half-width.

    Raises
    ------
    FmuError
        If the unit fails a step (the blocks before it stay checkpointed).
    """
    case, n, dt = model.case, model.n, model.dt
    ident, densities = case["identification"], case["sweep"]["densities"]
    durations = MULTISTEP_PATTERNS[config["block_pattern"]]
    base = max(1, round(config["base_duration"] / dt))
    amplitudes = np.broadcast_to(np.asarray(config["amplitude"], float), (n,))
    max_steps = round(config["max_duration"] / dt)
    na_max, nb_max = max(ident["na"]), max(ident["nb"])
    unknowns = n * (na_max + nb_max)
    rng = np.random.default_rng(config["seed"])
    every = model.unit.checkpoint_every(case)
    structure = coupled.discretize_structure(model.M, model.C, model.K, dt, model.hold, model.force_input)
    q, fa, y = np.zeros((0, n)), np.zeros((0, n)), np.zeros((0, n))  # y: the forces scaled, (fa - f0) / rho
    design = []
    while len(q) < max_steps:  # the last block is cut to what max_duration leaves
        fit = None
        if len(q) >= 2 * unknowns:  # determined with a margin: an interim model to predict the block's forces
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RankDeficientWarning)
                fit = fit_arx([(q, y)], na_max, nb_max).model
        blocks = [b[:max_steps - len(q)] for b in candidate_blocks(n, durations, base, amplitudes,
                                                                     config["candidates"], rng)]
        chosen, score = choose_block(q, y, blocks, fit, na_max, nb_max)
        block = blocks[chosen]
        qdot = bdf2_velocity(np.vstack([q, block]), dt)[len(q):]
        checkpoint = None
        if checkpoints is not None and every:  # named by the run so far: a block resumes only after the same history
            history = hashlib.sha256(np.ascontiguousarray(q).tobytes()).hexdigest()[:16]
            checkpoint = Checkpoint(Path(checkpoints) / f"{DESIGN_PREFIX}{len(design)}_{history}.npz", every,
                                    keep_complete=True)
        forces = run_driven(aero, block, qdot, dt, start_time=len(q) * dt,
                            progress=progress_bar(f"training block {len(design) + 1}", aero), checkpoint=checkpoint)
        q, fa = np.vstack([q, block]), np.vstack([fa, forces])
        y = (fa - f0) / rho
        row = {"steps": len(q), "candidate": "zeros" if chosen == len(blocks) - 1 else int(chosen),
               "log_det": score if math.isfinite(score) else None}
        if len(q) >= 2 * unknowns:
            row.update(interval_of(structure, [(q, y)], ident, densities))
        design.append(row)
        log.info("designed training: block %d, %d steps, %s", len(design), len(q),
                 row.get("note") or (f"flutter density {row['flutter_density']:.6g}, 95% half-width "
                                     f"{row['half_width']:.3%}" if "half_width" in row else "not yet evaluated"))
        if (row.get("half_width") is not None and row["half_width"] <= config["interval_bound"]
                and row["held_out_nrmse"] <= ident["max_nrmse"]):  # a model the identification will take
            break
    else:
        log.warning("designed training: [training] max_duration = %g s reached before the flutter density's "
                    "interval met interval_bound = %g", config["max_duration"], config["interval_bound"])
    if checkpoints is not None:  # the run is whole: its blocks' checkpoints (and any of another history) are spent
        for path in Path(checkpoints).glob(f"{DESIGN_PREFIX}*.npz"):
            path.unlink(missing_ok=True)
    return q, fa, design
