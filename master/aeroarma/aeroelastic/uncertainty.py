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
from . import coupled

__all__ = ["Z95", "MONTE_CARLO_SAMPLES", "MONTE_CARLO_SEED", "critical_root", "PointUncertainty",
           "point_uncertainty", "arma_density_matrix", "interval_entries", "in_sample_nrmse", "training_covariance",
           "held_out_part", "COVERS", "uncertainty_summary", "flutter_uncertainty"]

#: The standard normal's 97.5% quantile: the 95% interval's half-width in standard deviations.
Z95 = 1.959963984540054
#: Monte Carlo samples of the parameter distribution, and the generator's seed.
MONTE_CARLO_SAMPLES, MONTE_CARLO_SEED = 400, 32
#: Relative step of the central differences on theta (G_sa is affine in it: any step is exact) and on p.
THETA_STEP, PARAMETER_STEP = 1e-3, 1e-6


def critical_root(G: np.ndarray) -> tuple[complex, np.ndarray, np.ndarray]:
    """The root of largest modulus (Im >= 0 of a conjugate pair) with its right and left eigenvectors.

    Parameters
    ----------
    G : numpy.ndarray
        The system matrix.

    Returns
    -------
    z : complex
    v, w : numpy.ndarray
        G v = z v, w^H G = z w^H.
    """
    values, left, right = eig(G, left=True, right=True)
    modulus = np.abs(values)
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
        The point (density [kg/m^3] or velocity [m/s]) and its frequency [Hz].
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
        centre, sd = (self.frequency_hz, self.frequency_sd) if frequency else (self.value, self.sd)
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
                      seed: int = MONTE_CARLO_SEED) -> PointUncertainty:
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
    z, v, w = critical_root(G)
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
    values, frequencies, failures = _monte_carlo(matrix, step, point, sd, covariance, samples, seed)
    return PointUncertainty(point, frequency, sd, frequency_sd, J, Jf, values, frequencies, failures)


def _monte_carlo(matrix, step, point, sd, covariance, count, seed):
    """The crossing of each sampled theta, searched in a bracket about the point that widens (x4, up to
    6 times) from max(6 sd, 1e-6 |point|) until the growth changes sign in it."""
    values, frequencies, failures = np.full(count, np.nan), np.full(count, np.nan), 0
    if count == 0:
        return values, frequencies, failures
    for s, theta in enumerate(covariance.samples(count, seed)):
        def growth(p, theta=theta):
            return float(np.max(np.abs(np.linalg.eigvals(matrix(p, theta))))) - 1.0
        width = max(6 * sd, 1e-6 * abs(point))
        for _ in range(7):
            lo, hi = max(point - width, 1e-12 * abs(point)), point + width
            g_lo, g_hi = growth(lo), growth(hi)
            if g_lo < 0 < g_hi:
                p = brentq(growth, lo, hi, xtol=1e-12 * abs(point), rtol=1e-14)
                z = critical_root(matrix(p, theta))[0]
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
        value, sd, delta, monte_carlo, samples, failures (and held_out_scaled).
    """
    value = uncertainty.frequency_hz if frequency else uncertainty.value
    sd = uncertainty.frequency_sd if frequency else uncertainty.sd
    entry = {"value": value, "sd": sd, "delta": uncertainty.delta(frequency),
             "monte_carlo": uncertainty.monte_carlo(frequency),
             "samples": int(np.isfinite(uncertainty.frequency_samples if frequency else uncertainty.samples).sum()),
             "failures": uncertainty.failures}
    if held_out_ratio is not None:
        widen = max(1.0, held_out_ratio)
        entry["held_out_scaled"] = [value - Z95 * sd * widen, value + Z95 * sd * widen]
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
                        samples: int = MONTE_CARLO_SAMPLES, seed: int = MONTE_CARLO_SEED) -> dict:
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

    Returns
    -------
    dict
        The three entries, by key.
    """
    chosen = ident["chosen"]
    covariance, runs = training_covariance(folder, ident["model"], chosen["na"], chosen["nb"], ident["f0"],
                                           ident["training_density"])
    held_out = held_out_part(ident["model"], runs, chosen["evaluation_nrmse"])
    point = point_uncertainty(arma_density_matrix(structure, covariance), lambda p: structure.dt, density,
                              covariance, samples, seed)
    return {"flutter_density_interval": interval_entries(point, False, held_out["held_out_ratio"]),
            "flutter_frequency_interval": interval_entries(point, True, held_out["held_out_ratio"]),
            "uncertainty": uncertainty_summary(covariance, held_out, samples, seed)}
