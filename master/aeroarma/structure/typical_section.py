"""The pitch-plunge typical section: a flat plate of chord 2b in a supersonic stream, optionally with a
trailing-edge flap.

Coordinates (per unit span): q = [h, alpha] (and beta with a flap), h the plunge of the elastic axis
(positive down), alpha the pitch (positive nose up), beta the flap deflection (positive trailing edge
down); x is the chordwise coordinate from mid-chord (positive aft), the elastic axis at x = a b, the
hinge at x = x_h. A plate point at x moves down by h + (x - a b) alpha (+ (x - x_h) beta aft of x_h).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["TypicalSection", "piston_matrices", "COORDINATES", "FLAP"]


@dataclass(frozen=True)
class TypicalSection:
    """Structural data of the section (SI, per unit span).

    Parameters
    ----------
    semichord : float
        b, half the chord [m].
    elastic_axis : float
        a, the elastic axis at x = a b from mid-chord (a = -0.2: 10% of the chord ahead of
        mid-chord) [semichords].
    x_alpha : float
        Distance of the centre of mass aft of the elastic axis [semichords].
    r_alpha_squared : float
        Squared radius of gyration about the elastic axis [semichords squared].
    plunge_frequency_hz : float
        Uncoupled natural frequency in plunge [Hz].
    pitch_frequency_hz : float
        Uncoupled natural frequency in pitch [Hz].
    mass_per_span : float
        Mass per unit span [kg/m].
    damping_ratios : tuple of float, optional
        Structural damping ratios of the uncoupled plunge and pitch (of critical), none by default.
    """

    semichord: float
    elastic_axis: float
    x_alpha: float
    r_alpha_squared: float
    plunge_frequency_hz: float
    pitch_frequency_hz: float
    mass_per_span: float
    damping_ratios: tuple[float, float] = (0.0, 0.0)

    @property
    def static_moment(self) -> float:
        return self.mass_per_span * self.x_alpha * self.semichord

    @property
    def pitch_inertia(self) -> float:
        return self.mass_per_span * self.r_alpha_squared * self.semichord**2

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Generalized mass, damping and stiffness of [h, alpha].

        Returns
        -------
        M, C, K : ndarray, shape (2, 2)
            M = [[m, S], [S, I]] with the static moment S = m x_alpha b and the inertia
            I = m r_alpha^2 b^2 about the elastic axis; K and C diagonal, from the uncoupled
            frequencies and damping ratios on m and I (per unit span, SI).
        """
        m, s, i = self.mass_per_span, self.static_moment, self.pitch_inertia
        w = 2 * np.pi * np.array([self.plunge_frequency_hz, self.pitch_frequency_hz])
        uncoupled_mass = np.array([m, i])
        M = np.array([[m, s], [s, i]])
        K = np.diag(uncoupled_mass * w**2)
        C = np.diag(2 * np.asarray(self.damping_ratios) * uncoupled_mass * w)
        return M, C, K

    def hinge_position(self, hinge_chord_fraction: float) -> float:
        """x of a hinge at the given fraction of the chord from the leading edge.

        Parameters
        ----------
        hinge_chord_fraction : float
            The hinge's position as a fraction of the chord from the leading edge (0.75: at three
            quarters of the chord).

        Returns
        -------
        float
            Its x from mid-chord, positive aft [m].
        """
        return self.semichord * (2.0 * hinge_chord_fraction - 1.0)

    def shapes(self, hinge: float | None = None) -> list[list[tuple[float, float, np.poly1d]]]:
        """Downward displacement of the plate per unit coordinate, piecewise polynomial in x.

        h: 1; alpha: x - ab; a flap hinged at x = hinge (positive trailing edge down): x - hinge
        aft of the hinge, 0 ahead of it.

        Parameters
        ----------
        hinge : float, optional
            x of the flap hinge from mid-chord [m], or None without a flap.

        Returns
        -------
        list of list of (float, float, numpy.poly1d)
            Per coordinate (h, alpha and the flap's beta with a hinge), its pieces
            (x_from, x_to, polynomial in x) [m per coordinate unit].
        """
        b, ab = self.semichord, self.elastic_axis * self.semichord
        shapes = [[(-b, b, np.poly1d([1.0]))], [(-b, b, np.poly1d([1.0, -ab]))]]
        if hinge is not None:
            shapes.append([(hinge, b, np.poly1d([1.0, -hinge]))])
        return shapes

    def surface_points(self, panels: int = 4, hinge: float | None = None) -> dict[str, np.ndarray]:
        """Wetted-surface quadrature of the plate for piston.fmu: both faces, 2 Gauss points per panel.

        With a flap the panels are split at the hinge (the flap's shape has a kink there), in
        proportion to each side's length, at least one on each side. The integrands of first-order
        piston theory are polynomials of degree <= 2 in x on each side of the hinge, so 2-point
        Gauss is exact. The points themselves are not returned.

        Parameters
        ----------
        panels : int, optional
            Panels along the chord.
        hinge : float, optional
            x of the flap hinge from mid-chord [m], or None without a flap.

        Returns
        -------
        dict of str to ndarray
            ``area`` (points,): the quadrature weights [m^2 per m of span]; ``normal`` (points, 3):
            outward (into the fluid), +z on the upper face (listed first), -z on the lower;
            ``phi`` and ``dnormal`` (points, N, 3): the displacement [m] and the normal change per
            unit of each coordinate.
        """
        b = self.semichord
        if hinge is None:
            edges = np.linspace(-b, b, panels + 1)
        else:  # panels on each side in proportion to its length, at least one
            ahead = min(max(1, round(panels * (hinge + b) / (2 * b))), max(panels - 1, 1))
            edges = np.r_[np.linspace(-b, hinge, ahead + 1), np.linspace(hinge, b, max(panels - ahead, 1) + 1)[1:]]
        centres, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
        gauss = np.array([-1.0, 1.0]) / np.sqrt(3.0)
        x = (centres[:, None] + half[:, None] * gauss[None, :]).ravel()
        w = np.repeat(half, 2)  # Gauss weights are 1 on [-1, 1]
        shapes = self.shapes(hinge)
        area, normal, phi, dnormal = [], [], [], []
        for face in (+1.0, -1.0):  # upper face: normal +z; lower face: normal -z
            for xp, wp in zip(x, w):
                area.append(wp)
                normal.append([0.0, 0.0, face])
                # a downward displacement w(x) is -w z; its slope w' (a rotation +y, nose up) turns
                # the normal by theta x n0 = face w' x_hat
                point_phi, point_dn = [], []
                for pieces in shapes:
                    value = slope = 0.0
                    for lo, hi, poly in pieces:
                        if lo <= xp <= hi:
                            value, slope = poly(xp), poly.deriv()(xp)
                    point_phi.append([0.0, 0.0, -value])
                    point_dn.append([face * slope, 0.0, 0.0])
                phi.append(point_phi)
                dnormal.append(point_dn)
        return dict(area=np.array(area), normal=np.array(normal), phi=np.array(phi),
                    dnormal=np.array(dnormal))


def piston_matrices(section: TypicalSection, mach: float, speed_of_sound: float,
                    hinge: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """First-order piston theory for the plate by exact integration, fa = rho (E q + D qdot).

    With the downward displacement w(x, t) = sum_k phi_k(x) q_k, the pressure jump is
    p_lower - p_upper = 2 rho a (w_t + V w_x), and the generalized forces Q_j = -int (p_l - p_u) phi_j dx:
        E_jk = -2 a V int phi_j phi_k' dx,   D_jk = -2 a int phi_j phi_k dx
    integrated exactly piece by piece (an independent path to the surface quadrature in piston.fmu).
    For pitch and plunge this is, in closed form,
        Q_h     = -4 rho a b (hdot + V alpha - a b alphadot)
        Q_alpha =  4 rho a b^2 (a (hdot + V alpha) - b (1 + 3 a^2) alphadot / 3)
    (a inside the brackets is the elastic axis, outside them the speed of sound).

    Parameters
    ----------
    section : TypicalSection
        The section (its semichord and elastic axis).
    mach : float
        The free-stream Mach number.
    speed_of_sound : float
        The free stream's speed of sound a [m/s].
    hinge : float, optional
        x of the flap hinge from mid-chord [m], or None without a flap.

    Returns
    -------
    E, D : ndarray, shape (N, N)
        The stiffness and damping terms of fa = rho (E q + D qdot), with rho the density [kg/m^3]
        and fa the generalized forces per unit span.
    """
    a_inf, V = speed_of_sound, mach * speed_of_sound
    shapes = section.shapes(hinge)
    n = len(shapes)

    def integral(j, k, derivative):
        total = 0.0
        for lo_j, hi_j, pj in shapes[j]:
            for lo_k, hi_k, pk in shapes[k]:
                lo, hi = max(lo_j, lo_k), min(hi_j, hi_k)
                if hi > lo:
                    antiderivative = (pj * (pk.deriv() if derivative else pk)).integ()
                    total += antiderivative(hi) - antiderivative(lo)
        return total

    E = np.array([[-2 * a_inf * V * integral(j, k, True) for k in range(n)] for j in range(n)])
    D = np.array([[-2 * a_inf * integral(j, k, False) for k in range(n)] for j in range(n)])
    return E, D


COORDINATES = (("h", "m", "m/s", "N/m", "plunge of the elastic axis, positive down"),
               ("alpha", "rad", "rad/s", "N.m/m", "pitch about the elastic axis, positive nose up"))
FLAP = ("beta", "rad", "rad/s", "N.m/m", "trailing-edge flap deflection about its hinge, positive trailing edge down")
