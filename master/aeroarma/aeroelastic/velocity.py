"""The surrogate scaled in velocity: one identification per Mach number, any
free-stream velocity.

In inviscid flow at a fixed Mach number the speed of sound scales with the velocity, so a change
of velocity U -> U' = s U changes nothing but the time scale (t' = t / s) and the dynamic pressure
(rho U^2). An ARX model identified at (M, U, dt) maps q(k) to fhat(k) per unit density in steps;
at (M, U', dt' = dt / s) the same step-to-step map holds with the forces scaled by s^2: the A
coefficients are unchanged, the B coefficients and the steady force f0 multiplied by s^2. The
structure is discretized exactly at dt'. Exact for piston theory (p = rho a^2 (M w_x + w_t / a)),
and for the Euler equations up to the CFD's own discretization (tests/test_velocity_scaling.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..identification.arx import ArxModel
from ..identification.damping import counted_poles
from . import coupled

__all__ = ["scaled_arx", "VelocityScaledSurrogate", "VelocityFlutterPoint", "flutter_velocity", "flutter_branch"]


def scaled_arx(model: ArxModel, ratio: float) -> ArxModel:
    """The ARX model identified at velocity U, at U' = ratio U and step dt / ratio: forces x ratio^2.

    Parameters
    ----------
    model : ArxModel
        The model identified at U.
    ratio : float
        U' / U, finite and > 0.

    Returns
    -------
    ArxModel
        A unchanged, B multiplied by ratio^2.

    Raises
    ------
    ValueError
        If `ratio` is not finite and positive.
    """
    if not (np.isfinite(ratio) and ratio > 0):
        raise ValueError(f"velocity ratio U'/U must be a finite number > 0, got {ratio}")
    return ArxModel(model.A, model.B * ratio ** 2)


@dataclass(frozen=True)
class VelocityScaledSurrogate:
    """A structure (M, C, K, its hold and force input) and the ARX surrogate identified at velocity
    `velocity` [m/s] and step `dt` [s]: G_sa at any density and velocity of the same Mach number.

    The time step follows the velocity (dt' = dt U / U'), so that the surrogate's steps stay the
    identified ones; the structure is discretized exactly at each dt'.

    Parameters
    ----------
    M, C, K : numpy.ndarray, shape (N, N)
        The generalized mass, damping and stiffness matrices.
    arx : ArxModel
        The surrogate identified at `velocity`.
    velocity : float
        The identification's velocity U [m/s].
    dt : float
        The identification's step [s].
    hold : str, optional
        The structure's hold ("foh" by default).
    force_input : numpy.ndarray, optional
        The force's input matrix P (the identity by default).
    neutral_rate : float, optional
        Roots with |s| below it [1/s] are a free body's neutral motions, left out of the growth and
        the frequency (aeroelastic.rigid_body; 0 without rigid-body modes).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    arx: ArxModel
    velocity: float
    dt: float
    hold: str = "foh"
    force_input: np.ndarray | None = None
    neutral_rate: float = 0.0

    def __repr__(self) -> str:
        return (f"VelocityScaledSurrogate(identified at U = {self.velocity:g} m/s, dt = {self.dt:g} s, "
                f"N = {len(self.M)}, na = {self.arx.na}, nb = {self.arx.nb})")

    def step(self, velocity: float) -> float:
        """dt' [s] at the velocity.

        Parameters
        ----------
        velocity : float
            U' [m/s].

        Returns
        -------
        float
        """
        return self.dt * self.velocity / velocity

    def matrix_at(self, velocity: float):
        """density -> G_sa at the velocity: the structure discretized and the surrogate scaled once, for
        a search over densities.

        Parameters
        ----------
        velocity : float
            U' [m/s].

        Returns
        -------
        callable
            density [kg/m^3] -> G_sa.
        """
        structure = coupled.discretize_structure(self.M, self.C, self.K, self.step(velocity), self.hold,
                                                 self.force_input)
        aero = coupled.AeroStateSpace.from_arx(*scaled_arx(self.arx, velocity / self.velocity).state_space())
        return lambda density: coupled.coupled_matrix(structure, aero, density)

    def matrix(self, density: float, velocity: float) -> np.ndarray:
        """G_sa at the density and velocity.

        Parameters
        ----------
        density : float
            [kg/m^3].
        velocity : float
            [m/s].

        Returns
        -------
        numpy.ndarray
        """
        return self.matrix_at(velocity)(density)

    def growth(self, density: float, velocity: float) -> float:
        """max |z| - 1 of G_sa: negative while stable.

        Parameters
        ----------
        density : float
            [kg/m^3].
        velocity : float
            [m/s].

        Returns
        -------
        float
        """
        return float(np.max(np.abs(self._roots(density, velocity))) - 1.0)

    def _roots(self, density: float, velocity: float) -> np.ndarray:
        z = np.linalg.eigvals(self.matrix(density, velocity))
        return z[counted_poles(z, self.step(velocity), self.neutral_rate)]

    def frequency_hz(self, density: float, velocity: float) -> float:
        """The frequency [Hz] of the root of G_sa of largest modulus.

        Parameters
        ----------
        density : float
            [kg/m^3].
        velocity : float
            [m/s].

        Returns
        -------
        float
        """
        z = self._roots(density, velocity)
        s = coupled.discrete_to_continuous(z[np.argmax(np.abs(z))], self.step(velocity))
        return float(abs(s.imag) / (2 * np.pi))


@dataclass(frozen=True)
class VelocityFlutterPoint:
    """The flutter velocity [m/s] at a density [kg/m^3], its frequency [Hz] and how it was found.

    Parameters
    ----------
    velocity : float
        The flutter velocity [m/s].
    density : float
        The density searched at [kg/m^3].
    frequency_hz : float
        The frequency of the critical root [Hz].
    method : str
        What found it.
    """

    velocity: float
    density: float
    frequency_hz: float
    method: str

    def __repr__(self) -> str:
        return (f"VelocityFlutterPoint(velocity={self.velocity:.6g} m/s at rho={self.density:.6g} kg/m^3, "
                f"frequency={self.frequency_hz:.4g} Hz, {self.method})")


def flutter_velocity(surrogate: VelocityScaledSurrogate, density: float, velocities) -> VelocityFlutterPoint:
    """The lowest velocity of the grid's range at which G_sa at `density` loses stability: a scan of
    `velocities`, then Brent's method on max |z| - 1 (coupled.flutter_from_growth).

    Parameters
    ----------
    surrogate : VelocityScaledSurrogate
        The surrogate.
    density : float
        The density [kg/m^3].
    velocities : array_like
        The scan [m/s], increasing.

    Returns
    -------
    VelocityFlutterPoint

    Raises
    ------
    ValueError
        Unstable at the lowest velocity, or stable up to the highest (the message says which).
    """
    point = coupled.flutter_from_growth(lambda u: surrogate.growth(density, u), velocities,
                                        lambda u: surrogate.frequency_hz(density, u),
                                        "arma: roots of G_sa scaled in velocity", xtol=1e-9 * float(np.max(velocities)),
                                        parameter="velocity", parameter_unit="m/s")
    return VelocityFlutterPoint(point.density, float(density), point.frequency_hz, point.method)


def flutter_branch(path_roots, count: int) -> int:
    """Which structural mode flutters: the rank (1-based, by frequency) at the start of a velocity
    path of the branch whose root loses stability at its end.

    The `count` least-damped oscillatory roots at the first velocity start the branches; each is
    followed, velocity by velocity, to the root nearest it in the s-plane (one assignment for all
    branches, so two branches never take the same root). At a coalescence the branches may swap, as
    the modes do; the rank is that of the least-aerodynamic end of the search, which is what a
    reader of the damping curves compares with the natural frequencies. A branch whose root stops
    being oscillatory (fewer roots than branches at a velocity) is lost and cannot be named.

    Parameters
    ----------
    path_roots : sequence of array_like
        The continuous roots s [1/s] of G_sa at each velocity of the search below the flutter
        velocity, in increasing velocity, and last at the flutter velocity.
    count : int
        The structural modes (branches) followed.

    Returns
    -------
    int
        The rank of the branch with the largest real part at the end.

    Raises
    ------
    ValueError
        If the first velocity has fewer than `count` oscillatory roots.
    """
    def oscillatory(s):
        s = np.asarray(s)
        return s[s.imag > 1e-9]

    start = oscillatory(path_roots[0])
    if len(start) < count:
        raise ValueError(f"{len(start)} oscillatory roots of G_sa at the search's lowest velocity, fewer than the "
                         f"{count} modes")
    start = start[np.argsort(-start.real / np.abs(start))[:count]]  # the least damped: damping ratio -Re s / |s|
    branches = start[np.argsort(start.imag)]
    for s in path_roots[1:]:
        candidates = oscillatory(s)
        followed = np.isfinite(branches.real)
        rows, columns = linear_sum_assignment(np.abs(branches[followed, None] - candidates[None, :]))
        # a branch left without an oscillatory root (fewer roots than branches: it went real) stays
        # lost, so it cannot be named, and the others keep their ranks
        moved = np.full(len(branches), complex(-np.inf, 0.0))
        moved[np.flatnonzero(followed)[rows]] = candidates[columns]
        branches = moved
    return int(np.argmax(branches.real)) + 1
