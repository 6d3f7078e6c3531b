"""``[structure] model = "typical_section"``: the pitch-plunge section (typical_section.py) as a
structural model of the procedure, with an optional trailing-edge flap and its actuator (the
[flap], [actuator] and [control] sections are ase/schema.py's; the section takes them)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import CaseError
from ..schema import REQUIRED, Number, each, finite_number, in_range, positive_at_most, validate_section
from ..geometry.bodies import RigidSection
from ..geometry.rigid_motion import pitch_shape
from .base import register_structural_model
from .typical_section import COORDINATES, FLAP, TypicalSection, piston_matrices  # closed_form_system

__all__ = ["SectionStructure", "TypicalSectionKind", "SECTIONS"]

SECTIONS = {
    "typical_section": {
        "semichord": (Number, REQUIRED, positive_at_most(1e3, "m")),
        "elastic_axis": (Number, REQUIRED, in_range(-10.0, 10.0)),  # on the chord (-1, 1) unless off_chord
        "x_alpha": (Number, REQUIRED, in_range(-10.0, 10.0)),
        "r_alpha_squared": (Number, REQUIRED, positive_at_most(1e3, "semichords squared")),
        "plunge_frequency_hz": (Number, REQUIRED, positive_at_most(1e5, "Hz")),
        "pitch_frequency_hz": (Number, REQUIRED, positive_at_most(1e5, "Hz")),
        "mass_per_span": (Number, REQUIRED, positive_at_most(1e9, "kg/m")),
        "off_chord": (bool, False, None),  # true: the elastic axis or the centre of mass may lie off the chord
        "damping_ratios": (list, [0.0, 0.0], each(finite_number(lambda x: (0 <= x < 1, "must be in [0, 1)")))),
    },
}


def section_geometry(section: TypicalSection, flapped: bool) -> RigidSection:
    """The section as the aerodynamic side sees it: chord 2b, pitch axis at (1 + a) / 2 of the chord."""
    return RigidSection(2.0 * section.semichord, (1.0 + section.elastic_axis) / 2.0, flapped)


@dataclass(frozen=True)
class SectionStructure:
    """A built typical section: its matrices, coordinates, geometry and rigid shapes.

    Parameters
    ----------
    section : TypicalSection
        The section's structural data.
    hinge : float or None
        x of the flap hinge from mid-chord [m], or None without a flap.
    """

    section: TypicalSection
    hinge: float | None   # x of the flap hinge from mid-chord [m], or None without a flap

    @property
    def coordinates(self) -> tuple:
        return COORDINATES + ((FLAP,) if self.hinge is not None else ())

    @property
    def total_mass(self) -> float:
        """[kg/m]: the section's mass per unit span."""
        return self.section.mass_per_span

    def matrices(self):
        """Generalized mass, damping and stiffness of [h, alpha] (TypicalSection.matrices).

        Without the flap's row: a commanded flap's actuator rows are added by step 0
        (structure.actuators.Actuators.augment).

        Returns
        -------
        M, C, K : ndarray, shape (2, 2)
        """
        return self.section.matrices()

    @property
    def geometry(self) -> RigidSection:
        return section_geometry(self.section, self.hinge is not None)

    def surface_modes(self, points, normals):
        """Rigid plunge (down) and pitch (nose up about the elastic axis), and the flap's rotation aft
        of its hinge, at points (x from mid-chord, y, z up).

        The pitch and the flap turn about axes along y at z = 0; the flap moves the points at or
        aft of the hinge (x >= hinge) only.

        Parameters
        ----------
        points : array_like, shape (P, 3)
            Surface points [m], x from mid-chord (aft), y spanwise, z up.
        normals : array_like, shape (P, 3)
            Their unit normals, out of the body.

        Returns
        -------
        phi, dnormal : ndarray, shape (P, N, 3)
            Displacement [m per coordinate unit] and normal change per unit of h, alpha (and beta).
        """
        points, normals = np.asarray(points, float), np.asarray(normals, float)
        ab = self.section.elastic_axis * self.section.semichord
        pivots = [None, ab] + ([self.hinge] if self.hinge is not None else [])
        phi, dnormal = np.zeros((len(points), len(pivots), 3)), np.zeros((len(points), len(pivots), 3))
        phi[:, 0, 2] = -1.0
        for k, pivot in enumerate(pivots[1:], start=1):
            moving = np.ones(len(points), bool) if k == 1 else points[:, 0] >= pivot
            pitch, turn = pitch_shape(points, normals, (pivot, 0.0))
            phi[moving, k], dnormal[moving, k] = pitch[moving], turn[moving]
        return phi, dnormal

    def __repr__(self) -> str:
        return f"SectionStructure({self.section}, flap hinge {self.hinge})"


class TypicalSectionKind:
    """The registry entry of the typical section."""

    name = "typical_section"
    sections = tuple(SECTIONS)
    takes_flap = True  # a case of it may have [flap] (and [actuator], [control]: ase/schema.py)

    def validate_sections(self, raw: dict, source: str) -> dict:
        """Its [typical_section], checked, with defaults filled in.

        Parameters
        ----------
        raw : dict
            The parsed case.
        source : str
            The case file.

        Returns
        -------
        dict
            {"typical_section": its validated keys}.

        Raises
        ------
        CaseError
            If a key is missing, unknown or out of range.
        """
        return {name: validate_section(name, keys, raw.get(name, {}), source) for name, keys in SECTIONS.items()}

    def coordinate_count(self, sections: dict) -> int:
        """N: h and alpha, and the flap's beta with a [flap].

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        int
        """
        return 2 + ("flap" in sections)

    def commanded_count(self, sections: dict) -> int:
        """How many coordinates are commanded: 1 with a [flap] (its deflection), else 0.

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        int
        """
        return int("flap" in sections)

    def check(self, sections: dict, source: str) -> None:
        """Physical checks before any computation: a positive definite mass matrix, the elastic axis
        and the centre of mass on the chord (unless off_chord = true), one damping ratio a free coordinate.

        Parameters
        ----------
        sections : dict
            The case's validated sections.
        source : str
            The case file, for the messages.

        Raises
        ------
        CaseError
            If r_alpha_squared <= x_alpha^2, the elastic axis or the centre of mass is off the chord
            (-1, 1) semichords without off_chord, or damping_ratios does not have one entry per free
            coordinate.
        """
        s = sections["typical_section"]
        a, x_alpha, r2 = s["elastic_axis"], s["x_alpha"], s["r_alpha_squared"]
        if r2 <= x_alpha**2:
            raise CaseError(f"{source}: [typical_section] r_alpha_squared = {r2:g} must exceed x_alpha^2 = "
                            f"{x_alpha**2:g} (x_alpha = {x_alpha:g}): the mass matrix [[m, m x_a b], [m x_a b, "
                            f"m r_a^2 b^2]] is not positive definite otherwise")
        if not s["off_chord"]:
            for what, x in (("the elastic axis (elastic_axis)", a), ("the centre of mass (elastic_axis + x_alpha)",
                                                                    a + x_alpha)):
                if not -1.0 < x < 1.0:
                    raise CaseError(f"{source}: [typical_section] {what} = {x:g} semichords from mid-chord is off "
                                    "the chord (-1, 1); set off_chord = true if that is meant")
        n_free = self.coordinate_count(sections) - self.commanded_count(sections)
        given = len(sections["typical_section"]["damping_ratios"])
        if given != n_free:
            raise CaseError(f"{source}: [typical_section] damping_ratios has {given} entries, the case has "
                            f"{n_free} free (force-driven) coordinates")

    def default_outputs(self, sections: dict) -> tuple:
        """Without [outputs]: the deflection and twist at the elastic axis (-h and alpha: plunge and pitch).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        tuple of outputs.OutputPoint
            One point, "elastic_axis", at x = a b, y = 0, with every quantity.
        """
        from .outputs import QUANTITIES, OutputPoint
        s = sections["typical_section"]
        return (OutputPoint("elastic_axis", s["elastic_axis"] * s["semichord"], 0.0, tuple(QUANTITIES)),)

    def output_point_error(self, sections: dict, x: float, y: float) -> str | None:
        """Why (x, y) is not a point of the section (None if it is): on the chord, y = 0 (a 2D section).

        Parameters
        ----------
        sections : dict
            The case's validated sections.
        x : float
            Chordwise position from mid-chord [m] (the chord is -b .. b, to a relative 1e-9).
        y : float
            Spanwise position [m]: must be 0.

        Returns
        -------
        str or None
        """
        b = sections["typical_section"]["semichord"]
        if y != 0.0:
            return "a typical section is two-dimensional: y must be 0"
        if not -b * (1 + 1e-9) <= x <= b * (1 + 1e-9):
            return f"the chord spans x = {-b:g} .. {b:g} m from mid-chord"
        return None

    def natural_frequencies_hz(self, sections: dict) -> np.ndarray:
        """The coupled natural frequencies of the section in vacuum (known before any computation).

        They do not depend on the mass, which is taken as 1 kg/m here so that a mass of 1e-300
        kg/m does not underflow (check_coupled_roots judges the mass against the air).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        ndarray, shape (2,)
            The frequencies of plunge and pitch coupled by the static moment [Hz], undamped, in
            the order numpy's eigenvalue solver gives them (not sorted).

        Raises
        ------
        CaseError
            If the mass matrix is singular.
        """
        s = sections["typical_section"]
        section = TypicalSection(s["semichord"], s["elastic_axis"], s["x_alpha"], s["r_alpha_squared"],
                                 s["plunge_frequency_hz"], s["pitch_frequency_hz"], 1.0)
        M, _, K = section.matrices()
        try:
            return np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(M, K)))) / (2 * np.pi)
        except np.linalg.LinAlgError as error:  # check() has refused a singular mass matrix already
            raise CaseError(f"[typical_section]: the section's frequencies cannot be computed: {error}") from None

    def closed_form_system(self, sections: dict):
        """(M, C, K, E, D, P) of the case's open loop before step 0, as step 0 builds them.

        As aeroelastic.model.make_model does: the section, the flap's actuator rows, piston theory's
        fa = rho (E q + D qdot) at [flow] and P the force input; for preflight.check_coupled_roots.

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        M, C, K : ndarray, shape (N, N)
            The structure's matrices, with the actuator's rows when the case has an [actuator].
        E, D : ndarray, shape (N, N)
            Piston theory's stiffness and damping terms (per unit density).
        P : ndarray, shape (N, N)
            The force input: the identity, or zero on the commanded coordinate with an actuator.
        """
        from .actuators import Actuators
        s, flow = sections["typical_section"], sections["flow"]
        section = TypicalSection(s["semichord"], s["elastic_axis"], s["x_alpha"], s["r_alpha_squared"],
                                 s["plunge_frequency_hz"], s["pitch_frequency_hz"], s["mass_per_span"],
                                 tuple(s["damping_ratios"]))
        hinge = section.hinge_position(sections["flap"]["hinge"]) if "flap" in sections else None
        M, C, K = section.matrices()
        E, D = piston_matrices(section, flow["mach"], flow["speed_of_sound"], hinge)
        P = np.eye(len(M))
        if "actuator" in sections:
            a = sections["actuator"]
            actuators = Actuators(len(M), a["frequency_hz"], a["damping_ratio"], a["stroke"], a["rate_limit"])
            M, C, K = actuators.augment(M, C, K)
            P = actuators.force_input
        return M, C, K, E, D, P

    def density_note(self, sections: dict, rho: float) -> str:
        """What a density means for the section: its mass ratio m / (pi rho b^2) (for messages).

        Parameters
        ----------
        sections : dict
            The case's validated sections.
        rho : float
            The air's density [kg/m^3].

        Returns
        -------
        str
            A parenthesis to append to a message, starting with a space.
        """
        s = sections["typical_section"]
        mass_ratio = s["mass_per_span"] / (math.pi * rho * s["semichord"] ** 2)
        return (f" ([typical_section] mass_per_span = {s['mass_per_span']:g} kg/m is a mass ratio m / (pi rho b^2) = "
                f"{mass_ratio:.3g} there; wings in air have about 10 to a few hundred)")

    def flutter_note(self, sections: dict, rho: float) -> str:
        """What sets where the section flutters: its frequency and mass ratios (for messages).

        Parameters
        ----------
        sections : dict
            The case's validated sections.
        rho : float
            The air's density [kg/m^3].

        Returns
        -------
        str
            A parenthesis to append to a message, starting with a space.
        """
        s = sections["typical_section"]
        mass_ratio = s["mass_per_span"] / (math.pi * rho * s["semichord"] ** 2)
        return (f" (the flutter density follows [typical_section] pitch_frequency_hz / plunge_frequency_hz = "
                f"{s['pitch_frequency_hz']:g} / {s['plunge_frequency_hz']:g} Hz and the mass ratio m / (pi rho b^2), "
                f"{mass_ratio:.3g} at {rho:g} kg/m^3)")

    def geometry(self, sections: dict) -> RigidSection:
        """A rigid section (aero.cfd_wall meshes it at unit chord and moves its wall in plunge and pitch).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        geometry.bodies.RigidSection
            Chord 2b, the pitch axis at (1 + a) / 2 of the chord, flapped with a [flap].
        """
        s = sections["typical_section"]
        return RigidSection(2.0 * s["semichord"], (1.0 + s["elastic_axis"]) / 2.0, "flap" in sections)

    def build(self, case) -> SectionStructure:
        """Step 0: the section of a validated case, with its flap's hinge if it has a [flap].

        Parameters
        ----------
        case : case.Case
            The validated case.

        Returns
        -------
        SectionStructure
        """
        s = case["typical_section"]
        section = TypicalSection(s["semichord"], s["elastic_axis"], s["x_alpha"], s["r_alpha_squared"],
                                 s["plunge_frequency_hz"], s["pitch_frequency_hz"], s["mass_per_span"],
                                 tuple(s["damping_ratios"]))
        flap = case.sections.get("flap")
        hinge = section.hinge_position(flap["hinge"]) if flap else None
        return SectionStructure(section, hinge)

    def __repr__(self) -> str:
        return f"TypicalSectionKind(sections {list(self.sections)})"


TYPICAL_SECTION = register_structural_model(TypicalSectionKind())
