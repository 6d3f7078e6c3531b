"""``[structure] model = "nastran"``: real modes from a NASTRAN BDF and OP2 (read by pyNastran in
structure.nastran.files) or F06 (structure.nastran.f06) as a structural model.

The modes are carried to aerodynamic points (piston theory's, a CFD wall's) from a chosen set of
grids (a SET1 of the deck, as its SPLINE1 or SPLINE2 names one, or a list) in the aerodynamic frame
(the basic system shifted by ``origin``): by the plate wing's thin-plate spline (structure.transfer)
of the translation T3 over the grids' (x, y) (``spline = "plate"``, a SPLINE1's kind), or for a stick
model by a beam spline of T1-T3 and R1-R3 with rigid chordwise arms (``spline = "beam"``,
structure.beam_spline, a SPLINE2's kind). Rigid-body modes (zero frequency) and control-surface modes are
modes like any other: the spline reproduces any affine deflection exactly.

M = diag(generalized masses), K = diag(omega^2 M), C = diag(2 zeta omega M), in SI; zeta is
``[modes] damping_ratio`` if given, else the deck's SDAMPING table's, else 0. With
``symmetric_half`` the aerodynamic surfaces (the deck's CAERO1 boxes for piston theory, the CFD half
wing) cover the +y half of a structure symmetric about the frame's x-z plane, and M, C, K are halved
to match: the half's share of every symmetric mode.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import CaseError
from ...geometry.bodies import WingSurface
from ...schema import REQUIRED, Number, each, finite_number, in_range, one_of, positive_int, validate_section
from ..base import register_structural_model
from .files import UNIT_SYSTEMS, NastranModes, read_modes
from .modes_files import NASTRAN_MODES
from ..beam_spline import beam_spline_modes
from ..transfer import SurfaceModes, transfer_modes

__all__ = ["NastranStructure", "NastranKind", "SECTIONS", "load_modes"]

log = logging.getLogger(__name__)

SECTIONS = {
    "nastran": {
        "bdf": (str, REQUIRED, None),            # the deck, relative to the case folder
        "modes": (str, "results", one_of("results", "solve")),  # read from `results`, or solved here from the deck
        "results": (str, None, None),            # its SOL 103/145 OP2 (or F06): modes = "results"
        "reference": (str, None, None),          # NASTRAN's own F06/OP2 of a deck solved here: `modes` compares
        "units": (str, REQUIRED, one_of(*UNIT_SYSTEMS)),
        "subcase": (int, None, positive_int),
        "spline_set": (int, None, positive_int),  # a SET1 of the deck: the spline's grids
        "spline": (str, "plate", one_of("plate", "beam")),  # thin-plate spline of T3, or a stick's beam spline
        "spline_grids": (list, None, lambda x: (each(positive_int)(x)[0] and len(x) >= 3,
                                                "must be at least 3 GRID ids")),
        "origin": (list, [0.0, 0.0, 0.0], lambda x: (len(x) == 3 and each(finite_number())(x)[0],
                                                     "must be [x, y, z] in metres")),
        "symmetric_half": (bool, False, None),
    },
    "modes": {
        "selection": (list, None, lambda x: (each(positive_int)(x)[0] and len(set(x)) == len(x) and len(x) > 0,
                                             "must be distinct positive mode numbers")),
        "damping_ratio": (Number, None, in_range(0.0, 0.99)),  # None: the deck's SDAMPING, else 0
    },
}


def _path(source: str, name: str) -> str:
    path = Path(name).expanduser()
    return str(path if path.is_absolute() else (Path(source).parent / path).resolve())


@functools.lru_cache(maxsize=8)
def _cached(bdf: str, results: str | None, units: str, subcase, stamp) -> NastranModes:
    return read_modes(bdf, results, units, subcase)


def load_modes(sections: dict, source: str = "") -> NastranModes:
    """The case's NASTRAN modes, read once per file version.

    The files are those of [nastran] bdf and results (none with modes = "solve": the deck is solved
    by structure.nastran.deck_model), resolved by `NastranKind.validate_sections`; the reading is
    cached by their paths, units, subcase and modification times.

    Parameters
    ----------
    sections : dict
        The case's validated sections.
    source : str, optional
        The case file, prefixed to a reading error's message.

    Returns
    -------
    NastranModes

    Raises
    ------
    CaseError
        If the files cannot be read or hold no real modes (structure.nastran.files.read_modes).
    """
    config = sections["nastran"]
    stamp = tuple(Path(p).stat().st_mtime_ns if p and Path(p).is_file() else None
                  for p in (config["bdf"], config["results"]))
    try:
        return _cached(config["bdf"], config["results"], config["units"], config["subcase"], stamp)
    except CaseError as error:
        raise CaseError(f"{source}: {error}" if source else str(error)) from None


def _selection(modes: NastranModes, sections: dict, source: str) -> np.ndarray:
    numbers = sections["modes"]["selection"] or modes.mode_numbers.tolist()
    return modes.index_of_modes(numbers, source, "[modes] selection")


def _spline_rows(modes: NastranModes, sections: dict, source: str) -> np.ndarray:
    config = sections["nastran"]
    if config["spline_set"] is not None and config["spline_grids"] is not None:
        raise CaseError(f"{source}: [nastran] spline_set and spline_grids: give one")
    if config["spline_set"] is not None:
        if config["spline_set"] not in modes.sets:
            raise CaseError(f"{source}: [nastran] spline_set = {config['spline_set']}: {modes.bdf} has no SET1 of "
                            f"that id (its SET1s: {sorted(modes.sets) or 'none'})")
        grids, key = modes.sets[config["spline_set"]], f"[nastran] spline_set = {config['spline_set']}"
    elif config["spline_grids"] is not None:
        grids, key = config["spline_grids"], "[nastran] spline_grids"
    else:
        return np.arange(len(modes.grids))
    rows = modes.index_of_grids(grids, source, key)
    if config["spline"] == "beam":
        if len(rows) < 2 or len(np.unique(modes.positions[rows], axis=0)) < len(rows):
            raise CaseError(f"{source}: {key}: the beam spline needs at least 2 grids at distinct positions")
        return rows
    xy = modes.positions[rows, :2]
    if len(np.unique(xy, axis=0)) < len(xy):
        raise CaseError(f"{source}: {key}: two grids share an (x, y) position: the planar spline needs distinct ones")
    return rows


@dataclass(frozen=True)
class NastranStructure:
    """The kept NASTRAN modes as a modal structure, with their shapes at piston theory's points.

    Parameters
    ----------
    modes : NastranModes
        Every mode of the result, in SI.
    selection : ndarray of int
        0-based rows of the kept modes.
    spline : ndarray of int
        0-based rows of the spline's grids.
    origin : ndarray, shape (3,)
        The aerodynamic frame's origin in the basic system [m].
    share : float
        0.5 with symmetric_half, else 1: the factor on M, C, K.
    damping_ratio : ndarray
        The kept modes' damping ratios (of critical).
    surface : SurfaceModes
        The kept modes on the CAERO1 boxes (piston theory).
    spline_kind : str, optional
        "plate" (the thin-plate spline of T3) or "beam" (structure.beam_spline).
    reference : (str, str), optional
        NASTRAN's own F06 or OP2 of a deck solved here ([nastran] reference) and the deck's units,
        for `aeroarma modes`.
    """

    modes: NastranModes
    selection: np.ndarray     # 0-based rows of the kept modes
    spline: np.ndarray        # 0-based rows of the spline's grids
    origin: np.ndarray        # of the aerodynamic frame in the basic system [m]
    share: float              # 0.5 with symmetric_half, else 1
    damping_ratio: np.ndarray  # of the kept modes
    surface: SurfaceModes     # the kept modes on the CAERO1 boxes (piston theory)
    spline_kind: str = "plate"  # "plate" (thin-plate spline of T3) or "beam" (structure.beam_spline)
    reference: tuple[str, str] | None = None  # NASTRAN's F06/OP2 of the deck and its units, for `aeroarma modes`

    @property
    def n(self) -> int:
        return len(self.selection)

    def matrices(self):
        """M, C, K of the kept modes in SI (halved with symmetric_half).

        Returns
        -------
        M, C, K : ndarray, shape (n, n)
            diag(m), diag(2 zeta omega m), diag(omega^2 m) with the kept modes' generalized masses
            m times `share` (omega^2 below zero, a rigid-body mode's round-off, gives no damping).
        """
        mass = self.share * self.modes.generalized_mass[self.selection]
        omega2 = self.modes.omega_squared[self.selection]
        omega = np.sqrt(np.clip(omega2, 0.0, None))
        return np.diag(mass), np.diag(2 * self.damping_ratio * omega * mass), np.diag(omega2 * mass)

    @property
    def coordinates(self) -> tuple:
        f = self.modes.frequencies_hz
        return tuple((f"mode {self.modes.mode_numbers[k]}", "1", "1/s", "N.m",
                      f"NASTRAN mode {self.modes.mode_numbers[k]} ({f[k]:.4g} Hz), the result's normalization")
                     for k in self.selection)

    def spline_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """The spline grids' (x, y) in the aerodynamic frame [m] and their T3 of the kept modes.

        Returns
        -------
        xy : ndarray, shape (grids, 2)
            The grids' x, y less the origin's [m].
        w : ndarray, shape (grids, n)
            Their translation along z per unit of each kept mode's coordinate [m].
        """
        xy = self.modes.positions[self.spline, :2] - self.origin[:2]
        return xy, self.modes.shapes[np.ix_(self.spline, self.selection)][:, :, 2]

    def surface_modes(self, points, normals):
        """The kept modes at surface points of the aerodynamic frame, by the case's spline (plate or beam).

        Parameters
        ----------
        points : array_like, shape (P, 3)
            Surface points in the aerodynamic frame [m] (the basic system shifted by `origin`).
        normals : array_like, shape (P, 3)
            Their unit normals, out of the body.

        Returns
        -------
        phi, dnormal : ndarray, shape (P, n, 3)
            Displacement [m] and normal change per unit of each kept mode's coordinate.
        """
        points = np.asarray(points, float)
        surface = dict(points=points, normal=np.asarray(normals, float), area=np.ones(len(points)))
        on = self._transfer(surface)
        return on.phi, on.dnormal

    def _transfer(self, surface: dict) -> SurfaceModes:
        if self.spline_kind == "beam":
            positions = self.modes.positions[self.spline] - self.origin
            return beam_spline_modes(positions, self.modes.shapes[np.ix_(self.spline, self.selection)], surface)
        return transfer_modes(*self.spline_nodes(), surface)

    @property
    def geometry(self) -> WingSurface:
        return NASTRAN_SURFACE

    def __repr__(self) -> str:
        return f"NastranStructure({self.modes!r}, kept {self.modes.mode_numbers[self.selection].tolist()})"


# the modes are splined to any point of the aerodynamic frame: any half wing in metres is a mesh of them
NASTRAN_SURFACE = WingSurface("NASTRAN modes'")


def _surface(modes: NastranModes, origin: np.ndarray, half: bool) -> dict:
    panels = modes.panels
    points = panels["centre"] - origin
    keep = points[:, 1] >= 0 if half else np.ones(len(points), bool)
    return dict(points=points[keep], normal=panels["normal"][keep], area=panels["area"][keep])


class NastranKind:
    """The registry entry of NASTRAN modes."""

    name = "nastran"
    sections = tuple(SECTIONS)
    modes_output = NASTRAN_MODES  # `aeroarma modes` reports the modes read

    def validate_sections(self, raw: dict, source: str) -> dict:
        """The sections checked, with the file names resolved against the case's folder.

        Parameters
        ----------
        raw : dict
            The parsed case.
        source : str
            The case file, for the messages and the files' paths.

        Returns
        -------
        dict
            Section name ([nastran], [modes]) -> its validated keys.

        Raises
        ------
        CaseError
            If a key is missing, unknown or out of range.
        """
        sections = {name: validate_section(name, keys, raw.get(name, {}), source) for name, keys in SECTIONS.items()}
        config = sections["nastran"]
        if config["modes"] == "results" and config["results"] is None:
            raise CaseError(f"{source}: [nastran] results is required (the OP2 or F06 with the modes), unless "
                            "modes = \"solve\" (the modes solved here from the deck)")
        if config["modes"] == "solve" and config["results"] is not None:
            raise CaseError(f"{source}: [nastran] modes = \"solve\" with results = {config['results']!r}: the modes "
                            "are either solved here or read from the results; give one")
        if config["reference"] is not None and config["modes"] != "solve":
            raise CaseError(f"{source}: [nastran] reference = {config['reference']!r} is compared with modes solved "
                            "here: it needs modes = \"solve\" (with modes = \"results\" the results are NASTRAN's)")
        for key in ("bdf", "results", "reference"):
            if config[key] is not None:
                config[key] = _path(source, config[key])
        return sections

    def coordinate_count(self, sections: dict) -> int:
        """N: the selected modes, or every mode of the result without a selection (then read).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        int

        Raises
        ------
        CaseError
            If the result must be read and cannot be.
        """
        selection = sections["modes"]["selection"]
        return len(selection) if selection else len(load_modes(sections).mode_numbers)

    def commanded_count(self, sections: dict) -> int:
        """None of the coordinates is commanded.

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
        """The files parse and hold real modes; the selected modes and the spline grids exist; the
        deck has CAERO1 boxes (piston theory's surface).

        Parameters
        ----------
        sections : dict
            The case's validated sections.
        source : str
            The case file, for the messages.

        Raises
        ------
        CaseError
            If the files cannot be read, a selected mode or spline grid is missing, both spline_set
            and spline_grids are given, spline_set is not a SET1 of the deck, two spline grids share
            an (x, y), or the deck has no CAERO1 panels.
        """
        modes = load_modes(sections, source)
        _selection(modes, sections, source)
        _spline_rows(modes, sections, source)
        if not len(modes.panels["area"]):
            raise CaseError(f"{source}: [nastran] bdf = {sections['nastran']['bdf']!r} has no CAERO1 panels: piston "
                            "theory (the comparison of every run) needs the aerodynamic surface")

    def natural_frequencies_hz(self, sections: dict) -> np.ndarray:
        """The kept modes' frequencies, read from the result.

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        ndarray
            [Hz], in the selection's order (zero for a rigid-body mode).

        Raises
        ------
        CaseError
            If the result cannot be read or a selected mode is not in it.
        """
        modes = load_modes(sections)
        return modes.frequencies_hz[_selection(modes, sections, "")]

    def geometry(self, sections: dict) -> WingSurface:
        """Modes at any point of a half wing in metres in the aerodynamic frame (aero.cfd_wall).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        geometry.bodies.WingSurface
            The same for every case: no planform or airfoil is imposed on a CFD half wing.
        """
        return NASTRAN_SURFACE

    def build(self, case) -> NastranStructure:
        """Step 0: the kept modes of the case's result, splined to the deck's CAERO1 boxes.

        The boxes are those on y >= 0 of the aerodynamic frame with symmetric_half. The damping
        ratio is [modes] damping_ratio if given, else the deck's (0 where it has none).

        Parameters
        ----------
        case : case.Case
            The validated case.

        Returns
        -------
        NastranStructure

        Raises
        ------
        CaseError
            As `check`, for the files, the selection and the spline grids.
        """
        source = str(case.path)
        modes = load_modes(case.sections, source)
        config = case["nastran"]
        origin = np.asarray(config["origin"], float)
        selection, spline = _selection(modes, case.sections, source), _spline_rows(modes, case.sections, source)
        given = case["modes"]["damping_ratio"]
        damping = (np.full(len(selection), given) if given is not None
                   else np.nan_to_num(modes.damping_ratio[selection], nan=0.0))
        share = 0.5 if config["symmetric_half"] else 1.0
        reference = None if config["reference"] is None else (config["reference"], config["units"])
        unsplined = NastranStructure(modes, selection, spline, origin, share, damping, None, config["spline"], reference)
        structure = dataclasses.replace(unsplined, surface=unsplined._transfer(
            _surface(modes, origin, config["symmetric_half"])))
        log.info("step 0: NASTRAN modes %s (%s Hz) of %s; spline on %d grids", modes.mode_numbers[selection].tolist(),
                 np.round(modes.frequencies_hz[selection], 4).tolist(),
                 modes.results or f"{modes.bdf.name} (solved here)", len(spline))
        return structure

    def __repr__(self) -> str:
        return f"NastranKind(sections {list(self.sections)})"


NASTRAN = register_structural_model(NastranKind())
