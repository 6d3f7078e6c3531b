"""Least-squares ARX identification (steps 3 and 4 of Gupta & Bach's procedure).

The model, with A_i (n_out x n_out) and B_i (n_out x n_in), na >= 0 and nb >= 1::

    y(k) = sum_{i=1..na} A_i y(k-i) + sum_{i=0..nb-1} B_i u(k-i)

Every run starts from rest (y = u = 0 before sample 0), so every sample is a regression row and
the fitted model, simulated from rest, reproduces a noise-free run exactly.
"""

import itertools
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import RankDeficientWarning

__all__ = ["ArxModel", "ArxFit", "OrderCandidate", "RankDeficientWarning", "fit_arx", "nrmse",
           "search_orders"]

#: Evaluation NRMSEs closer than this count as equal in `search_orders`; the smaller model wins.
NRMSE_TIE = 1e-9


def _as_signal(name, x):
    """A (n, channels) float array with finite entries; 1-D means one channel."""
    x = np.asarray(x, dtype=float)
    x = x[:, None] if x.ndim == 1 else x
    if x.ndim != 2 or x.shape[0] < 1 or x.shape[1] < 1:
        raise ValueError(f"{name} must have shape (n,) or (n, channels) with n >= 1, got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} contains NaN or inf")
    return x


def _order(name, value, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _delayed(x, lag):
    """x(k - lag) for every k, with zeros before the run starts."""
    lag = min(lag, len(x))
    return np.concatenate([np.zeros((lag, x.shape[1])), x[:len(x) - lag]])


@dataclass(frozen=True, eq=False, repr=False)
class ArxModel:
    """ARX coefficients: `A` has shape (na, n_out, n_out), `B` shape (nb, n_out, n_in)."""

    A: np.ndarray
    B: np.ndarray

    def __post_init__(self):
        A, B = np.array(self.A, dtype=float), np.array(self.B, dtype=float)
        if B.ndim != 3 or 0 in B.shape:
            raise ValueError(f"B must have shape (nb, n_out, n_in) with nb >= 1, got {B.shape}")
        A = A.reshape(0, B.shape[1], B.shape[1]) if A.size == 0 and A.ndim < 3 else A  # na = 0
        if A.ndim != 3 or A.shape[1:] != (B.shape[1],) * 2:
            raise ValueError(f"A must have shape (na, {B.shape[1]}, {B.shape[1]}) to match B, "
                             f"got {A.shape}")
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
            raise ValueError("A and B must be finite")
        A.flags.writeable = B.flags.writeable = False  # frozen means frozen
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", B)

    na = property(lambda self: self.A.shape[0], doc="Number of output lags.")
    nb = property(lambda self: self.B.shape[0], doc="Number of input terms, u(k) .. u(k-nb+1).")
    n_in = property(lambda self: self.B.shape[2], doc="Number of inputs.")
    n_out = property(lambda self: self.B.shape[1], doc="Number of outputs.")

    @property
    def n_states(self):
        """Size of the state space: n_out*na + n_in*(nb-1)."""
        return self.n_out * self.na + self.n_in * (self.nb - 1)

    def state_space(self):
        """``(G, H, C, D)`` of ``x(k+1) = G x + H u, y = C x + D u`` with the state
        ``x(k) = [y(k-1); ...; y(k-na); u(k-1); ...; u(k-nb+1)]`` of size `n_states`."""
        na, nb, n_in, n_out = self.na, self.nb, self.n_in, self.n_out
        ny = n_out * na  # the y history comes first, the u history after it
        C = np.hstack([*self.A, *self.B[1:]]) if self.n_states else np.zeros((n_out, 0))
        D = self.B[0].copy()
        G = np.zeros((self.n_states, self.n_states))
        H = np.zeros((self.n_states, n_in))
        if na >= 1:
            G[:n_out] = C
            H[:n_out] = D
            G[n_out:ny, :ny - n_out] = np.eye(ny - n_out)
        if nb >= 2:
            H[ny:ny + n_in] = np.eye(n_in)
            G[ny + n_in:, ny:-n_in] = np.eye(n_in * (nb - 2))
        return G, H, C, D

    @property
    def spectral_radius(self):
        """Largest eigenvalue modulus of G (0 for a model without states)."""
        G = self.state_space()[0]
        return float(np.max(np.abs(np.linalg.eigvals(G)))) if G.size else 0.0

    def simulate(self, u):
        """Free-run response from rest, shape (n, n_out), to `u` of shape (n, n_in)."""
        u = _as_signal("u", u)
        if u.shape[1] != self.n_in:
            raise ValueError(f"u has {u.shape[1]} channels, the model has n_in={self.n_in}")
        n, na = len(u), self.na
        forced = sum(_delayed(u, i) @ Bi.T for i, Bi in enumerate(self.B))
        if na == 0:
            return forced
        A_row = np.hstack(list(self.A))  # [A_1 ... A_na]
        y = np.zeros((na + n, self.n_out))  # na rows of rest before sample 0
        for k in range(n):
            y[na + k] = forced[k] + A_row @ y[k:na + k][::-1].ravel()
        return y[na:]

    def __repr__(self):
        return (f"ArxModel(na={self.na}, nb={self.nb}, n_in={self.n_in}, n_out={self.n_out}, "
                f"n_states={self.n_states}, spectral_radius={self.spectral_radius:.4g})")


@dataclass(frozen=True, eq=False, repr=False)
class ArxFit:
    """Result of `fit_arx`: the model and how well determined it was."""

    model: ArxModel
    residual_rms: np.ndarray  # one-step equation error per output
    condition_number: float   # of the column-normalized regressor matrix
    n_rows: int
    rank: int

    @property
    def n_params(self):
        """Unknowns per output: n_out*na + n_in*nb."""
        return self.model.n_out * self.model.na + self.model.n_in * self.model.nb

    def __repr__(self):
        return (f"ArxFit(na={self.model.na}, nb={self.model.nb}, n_rows={self.n_rows}, "
                f"rank={self.rank}/{self.n_params}, condition_number={self.condition_number:.3g}, "
                f"residual_rms={np.array2string(self.residual_rms, precision=3)})")


def _checked_runs(runs, name="runs"):
    """List of (u, y) 2-D arrays of equal length, with the same channel counts in every run."""
    if not isinstance(runs, (list, tuple)) or not runs or isinstance(runs[0], np.ndarray):
        raise ValueError(f"{name} must be a non-empty list of (u, y) pairs; "
                         "wrap one run as [(u, y)]")
    checked = []
    for j, run in enumerate(runs):
        if len(run) != 2:
            raise ValueError(f"{name}[{j}] must be a (u, y) pair, got {len(run)} items")
        u, y = _as_signal(f"{name}[{j}] u", run[0]), _as_signal(f"{name}[{j}] y", run[1])
        if len(u) != len(y):
            raise ValueError(f"{name}[{j}]: u has {len(u)} samples but y has {len(y)}")
        channels = (u.shape[1], y.shape[1])
        if checked and channels != (checked[0][0].shape[1], checked[0][1].shape[1]):
            raise ValueError(f"{name}[{j}] has {channels[0]} inputs and {channels[1]} outputs, "
                             f"unlike {name}[0]")
        checked.append((u, y))
    return checked


def fit_arx(runs, na, nb, rcond=None):
    """Least-squares ARX coefficients from one or more training runs.

    Parameters
    ----------
    runs : list of (u, y) pairs
        u of shape (n, n_in), y of shape (n, n_out) (1-D for one channel), each run from rest;
        all runs' samples are stacked into one least-squares problem.
    na, nb : int
        Output lags (>= 0) and input terms (>= 1).
    rcond : float, optional
        Relative singular-value cutoff for the rank, as in `numpy.linalg.lstsq`.

    Returns
    -------
    ArxFit
        Warns `RankDeficientWarning` (and returns the minimum-norm solution) when the data do not
        determine every coefficient.
    """
    na, nb = _order("na", na, 0), _order("nb", nb, 1)
    runs = _checked_runs(runs)
    n_in, n_out = runs[0][0].shape[1], runs[0][1].shape[1]
    n_params = n_out * na + n_in * nb
    n_rows = sum(len(y) for _, y in runs)
    if n_rows < n_params:
        raise ValueError(f"too few samples: {n_rows} rows for {n_params} unknowns per output "
                         f"(na={na}, nb={nb}, n_in={n_in}, n_out={n_out})")
    # Row k: [y(k-1) ... y(k-na)  u(k) ... u(k-nb+1)]
    Phi = np.vstack([np.hstack([_delayed(y, i) for i in range(1, na + 1)]
                               + [_delayed(u, i) for i in range(nb)]) for u, y in runs])
    Y = np.vstack([y for _, y in runs])
    # Normalize columns: forces and displacements differ by orders of magnitude in SI units.
    scale = np.linalg.norm(Phi, axis=0)
    scale[scale == 0] = 1.0
    theta, _, rank, sv = np.linalg.lstsq(Phi / scale, Y, rcond=rcond)
    coeffs = (theta / scale[:, None]).T  # [A_1 ... A_na  B_0 ... B_{nb-1}], (n_out, n_params)
    if rank < n_params:
        warnings.warn(f"ARX regressor is rank deficient: rank {rank} < {n_params} unknowns "
                      f"(na={na}, nb={nb}); coefficients are the minimum-norm solution",
                      RankDeficientWarning, stacklevel=2)
    A = coeffs[:, :n_out * na].reshape(n_out, na, n_out).transpose(1, 0, 2)
    B = coeffs[:, n_out * na:].reshape(n_out, nb, n_in).transpose(1, 0, 2)
    residual = Y - Phi @ coeffs.T
    condition = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    residual_rms = np.sqrt(np.mean(residual**2, axis=0))
    return ArxFit(ArxModel(A, B), residual_rms, condition, n_rows, int(rank))


def nrmse(predicted, reference):
    """Normalized RMS error ``||predicted - reference||_F / ||reference||_F``, channels pooled.

    The reference is not mean-removed: identified responses are deviations from a steady state
    (fhat = (fa - f0) / rho_hat), so zero is the natural baseline. 0 is exact, 1 is as bad as
    predicting zero; the value does not depend on units.
    """
    predicted, reference = np.asarray(predicted, dtype=float), np.asarray(reference, dtype=float)
    if predicted.shape != reference.shape:
        raise ValueError(f"predicted has shape {predicted.shape}, reference {reference.shape}")
    for name, x in (("predicted", predicted), ("reference", reference)):
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{name} contains NaN or inf")
    scale = np.linalg.norm(reference)
    if scale == 0:
        raise ValueError("reference is identically zero; its NRMSE is undefined")
    return float(np.linalg.norm(predicted - reference) / scale)


@dataclass(frozen=True, eq=False)
class OrderCandidate:
    """One (na, nb) tried by `search_orders`."""

    na: int
    nb: int
    fit: ArxFit
    evaluation_nrmse: float
    stable: bool  # spectral radius of G < 1

    def __repr__(self):
        return (f"OrderCandidate(na={self.na}, nb={self.nb}, n_states={self.fit.model.n_states}, "
                f"evaluation_nrmse={self.evaluation_nrmse:.3e}, stable={self.stable})")


def _evaluate(model, runs):
    with np.errstate(over="ignore", invalid="ignore"):  # an unstable fit may overflow
        predicted = np.vstack([model.simulate(u) for u, _ in runs])
    reference = np.vstack([y for _, y in runs])
    return nrmse(predicted, reference) if np.all(np.isfinite(predicted)) else float("inf")


def _ranked(candidates):
    """Stable first, then by NRMSE; within NRMSE_TIE of the best left, the fewest states wins."""
    remaining = sorted(candidates, key=lambda c: (not c.stable, c.evaluation_nrmse))
    ranked = []
    while remaining:
        head = remaining[0]
        ties = [c for c in remaining if c.stable == head.stable
                and c.evaluation_nrmse <= head.evaluation_nrmse + NRMSE_TIE]
        best = min(ties, key=lambda c: (c.fit.model.n_states, c.evaluation_nrmse))
        ranked.append(best)
        remaining.remove(best)
    return ranked


def search_orders(training_runs, evaluation_runs, na_values, nb_values):
    """Fit every (na, nb) on the training runs; rank by free-run NRMSE on the evaluation runs.

    Returns the `OrderCandidate` list best first: stable fits by NRMSE (within `NRMSE_TIE`, fewer
    states first), then unstable ones. Orders above the true one are often rank deficient, so
    that warning is silenced here; see ``candidate.fit.rank``.
    """
    training_runs = _checked_runs(training_runs, "training_runs")
    evaluation_runs = _checked_runs(evaluation_runs, "evaluation_runs")
    channels = [(u.shape[1], y.shape[1]) for u, y in (training_runs[0], evaluation_runs[0])]
    if channels[0] != channels[1]:
        raise ValueError(f"evaluation_runs have (n_in, n_out) = {channels[1]}, not {channels[0]}")
    na_values, nb_values = list(na_values), list(nb_values)
    if not na_values or not nb_values:
        raise ValueError(f"na_values and nb_values must be non-empty, got {na_values}, {nb_values}")
    candidates = []
    for na, nb in itertools.product(na_values, nb_values):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RankDeficientWarning)
            fit = fit_arx(training_runs, na, nb)
        candidates.append(OrderCandidate(na, nb, fit, _evaluate(fit.model, evaluation_runs),
                                         fit.model.spectral_radius < 1.0))
    return _ranked(candidates)
