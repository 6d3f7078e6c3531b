"""The uncertainty of a flutter point from the ARX parameters' covariance (issue 32,
docs/flutter_uncertainty.md): the delta method on the zero-damping condition of G_sa, checked by
Monte Carlo over the parameters' distribution.

A flutter point p_f (a density, or a velocity at a fixed density) solves g(p, theta) = 0 with
g = max |z| - 1 over the roots z of G_sa(p, theta). With the critical root z (simple, of largest
modulus; its right and left eigenvectors v, w), first-order perturbation of the eigenvalue gives
dz = w^H dG v / (w^H v) for any change dG of the matrix, so

    dg = Re(conj(z) dz) / |z|,     d p_f / d theta_i = -(dg / d theta_i) / (dg / dp)

with dG / d theta_i by central differences on the matrix (exact up to rounding where G_sa is affine
in theta, as it is for the ARMA surrogate: theta enters C_a, D_a and the ARX recursion's rows of
G_a linearly) and dG / dp likewise. var(p_f) = J Cov J^T; the 95% interval p_f -+ 1.96 sd. The
frequency f = arg z / (2 pi dt(p)) of the critical root at the point has
df/dtheta = Im(dz_total / z) / (2 pi dt) - f dt'(p)/dt(p) J, dz_total = dz/dtheta + dz/dp J.

The Monte Carlo check draws theta ~ N(theta_hat, Cov) (seeded), solves g(p, theta_s) = 0 for each by
Brent in a bracket about p_f that widens until it holds the crossing (the same root the delta method
linearizes), and reports the 2.5 and 97.5 percentiles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.linalg import eig
from scipy.optimize import brentq

from ..identification.covariance import ArxCovariance
from ..identification.damping import counted_poles
from . import coupled

__all__ = ["Z95", "MONTE_CARLO_SAMPLES", "MONTE_CARLO_SEED", "critical_root", "PointUncertainty",
           "point_uncertainty", "arma_density_matrix", "interval_entries", "in_sample_nrmse", "training_covariance",
           "identified_covariance",
           "held_out_part", "COVERS", "uncertainty_summary", "flutter_uncertainty",
           "scaled_matrices", "boundary_uncertainty"]

#: The standard normal's 97.5% quantile: the 95% interval's half-width in standard deviations.
Z95 = 1.959963984540054
#: Monte Carlo samples of the parameter distribution, and the generator's seed.
MONTE_CARLO_SAMPLES, MONTE_CARLO_SEED = 400, 32
#: Relative step of the central differences on theta (G_sa is affine in it: any step is exact) and on p.
THETA_STEP, PARAMETER_STEP = 1e-3, 1e-6


def critical_root(G: np.ndarray, dt: float = 1.0, neutral_rate: float = 0.0) -> tuple[complex, np.ndarray, np.ndarray]:
    """The root of largest modulus (Im >= 0 of a conjugate pair) with its right and left eigenvectors.

    Parameters
    ----------
    G : numpy.ndarray
        The system matrix.
    dt : float, optional
        Its step [s], for `neutral_rate`.
    neutral_rate : float, optional
        Roots with |ln z| / dt below it (a free body's neutral motions) are not candidates.

    Returns
    -------
    z : complex
    v, w : numpy.ndarray
        G v = z v, w^H G = z w^H.
    """
    values, left, right = eig(G, left=True, right=True)
    modulus = np.where(counted_poles(values, dt, neutral_rate), np.abs(values), 0.0)
    candidates = np.nonzero(modulus >= modulus.max() * (1 - 1e-9))[0]
    i = candidates[np.argmax(values[candidates].imag)]
    return complex(values[i]), right[:, i], left[:, i]


def _sensitivity(z, v, w, dG) -> complex:
    """dz of a simple eigenvalue z for the change dG of its matrix."""
    return complex(np.conj(w) @ dG @ v / (np.conj(w) @ v))


def _growth_rate(z, dz) -> float:
    """d|z| of dz."""
    return float((np.conj(z) * dz).real / abs(z))


@dataclass
class PointUncertainty:
    """A flutter point's uncertainty from the parameters' covariance.

    Parameters
    ----------
    value, frequency_hz : float
        The point (density [kg/m^3] or velocity [m/s]) as the search gave it, and its frequency [Hz].
    root, root_frequency_hz : float
        The point refined by a Newton step on the growth (a search's tolerance, 1e-10 kg/m^3 or 1e-9
        of the velocities, can exceed a small standard deviation), and its frequency: the intervals'
        centre.
    sd, frequency_sd : float
        Their standard deviations by the delta method.
    gradient, frequency_gradient : numpy.ndarray
        d value / d theta and d frequency / d theta.
    samples, frequency_samples : numpy.ndarray
        The Monte Carlo values (NaN where no crossing was found), empty without a check.
    failures : int
        Monte Carlo samples without a crossing in the widest bracket.
    """

    value: float
    frequency_hz: float
    root: float
    root_frequency_hz: float
    sd: float
    frequency_sd: float
    gradient: np.ndarray
    frequency_gradient: np.ndarray
    samples: np.ndarray
    frequency_samples: np.ndarray
    failures: int

    def delta(self, frequency: bool = False) -> list[float]:
        """The 95% interval by the delta method, [lo, hi].

        Parameters
        ----------
        frequency : bool, optional
            The frequency's (the point's by default).

        Returns
        -------
        list of float
        """
        centre, sd = (self.root_frequency_hz, self.frequency_sd) if frequency else (self.root, self.sd)
        return [centre - Z95 * sd, centre + Z95 * sd]

    def monte_carlo(self, frequency: bool = False) -> list[float] | None:
        """The 2.5 and 97.5 percentiles of the Monte Carlo values, or None without them.

        Parameters
        ----------
        frequency : bool, optional
            The frequency's (the point's by default).

        Returns
        -------
        list of float or None
        """
        values = self.frequency_samples if frequency else self.samples
        values = values[np.isfinite(values)]
        return None if values.size == 0 else np.percentile(values, [2.5, 97.5]).tolist()


def point_uncertainty(matrix: Callable[[float, np.ndarray], np.ndarray], step: Callable[[float], float],
                      point: float, covariance: ArxCovariance, samples: int = MONTE_CARLO_SAMPLES,
                      seed: int = MONTE_CARLO_SEED, neutral_rate: float = 0.0) -> PointUncertainty:
    """The delta method (and a Monte Carlo check) on the zero-damping point of matrix(p, theta).

    Parameters
    ----------
    matrix : callable
        (p, theta) -> G_sa, p the density or the velocity searched.
    step : callable
        p -> the discrete step [s] at p (constant for a density search).
    point : float
        The flutter point p_f of the estimate (max |z| = 1 there).
    covariance : ArxCovariance
        The estimate theta_hat and its covariance.
    samples : int, optional
        Monte Carlo samples (0: none).
    seed : int, optional
        Their generator's seed.
    neutral_rate : float, optional
        Roots slower than it [1/s] are a free body's neutral motions (identification.damping.counted_poles).

    Returns
    -------
    PointUncertainty

    Raises
    ------
    ValueError
        If the growth does not change with p at the point (no crossing to linearize).
    """
    theta = covariance.theta
    G = matrix(point, theta)
    z, v, w = critical_root(G, step(point), neutral_rate)
    h = PARAMETER_STEP * abs(point)
    dz_p = _sensitivity(z, v, w, (matrix(point + h, theta) - matrix(point - h, theta)) / (2 * h))
    dg_p = _growth_rate(z, dz_p)
    if not dg_p > 0:
        raise ValueError(f"the growth of the critical root does not rise with the parameter at {point:g} "
                         f"(d|z|/dp = {dg_p:.3g}): no crossing to linearize")
    scale = np.abs(theta).max() if np.any(theta) else 1.0
    dz_theta = np.empty(len(theta), dtype=complex)
    for i in range(len(theta)):
        hi = THETA_STEP * max(abs(theta[i]), covariance.standard_errors[i], 1e-6 * scale)
        e = np.zeros(len(theta))
        e[i] = hi
        dz_theta[i] = _sensitivity(z, v, w, (matrix(point, theta + e) - matrix(point, theta - e)) / (2 * hi))
    dg_theta = (np.conj(z) * dz_theta).real / abs(z)
    J = -dg_theta / dg_p
    dt = step(point)
    frequency = math.atan2(z.imag, z.real) / (2 * math.pi * dt)
    ddt = (step(point + h) - step(point - h)) / (2 * h)
    dz_total = dz_theta + dz_p * J
    Jf = (dz_total / z).imag / (2 * math.pi * dt) - frequency * ddt / dt * J
    cov = covariance.covariance
    sd, frequency_sd = (math.sqrt(max(float(g @ cov @ g), 0.0)) for g in (J, Jf))
    root = point - (abs(z) - 1.0) / dg_p
    z_root = critical_root(matrix(root, theta), step(root), neutral_rate)[0]
    root_frequency = math.atan2(z_root.imag, z_root.real) / (2 * math.pi * step(root))
    values, frequencies, failures = _monte_carlo(matrix, step, root, sd, covariance, samples, seed, neutral_rate)
    return PointUncertainty(point, frequency, root, root_frequency, sd, frequency_sd, J, Jf, values, frequencies,
                            failures)


def _monte_carlo(matrix, step, point, sd, covariance, count, seed, neutral_rate=0.0):
    """The crossing of each sampled theta, searched in a bracket about the point that widens (x4, up to
    6 times) from max(6 sd, 1e-6 |point|) until the growth changes sign in it."""
    values, frequencies, failures = np.full(count, np.nan), np.full(count, np.nan), 0
    if count == 0:
        return values, frequencies, failures
    for s, theta in enumerate(covariance.samples(count, seed)):
        def growth(p, theta=theta):  # the eigenvalues alone: Brent calls it often, the vectors are not needed
            z = np.linalg.eigvals(matrix(p, theta))
            return float(np.max(np.abs(z[counted_poles(z, step(p), neutral_rate)]))) - 1.0
        width = max(6 * sd, 1e-6 * abs(point))
        for _ in range(7):
            lo, hi = max(point - width, 1e-12 * abs(point)), point + width
            g_lo, g_hi = growth(lo), growth(hi)
            if g_lo < 0 < g_hi:
                p = brentq(growth, lo, hi, xtol=max(1e-3 * sd, 1e-15 * abs(point)), rtol=4 * np.finfo(float).eps)
                z = critical_root(matrix(p, theta), step(p), neutral_rate)[0]
                values[s], frequencies[s] = p, math.atan2(z.imag, z.real) / (2 * math.pi * step(p))
                break
            width *= 4
        else:
            failures += 1
    return values, frequencies, failures


def arma_density_matrix(structure: coupled.DiscreteStructure, covariance: ArxCovariance):
    """(rho, theta) -> G_sa of the discrete structure and the ARX model of theta (flutter.py's G_sa).

    Parameters
    ----------
    structure : DiscreteStructure
        The discrete structure.
    covariance : ArxCovariance
        Gives the order and channels of theta.

    Returns
    -------
    callable
    """
    def matrix(rho, theta):
        aero = coupled.AeroStateSpace.from_arx(*covariance.model(theta).state_space())
        return coupled.coupled_matrix(structure, aero, rho)
    return matrix


def interval_entries(uncertainty: PointUncertainty, frequency: bool, held_out_ratio: float | None = None) -> dict:
    """flutter.json's interval entry (docs/results.md): the value, the delta and Monte Carlo intervals.

    Parameters
    ----------
    uncertainty : PointUncertainty
        The point's.
    frequency : bool
        The frequency's entry (else the point's).
    held_out_ratio : float, optional
        held-out NRMSE / in-sample NRMSE: with it, `held_out_scaled`, the delta interval widened by
        max(1, ratio).

    Returns
    -------
    dict
        value (the search's), root (refined: the centre), sd, delta, monte_carlo, samples, failures (and
        held_out_scaled).
    """
    value = uncertainty.frequency_hz if frequency else uncertainty.value
    sd = uncertainty.frequency_sd if frequency else uncertainty.sd
    entry = {"value": value, "root": uncertainty.root_frequency_hz if frequency else uncertainty.root, "sd": sd,
             "delta": uncertainty.delta(frequency),
             "monte_carlo": uncertainty.monte_carlo(frequency),
             "samples": int(np.isfinite(uncertainty.frequency_samples if frequency else uncertainty.samples).sum()),
             "failures": uncertainty.failures}
    if held_out_ratio is not None:
        widen = max(1.0, held_out_ratio)
        centre = entry["root"]
        entry["held_out_scaled"] = [centre - Z95 * sd * widen, centre + Z95 * sd * widen]
    return entry


def in_sample_nrmse(model, runs) -> float:
    """The free-run NRMSE of a model on its own training runs, each simulated from rest: the in-sample
    counterpart of the held-out NRMSE the order was chosen by.

    Parameters
    ----------
    model : ArxModel
        The model.
    runs : list of (u, y) pairs
        Its training runs.

    Returns
    -------
    float
        inf if the simulation diverged.
    """
    from ..identification.arx import nrmse
    with np.errstate(over="ignore", invalid="ignore"):
        predicted = np.vstack([model.simulate(u) for u, _ in runs])
    if not np.all(np.isfinite(predicted)):
        return float("inf")
    return nrmse(predicted, np.vstack([y for _, y in runs]))


def training_covariance(folder, model, na: int, nb: int, f0, training_density: float):
    """The chosen order's covariance from a run's training.csv, about the model the run uses.

    Parameters
    ----------
    folder : str or Path
        The run's (or Mach point's) folder, with training.csv.
    model : ArxModel
        The model used (arma.fmu's): the centre.
    na, nb : int
        Its order.
    f0 : array_like
        The steady force.
    training_density : float
        rho_hat [kg/m^3].

    Returns
    -------
    covariance : ArxCovariance
    runs : list of (q, fhat)
        The training runs read back.
    """
    from pathlib import Path
    from ..identification.covariance import arx_covariance, read_training, theta_of
    runs = read_training(Path(folder) / "training.csv", f0, training_density)
    return arx_covariance(runs, na, nb).with_centre(theta_of(model)), runs


def identified_covariance(ident: dict, folder):
    """The covariance of an identification's chosen order from its training.csv, and its held-out part.

    Parameters
    ----------
    ident : dict
        training.identify's report (its chosen order and evaluation NRMSE, f0, training_density, model).
    folder : str or Path
        The run's folder, with training.csv.

    Returns
    -------
    covariance : ArxCovariance
        Centred on ident["model"] (`training_covariance`).
    held_out : dict
        `held_out_part`'s.
    """
    chosen = ident["chosen"]
    covariance, runs = training_covariance(folder, ident["model"], chosen["na"], chosen["nb"], ident["f0"],
                                           ident["training_density"])
    return covariance, held_out_part(ident["model"], runs, chosen["evaluation_nrmse"])


def held_out_part(model, runs, held_out_nrmse: float) -> dict:
    """The held-out error beside the training's: what the interval's variance does not see.

    Parameters
    ----------
    model : ArxModel
        The model.
    runs : list of (u, y) pairs
        Its training runs.
    held_out_nrmse : float
        The held-out NRMSE the order was chosen by (identification.json's chosen evaluation_nrmse).

    Returns
    -------
    dict
        held_out_nrmse, in_sample_nrmse, held_out_ratio (held out / in sample; None if the in-sample
        NRMSE is 0 or not finite).
    """
    inside = in_sample_nrmse(model, runs)
    ratio = held_out_nrmse / inside if np.isfinite(inside) and inside > 0 and np.isfinite(held_out_nrmse) else None
    return {"held_out_nrmse": held_out_nrmse, "in_sample_nrmse": inside, "held_out_ratio": ratio}


#: What flutter.json's and boundary.json's intervals cover, in one sentence (docs/flutter_uncertainty.md).
COVERS = ("95% intervals of the ARX parameters' variance (Cov = Sigma (x) (Phi^T Phi)^-1, Sigma from the training "
          "residuals, dof-corrected) by the delta method on max|z(G_sa)| = 1, Monte Carlo beside it; not the model "
          "structure's bias (the time step, the orders) nor a non-white residual: held_out_ratio compares the "
          "held-out NRMSE with the in-sample one, held_out_scaled widens the delta interval by it")


def uncertainty_summary(covariance, held_out: dict, samples: int, seed: int) -> dict:
    """The `uncertainty` entry of flutter.json and of a boundary point (docs/results.md).

    Parameters
    ----------
    covariance : ArxCovariance
        The parameters' covariance.
    held_out : dict
        `held_out_part`'s.
    samples, seed : int
        The Monte Carlo's.

    Returns
    -------
    dict
    """
    return {"covers": COVERS, "source": "training.csv refitted at the chosen order, centred on arma.fmu's model",
            "parameters": covariance.summary(), **held_out, "monte_carlo_samples": samples, "monte_carlo_seed": seed}


def flutter_uncertainty(structure: coupled.DiscreteStructure, ident: dict, folder, density: float,
                        samples: int = MONTE_CARLO_SAMPLES, seed: int = MONTE_CARLO_SEED,
                        neutral_rate: float = 0.0) -> dict:
    """flutter.json's `flutter_density_interval`, `flutter_frequency_interval` and `uncertainty` of the
    ARMA G_sa's flutter density.

    Parameters
    ----------
    structure : DiscreteStructure
        The discrete structure of G_sa.
    ident : dict
        training.identify's report (its chosen order, f0, training_density, model).
    folder : str or Path
        The run's folder (training.csv).
    density : float
        The ARMA G_sa's flutter density [kg/m^3].
    samples, seed : int, optional
        The Monte Carlo's.
    neutral_rate : float, optional
        Roots slower than it [1/s] are a free body's neutral motions (identification.damping.counted_poles).

    Returns
    -------
    dict
        The three entries, by key.
    """
    covariance, held_out = identified_covariance(ident, folder)
    point = point_uncertainty(arma_density_matrix(structure, covariance), lambda p: structure.dt, density,
                              covariance, samples, seed, neutral_rate)
    return {"flutter_density_interval": interval_entries(point, False, held_out["held_out_ratio"]),
            "flutter_frequency_interval": interval_entries(point, True, held_out["held_out_ratio"]),
            "uncertainty": uncertainty_summary(covariance, held_out, samples, seed)}


def scaled_matrices(surrogate, covariance: ArxCovariance):
    """G_sa of the surrogate scaled in velocity (aeroelastic.velocity) with the ARX model of theta.

    The structure is discretized once per velocity (kept for the last few), the surrogate scaled by
    (U / U_identified)^2 as `VelocityScaledSurrogate.matrix_at` does.

    Parameters
    ----------
    surrogate : VelocityScaledSurrogate
        The structure and the identification's velocity and step (its own ARX model is not used).
    covariance : ArxCovariance
        Gives the order and channels of theta.

    Returns
    -------
    callable
        (density, velocity, theta) -> G_sa.
    """
    from .velocity import scaled_arx
    cache: dict = {}

    def structure_at(velocity):
        if velocity not in cache:
            if len(cache) > 8:
                cache.clear()
            cache[velocity] = coupled.discretize_structure(surrogate.M, surrogate.C, surrogate.K,
                                                           surrogate.step(velocity), surrogate.hold,
                                                           surrogate.force_input)
        return cache[velocity]

    def matrix(density, velocity, theta):
        arx = scaled_arx(covariance.model(theta), velocity / surrogate.velocity)
        return coupled.coupled_matrix(structure_at(velocity), coupled.AeroStateSpace.from_arx(*arx.state_space()),
                                      density)
    return matrix


def boundary_uncertainty(surrogate, covariance: ArxCovariance, held_out: dict, velocity: float,
                         flutter_density: float | None, search_density: float, flutter_velocity: float | None,
                         samples: int = MONTE_CARLO_SAMPLES, seed: int = MONTE_CARLO_SEED) -> dict:
    """A boundary point's intervals (docs/results.md): the flutter density at M a and its frequency, the
    flutter velocity at the search density and its frequency, and the `uncertainty` summary.

    Parameters
    ----------
    surrogate : VelocityScaledSurrogate
        The point's surrogate.
    covariance : ArxCovariance
        Its parameters' covariance (centred on the surrogate's model).
    held_out : dict
        `held_out_part`'s.
    velocity : float
        M a [m/s], the flutter density's velocity.
    flutter_density : float or None
        The flutter density at M a [kg/m^3] (None: no interval).
    search_density : float
        The flutter velocity's density [kg/m^3].
    flutter_velocity : float or None
        The flutter velocity [m/s] (None: no interval).
    samples, seed : int, optional
        The Monte Carlo's.

    Returns
    -------
    dict
        flutter_density_interval, flutter_density_frequency_interval, flutter_velocity_interval,
        flutter_frequency_interval (each None without its point), uncertainty.
    """
    matrix = scaled_matrices(surrogate, covariance)
    ratio = held_out["held_out_ratio"]
    entries = {"flutter_density_interval": None, "flutter_density_frequency_interval": None,
               "flutter_velocity_interval": None, "flutter_frequency_interval": None}
    if flutter_density is not None:
        point = point_uncertainty(lambda r, t: matrix(r, velocity, t), lambda r: surrogate.step(velocity),
                                  flutter_density, covariance, samples, seed, surrogate.neutral_rate)
        entries["flutter_density_interval"] = interval_entries(point, False, ratio)
        entries["flutter_density_frequency_interval"] = interval_entries(point, True, ratio)
    if flutter_velocity is not None:
        point = point_uncertainty(lambda u, t: matrix(search_density, u, t), surrogate.step, flutter_velocity,
                                  covariance, samples, seed, surrogate.neutral_rate)
        entries["flutter_velocity_interval"] = interval_entries(point, False, ratio)
        entries["flutter_frequency_interval"] = interval_entries(point, True, ratio)
    return {**entries, "uncertainty": uncertainty_summary(covariance, held_out, samples, seed)}
