"""Aeroservoelastic design on the coupled matrix: the plant, an LQG law, its margins, the closed loop.

The open-loop design model is G_sa with its command input (coupled.py), at one density:

    X(k+1) = A X(k) + B u(k),   y(k) = Cy X(k)      (y: the structure's q, qdot as measured)

The law is observer-based (predictor form), designed with python-control's dlqr and dlqe:

    xhat(k+1) = (A - L Cy) xhat + L y(k) + B u(k),   u(k) = -K xhat(k)

which is controller.fmu with A_c = A - L Cy, B_c = L, C_c = -K, D_c = 0, E_c = B (E multiplies the
command the unit issues, zero while it is off, so the estimate is right at switch-on).

Margins are those of the loop broken at the plant input, L(z) = -C(z) P(z) (negative feedback):
the gain margins (up and down: the plant is open-loop unstable at the design density, so the
closed loop has a lower limit of gain as well as an upper one) from the crossings of the negative
real axis, the phase margin from the crossings of the unit circle, on a dense frequency grid
refined by Brent's method. `gain_limits` finds the same gain limits from the closed-loop
eigenvalues, a second, independent path.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import brentq

__all__ = ["Plant", "ControlLaw", "measurement_matrix", "design_lqg", "check_finite", "closed_loop_matrix",
           "spectral_radius", "loop_transfer", "Margins", "margins", "gain_limits", "phase_limit"]


@dataclass(frozen=True)
class Plant:
    """The open-loop design model X+ = A X + B u, y = Cy X at one density.

    Parameters
    ----------
    A : numpy.ndarray
        G_sa at the density.
    B : numpy.ndarray
        Its command input (coupled.coupled_input).
    Cy : numpy.ndarray
        The measurement matrix (`measurement_matrix`).
    dt : float
        The step [s].
    density : float
        The design density [kg/m^3].
    """

    A: np.ndarray
    B: np.ndarray
    Cy: np.ndarray
    dt: float
    density: float

    def __repr__(self) -> str:
        return (f"Plant({self.A.shape[0]} states, {self.B.shape[1]} command(s), {self.Cy.shape[0]} measurements, "
                f"rho={self.density:.6g} kg/m^3, dt={self.dt:g} s)")


@dataclass(frozen=True)
class ControlLaw:
    """x+ = A x + B y + E u, u = C x + D y (controller.fmu's form).

    Parameters
    ----------
    A, B, C, D, E : numpy.ndarray
        The law's matrices.
    dt : float
        Its step [s].
    design_density : float
        The density it was designed at [kg/m^3].
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    E: np.ndarray
    dt: float
    design_density: float

    def matrices(self) -> tuple[np.ndarray, ...]:
        """The law's matrices in controller.fmu's order.

        Returns
        -------
        tuple of numpy.ndarray
            (A, B, C, D, E).
        """
        return self.A, self.B, self.C, self.D, self.E

    def __repr__(self) -> str:
        return (f"ControlLaw({self.A.shape[0]} states, {self.B.shape[1]} measurements -> {self.C.shape[0]} "
                f"command(s), designed at rho={self.design_density:.6g} kg/m^3, dt={self.dt:g} s)")


def measurement_matrix(n: int, state_size: int, measurements: str) -> np.ndarray:
    """Cy picking the structure's q and qdot (or q) from the coupled state [x_s; ...].

    Parameters
    ----------
    n : int
        The structure's number of coordinates.
    state_size : int
        The size of the coupled state.
    measurements : str
        "q_qdot" for q and qdot; anything else for q only.

    Returns
    -------
    numpy.ndarray, shape (2n or n, state_size)
    """
    measured = 2 * n if measurements == "q_qdot" else n
    Cy = np.zeros((measured, state_size))
    Cy[:, :measured] = np.eye(measured)
    return Cy


def design_lqg(plant: Plant, state_weight: np.ndarray, control_weight: float, disturbance_input: np.ndarray,
               force_noise: float, input_noise: float, measurement_noise: float) -> ControlLaw:
    """A discrete LQG law for ``plant``.

    Parameters
    ----------
    plant : Plant
        The open-loop design model.
    state_weight : numpy.ndarray
        Q of the LQR cost sum X' Q X + u' R u.
    control_weight : float
        R (times the identity).
    disturbance_input : numpy.ndarray
        How the disturbance forces enter the state (the Kalman filter's process noise).
    force_noise : float
        The variance of the disturbance forces.
    input_noise : float
        The variance of a disturbance at the command (plant input), which recovers the LQR's
        robustness at the loop's input as it grows (loop-transfer recovery).
    measurement_noise : float
        The variance of each measurement's noise.

    Returns
    -------
    ControlLaw
        The observer-based law (predictor form), A - L Cy, L, -K, 0, B.

    Raises
    ------
    ValueError
        If the law's matrices are not finite (`check_finite`).
    """
    nu, ny = plant.B.shape[1], plant.Cy.shape[0]
    with warnings.catch_warnings():  # the Riccati solvers warn on rcond of the (tiny) B' X B + R
        warnings.simplefilter("ignore")
        K, _, _ = control.dlqr(plant.A, plant.B, state_weight, control_weight * np.eye(nu))
        G = np.hstack([disturbance_input, plant.B])
        W = np.diag(np.r_[np.full(disturbance_input.shape[1], force_noise), np.full(nu, input_noise)])
        L, _, _ = control.dlqe(plant.A, G, plant.Cy, W, measurement_noise * np.eye(ny))
    law = ControlLaw(plant.A - L @ plant.Cy, L, -K, np.zeros((nu, ny)), plant.B.copy(), plant.dt, plant.density)
    check_finite(law)
    return law


def check_finite(law: ControlLaw) -> None:
    """Refuse a law with a non-finite matrix (a design that failed).

    Parameters
    ----------
    law : ControlLaw
        The law.

    Raises
    ------
    ValueError
        Naming the first non-finite matrix.
    """
    for name, matrix in zip("ABCDE", law.matrices()):
        if not np.all(np.isfinite(matrix)):
            raise ValueError(f"control law matrix {name} has non-finite values: the design failed")


def closed_loop_matrix(A: np.ndarray, B: np.ndarray, Cy: np.ndarray, law: ControlLaw, enabled: bool = True,
                       gain: float = 1.0) -> np.ndarray:
    """The closed loop [X; x_c] of a plant (A, B, Cy) and a law.

    Parameters
    ----------
    A, B, Cy : numpy.ndarray
        The plant's matrices.
    law : ControlLaw
        The law.
    enabled : bool, optional
        False: the command is zero (the open loop, with the law's estimator running).
    gain : float or complex, optional
        Multiplies the command where it enters the plant only (an actuator gain the law does not
        know of: the loop broken at the plant input, as in `margins`); 1 by default.

    Returns
    -------
    numpy.ndarray
    """
    on = 1.0 if enabled else 0.0
    u_from_x, u_from_y = on * law.C, on * law.D @ Cy  # u = C x_c + D Cy X
    return np.block([[A + gain * B @ u_from_y, gain * B @ u_from_x],
                     [law.B @ Cy + law.E @ u_from_y, law.A + law.E @ u_from_x]])


def spectral_radius(matrix: np.ndarray) -> float:
    """The largest eigenvalue modulus of a matrix.

    Parameters
    ----------
    matrix : numpy.ndarray
        A square matrix.

    Returns
    -------
    float
    """
    return float(np.max(np.abs(np.linalg.eigvals(matrix))))


def loop_transfer(plant: Plant, law: ControlLaw) -> control.StateSpace:
    """L(z) = -C(z) P(z), broken at the plant input (SISO for one command).

    Parameters
    ----------
    plant : Plant
        The plant.
    law : ControlLaw
        The law.

    Returns
    -------
    control.StateSpace
    """
    P = control.ss(plant.A, plant.B, plant.Cy, np.zeros((plant.Cy.shape[0], plant.B.shape[1])), plant.dt)
    C = control.ss(law.A + law.E @ law.C, law.B + law.E @ law.D, law.C, law.D, law.dt)
    return -(C * P)


@dataclass(frozen=True)
class Margins:
    """Stability margins of the loop at the plant input.

    Parameters
    ----------
    gain_margin_db : float
        min(upper, -lower): the gain change either way that destabilizes [dB].
    upper_gain_margin_db : float
        [dB]; +inf if no upper limit.
    lower_gain_margin_db : float
        [dB]; -inf if the gain may go to zero.
    phase_margin_deg : float
        [deg]; inf if the loop's gain never crosses 1.
    crossover_hz : list of float
        The gain crossover frequencies [Hz].
    phase_crossover_hz : list of float
        The frequencies where the loop crosses the negative real axis [Hz].
    """

    gain_margin_db: float          # min(upper, -lower): the gain change either way that destabilizes
    upper_gain_margin_db: float    # +inf if no upper limit
    lower_gain_margin_db: float    # -inf if the gain may go to zero
    phase_margin_deg: float
    crossover_hz: list[float]
    phase_crossover_hz: list[float]

    def __repr__(self) -> str:
        return (f"Margins(gain {self.gain_margin_db:.2f} dB (up {self.upper_gain_margin_db:.2f}, down "
                f"{self.lower_gain_margin_db:.2f}), phase {self.phase_margin_deg:.1f} deg at "
                f"{[round(f, 2) for f in self.crossover_hz]} Hz)")


def margins(plant: Plant, law: ControlLaw, points: int = 20000) -> Margins:
    """Gain and phase margins of the single-input loop from its frequency response.

    python-control's stability_margins finds crossings through the roots of the loop's transfer
    function polynomials, which for a loop of this order (the flap case: an 18-state plant and an
    18-state law) are too ill-conditioned to trust (it reports crossings where |L| is far from 1);
    the frequency response itself is evaluated here from the state space, on a grid up to the
    Nyquist frequency, and each crossing is refined by Brent's method.

    Parameters
    ----------
    plant : Plant
        The plant, one command.
    law : ControlLaw
        The law.
    points : int, optional
        The frequency grid's points (20000 by default).

    Returns
    -------
    Margins

    Raises
    ------
    ValueError
        If the plant has more than one command.
    """
    if plant.B.shape[1] != 1:
        raise ValueError(f"margins are computed for one command; the plant has {plant.B.shape[1]}")
    loop = loop_transfer(plant, law)
    dt = plant.dt

    def response(w):
        return complex(np.squeeze(loop(np.exp(1j * w * dt))))

    w = np.linspace(1e-6, np.pi / dt, points)[:-1]
    values = np.array([response(x) for x in w])
    crossover, phase_margin = [], np.inf
    magnitude = np.abs(values) - 1.0
    for i in np.nonzero(np.sign(magnitude[:-1]) != np.sign(magnitude[1:]))[0]:
        wc = brentq(lambda x: abs(response(x)) - 1.0, w[i], w[i + 1], xtol=1e-12)
        crossover.append(wc / (2 * np.pi))
        # the phase rotation that brings L(wc) onto -1
        phase_margin = min(phase_margin, 180.0 - abs(np.degrees(np.angle(response(wc)))))
    # the gains k that put k L on -1 at a crossing of the negative real axis (and at w = 0, Nyquist)
    gains, phase_crossover = [], []
    imag = values.imag
    for i in np.nonzero(np.sign(imag[:-1]) != np.sign(imag[1:]))[0]:
        wp = brentq(lambda x: response(x).imag, w[i], w[i + 1], xtol=1e-12)
        real = response(wp).real
        if real < 0:
            gains.append(-1.0 / real)
            phase_crossover.append(wp / (2 * np.pi))
    for end in (1.0, -1.0):
        real = complex(np.squeeze(loop(end))).real
        if real < 0:
            gains.append(-1.0 / real)
    gains = np.array(gains)
    upper = gains[gains > 1].min() if np.any(gains > 1) else np.inf
    lower = gains[gains < 1].max() if np.any(gains < 1) else 0.0
    upper_db = 20 * np.log10(upper) if np.isfinite(upper) else np.inf
    lower_db = 20 * np.log10(lower) if lower > 0 else -np.inf
    return Margins(float(min(upper_db, -lower_db)), float(upper_db), float(lower_db), float(phase_margin),
                   crossover, phase_crossover)


def gain_limits(plant: Plant, law: ControlLaw, k_max: float = 100.0, points: int = 400) -> tuple[float, float]:
    """The range of command gain k around 1 over which the closed loop is stable, from eigenvalues.

    Parameters
    ----------
    plant : Plant
        The plant.
    law : ControlLaw
        The law.
    k_max : float, optional
        The largest gain (and 1 / k_max the smallest) searched (100 by default).
    points : int, optional
        The points of each geometric scan (400 by default).

    Returns
    -------
    lower, upper : float
        The gain limits; 0 and inf where none is found within the scan.

    Raises
    ------
    ValueError
        If the closed loop is unstable at gain 1.
    """
    def growth(k):
        return spectral_radius(closed_loop_matrix(plant.A, plant.B, plant.Cy, law, gain=k)) - 1.0

    if growth(1.0) >= 0:
        raise ValueError(f"the closed loop is unstable at the design density {plant.density:g} kg/m^3")
    ks = np.geomspace(1.0, k_max, points)
    up = next((i for i, k in enumerate(ks) if growth(k) >= 0), None)
    upper = np.inf if up is None else brentq(growth, ks[up - 1], ks[up], xtol=1e-10)
    ks = np.geomspace(1.0, 1.0 / k_max, points)
    down = next((i for i, k in enumerate(ks) if growth(k) >= 0), None)
    lower = 0.0 if down is None else brentq(growth, ks[down], ks[down - 1], xtol=1e-10)
    return float(lower), float(upper)


def phase_limit(plant: Plant, law: ControlLaw, points: int = 361) -> float:
    """The smallest phase lag or lead (degrees) at the plant input that destabilizes the loop.

    From the eigenvalues of the closed loop with the complex gain exp(-+ j phi): a second path to
    the phase margin of `margins` (1 + exp(-j phi) L(z) = 0 exactly where the Nyquist curve, turned
    by phi, meets -1).

    Parameters
    ----------
    plant : Plant
        The plant.
    law : ControlLaw
        The law; the closed loop must be stable at phi = 0.
    points : int, optional
        The points of the scan from 0 to 180 deg (361 by default).

    Returns
    -------
    float
        [deg]; inf if no phase change up to 180 deg destabilizes it.

    Raises
    ------
    ValueError
        If the closed loop is not stable at phi = 0.
    """
    def growth(phi_deg, sign):
        gain = np.exp(sign * 1j * np.radians(phi_deg))
        return spectral_radius(closed_loop_matrix(plant.A, plant.B, plant.Cy, law, gain=gain)) - 1.0

    at_zero = growth(0.0, 1.0)
    if at_zero >= 0:  # no phase to lose: the scan below would bracket nothing
        raise ValueError(f"phase_limit: the closed loop is not stable at phi = 0 (spectral radius "
                         f"{at_zero + 1.0:.6g} at rho = {plant.density:.6g} kg/m^3)")
    found = []
    phis = np.linspace(0.0, 180.0, points)
    for sign in (-1.0, 1.0):
        values = [growth(p, sign) for p in phis]
        i = next((i for i, v in enumerate(values) if v >= 0), None)
        if i is not None:
            found.append(brentq(growth, phis[i - 1], phis[i], args=(sign,), xtol=1e-9))
    return float(min(found)) if found else float("inf")
