"""The ARX parameters' covariance (issue 32, docs/flutter_uncertainty.md).

The least-squares fit of `arx.fit_arx` solves, for every output j at once, Y = Phi Theta + E with
one regressor matrix Phi (n_rows x p, p = n_out na + n_in nb unknowns per output) shared by the
outputs. With the equation errors white and of covariance Sigma between the outputs, the estimate's
covariance is

    Cov(vec Theta) = Sigma (x) (Phi^T Phi)^-1,    Sigma = E^T E / (n_rows - rank)

(the Kronecker product: Cov(theta_j,i, theta_k,l) = Sigma_jk [(Phi^T Phi)^-1]_il), Sigma from the
fit's residuals with the degrees of freedom corrected. The parameter vector is the coefficients
output by output, each output's row [A_1[j] .. A_na[j], B_0[j] .. B_{nb-1}[j]] (the row of C, D in
`ArxModel.state_space`), so that ``theta.reshape(n_out, p)`` is that matrix.

What it covers: the variance of the estimate from the residuals of the training run, as if they were
white noise. What it does not: a model structure that cannot represent the unit (its bias), a
residual that is not white (the held-out error tells: `ArxCovariance.residual_nrmse` beside the
held-out NRMSE).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .arx import ArxModel, _checked_runs, _delayed, _order

__all__ = ["ArxCovariance", "regression", "arx_covariance", "theta_of", "model_of", "read_training"]


def regression(runs, na: int, nb: int, rows=None) -> tuple[np.ndarray, np.ndarray]:
    """The regressor matrix Phi and the outputs Y of `arx.fit_arx`, row k [y(k-1) .. y(k-na) u(k) .. u(k-nb+1)].

    Parameters
    ----------
    runs : list of (u, y) pairs
        As for `fit_arx`.
    na, nb : int
        The order.
    rows : list of boolean arrays, optional
        The regression rows used, per run (default all).

    Returns
    -------
    Phi : numpy.ndarray, shape (n_rows, n_out na + n_in nb)
    Y : numpy.ndarray, shape (n_rows, n_out)
    """
    na, nb = _order("na", na, 0), _order("nb", nb, 1)
    runs = _checked_runs(runs)
    if rows is None:
        rows = [np.ones(len(y), dtype=bool) for _, y in runs]
    rows = [np.asarray(r, dtype=bool) for r in rows]
    Phi = np.vstack([np.hstack([_delayed(y, i) for i in range(1, na + 1)]
                               + [_delayed(u, i) for i in range(nb)])[r] for (u, y), r in zip(runs, rows)])
    Y = np.vstack([y[r] for (_, y), r in zip(runs, rows)])
    return Phi, Y


def theta_of(model: ArxModel) -> np.ndarray:
    """The parameter vector of a model: its coefficients output by output.

    Parameters
    ----------
    model : ArxModel
        The model.

    Returns
    -------
    numpy.ndarray, shape (n_out (n_out na + n_in nb),)
        ``np.hstack([*A, *B]).ravel()``.
    """
    return np.hstack([*model.A, *model.B]).ravel()


def model_of(theta, na: int, nb: int, n_in: int, n_out: int) -> ArxModel:
    """The ARX model of a parameter vector (the inverse of `theta_of`).

    Parameters
    ----------
    theta : array_like, shape (n_out (n_out na + n_in nb),)
        The coefficients output by output.
    na, nb, n_in, n_out : int
        The order and the channels.

    Returns
    -------
    ArxModel
    """
    coeffs = np.asarray(theta, dtype=float).reshape(n_out, n_out * na + n_in * nb)
    A = coeffs[:, :n_out * na].reshape(n_out, na, n_out).transpose(1, 0, 2)
    B = coeffs[:, n_out * na:].reshape(n_out, nb, n_in).transpose(1, 0, 2)
    return ArxModel(A, B)


@dataclass(frozen=True, eq=False, repr=False)
class ArxCovariance:
    """An ARX estimate and its parameter covariance.

    Parameters
    ----------
    na, nb, n_in, n_out : int
        The order and the channels.
    theta : numpy.ndarray
        The estimate (`theta_of`), the centre of the distribution.
    covariance : numpy.ndarray, shape (len(theta), len(theta))
        Sigma (x) (Phi^T Phi)^-1 (the pseudo-inverse where Phi is rank deficient: directions the data
        do not determine get no variance, see `rank`).
    residual_covariance : numpy.ndarray, shape (n_out, n_out)
        Sigma, of the one-step equation errors, dof-corrected.
    n_rows : int
        The regression rows.
    rank : int
        The numerical rank of Phi (n_params when determined).
    residual_nrmse : float
        ||E||_F / ||Y||_F, the one-step equation error of the fit relative to its outputs.
    """

    na: int
    nb: int
    n_in: int
    n_out: int
    theta: np.ndarray
    covariance: np.ndarray
    residual_covariance: np.ndarray
    n_rows: int
    rank: int
    residual_nrmse: float

    @property
    def n_params(self) -> int:
        """Unknowns per output, n_out na + n_in nb."""
        return self.n_out * self.na + self.n_in * self.nb

    @property
    def dof(self) -> int:
        """The residuals' degrees of freedom, n_rows - rank."""
        return self.n_rows - self.rank

    @property
    def standard_errors(self) -> np.ndarray:
        """The square roots of the covariance's diagonal, one per parameter."""
        return np.sqrt(np.clip(np.diag(self.covariance), 0.0, None))

    def model(self, theta=None) -> ArxModel:
        """The ARX model of a parameter vector.

        Parameters
        ----------
        theta : array_like, optional
            The parameters (the estimate by default).

        Returns
        -------
        ArxModel
        """
        return model_of(self.theta if theta is None else theta, self.na, self.nb, self.n_in, self.n_out)

    def principal_axes(self) -> tuple[np.ndarray, np.ndarray]:
        """The covariance's eigenvalues (>= 0, decreasing) and unit eigenvectors (columns).

        Returns
        -------
        variances : numpy.ndarray
        axes : numpy.ndarray, shape (len(theta), len(theta))
        """
        values, vectors = np.linalg.eigh(self.covariance)
        order = np.argsort(values)[::-1]
        return np.clip(values[order], 0.0, None), vectors[:, order]

    def samples(self, count: int, seed: int = 0) -> np.ndarray:
        """Parameter vectors drawn from N(theta, covariance), reproducibly.

        Parameters
        ----------
        count : int
            How many.
        seed : int, optional
            numpy's default_rng seed.

        Returns
        -------
        numpy.ndarray, shape (count, len(theta))
        """
        variances, axes = self.principal_axes()
        z = np.random.default_rng(seed).standard_normal((count, len(variances)))
        return self.theta + (z * np.sqrt(variances)) @ axes.T

    def with_centre(self, theta) -> "ArxCovariance":
        """The same covariance about another estimate (the model actually used, from arma.fmu).

        Parameters
        ----------
        theta : array_like
            The centre.

        Returns
        -------
        ArxCovariance
        """
        theta = np.asarray(theta, dtype=float)
        if theta.shape != self.theta.shape:
            raise ValueError(f"theta has shape {theta.shape}, the covariance's parameters {self.theta.shape}")
        return ArxCovariance(self.na, self.nb, self.n_in, self.n_out, theta, self.covariance,
                             self.residual_covariance, self.n_rows, self.rank, self.residual_nrmse)

    def summary(self) -> dict:
        """The scalars docs/flutter_uncertainty.md reports: rows, unknowns, rank, dof, the residuals'
        RMS per output and their NRMSE, the largest relative standard error.

        Returns
        -------
        dict
        """
        se, theta = self.standard_errors, np.abs(self.theta)
        relative = se[theta > 0] / theta[theta > 0]
        return {"n_rows": self.n_rows, "n_params": self.n_params, "n_outputs": self.n_out, "rank": self.rank,
                "dof": self.dof, "residual_rms": np.sqrt(np.diag(self.residual_covariance)).tolist(),
                "residual_nrmse": self.residual_nrmse,
                "largest_relative_standard_error": float(relative.max()) if relative.size else 0.0}

    def __repr__(self) -> str:
        return (f"ArxCovariance(na={self.na}, nb={self.nb}, n_rows={self.n_rows}, rank={self.rank}/{self.n_params}, "
                f"residual_nrmse={self.residual_nrmse:.3g})")


def arx_covariance(runs, na: int, nb: int, rows=None, rcond=None) -> ArxCovariance:
    """The least-squares ARX estimate of `arx.fit_arx` (the same solution, bit for bit) and its covariance.

    Parameters
    ----------
    runs : list of (u, y) pairs
        As for `fit_arx`.
    na, nb : int
        The order.
    rows : list of boolean arrays, optional
        As for `fit_arx`.
    rcond : float, optional
        As for `fit_arx`: the rank's relative singular-value cutoff.

    Returns
    -------
    ArxCovariance

    Raises
    ------
    ValueError
        If there are no more rows than the rank (no degree of freedom for the residuals' variance).
    """
    Phi, Y = regression(runs, na, nb, rows)
    n_rows, p = Phi.shape
    n_out = Y.shape[1]
    n_in = (p - n_out * na) // nb
    scale = np.linalg.norm(Phi, axis=0)
    scale[scale == 0] = 1.0
    solution, _, rank, _ = np.linalg.lstsq(Phi / scale, Y, rcond=rcond)  # as fit_arx does
    coeffs = (solution / scale[:, None]).T
    if n_rows <= rank:
        raise ValueError(f"{n_rows} rows for {rank} determined unknowns per output: no degree of freedom left "
                         "for the residuals' variance")
    residual = Y - Phi @ coeffs.T
    sigma = residual.T @ residual / (n_rows - rank)
    # (Phi^T Phi)^-1 from the SVD of the column-scaled Phi, its rank's singular values only
    U, s, Vt = np.linalg.svd(Phi / scale, full_matrices=False)
    kept = s > (rcond if rcond is not None else max(Phi.shape) * np.finfo(float).eps) * s[0]
    V = Vt[kept].T / s[kept]
    P = (V @ V.T) / np.outer(scale, scale)
    covariance = np.kron(sigma, P)
    covariance = (covariance + covariance.T) / 2
    norm = np.linalg.norm(Y)
    return ArxCovariance(int(na), int(nb), int(n_in), int(n_out), coeffs.ravel(), covariance, sigma, int(n_rows),
                         int(rank), float(np.linalg.norm(residual) / norm) if norm > 0 else 0.0)


def read_training(path: Path, f0, training_density: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """The training runs of a run's training.csv as the identification fits them: (q, (fa - f0) / rho_hat).

    Parameters
    ----------
    path : str or Path
        training.csv (`run, t_s, q1..qN, fa1..faN`, 12 significant digits).
    f0 : array_like
        The steady force (identification.json's f0).
    training_density : float
        rho_hat [kg/m^3].

    Returns
    -------
    list of (q, fhat)
        One pair per run, in the file's order.
    """
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        table = np.array([[float(v) for v in row] for row in reader])
    n = sum(1 for name in header if name.startswith("q"))
    f0 = np.asarray(f0, dtype=float)
    runs = []
    for r in np.unique(table[:, 0]).astype(int):
        block = table[table[:, 0] == r]
        runs.append((block[:, 2:2 + n], (block[:, 2 + n:2 + 2 * n] - f0) / training_density))
    return runs
