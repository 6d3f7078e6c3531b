"""Commanded coordinates: control surfaces moved by second-order actuators.

A commanded coordinate (a flap's deflection beta) is one more generalized coordinate whose motion is
set by its actuator, not by the forces on it: an ideal, stiff servo carries the hinge moment, so

    beta'' + 2 zeta w beta' + w^2 beta = w^2 delta_cmd

and the aerodynamic force on beta's row is dropped (P = 0 there); the forces beta puts on the free
coordinates stay. The flap is taken massless (its inertia coupling into pitch and plunge is
neglected; docs/decisions.md). structure.fmu holds this as M q'' + C q' + K q = P f + Bc delta_cmd.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Actuators", "MIN_STEPS_PER_CYCLE"]

# steps a cycle an actuator needs: its command is held over each step (preflight.check_actuator)
MIN_STEPS_PER_CYCLE = 8


@dataclass(frozen=True)
class Actuators:
    """Second-order actuators on the last ``count`` coordinates of a model.

    Parameters
    ----------
    free : int
        Number of free (structural) coordinates before the commanded ones.
    frequency_hz : float or array_like, shape (count,)
        The actuators' natural frequencies [Hz].
    damping_ratio : float or array_like, shape (count,)
        Their damping ratios (of critical).
    stroke : float or array_like, shape (count,)
        Position limit (|beta| <= stroke), in the coordinate's unit (rad for a flap).
    rate_limit : float or array_like, shape (count,)
        Rate limit (|beta'| <= rate_limit), in the coordinate's unit per second.

    Raises
    ------
    ValueError
        If a value is not positive and finite, or the four do not have the same count.
    """

    free: int
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    stroke: np.ndarray
    rate_limit: np.ndarray

    def __post_init__(self):
        for name in ("frequency_hz", "damping_ratio", "stroke", "rate_limit"):
            values = np.atleast_1d(np.asarray(getattr(self, name), float))
            object.__setattr__(self, name, values)
            if values.shape != (self.count,) or not np.all(np.isfinite(values)) or not np.all(values > 0):
                raise ValueError(f"actuator {name} must be {self.count} positive finite value(s), got "
                                 f"{values.tolist()} (a zero or negative damping or frequency is an unstable or "
                                 "undefined actuator)")

    @property
    def count(self) -> int:
        return np.atleast_1d(self.frequency_hz).size

    @property
    def commanded(self) -> np.ndarray:
        """0-based indices of the commanded coordinates."""
        return self.free + np.arange(self.count)

    @property
    def n(self) -> int:
        return self.free + self.count

    @property
    def force_input(self) -> np.ndarray:
        """P: the identity on the free coordinates, zero on the commanded ones."""
        return np.diag(np.r_[np.ones(self.free), np.zeros(self.count)])

    @property
    def command_input(self) -> np.ndarray:
        """Bc (n x count): w^2 on each commanded coordinate's row."""
        Bc = np.zeros((self.n, self.count))
        Bc[self.commanded, np.arange(self.count)] = (2 * np.pi * self.frequency_hz) ** 2
        return Bc

    def augment(self, M, C, K) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M, C, K of the free coordinates with the actuators' rows appended (massless surfaces).

        Each actuator's row and column are 1, 2 zeta w and w^2 on the diagonal (w = 2 pi
        frequency_hz [rad/s]) and zero elsewhere: the free coordinates' inertia and stiffness
        do not couple into the commanded ones.

        Parameters
        ----------
        M : array_like, shape (free, free)
            Generalized mass of the free coordinates.
        C : array_like, shape (free, free)
            Their generalized damping.
        K : array_like, shape (free, free)
            Their generalized stiffness.

        Returns
        -------
        M, C, K : ndarray, shape (n, n)
            The matrices of all n = free + count coordinates.
        """
        w = 2 * np.pi * self.frequency_hz
        blocks = []
        for free_block, actuator in ((M, np.ones(self.count)), (C, 2 * self.damping_ratio * w), (K, w**2)):
            full = np.zeros((self.n, self.n))
            full[: self.free, : self.free] = free_block
            full[self.commanded, self.commanded] = actuator
            blocks.append(full)
        return tuple(blocks)

    def check_resolved(self, dt: float) -> None:
        """Check that the step resolves the fastest actuator: its command is held over a step.

        Parameters
        ----------
        dt : float
            The co-simulation step [s].

        Raises
        ------
        ValueError
            If the fastest actuator has fewer than MIN_STEPS_PER_CYCLE steps a cycle at `dt`.
        """
        steps = 1.0 / (self.frequency_hz.max() * dt)
        if steps < MIN_STEPS_PER_CYCLE:
            raise ValueError(f"actuator frequency {self.frequency_hz.max():g} Hz gives {steps:.1f} steps a cycle at "
                             f"dt = {dt:g} s; at least {MIN_STEPS_PER_CYCLE} are needed: lower [actuator] "
                             "frequency_hz or [time] dt")

    def __repr__(self) -> str:
        return (f"Actuators({self.count} on coordinates {(self.commanded + 1).tolist()}, "
                f"{self.frequency_hz.tolist()} Hz, zeta {self.damping_ratio.tolist()}, "
                f"stroke {self.stroke.tolist()}, rate {self.rate_limit.tolist()})")
