"""Least-squares ARX identification (steps 3 and 4 of Gupta & Bach's procedure).

The model, with A_i (n_out x n_out) and B_i (n_out x n_in), na >= 0 and nb >= 1::

    y(k) = sum_{i=1..na} A_i y(k-i) + sum_{i=0..nb-1} B_i u(k-i)

Every run starts from rest (y = u = 0 before sample 0), so every sample is a regression row and
the fitted model, simulated from rest, reproduces a noise-free run exactly.

An order is judged by the free-run error on data the fit did not see: a separate run
(`search_orders`), or segments of the training runs themselves (`cross_validated_orders`), each
left out of the fit in turn and predicted from the run's measured history before it.
"""

import itertools
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import RankDeficientWarning

__all__ = ["ArxModel", "ArxFit", "OrderCandidate", "RankDeficientWarning", "fit_arx", "nrmse",
           "search_orders", "contiguous_folds", "excitation_outside", "fewest_folds", "held_out_prediction", "cross_validated_orders"]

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


def _history(name, x, length, channels):
    """The last `length` samples of a history (zeros before a shorter or missing one), (length, channels)."""
    out = np.zeros((length, channels))
    if x is None or length == 0:
        return out
    x = np.asarray(x, dtype=float).reshape(-1, channels) if np.size(x) else np.zeros((0, channels))
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} contains NaN or inf")
    kept = x[len(x) - min(length, len(x)):]
    out[length - len(kept):] = kept
    return out


def _delayed(x, lag):
    """x(k - lag) for every k, with zeros before the run starts."""
    lag = min(lag, len(x))
    return np.concatenate([np.zeros((lag, x.shape[1])), x[:len(x) - lag]])


@dataclass(frozen=True, eq=False, repr=False)
class ArxModel:
    """ARX coefficients: `A` has shape (na, n_out, n_out), `B` shape (nb, n_out, n_in).

    Parameters
    ----------
    A : array_like, shape (na, n_out, n_out)
        The output-lag coefficients A_1 .. A_na (empty for na = 0).
    B : array_like, shape (nb, n_out, n_in)
        The input coefficients B_0 .. B_{nb-1}, nb >= 1.

    Raises
    ------
    ValueError
        If the shapes do not match or a coefficient is not finite.
    """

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

    def simulate(self, u, u_past=None, y_past=None):
        """Free-run response to `u`.

        From rest by default; `u_past` and `y_past` are the samples just before u[0] (a measured history:
        the last nb - 1 and na of them are used, zeros before a shorter one), so the response of a
        segment inside a run continues from the run's own state.

        Parameters
        ----------
        u : array_like, shape (n, n_in)
            The input (1-D for one channel).
        u_past : array_like, shape (m, n_in), optional
            The inputs before u[0].
        y_past : array_like, shape (m', n_out), optional
            The outputs before u[0].

        Returns
        -------
        numpy.ndarray, shape (n, n_out)

        Raises
        ------
        ValueError
            If `u` has the wrong number of channels, or any input is not finite.
        """
        u = _as_signal("u", u)
        if u.shape[1] != self.n_in:
            raise ValueError(f"u has {u.shape[1]} channels, the model has n_in={self.n_in}")
        n, na, lag = len(u), self.na, self.nb - 1
        u_full = np.concatenate([_history("u_past", u_past, lag, self.n_in), u])
        forced = sum(_delayed(u_full, i) @ Bi.T for i, Bi in enumerate(self.B))[lag:]
        if na == 0:
            return forced
        A_row = np.hstack(list(self.A))  # [A_1 ... A_na]
        y = np.concatenate([_history("y_past", y_past, na, self.n_out), np.zeros((n, self.n_out))])
        for k in range(n):
            y[na + k] = forced[k] + A_row @ y[k:na + k][::-1].ravel()
        return y[na:]

    def __repr__(self):
        return (f"ArxModel(na={self.na}, nb={self.nb}, n_in={self.n_in}, n_out={self.n_out}, "
                f"n_states={self.n_states}, spectral_radius={self.spectral_radius:.4g})")


@dataclass(frozen=True, eq=False, repr=False)
class ArxFit:
    """Result of `fit_arx`: the model and how well determined it was.

    Parameters
    ----------
    model : ArxModel
        The fitted coefficients.
    residual_rms : numpy.ndarray
        The one-step equation error per output (RMS over the rows).
    condition_number : float
        Of the column-normalized regressor matrix (inf if singular).
    n_rows : int
        The regression rows used.
    rank : int
        The regressor matrix's numerical rank (n_params when every coefficient is determined).
    """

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


def fit_arx(runs, na, nb, rcond=None, rows=None):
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
    rows : list of boolean arrays, optional
        One per run: the regression rows (samples) used. Every row's regressors are the run's own
        past samples, so any subset is a valid regression (`held_out_prediction` leaves segments out).
        Default: all.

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
    if rows is None:
        rows = [np.ones(len(y), dtype=bool) for _, y in runs]
    rows = [np.asarray(r, dtype=bool) for r in rows]
    if len(rows) != len(runs) or any(r.shape != (len(y),) for r, (_, y) in zip(rows, runs)):
        raise ValueError("rows must hold one boolean array per run, of the run's length")
    n_rows = int(sum(r.sum() for r in rows))
    if n_rows < n_params:
        raise ValueError(f"too few samples: {n_rows} rows for {n_params} unknowns per output "
                         f"(na={na}, nb={nb}, n_in={n_in}, n_out={n_out})")
    # Row k: [y(k-1) ... y(k-na)  u(k) ... u(k-nb+1)]
    Phi = np.vstack([np.hstack([_delayed(y, i) for i in range(1, na + 1)]
                               + [_delayed(u, i) for i in range(nb)])[r] for (u, y), r in zip(runs, rows)])
    Y = np.vstack([y[r] for (_, y), r in zip(runs, rows)])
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

    Parameters
    ----------
    predicted : array_like
        The prediction.
    reference : array_like
        What it predicts, of the same shape.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If the shapes differ, an entry is not finite, or the reference is identically zero.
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
    """One (na, nb) tried by `search_orders`.

    Parameters
    ----------
    na, nb : int
        The order: output lags and input terms.
    fit : ArxFit
        The fit on all the training runs.
    evaluation_nrmse : float
        The free-run NRMSE on the evaluation data (inf where the prediction diverged).
    stable : bool
        Whether the spectral radius of G is below 1.
    """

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


def _search(training_runs, na_values, nb_values, score):
    """Every (na, nb) fitted on all the training runs and scored by ``score(na, nb, fit)``, ranked."""
    na_values, nb_values = list(na_values), list(nb_values)
    if not na_values or not nb_values:
        raise ValueError(f"na_values and nb_values must be non-empty, got {na_values}, {nb_values}")
    candidates = []
    for na, nb in itertools.product(na_values, nb_values):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RankDeficientWarning)
            fit = fit_arx(training_runs, na, nb)
        candidates.append(OrderCandidate(na, nb, fit, score(na, nb, fit), fit.model.spectral_radius < 1.0))
    return _ranked(candidates)


def search_orders(training_runs, evaluation_runs, na_values, nb_values):
    """Fit every (na, nb) on the training runs; rank by free-run NRMSE on the evaluation runs.

    Orders above the true one are often rank deficient, so that warning is silenced here; see
    ``candidate.fit.rank``.

    Parameters
    ----------
    training_runs : list of (u, y) pairs
        As for `fit_arx`.
    evaluation_runs : list of (u, y) pairs
        Runs the fits do not see, with the same channels; each simulated from rest.
    na_values, nb_values : iterable of int
        The output lags and input terms tried (every pair).

    Returns
    -------
    list of OrderCandidate
        Best first: stable fits by NRMSE (within `NRMSE_TIE`, fewer states first), then unstable ones.

    Raises
    ------
    ValueError
        If the runs are malformed, the channel counts of the two sets differ, or a list of orders is
        empty.
    """
    training_runs = _checked_runs(training_runs, "training_runs")
    evaluation_runs = _checked_runs(evaluation_runs, "evaluation_runs")
    channels = [(u.shape[1], y.shape[1]) for u, y in (training_runs[0], evaluation_runs[0])]
    if channels[0] != channels[1]:
        raise ValueError(f"evaluation_runs have (n_in, n_out) = {channels[1]}, not {channels[0]}")
    return _search(training_runs, na_values, nb_values, lambda na, nb, fit: _evaluate(fit.model, evaluation_runs))


def contiguous_folds(lengths, k):
    """k folds of contiguous samples over runs of the given lengths, taken end to end.

    Parameters
    ----------
    lengths : sequence of int
        Samples of each run.
    k : int
        Folds, >= 2 and at most the total number of samples.

    Returns
    -------
    list of folds, each a list of ``(run, start, stop)`` segments
        The samples of all runs, in order, cut into k blocks of lengths differing by at most one;
        a block that spans the end of a run is two segments.
    """
    lengths = [_order("a run's length", n, 1) for n in lengths]
    total = sum(lengths)
    k = _order("k", k, 2)
    if k > total:
        raise ValueError(f"k = {k} folds of {total} samples")
    edges = [round(j * total / k) for j in range(k + 1)]
    offsets = np.concatenate([[0], np.cumsum(lengths)])
    folds = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        folds.append([(r, max(lo, offsets[r]) - offsets[r], min(hi, offsets[r + 1]) - offsets[r])
                      for r in range(len(lengths)) if max(lo, offsets[r]) < min(hi, offsets[r + 1])])
    return [[(int(r), int(a), int(b)) for r, a, b in fold] for fold in folds]


def excitation_outside(inputs, folds):
    """The fraction of each input channel's energy (sum of u^2 over all runs) outside each fold.

    Parameters
    ----------
    inputs : list of arrays (n_r, n_in), the runs' inputs.
    folds : as from `contiguous_folds`.

    Returns
    -------
    numpy.ndarray, shape (len(folds), n_in)
        1 where a fold holds none of a channel's excitation, 0 where it holds all (a channel never
        excited counts as 1).
    """
    inputs = [_as_signal(f"inputs[{r}]", u) for r, u in enumerate(inputs)]
    total = sum((u**2).sum(axis=0) for u in inputs)
    inside = np.array([sum((inputs[r][a:b]**2).sum(axis=0) for r, a, b in fold) for fold in folds])
    return np.where(total > 0, 1.0 - inside / np.where(total > 0, total, 1.0), 1.0)


def fewest_folds(inputs, minimum, k_min=2, k_max=1000):
    """The fewest contiguous folds that leave every fold's fit `minimum` of each input's excitation.

    Parameters
    ----------
    inputs : list of array_like, each (n_r, n_in)
        The runs' inputs.
    minimum : float
        The least fraction of each channel's excitation (`excitation_outside`) every fold must leave.
    k_min : int, optional
        The fewest folds tried (2 by default).
    k_max : int, optional
        The most folds tried (1000 by default; never more than half the samples).

    Returns
    -------
    int or None
        The number of folds, or None if no k up to k_max (or half the samples) does.
    """
    lengths = [len(u) for u in inputs]
    for k in range(k_min, min(k_max, sum(lengths) // 2) + 1):
        if excitation_outside(inputs, contiguous_folds(lengths, k)).min() >= minimum:
            return k
    return None


def held_out_prediction(runs, na, nb, folds):
    """Each fold's samples predicted by a fit that did not see them.

    For each fold, the ARX model of order (na, nb) is fitted on the rows of `runs` outside the
    fold's segments and outside the max(na, nb - 1) rows after each (whose regressors reach into
    it), then simulated free over each segment from the run's measured samples before it.

    Parameters
    ----------
    runs : list of (u, y) pairs, as for `fit_arx`.
    na, nb : int
    folds : list of folds, each a list of ``(run, start, stop)`` segments (`contiguous_folds`);
        the folds must not overlap.

    Returns
    -------
    list of numpy.ndarray
        Per run, shaped like its y: the prediction in the held-out segments, NaN elsewhere (and
        inf where a fold's model diverged).
    """
    runs = _checked_runs(runs)
    na, nb = _order("na", na, 0), _order("nb", nb, 1)
    guard = max(na, nb - 1)
    predicted = [np.full(y.shape, np.nan) for _, y in runs]
    for fold in folds:
        rows = [np.ones(len(y), dtype=bool) for _, y in runs]
        for r, start, stop in fold:
            if not (0 <= r < len(runs) and 0 <= start < stop <= len(runs[r][1])):
                raise ValueError(f"segment {(r, start, stop)} is outside the runs")
            if not np.all(np.isnan(predicted[r][start:stop])):
                raise ValueError(f"segment {(r, start, stop)} overlaps another fold")
            rows[r][start:stop + guard] = False
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RankDeficientWarning)
            model = fit_arx(runs, na, nb, rows=rows).model
        for r, start, stop in fold:
            u, y = runs[r]
            with np.errstate(over="ignore", invalid="ignore"):  # an unstable fit may overflow
                segment = model.simulate(u[start:stop], u[:start], y[:start])
            predicted[r][start:stop] = np.where(np.isfinite(segment), segment, np.inf)
    return predicted


def _held_out_nrmse(runs, predicted):
    """NRMSE over the held-out samples of every run, pooled (inf if a prediction diverged)."""
    held = [~np.isnan(p[:, 0]) for p in predicted]
    prediction = np.vstack([p[h] for p, h in zip(predicted, held)])
    if not np.all(np.isfinite(prediction)):
        return float("inf")
    return nrmse(prediction, np.vstack([y[h] for (_, y), h in zip(runs, held)]))


def cross_validated_orders(training_runs, folds, na_values, nb_values):
    """Fit every (na, nb) on all the training runs; rank by the held-out NRMSE of the folds.

    The NRMSE of a candidate pools, over every fold, the free-run error of the fold's samples
    predicted by a fit without them (`held_out_prediction`); its ``fit`` is the fit on all the
    samples. Ranked as by `search_orders`.

    Parameters
    ----------
    training_runs : list of (u, y) pairs
        As for `fit_arx`.
    folds : list of folds
        Each a list of ``(run, start, stop)`` segments (`contiguous_folds`), not overlapping.
    na_values, nb_values : iterable of int
        The output lags and input terms tried (every pair).

    Returns
    -------
    list of OrderCandidate
        Best first, as by `search_orders`; ``evaluation_nrmse`` is the held-out NRMSE.
    """
    training_runs = _checked_runs(training_runs, "training_runs")
    return _search(training_runs, na_values, nb_values, lambda na, nb, fit: _held_out_nrmse(
        training_runs, held_out_prediction(training_runs, na, nb, folds)))
