"""``[structure] model = "plate_wing"``: the FE plate wing (MITC4, clamped root) as a structural
model: the FE model, its modes, the selection, and the modes on the surface and on a CFD wall."""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from ...enums import FIBRES
from ...errors import CaseError
from ...schema import REQUIRED, Number, each, in_range, is_number, one_of, positive, positive_int, validate_section
from ..base import register_structural_model

from .plate import DOFS_PER_NODE, Material, Modes, PlateMesh, assemble, clamped_dofs, solve_modes
from .modes_files import PLATE_MODES
from ..transfer import SurfaceModes, transfer_modes
from ...geometry.airfoils import airfoil_thickness
from ...geometry.bodies import WingSurface
from ...geometry.coordinate_files import resolved
from ...geometry.planform import Planform, surface_points
from .mesh import wing_mesh

__all__ = ["WingModes", "PlateWingKind", "build_wing_modes", "kept_deflections", "SECTIONS"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class WingModes:
    """The computed modes, the selected ones as a modal structure, and their surface shapes.

    Parameters
    ----------
    planform : geometry.planform.Planform
        The wing's planform.
    mesh : PlateMesh
        The MITC4 mesh of the planform.
    modes : Modes
        Every computed mode.
    selection : ndarray of int
        0-based indices of the modes kept (the generalized coordinates).
    surface : SurfaceModes
        The kept modes on the piston points.
    damping_ratio : float
        Modal damping ratio of every kept mode (of critical).
    total_mass : float
        The plate's and its lumped masses' mass [kg] (the test article's is [boundary] mass).
    wing_surface : geometry.bodies.WingSurface
        The planform and airfoil a CFD half wing must have.
    """

    planform: Planform
    mesh: PlateMesh
    modes: Modes              # every computed mode
    selection: np.ndarray     # 0-based indices of the modes kept
    surface: SurfaceModes     # of the selected modes on the piston points
    damping_ratio: float
    total_mass: float         # [kg]: the plate's and its lumped masses' (the test article's is [boundary] mass)
    wing_surface: WingSurface  # the planform and airfoil a CFD half wing must have

    @property
    def n(self) -> int:
        return len(self.selection)

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Generalized M, C, K of the selected (mass-normalized) modes.

        Returns
        -------
        M, C, K : ndarray, shape (n, n)
            The kept modes' generalized mass and stiffness, and the damping diag(2 zeta w).
        """
        omega2 = self.modes.omega_squared[self.selection]
        M = self.modes.generalized_mass[np.ix_(self.selection, self.selection)]
        K = self.modes.generalized_stiffness[np.ix_(self.selection, self.selection)]
        return M, np.diag(2 * self.damping_ratio * np.sqrt(omega2)), K

    @property
    def coordinates(self) -> tuple:
        return tuple((f"mode {k + 1}", "kg0.5.m", "kg0.5.m/s", "kg0.5.m/s2",
                      f"mass-normalized mode {k + 1} ({self.modes.frequencies_hz[k]:.4g} Hz)")
                     for k in self.selection)

    def surface_modes(self, points, normals):
        """The kept modes at any surface points, by the spline of structure.transfer.

        Parameters
        ----------
        points : array_like, shape (P, 3)
            Surface points [m], the planform's axes (x aft, y spanwise, z up from the mid-plane).
        normals : array_like, shape (P, 3)
            Their unit normals, out of the body.

        Returns
        -------
        phi, dnormal : ndarray, shape (P, n, 3)
            Displacement and normal change per unit of each kept mode's coordinate.
        """
        points = np.asarray(points, float)
        on = transfer_modes(self.mesh.nodes, kept_deflections(self.modes, self.selection),
                            dict(points=points, normal=np.asarray(normals, float), area=np.ones(len(points))))
        return on.phi, on.dnormal

    @property
    def geometry(self) -> WingSurface:
        return self.wing_surface

    def __repr__(self) -> str:
        return (f"WingModes({self.mesh!r}, kept modes {(self.selection + 1).tolist()} of "
                f"{len(self.modes.frequencies_hz)})")


def fibre_angle(planform: Planform, fibre: str) -> float:
    """The fibre direction (radians from x towards y) of a named line of the planform."""
    if fibre == "streamwise":
        return 0.0
    if fibre == "spanwise":
        return np.pi / 2
    fraction = {"quarter_chord": 0.25, "mid_chord": 0.5}[fibre]
    dx = planform.point(fraction, 1.0)[0] - planform.point(fraction, 0.0)[0]
    return float(np.arctan2(planform.semispan, dx))


def material_from(config: dict) -> Material:
    """[material] of a case: orthotropic, with isotropic defaults for the keys not given."""
    E1, nu = config["E1"], config["nu12"]
    E2 = config["E2"] or E1
    G12 = config["G12"] or E1 / (2 * (1 + nu))
    return Material(E1, E2, G12, config["G13"] or G12, config["G23"] or G12, nu, config["density"])


def build_wing_modes(case) -> WingModes:
    """Step 0 of a plate wing: the MITC4 mesh of the planform, its modes (clamped root), the
    kept ones and their shapes at the piston points.

    A lumped mass sits on the structural node nearest to its (x, y).

    Parameters
    ----------
    case : case.Case
        The validated case ([wing], [material], [modes], [aerodynamics]).

    Returns
    -------
    WingModes

    Raises
    ------
    ValueError
        If the assembly fails or the model is singular (`assemble`, `solve_modes`).
    """
    wing, modes_config, aero = case["wing"], case["modes"], case["aerodynamics"]
    planform = _planform(wing)
    thickness = airfoil_thickness(wing["airfoil"])
    mesh = wing_mesh(planform, thickness, wing["chordwise_elements"], wing["spanwise_elements"],
                     fibre_angle(planform, case["material"]["fibre"]))
    # a lumped mass sits on the structural node nearest to its (x, y)
    masses = {}
    for x, y, mass in wing["lumped_masses"]:
        node = int(np.argmin(np.hypot(mesh.nodes[:, 0] - x, mesh.nodes[:, 1] - y)))
        masses[node] = masses.get(node, 0.0) + mass
    K, M = assemble(mesh, material_from(case["material"]), masses)
    modes = solve_modes(K, M, clamped_dofs(mesh), modes_config["count"])
    # a unit translation in w: the consistent mass matrix's shape functions sum to one, so this is the mass
    translation = np.zeros(M.shape[0])
    translation[0::DOFS_PER_NODE] = 1.0
    selection = np.array(modes_config["selection"] or range(1, modes_config["count"] + 1)) - 1
    surface = transfer_modes(mesh.nodes, kept_deflections(modes, selection),
                             surface_points(planform, thickness, aero["chordwise_panels"], aero["spanwise_panels"]))
    return WingModes(planform, mesh, modes, selection, surface, modes_config["damping_ratio"],
                     float(translation @ (M @ translation)), wing_geometry(wing))


def kept_deflections(modes: Modes, selection: np.ndarray) -> np.ndarray:
    """The plate deflection w of the kept modes at the structural nodes.

    Parameters
    ----------
    modes : Modes
        The computed modes.
    selection : ndarray of int
        0-based indices of the kept modes.

    Returns
    -------
    ndarray, shape (nodes, kept)
    """
    return modes.shapes[0::DOFS_PER_NODE][:, selection]


def ELEMENTS(x):
    """Elements along a side: at least 2 (the coarsest mesh), at most 1000 (a million-DOF plate)."""
    if x < 2:
        return False, "must be >= 2 (too coarse a mesh)"
    return x <= 1000, "must be <= 1000 (a plate of over a million DOFs)"


SECTIONS = {
    "wing": {
        "root_chord": (Number, REQUIRED, positive),
        "tip_chord": (Number, REQUIRED, positive),
        "semispan": (Number, REQUIRED, positive),
        "quarter_chord_sweep_deg": (Number, 0.0, in_range(-80.0, 80.0)),
        "airfoil": (str, REQUIRED, None),
        "chordwise_elements": (int, 16, ELEMENTS),
        "spanwise_elements": (int, 32, ELEMENTS),
        "lumped_masses": (list, [], lambda x: (all(isinstance(m, list) and len(m) == 3 and
                                                   all(is_number(v) and math.isfinite(v) for v in m)
                                                   and m[2] > 0 for m in x),
                                               "must be a list of finite [x, y, mass] with mass > 0")),
    },
    "material": {
        "E1": (Number, REQUIRED, positive),
        "E2": (Number, None, positive),
        "G12": (Number, None, positive),
        "G13": (Number, None, positive),
        "G23": (Number, None, positive),
        "nu12": (Number, REQUIRED, in_range(-0.99, 0.99)),
        "density": (Number, REQUIRED, positive),
        "fibre": (str, "spanwise", one_of(*FIBRES)),
    },
    "modes": {
        "count": (int, 10, in_range(1, 500)),
        "selection": (list, None, lambda x: (each(positive_int)(x)[0] and len(set(x)) == len(x),
                                             "must be distinct positive mode numbers")),
        "damping_ratio": (Number, 0.0, in_range(0.0, 0.99)),
    },
}
def _planform(wing: dict) -> Planform:
    """The planform of a case's [wing] section."""
    return Planform(wing["root_chord"], wing["tip_chord"], wing["semispan"], wing["quarter_chord_sweep_deg"])


def wing_geometry(wing: dict) -> WingSurface:
    """The wing as the aerodynamic side sees it: its planform and airfoil, which a CFD half wing must have."""
    return WingSurface("a plate wing's", _planform(wing), wing["airfoil"], "wing")


class PlateWingKind:
    """The registry entry of the plate wing."""

    name = "plate_wing"
    sections = tuple(SECTIONS)
    modes_output = PLATE_MODES  # `aeroarma modes` writes its FE modes

    def validate_sections(self, raw: dict, source: str) -> dict:
        """The sections checked, a coordinate file's path in [wing] airfoil resolved against the case's folder.

        Parameters
        ----------
        raw : dict
            The parsed case.
        source : str
            The case file, for the messages and the airfoil's path.

        Returns
        -------
        dict
            Section name ([wing], [material], [modes]) -> its validated keys.

        Raises
        ------
        CaseError
            If a key is missing, unknown or out of range.
        """
        sections = {name: validate_section(name, keys, raw.get(name, {}), source) for name, keys in SECTIONS.items()}
        sections["wing"]["airfoil"] = resolved(sections["wing"]["airfoil"], source)
        return sections

    def coordinate_count(self, sections: dict) -> int:
        """N: the selected modes, or all [modes] count without a selection.

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        int
        """
        modes = sections["modes"]
        return len(modes["selection"]) if modes["selection"] else modes["count"]

    def commanded_count(self, sections: dict) -> int:
        """None of the coordinates is commanded (the plate wing takes no flap).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        int
            0.
        """
        return 0

    def check(self, sections: dict, source: str) -> None:
        """Selected modes are computed; the airfoil is known; every lumped mass lies on the planform.

        Parameters
        ----------
        sections : dict
            The case's validated sections.
        source : str
            The case file, for the messages.

        Raises
        ------
        CaseError
            If a selected mode number exceeds [modes] count, the airfoil cannot be read, or a lumped
            mass is off the planform.
        """
        modes, wing = sections["modes"], sections["wing"]
        if modes["selection"] and max(modes["selection"]) > modes["count"]:
            raise CaseError(f"{source}: [modes] selection = {modes['selection']} asks for mode "
                            f"{max(modes['selection'])} but count = {modes['count']}")
        try:
            airfoil_thickness(wing["airfoil"])
        except ValueError as error:
            raise CaseError(f"{source}: [wing] airfoil = {wing['airfoil']!r}: {error}") from None
        planform = _planform(wing)
        for i, (x, y, _) in enumerate(wing["lumped_masses"]):
            xi = (x - planform.leading_edge(y)) / planform.chord(y)
            if not (0.0 <= y <= wing["semispan"] * (1 + 1e-9) and -1e-9 <= xi <= 1 + 1e-9):
                raise CaseError(f"{source}: [wing] lumped_masses[{i}] at x = {x:g}, y = {y:g} m is off the planform")

    def default_outputs(self, sections: dict) -> tuple:
        """Without [outputs]: the deflection and twist at the tip's leading and trailing edges.

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        tuple of outputs.OutputPoint
            "tip_leading_edge" and "tip_trailing_edge", with every quantity.
        """
        from ..outputs import QUANTITIES, OutputPoint
        planform = _planform(sections["wing"])
        tip = planform.semispan
        leading = float(planform.leading_edge(tip))
        return (OutputPoint("tip_leading_edge", leading, tip, tuple(QUANTITIES)),
                OutputPoint("tip_trailing_edge", leading + float(planform.chord(tip)), tip, tuple(QUANTITIES)))

    def output_point_error(self, sections: dict, x: float, y: float) -> str | None:
        """Why (x, y) is not a point of the plate (None if it is): on the planform, root to tip.

        Parameters
        ----------
        sections : dict
            The case's validated sections.
        x : float
            Chordwise position [m] (x aft, from the root's leading edge).
        y : float
            Spanwise position from the root [m].

        Returns
        -------
        str or None
        """
        planform = _planform(sections["wing"])
        if not -1e-9 * planform.semispan <= y <= planform.semispan * (1 + 1e-9):
            return f"the wing spans y = 0 .. {planform.semispan:g} m"
        leading, chord = float(planform.leading_edge(y)), float(planform.chord(y))
        if not -1e-9 <= (x - leading) / chord <= 1 + 1e-9:
            return f"at y = {y:g} m the chord spans x = {leading:g} .. {leading + chord:g} m"
        return None

    def natural_frequencies_hz(self, sections: dict) -> None:
        """Unknown before the FE solve (step 0 checks the step against them).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        None
        """
        return None

    def geometry(self, sections: dict) -> WingSurface:
        """A wing surface of the [wing]'s planform and airfoil (aero.cfd_wall: a CFD half wing must be it).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        geometry.bodies.WingSurface
        """
        return wing_geometry(sections["wing"])

    def build(self, case) -> WingModes:
        """Step 0: `build_wing_modes` of the case, its frequencies and kept modes logged.

        Parameters
        ----------
        case : case.Case
            The validated case.

        Returns
        -------
        WingModes
        """
        wing = build_wing_modes(case)
        log.info("step 0: plate wing, %d modes: %s Hz; kept %s", len(wing.modes.frequencies_hz),
                 np.round(wing.modes.frequencies_hz, 3).tolist(), (wing.selection + 1).tolist())
        return wing

    def __repr__(self) -> str:
        return f"PlateWingKind(sections {list(self.sections)})"


PLATE_WING = register_structural_model(PlateWingKind())
