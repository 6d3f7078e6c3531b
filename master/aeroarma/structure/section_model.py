"""``[structure] model = "typical_section"``: the pitch-plunge section (typical_section.py) as a
structural model of the procedure, with an optional trailing-edge flap and its actuator."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import CaseError
from ..enums import MEASUREMENTS
from ..schema import (REQUIRED, Number, each, finite_number, in_range, non_negative, one_of, positive,
                      positive_at_most, validate_section)
from ..defaults import ENVELOPE_WINDOW
from ..geometry.bodies import RigidSection
from ..geometry.rigid_motion import pitch_shape
from .base import register_structural_model
from .typical_section import COORDINATES, FLAP, TypicalSection, piston_matrices

__all__ = ["SectionStructure", "TypicalSectionKind", "SECTIONS", "check_windows"]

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
    # a trailing-edge flap on the typical section, its actuator, and the control design (aeroarma ase)
    "flap": {
        "hinge": (Number, 0.8, in_range(0.05, 0.95)),  # fraction of the chord from the leading edge
    },
    "actuator": {
        "frequency_hz": (Number, 50.0, positive),
        "damping_ratio": (Number, 0.7, positive),
        "stroke": (Number, 0.2618, positive),       # rad (15 deg)
        "rate_limit": (Number, 3.491, positive),    # rad/s (200 deg/s)
    },
    "control": {
        "design_density_factor": (Number, 1.3, in_range(1.0, 100.0)),
        "measurements": (str, "q_qdot", one_of(*MEASUREMENTS)),
        "control_weight": (Number, 1e5, positive),
        "force_noise": (Number, 1.0, positive),
        "input_noise": (Number, 100.0, non_negative),
        "measurement_noise": (Number, 1e-6, positive),
        "switch_on_time": (Number, 1.0, non_negative),
        "response_density_factor": (Number, 1.1, positive),
        "response_duration": (Number, 3.0, positive),  # its steps are in the memory estimate
        "disturbance": (list, None, each(finite_number())),
        "max_density_factor": (Number, 3.0, lambda x: (math.isfinite(x) and x > 1, "must be finite and > 1")),
        "density_points": (int, 300, in_range(10, 100_000)),
    },
}
# sections that exist only with [flap] (filled with their defaults when it is there)
FLAP_SECTIONS = ("flap", "actuator", "control")


def check_windows(config: dict, window: float = ENVELOPE_WINDOW, source: str = "") -> None:
    """The [control] envelope windows must fit: two before the switch-on, one after it."""
    t_on, duration = config["switch_on_time"], config["response_duration"]
    if not 2 * window <= t_on <= duration - window:
        raise CaseError(f"{source}{': ' if source else ''}[control] switch_on_time = {t_on:g} s must lie in [{2 * window:g}, {duration - window:g}] s "
                         f"(response_duration = {duration:g} s): the envelope is compared over {window:g} s windows "
                         "before and after it")


def section_geometry(section: TypicalSection, flapped: bool) -> RigidSection:
    """The section as the aerodynamic side sees it: chord 2b, pitch axis at (1 + a) / 2 of the chord."""
    return RigidSection(2.0 * section.semichord, (1.0 + section.elastic_axis) / 2.0, flapped)


@dataclass(frozen=True)
class SectionStructure:
    """A built typical section: its matrices, coordinates, surface and exact piston theory."""

    section: TypicalSection
    hinge: float | None   # x of the flap hinge from mid-chord [m], or None without a flap
    panels: int           # chordwise panels of piston.fmu's quadrature

    @property
    def coordinates(self) -> tuple:
        return COORDINATES + ((FLAP,) if self.hinge is not None else ())

    @property
    def total_mass(self) -> float:
        """[kg/m]: the section's mass per unit span."""
        return self.section.mass_per_span

    def matrices(self):
        return self.section.matrices()

    def piston_surface(self) -> dict[str, np.ndarray]:
        return self.section.surface_points(self.panels, self.hinge)

    @property
    def geometry(self) -> RigidSection:
        return section_geometry(self.section, self.hinge is not None)

    def surface_modes(self, points, normals):
        """Rigid plunge (down) and pitch (nose up about the elastic axis), and the flap's rotation aft
        of its hinge, at points (x from mid-chord, y, z up)."""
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

    def exact_aero(self, mach: float, speed_of_sound: float):
        # closed-form chord integrals, independent of the surface quadrature of piston.fmu
        return piston_matrices(self.section, mach, speed_of_sound, self.hinge)

    def __repr__(self) -> str:
        return f"SectionStructure({self.section}, flap hinge {self.hinge})"


class TypicalSectionKind:
    """The registry entry of the typical section."""

    name = "typical_section"
    sections = tuple(SECTIONS)

    def validate_sections(self, raw: dict, source: str) -> dict:
        out = {}
        for name, keys in SECTIONS.items():
            if name in FLAP_SECTIONS and "flap" not in raw:
                if name in raw:
                    raise CaseError(f"{source}: section [{name}] needs a [flap] section (the control surface)")
                continue
            out[name] = validate_section(name, keys, raw.get(name, {}), source)
        return out

    def coordinate_count(self, sections: dict) -> int:
        return 2 + ("flap" in sections)

    def commanded_count(self, sections: dict) -> int:
        return int("flap" in sections)

    def check(self, sections: dict, source: str) -> None:
        """Physical checks before any computation: a positive definite mass matrix, the elastic axis
        and the centre of mass on the chord (unless off_chord = true), one damping ratio a coordinate."""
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
        if "control" in sections:
            check_windows(sections["control"], source=source)
        n_free = self.coordinate_count(sections) - self.commanded_count(sections)
        given = len(sections["typical_section"]["damping_ratios"])
        if given != n_free:
            raise CaseError(f"{source}: [typical_section] damping_ratios has {given} entries, the case has "
                            f"{n_free} free (force-driven) coordinates")

    def default_outputs(self, sections: dict) -> tuple:
        """Without [outputs]: the deflection and twist at the elastic axis (-h and alpha: plunge and pitch)."""
        from .outputs import QUANTITIES, OutputPoint
        s = sections["typical_section"]
        return (OutputPoint("elastic_axis", s["elastic_axis"] * s["semichord"], 0.0, tuple(QUANTITIES)),)

    def output_point_error(self, sections: dict, x: float, y: float) -> str | None:
        """Why (x, y) is not a point of the section (None if it is): on the chord, y = 0 (a 2D section)."""
        b = sections["typical_section"]["semichord"]
        if y != 0.0:
            return "a typical section is two-dimensional: y must be 0"
        if not -b * (1 + 1e-9) <= x <= b * (1 + 1e-9):
            return f"the chord spans x = {-b:g} .. {b:g} m from mid-chord"
        return None

    def natural_frequencies_hz(self, sections: dict) -> np.ndarray:
        """The coupled natural frequencies of the section in vacuum (known before any computation).
        They do not depend on the mass, which is taken as 1 kg/m here so that a mass of 1e-300
        kg/m does not underflow (check_coupled_roots judges the mass against the air)."""
        s = sections["typical_section"]
        section = TypicalSection(s["semichord"], s["elastic_axis"], s["x_alpha"], s["r_alpha_squared"],
                                 s["plunge_frequency_hz"], s["pitch_frequency_hz"], 1.0)
        M, _, K = section.matrices()
        try:
            return np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(M, K)))) / (2 * np.pi)
        except np.linalg.LinAlgError as error:  # check() has refused a singular mass matrix already
            raise CaseError(f"[typical_section]: the section's frequencies cannot be computed: {error}") from None

    def closed_form_system(self, sections: dict):
        """(M, C, K, E, D, P) of the case's open loop before step 0, as step 0 builds them
        (aeroelastic.model.make_model: the section, the flap's actuator rows, piston theory's
        fa = rho (E q + D qdot) at [flow] and P the force input): for preflight.check_coupled_roots."""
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
        """What a density means for the section: its mass ratio m / (pi rho b^2) (for messages)."""
        s = sections["typical_section"]
        mass_ratio = s["mass_per_span"] / (math.pi * rho * s["semichord"] ** 2)
        return (f" ([typical_section] mass_per_span = {s['mass_per_span']:g} kg/m is a mass ratio m / (pi rho b^2) = "
                f"{mass_ratio:.3g} there; wings in air have about 10 to a few hundred)")

    def flutter_note(self, sections: dict, rho: float) -> str:
        """What sets where the section flutters: its frequency and mass ratios (for messages)."""
        s = sections["typical_section"]
        mass_ratio = s["mass_per_span"] / (math.pi * rho * s["semichord"] ** 2)
        return (f" (the flutter density follows [typical_section] pitch_frequency_hz / plunge_frequency_hz = "
                f"{s['pitch_frequency_hz']:g} / {s['plunge_frequency_hz']:g} Hz and the mass ratio m / (pi rho b^2), "
                f"{mass_ratio:.3g} at {rho:g} kg/m^3)")

    def geometry(self, sections: dict) -> RigidSection:
        """A rigid section (aero.cfd_wall meshes it at unit chord and moves its wall in plunge and pitch)."""
        s = sections["typical_section"]
        return RigidSection(2.0 * s["semichord"], (1.0 + s["elastic_axis"]) / 2.0, "flap" in sections)

    def build(self, case) -> SectionStructure:
        s = case["typical_section"]
        section = TypicalSection(s["semichord"], s["elastic_axis"], s["x_alpha"], s["r_alpha_squared"],
                                 s["plunge_frequency_hz"], s["pitch_frequency_hz"], s["mass_per_span"],
                                 tuple(s["damping_ratios"]))
        flap = case.sections.get("flap")
        hinge = section.hinge_position(flap["hinge"]) if flap else None
        return SectionStructure(section, hinge, case["aerodynamics"]["panels"])

    def __repr__(self) -> str:
        return f"TypicalSectionKind(sections {list(self.sections)})"


TYPICAL_SECTION = register_structural_model(TypicalSectionKind())
