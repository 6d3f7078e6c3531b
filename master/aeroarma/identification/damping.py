"""Modal frequency and damping from sampled time responses by the matrix pencil method.

The matrix pencil method (Hua & Sarkar, IEEE Trans. ASSP 38(5), 1990) fits a sum of complex
exponentials ``y[k] = sum_m r_m z_m**k`` to uniformly sampled data. The poles ``z_m`` are the
eigenvalues of the pencil formed by the signal subspace of a Hankel matrix of the data and its
one-sample shift; the residues ``r_m`` follow by least squares. Several channels that share their
poles (the generalized displacements of one response) are fitted together by stacking their Hankel
matrices. A discrete pole maps to ``s = ln(z) / dt``, with damping ratio ``-Re(s) / |s|`` and
frequency ``|Im s| / (2 pi)``, as in the design note (docs/design.md).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

__all__ = ["ModalEstimate", "matrix_pencil", "dominant_modes", "counted_poles", "without_neutral", "continuous_damping",
           "DEFAULT_RTOL"]

#: Default relative singular-value threshold for choosing the order: about six significant digits
#: in the data (Hua & Sarkar's rule sigma_M / sigma_max ~ 10**-p). Noisy data need ``order`` given.
DEFAULT_RTOL = 1e-6


@dataclass(frozen=True, eq=False)
class ModalEstimate:
    """Modes identified from a sampled response, sorted by frequency.

    Parameters
    ----------
    poles : ndarray of complex
        Discrete-time poles ``z``, one per mode (the member with ``Im z >= 0`` of a conjugate pair).
    frequency_hz : ndarray
        ``|Im s| / (2 pi)`` with ``s = ln(z) / dt`` [Hz]; 0 for a real positive pole.
    damping_ratio : ndarray
        ``-Re(s) / |s|``; negative for a growing mode.
    amplitude : ndarray
        Norm over channels of the mode's amplitude at sample 0: ``2 |r|`` for a conjugate pair
        (the amplitude of the damped cosine), ``|r|`` for a real pole.
    dt : float
        Sample step [s].
    """

    poles: np.ndarray
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    amplitude: np.ndarray
    dt: float

    def __len__(self) -> int:
        return len(self.poles)

    def __repr__(self) -> str:
        lines = [f"ModalEstimate(dt={self.dt:g}, {len(self)} modes)",
                 "  frequency [Hz]  damping ratio     amplitude"]
        for f, zeta, a in zip(self.frequency_hz, self.damping_ratio, self.amplitude):
            lines.append(f"  {f:14.6g}  {zeta:13.6g}  {a:12.4e}")
        return "\n".join(lines)


def continuous_damping(z, dt) -> tuple[np.ndarray, np.ndarray]:
    """Frequency and damping ratio of discrete-time poles.

    Parameters
    ----------
    z : array_like of complex
        Discrete poles, e.g. from :func:`matrix_pencil` or the eigenvalues of ``G_sa``.
    dt : float
        Sample step [s].

    Returns
    -------
    frequency_hz, damping_ratio : ndarray
        ``|Im s| / (2 pi)`` and ``-Re(s) / |s|`` with ``s = ln(z) / dt`` (principal branch, so
        frequencies lie in ``[0, 1 / (2 dt)]``; a negative real ``z`` is at the Nyquist frequency).
        A pole with ``|z|`` below the smallest normal float vanishes in one step: its damping is 1
        and its frequency 0. A pole at ``z = 1`` (a constant) has damping 0.
    """
    dt = _check_dt(dt)
    z = np.asarray(z, dtype=complex)
    vanished = np.abs(z) < np.finfo(float).tiny  # log(0) = -inf, so set these directly
    s = np.log(np.where(vanished, 1.0, z)) / dt
    magnitude = np.abs(s)
    damping = np.divide(-s.real, magnitude, out=np.zeros_like(magnitude), where=magnitude > 0)
    frequency = np.abs(s.imag) / (2.0 * np.pi)
    return np.where(vanished, 0.0, frequency), np.where(vanished, 1.0, damping)


def matrix_pencil(y, dt, order=None, pencil=None, rtol=None) -> ModalEstimate:
    """Identify modes from a sampled response by the matrix pencil method.

    Parameters
    ----------
    y : array_like, shape (n_samples,) or (n_samples, n_channels)
        Real samples at step `dt`; all channels share the poles.
    dt : float
        Sample step [s].
    order : int, optional
        Number of complex exponentials to fit (a damped oscillatory mode is 2, a real pole 1). If
        None, the number of Hankel singular values above ``rtol`` times the largest (capped at
        the numerical rank and at `pencil`). Give it for noisy data, where noise lifts every
        singular value above the threshold; or keep the largest with :func:`dominant_modes`.
    pencil : int, optional
        Pencil parameter L, the Hankel matrix having L + 1 columns. Default ``n_samples // 3``
        (raised to `order` if smaller), within Hua & Sarkar's low-noise-sensitivity range.
    rtol : float, optional
        Relative singular-value threshold for the automatic order; default :data:`DEFAULT_RTOL`.

    Returns
    -------
    ModalEstimate
        One mode per real pole or conjugate pair, sorted by frequency. Real poles (aerodynamic lag
        states) have frequency 0; a negative real pole is kept as a single mode at the Nyquist
        frequency ``1 / (2 dt)`` (usually a sign of noise or too large an order).

    Notes
    -----
    Channels of very different size are weighted by their size; scale them first if that matters.
    """
    samples = _as_samples(y)
    dt = _check_dt(dt)
    n_samples, n_channels = samples.shape
    rtol = DEFAULT_RTOL if rtol is None else float(rtol)
    if not 0.0 < rtol < 1.0:
        raise ValueError(f"rtol must lie in (0, 1); got rtol={rtol!r}")
    order = None if order is None else _positive_int("order", order)
    pencil = max(n_samples // 3, order or 1) if pencil is None else _positive_int("pencil", pencil)
    if pencil > n_samples - 1:
        raise ValueError(f"too few samples: pencil={pencil} needs n_samples > pencil, "
                         f"got n_samples={n_samples}")
    rows = n_channels * (n_samples - pencil)
    if order is not None and order > min(pencil, rows):
        raise ValueError(f"too few samples for order={order}: needs pencil >= order and "
                         f"n_channels * (n_samples - pencil) >= order; got pencil={pencil}, "
                         f"n_samples={n_samples}, n_channels={n_channels}")

    _, singular, row_space = np.linalg.svd(_stacked_hankel(samples, pencil), full_matrices=False)
    rank = int(np.sum(singular > singular[0] * max(rows, pencil + 1) * np.finfo(float).eps))
    if rank == 0:
        raise ValueError("y is identically zero: there is no mode to identify")
    if order is None:
        order = min(int(np.sum(singular > rtol * singular[0])), rank, pencil)
    elif order > rank:
        raise ValueError(f"order={order} exceeds the available rank {rank} of the Hankel matrix: "
                         f"y holds no more than {rank} exponentials above round-off")

    # Shifting the signal row space by one sample multiplies each exponential by its pole.
    basis = row_space[:order]
    shift = np.linalg.lstsq(basis[:, :-1].T, basis[:, 1:].T, rcond=None)[0].T
    poles = np.linalg.eigvals(shift)  # real matrix: real poles have Im exactly 0, the rest pair up

    vandermonde = np.vander(poles, n_samples, increasing=True).T
    residues = np.linalg.lstsq(vandermonde, samples.astype(complex), rcond=None)[0]
    # r z^k + conj(r z^k) = 2 Re(r z^k): a pair's cosine amplitude is 2|r|, counted once.
    amplitude = np.where(poles.imag > 0, 2.0, 1.0) * np.linalg.norm(residues, axis=1)
    upper = poles.imag >= 0
    return _estimate(poles[upper], amplitude[upper], dt)


def dominant_modes(estimate: ModalEstimate, count: int) -> ModalEstimate:
    """The `count` modes of `estimate` with the largest amplitude, sorted by frequency.

    Parameters
    ----------
    estimate : ModalEstimate
        The modes found.
    count : int
        How many to keep, >= 1.

    Returns
    -------
    ModalEstimate

    Raises
    ------
    ValueError
        If `count` is not a positive integer or exceeds the modes in `estimate`.
    """
    count = _positive_int("count", count)
    if count > len(estimate):
        raise ValueError(f"count={count} exceeds the {len(estimate)} modes in the estimate")
    largest = np.argsort(-estimate.amplitude, kind="stable")[:count]
    return _estimate(estimate.poles[largest], estimate.amplitude[largest], estimate.dt)


def counted_poles(z, dt: float, neutral_rate: float) -> np.ndarray:
    """The discrete poles that count for stability: |ln z| / dt >= neutral_rate (below it a pole is a
    free body's neutral motion, aeroelastic.rigid_body); every pole without a rate.

    Parameters
    ----------
    z : array_like of complex
        Discrete poles.
    dt : float
        Their step [s].
    neutral_rate : float
        The line [1/s]; 0 counts every pole.

    Returns
    -------
    ndarray of bool
    """
    z = np.asarray(z, dtype=complex)
    if neutral_rate <= 0:
        return np.ones(z.shape, bool)
    with np.errstate(divide="ignore"):  # a vanished pole (z = 0) is infinitely fast: counted
        return np.abs(np.log(z) / dt) >= neutral_rate


def without_neutral(estimate: ModalEstimate, neutral_rate: float) -> ModalEstimate:
    """The modes of `estimate` whose continuous root has |s| >= neutral_rate (a free body's neutral
    motions, heave and climb, are left out: aeroelastic.rigid_body).

    Parameters
    ----------
    estimate : ModalEstimate
        The modes found.
    neutral_rate : float
        The line [1/s]; 0 keeps every mode.

    Returns
    -------
    ModalEstimate
    """
    if neutral_rate <= 0:
        return estimate
    keep = counted_poles(estimate.poles, estimate.dt, neutral_rate)
    return _estimate(estimate.poles[keep], estimate.amplitude[keep], estimate.dt)


def _estimate(poles, amplitude, dt) -> ModalEstimate:
    frequency, damping = continuous_damping(poles, dt)
    order = np.lexsort((damping, frequency))  # by frequency; real poles by damping
    fields = [np.array(a[order]) for a in (poles, frequency, damping, amplitude)]
    for a in fields:
        a.flags.writeable = False  # a frozen estimate should not change under its users
    return ModalEstimate(*fields, dt=dt)


def _stacked_hankel(samples, pencil):
    """Rows ``y_c[i : i + pencil + 1]`` for every start i and channel c, channels stacked."""
    windows = np.lib.stride_tricks.sliding_window_view(samples, pencil + 1, axis=0)
    return windows.transpose(1, 0, 2).reshape(-1, pencil + 1)


def _as_samples(y):
    y = np.asarray(y)
    if np.iscomplexobj(y):
        raise ValueError(f"y must be real; got dtype {y.dtype}")
    y = y.astype(float)
    if y.ndim == 1:
        y = y[:, np.newaxis]
    if y.ndim != 2 or y.shape[1] == 0:
        raise ValueError(f"y must have shape (n_samples,) or (n_samples, n_channels); got {y.shape}")
    bad = np.argwhere(~np.isfinite(y))
    if bad.size:
        k, c = bad[0]
        raise ValueError(f"y has {len(bad)} non-finite samples; the first is {y[k, c]} "
                         f"at sample {k}, channel {c}")
    if y.shape[0] < 2:
        raise ValueError(f"too few samples: n_samples={y.shape[0]}, at least 2 are needed")
    return y


def _check_dt(dt) -> float:
    dt = float(dt)
    if not (np.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt must be a finite positive sample step; got dt={dt!r}")
    return dt


def _positive_int(name, value) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{name} must be a positive integer; got {name}={value!r}")
    return int(value)
