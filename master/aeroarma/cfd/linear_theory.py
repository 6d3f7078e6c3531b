"""Linearized supersonic thin-airfoil theory for a section oscillating slowly in pitch and plunge,
to first order in the frequency: the independent reference of the unsteady Euler solver.

The upper-surface pressure of a thin section whose surface moves up by z(x, t), x from the leading
edge, in a stream U at Mach M > 1 (beta = sqrt(M^2 - 1)), expanding the potential in the time
derivatives (the steady Ackeret solution plus its first-order correction):

    p_up - p_inf = rho U w(x) / beta - rho / beta^3 int_0^x w_t dxi,     w = z_t + U z_x

and p_low - p_inf = -(p_up - p_inf) for the antisymmetric (lifting) part. For plunge h (down) and
pitch alpha (nose up) about x0, z = -h - alpha (x - x0). The alpha-dot coefficient of the lift
carries the classical (M^2 - 2)/(M^2 - 1) factor; terms in h'' and alpha'' (second order in the
frequency) are dropped, so the result holds for reduced frequencies k = omega c / (2 U) << 1.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["upper_pressure_first_order", "section_forces_first_order"]


def upper_pressure_first_order(mach: float, x, pivot: float, omega: float, h_hat: complex, alpha_hat: complex,
                               rho: float = 1.0, speed: float | None = None) -> np.ndarray:
    """Complex amplitude of p_up - p_inf at chord positions x (from the leading edge) of the
    harmonic motion of section_forces_first_order; the lower side's is its negative.

    Units are any consistent set.

    Parameters
    ----------
    mach : float
        The free-stream Mach number M > 1.
    x : array_like
        Chord positions from the leading edge.
    pivot : float
        x of the pitch axis from the leading edge.
    omega : float
        The motion's circular frequency [rad per unit time].
    h_hat : complex
        The plunge's complex amplitude (h positive down), h = Re(h_hat e^{i omega t}).
    alpha_hat : complex
        The pitch's complex amplitude [rad] (nose up about the pivot).
    rho : float, optional
        The free-stream density.
    speed : float, optional
        The free-stream speed U; by default `mach` (a speed of sound of 1, the solver's units).

    Returns
    -------
    ndarray of complex, shape of x
        The upper surface's pressure amplitude, p_up - p_inf = Re(amplitude e^{i omega t}).

    Raises
    ------
    ValueError
        If mach <= 1.
    """
    if not mach > 1.0:
        raise ValueError(f"mach = {mach}: linearized supersonic theory needs M > 1")
    U = mach if speed is None else speed
    beta = math.sqrt(mach**2 - 1.0)
    x = np.asarray(x, float)
    s = 1j * omega
    # w = -h' - alpha' (x - x0) - U alpha; int_0^x w_t = -U alpha' x to first order
    w = -s * h_hat - s * alpha_hat * (x - pivot) - U * alpha_hat
    w_t_integral = -U * s * alpha_hat * x
    return rho * U * w / beta - rho * w_t_integral / beta**3


def section_forces_first_order(mach: float, chord: float, pivot: float, omega: float, h_hat: complex,
                               alpha_hat: complex, rho: float = 1.0, speed: float | None = None) -> np.ndarray:
    """Complex amplitudes of the generalized forces [fa_h, fa_alpha] (per unit span) of the harmonic
    motion h = Re(h_hat e^{i omega t}) (down), alpha = Re(alpha_hat e^{i omega t}) (nose up about
    x = pivot from the leading edge): fa_h = -lift, fa_alpha = the nose-up moment about the pivot.

    Units are any consistent set; speed defaults to mach (a speed of sound of 1, the solver's).
    The chord integrals are 4-point Gauss-Legendre, exact for the polynomial integrands.

    Parameters
    ----------
    mach : float
        The free-stream Mach number M > 1.
    chord : float
        The section's chord.
    pivot : float
        x of the pitch axis from the leading edge.
    omega : float
        The motion's circular frequency [rad per unit time].
    h_hat : complex
        The plunge's complex amplitude (h positive down), h = Re(h_hat e^{i omega t}).
    alpha_hat : complex
        The pitch's complex amplitude [rad] (nose up about the pivot).
    rho : float, optional
        The free-stream density.
    speed : float, optional
        The free-stream speed U; by default `mach` (a speed of sound of 1, the solver's units).

    Returns
    -------
    ndarray of complex, shape (2,)
        [fa_h, fa_alpha]: minus the lift and the nose-up moment about the pivot, per unit span.

    Raises
    ------
    ValueError
        If mach <= 1.
    """
    nodes, weights = np.polynomial.legendre.leggauss(4)  # exact: the integrands are polynomials of degree <= 3
    x = 0.5 * chord * (nodes + 1.0)
    weights = 0.5 * chord * weights
    load = -2.0 * upper_pressure_first_order(mach, x, pivot, omega, h_hat, alpha_hat, rho, speed)  # upward, per chord
    lift = np.sum(weights * load)
    moment = np.sum(weights * load * (pivot - x))
    return np.array([-lift, moment])
