"""Trapezoidal wing planforms: chords, leading edge and points over the span, the half thickness of
a wing of an airfoil's section, and the quadrature points of both faces.

Coordinates: x streamwise (aft), y spanwise from the root (y = 0), z up. The mid-surface lies in
z = 0; the thickness at (x, y) is the airfoil's at the local chord fraction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Planform", "chordwise_stations", "half_thickness", "surface_points"]


@dataclass(frozen=True)
class Planform:
    """A trapezoidal wing: chords at root and tip, semispan, sweep of the quarter-chord line.

    Parameters
    ----------
    root_chord : float
        The chord at y = 0 [m], > 0.
    tip_chord : float
        The chord at y = semispan [m], > 0.
    semispan : float
        The span from root to tip [m], > 0.
    quarter_chord_sweep_deg : float, optional
        The sweep of the quarter-chord line [deg], in (-80, 80); 0 by default.

    Raises
    ------
    ValueError
        If a length is not positive or the sweep is out of range.
    """

    root_chord: float
    tip_chord: float
    semispan: float
    quarter_chord_sweep_deg: float = 0.0

    def __post_init__(self):
        for key in ("root_chord", "tip_chord", "semispan"):
            value = getattr(self, key)
            if not value > 0:
                raise ValueError(f"{key} = {value} must be positive")
        if not -80 < self.quarter_chord_sweep_deg < 80:
            raise ValueError(f"quarter_chord_sweep_deg = {self.quarter_chord_sweep_deg} must be in (-80, 80)")

    def chord(self, y):
        """The local chord at span station y [m], linear from root to tip.

        Parameters
        ----------
        y : float or array_like
            Span station(s) [m].

        Returns
        -------
        float or numpy.ndarray
        """
        return self.root_chord + (self.tip_chord - self.root_chord) * np.asarray(y) / self.semispan

    def leading_edge(self, y):
        """x of the leading edge at span station y [m].

        Parameters
        ----------
        y : float or array_like
            Span station(s) [m].

        Returns
        -------
        float or numpy.ndarray
        """
        quarter = 0.25 * self.root_chord + np.asarray(y) * np.tan(np.radians(self.quarter_chord_sweep_deg))
        return quarter - 0.25 * self.chord(y)

    def point(self, xi, eta):
        """(x, y) of chord fraction xi at span fraction eta.

        Parameters
        ----------
        xi : float or array_like
            Chord fraction(s), 0 at the leading edge, 1 at the trailing edge.
        eta : float or array_like
            Span fraction(s), 0 at the root, 1 at the tip.

        Returns
        -------
        x, y : numpy.ndarray
            The point(s) [m].
        """
        y = np.asarray(eta) * self.semispan
        return self.leading_edge(y) + np.asarray(xi) * self.chord(y), y

    @property
    def area(self) -> float:
        return 0.5 * (self.root_chord + self.tip_chord) * self.semispan


def chordwise_stations(count: int) -> np.ndarray:
    """count + 1 chord fractions, clustered at both edges (cosine), where the thickness changes fastest.

    Parameters
    ----------
    count : int
        The number of chordwise intervals.

    Returns
    -------
    numpy.ndarray, shape (count + 1,)
    """
    return 0.5 * (1 - np.cos(np.pi * np.arange(count + 1) / count))


def half_thickness(planform: Planform, thickness, x, y) -> np.ndarray:
    """Half the section thickness at (x, y) [m] (zero outside the chord).

    Parameters
    ----------
    planform : Planform
        The wing.
    thickness : callable
        The section's full thickness / chord as a function of the chord fraction.
    x, y : float or array_like
        The point(s) [m].

    Returns
    -------
    numpy.ndarray
    """
    xi = np.clip((np.asarray(x) - planform.leading_edge(y)) / planform.chord(y), 0.0, 1.0)
    return 0.5 * thickness(xi) * planform.chord(y)


def surface_points(planform: Planform, thickness, chordwise: int, spanwise: int) -> dict[str, np.ndarray]:
    """Aerodynamic surface quadrature of both faces: centres of a chordwise x spanwise panelling with
    their face areas (the planform panel over |n_z|), outward unit normals and z = +-t/2.

    The face z = +-h(x, y) has the outward normal (-h_x, -h_y, +-1) / |.| (the x and y slopes by
    central differences of the thickness), so both faces lean forward at the leading edge.

    Parameters
    ----------
    planform : Planform
        The wing.
    thickness : callable
        The section's full thickness / chord as a function of the chord fraction.
    chordwise : int
        Panels along the chord (cosine-spaced, `chordwise_stations`).
    spanwise : int
        Panels along the span (evenly spaced).

    Returns
    -------
    dict of str to numpy.ndarray
        ``points`` (2 chordwise spanwise, 3) [m], upper face first; ``normal`` of the same shape;
        ``area`` (2 chordwise spanwise,) [m^2].
    """
    xi = chordwise_stations(chordwise)
    eta = np.linspace(0.0, 1.0, spanwise + 1)
    XI, ETA = np.meshgrid(0.5 * (xi[1:] + xi[:-1]), 0.5 * (eta[1:] + eta[:-1]), indexing="ij")
    x, y = planform.point(XI, ETA)
    area = (np.diff(xi)[:, None] * planform.chord(y)) * (np.diff(eta)[None, :] * planform.semispan)
    half = half_thickness(planform, thickness, x, y)
    step = 1e-6 * planform.root_chord
    hx = (half_thickness(planform, thickness, x + step, y) - half_thickness(planform, thickness, x - step, y)) / (2 * step)
    hy = (half_thickness(planform, thickness, x, y + step) - half_thickness(planform, thickness, x, y - step)) / (2 * step)
    # the face's own area: the planform projection divided by |n_z| = 1 / |(-h_x, -h_y, 1)|
    stretch = np.sqrt(1.0 + hx**2 + hy**2)
    points, normals = [], []
    for face in (+1.0, -1.0):
        n = np.stack([-hx, -hy, np.full_like(hx, face)], axis=-1)
        normals.append((n / stretch[..., None]).reshape(-1, 3))
        points.append(np.stack([x, y, face * half], axis=-1).reshape(-1, 3))
    return dict(points=np.vstack(points), normal=np.vstack(normals), area=np.concatenate([(area * stretch).ravel()] * 2))
