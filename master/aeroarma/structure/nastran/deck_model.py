"""A NASTRAN deck's structure solved here: real modes from the BDF alone (``[nastran] results =
"solve"``), without NASTRAN's results.

pyNastran reads the deck; structure_core (``fe_api.cpp``) forms the element matrices, assembles
them, applies the constraints (structure.nastran.constraints) and solves the eigenproblem. What the
cards become:

- GRID (CP and CD: rectangular, cylindrical, spherical systems), its permanent PS constraints;
- CBAR (PBAR, PBARL) and CBEAM (PBEAM of one section along the beam): the prismatic beam of
  structure_core/elements/bar.hpp, with the orientation vector (X or G0), offsets WA/WB (in the
  grids' CD systems: OFFT's G) and pin flags PA/PB; PBEAM's K1/K2 shear factors
  (default 1) make it a Timoshenko beam, PBAR's blank ones leave it rigid in shear;
- CROD (PROD) and CONROD; CELAS1/2 (PELAS), CMASS1/2 (PMASS); CONM2 (CID -1, 0 or a system),
  CONM1 (its 6 x 6 in CID, basic by default);
- CQUAD4 and CTRIA3 with PSHELL (MAT1, MAT2, MAT8; THETA or MCID): the flat shells of
  structure_core/elements/shell.hpp, membrane from MID1, bending from MID2 and 12I/T^3, transverse
  shear from MID3 and TS/T. MID3 blank (NASTRAN: rigid in transverse shear) takes MID2's shear
  modulus with 5/6, the Mindlin plate's: it differs from NASTRAN's Kirchhoff plate by O((t/L)^2).
  The normal rotation's stiffness is 1e-6 PARAM K6ROT (100) of the membrane shear's;
- RBE2, RBAR, RBE3 (the reference grid's REFC as the weighted least-squares rigid fit of its
  independent DOFs; rotational weights times Lc^2, Lc the mean distance of the independent grids
  from the reference); SPC, SPC1 (through SPCADD) of the subcase's SPC set;
- SUPORT: its DOFs are the rigid-body freedoms the deck declares; the modes found with frequencies
  below 1e-3 of the first elastic one must be exactly that many (fewer: a constraint holds the
  body; more: a mechanism outside SUPORT), else the deck is refused with both counts. The rigid
  modes are then rebuilt as NASTRAN builds them: unit motion at each SUPORT DOF in turn, made
  mass-orthogonal in SUPORT's order, at zero frequency (the eigensolver's are any basis of them);
- EIGRL or EIGR of the subcase's METHOD: the frequency range, the number of modes, NORM MASS or MAX;
- PARAM WTMASS (every mass term times it) and COUPMASS (> 0: coupled mass for bars and rods,
  NASTRAN's default being lumped).

A card with structural effect that is not supported is refused, naming the card, its file and
line; cards without structural effect on real modes (aerodynamics, loads, output, damping) are
skipped and listed in the log. A DOF with neither stiffness nor mass is constrained (NASTRAN's
AUTOSPC does the same); one that moves without stiffness or mass against the rest is a mechanism,
refused with its grid and component.
"""

from __future__ import annotations

import ctypes
import logging
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ...errors import CaseError
from ...fmi.native import library, pointer as _pointer
from .constraints import components, constraint_matrix, rigid_body_modes
from .f06 import ResultModes
from .frames import CYLINDRICAL, RECTANGULAR, SPHERICAL, output_frames

__all__ = ["SUPPORTED_CARDS", "UNSUPPORTED_CARDS", "DeckSolution", "solve_deck_modes", "card_location", "rigid_mode_count"]

log = logging.getLogger(__name__)

SUPPORTED_CARDS = frozenset({
    "GRID", "CORD1R", "CORD2R", "CORD1C", "CORD2C", "CORD1S", "CORD2S", "CBAR", "PBAR", "PBARL", "CBEAM", "PBEAM",
    "PBEAML", "CROD", "PROD", "CONROD", "CQUAD4", "CTRIA3", "PSHELL", "MAT2", "MAT8", "CONM1", "RBE3", "CELAS1", "CELAS2", "PELAS", "CMASS1", "CMASS2", "PMASS", "CONM2", "MAT1", "RBE2",
    "RBAR", "SPC", "SPC1", "SPCADD", "SUPORT", "EIGRL", "EIGR", "PARAM",
})
# cards that change K or M (or the sets) and are not (yet) formed here: refused rather than ignored
UNSUPPORTED_CARDS = frozenset({
    "CQUAD8", "CQUADR", "CTRIA6", "CTRIAR", "CSHEAR", "CHEXA", "CPENTA", "CTETRA", "CPYRAM",
    "CBUSH", "CBUSH1D", "CBUSH2D", "CGAP", "CBEND", "CELAS3", "CELAS4", "CMASS3", "CMASS4", "CTUBE",
    "CWELD", "CFAST", "CSEAM", "RBE1", "RROD", "RSPLINE", "RTRPLT", "MPC", "MPCADD", "ASET", "ASET1", "OMIT",
    "OMIT1", "QSET", "QSET1", "BSET", "BSET1", "CSET", "CSET1", "SPOINT", "EPOINT", "GENEL", "DMIG", "CORD3G",
    "NSM", "NSM1", "NSML", "NSML1", "NSMADD", "PBEAM3", "PBCOMP", "SUPORT1", "SPCAX", "GMSPC", "DEQATN",
})
TRIDIAGONAL_METHODS = {"GIV", "MGIV", "HOU", "MHOU", "AGIV", "AHOU"}
ERROR_SIZE = 1024


def card_location(model, name: str, ident: int | None = None) -> str:
    """Where a card first appears in the deck's files (its INCLUDEs too).

    Parameters
    ----------
    model : pyNastran BDF
        The deck read (its active_filenames are searched).
    name : str
        The card's name (CQUAD4).
    ident : int, optional
        Its id (the second field): the card of that id, else the first of its name.

    Returns
    -------
    str
        "file:line", or the deck's name if the card is not found as a line's first field.
    """
    tail = rf"\s*,?\s*{int(ident)}(,|\s|$)" if ident is not None else r"\s*(,|\s|$)"
    pattern = re.compile(rf"^\s*{re.escape(name)}\*?{tail}", re.IGNORECASE)
    for filename in getattr(model, "active_filenames", []):
        try:
            with open(filename, errors="replace") as stream:
                for number, line in enumerate(stream, 1):
                    if pattern.match(line):
                        return f"{filename}:{number}"
        except OSError:
            continue
    return str(getattr(model, "bdf_filename", "the deck"))


@lru_cache(maxsize=1)
def _core():
    lib = library("structure_core")
    double_p, long_p = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_long)
    c, i, d = ctypes.c_char_p, ctypes.c_long, ctypes.c_double
    lib.aeroarma_fe_create.restype = ctypes.c_void_p
    lib.aeroarma_fe_create.argtypes = [i, double_p, double_p, c, ctypes.c_size_t]
    lib.aeroarma_fe_free.argtypes = [ctypes.c_void_p]
    tail = [c, ctypes.c_size_t]
    lib.aeroarma_fe_add_bar.argtypes = [ctypes.c_void_p, c, i, i, i, double_p, double_p, double_p, double_p,
                                        ctypes.c_uint, ctypes.c_int] + tail
    lib.aeroarma_fe_add_rod.argtypes = [ctypes.c_void_p, c, i, i, i, double_p, ctypes.c_int] + tail
    lib.aeroarma_fe_add_point_mass.argtypes = [ctypes.c_void_p, c, i, i, d, double_p, double_p] + tail
    lib.aeroarma_fe_add_scalar.argtypes = [ctypes.c_void_p, c, i, i, i, d, ctypes.c_int] + tail
    lib.aeroarma_fe_modes.argtypes = [ctypes.c_void_p, i, long_p, long_p, double_p, i, c, d, i, d, d, ctypes.c_int,
                                      double_p, double_p, double_p, long_p, long_p] + tail
    lib.aeroarma_fe_add_quad4.argtypes = [ctypes.c_void_p, c, i, long_p, double_p, double_p, d, ctypes.c_int] + tail
    lib.aeroarma_fe_add_tria3.argtypes = lib.aeroarma_fe_add_quad4.argtypes
    lib.aeroarma_fe_add_grid_mass.argtypes = [ctypes.c_void_p, c, i, i, double_p] + tail
    for name in ("add_bar", "add_rod", "add_point_mass", "add_scalar", "add_quad4", "add_tria3", "add_grid_mass",
                 "modes"):
        getattr(lib, f"aeroarma_fe_{name}").restype = ctypes.c_int
    return lib


def _vector(values) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=float)


def pointer(array: np.ndarray):
    """A double* to a float array, a long* to an integer one (the array must outlive the call)."""
    return _pointer(array, ctypes.c_long if array.dtype.kind == "i" else ctypes.c_double)


@dataclass(frozen=True)
class DeckSolution:
    """What solving a deck found, beside its modes (for the log and docs/validation_nastran.md).

    Parameters
    ----------
    modes : ResultModes
        The modes as a result file would give them (CD components, deck units).
    free_dofs, analysis_dofs, condensed_dofs, null_dofs : int
        The f-set's size, the eigenproblem's (DOFs with mass), the massless DOFs condensed out and
        the DOFs with neither mass nor stiffness, held at zero (AUTOSPC).
    skipped : dict of str to int
        Cards without structural effect on real modes, with their counts.
    suport : list of (int, int)
        SUPORT's (grid, component) pairs.
    """

    modes: ResultModes
    free_dofs: int
    analysis_dofs: int
    condensed_dofs: int
    null_dofs: int
    skipped: dict
    suport: list

    def __repr__(self) -> str:
        hz = np.sqrt(np.clip(self.modes.omega_squared, 0, None)) / (2 * np.pi)
        return (f"DeckSolution({len(self.modes.grids)} grids, {self.free_dofs} free DOFs, {self.analysis_dofs} with "
                f"mass, {self.null_dofs} held (AUTOSPC), {len(hz)} modes {np.round(hz, 4).tolist()} Hz)")


class _Deck:
    """The deck's grids and frames, and the card checks, shared by the element readers."""

    def __init__(self, model, path: Path):
        self.model, self.path = model, path
        self.grid_ids = np.array(sorted(model.nodes), int)
        if not len(self.grid_ids):
            raise CaseError(f"[nastran] bdf = {str(path)!r}: no GRID cards")
        self.row = {int(g): k for k, g in enumerate(self.grid_ids)}
        self.positions = np.array([model.nodes[int(g)].get_position() for g in self.grid_ids], float)
        self.axes = np.repeat(np.eye(3)[None], len(self.grid_ids), axis=0)  # columns: CD axes in basic
        cd = np.array([model.nodes[int(g)].cd for g in self.grid_ids], int)
        for system in np.unique(cd[cd != 0]):
            rows = np.flatnonzero(cd == system)
            coord = model.coords.get(int(system))
            if coord is None or coord.type not in RECTANGULAR + CYLINDRICAL + SPHERICAL:
                self.refuse("GRID", f"GRID {int(self.grid_ids[rows[0]])} has CD {int(system)}, not a rectangular, "
                                    "cylindrical or spherical system")
            self.axes[rows] = np.transpose(output_frames(coord, self.positions[rows]), (0, 2, 1))
        self.labels = [f"GRID {int(g)} component {c}" for g in self.grid_ids for c in range(1, 7)]

    def refuse(self, card: str, why: str):
        raise CaseError(f"[nastran] bdf = {str(self.path)!r}: {card} ({card_location(self.model, card)}): {why}")

    def grid_row(self, card: str, eid: int, grid) -> int:
        grid = int(grid)
        if grid not in self.row:
            self.refuse(card, f"{card} {eid} refers to GRID {grid}, which the deck does not define (a scalar point?)")
        return self.row[grid]

    def dof(self, card: str, eid: int, grid, component) -> int:
        """The g-set DOF of a scalar element's (grid, component), -1 for a grounded end."""
        if grid in (None, 0):
            return -1
        c = int(component or 0)
        if not 1 <= c <= 6:
            self.refuse(card, f"{card} {eid}: component {component} at GRID {grid} (must be 1-6)")
        return 6 * self.grid_row(card, eid, grid) + c - 1

    def in_frame(self, card: str, eid: int, offt: str, position: int, grid_row: int, vector) -> np.ndarray:
        """A vector of a bar (OFFT character `position`: 0 the orientation vector, 1 and 2 the end
        offsets) in basic components: given in its grid's CD system (G) or the basic one (B)."""
        vector = np.asarray(vector if vector is not None else [0.0, 0.0, 0.0], float)
        flag = offt[position] if len(offt) == 3 else "?"
        if flag == "G":
            return self.axes[grid_row] @ vector
        if flag == "B" and position == 0:
            return vector
        if not vector.any():
            return vector
        self.refuse(card, f"{card} {eid}: OFFT {offt!r}: only G and B orientation vectors (first letter) and G "
                          "offsets (in the grids' CD systems) are supported; element-system offsets (O) are not")


def _material(deck: _Deck, card: str, eid: int, prop):
    mat = getattr(prop, "mid_ref", None)
    if mat is None or mat.type != "MAT1":
        kind = "none" if mat is None else mat.type
        deck.refuse(card, f"{card} {eid}: property {prop.pid} has material {kind}: only MAT1 is supported for it")
    g = mat.g if mat.g is not None else mat.e / (2 * (1 + (mat.nu or 0.0)))
    return float(mat.e), float(g or 0.0), float(mat.rho or 0.0)


# NASTRAN computes PBARL/PBEAML shear factors from the section; measured here: a ROD's 0.9 reproduces
# pyNastran's models/beam_modes F06 (Simcenter Nastran) to 5e-6 in all ten modes, 1.0 or rigid shear
# miss by 0.1-2% and 1-29%. Other sections' factors are not known here: they are taken rigid in
# shear, with a warning (the error is of order 12 E I / (k G A L^2) on an element of length L).
SECTION_SHEAR_FACTORS = {"ROD": 0.9}


def _section_shear_factor(prop) -> float:
    factor = SECTION_SHEAR_FACTORS.get(prop.beam_type)
    if factor is None:
        log.warning("%s %d of type %s: NASTRAN's shear factors for this section are not known here; taken rigid in "
                    "shear (docs/validation_nastran.md)", prop.type, prop.pid, prop.beam_type)
        return 0.0
    return factor


def _shear_factor(value) -> float:
    # pyNastran fills a blank PBAR K1/K2 with 1e8: "infinite", rigid in shear
    return 0.0 if value is None or value >= 1e8 else float(value)


def _bar_section(deck: _Deck, card: str, eid: int, prop) -> np.ndarray:
    """E, G, A, I1, I2, J, K1, K2, mass per length, polar inertia per length."""
    E, G, rho = _material(deck, card, eid, prop)
    if prop.type == "PBAR":
        A, I1, I2, I12, J, nsm = prop.A, prop.i1, prop.i2, prop.i12, prop.j, prop.nsm
        k1, k2, polar = _shear_factor(prop.k1), _shear_factor(prop.k2), 0.0
    elif prop.type == "PBARL" or (prop.type == "PBEAML" and np.ptp(np.asarray(prop.dim, float), axis=0).max() == 0.0):
        A, I1, I2, I12, J = prop.Area(), prop.I11(), prop.I22(), prop.I12(), prop.J()
        nsm = float(np.asarray(prop.nsm, float).ravel()[0])
        if J is None and prop.beam_type in ("ROD", "TUBE"):
            J = I1 + I2  # a circular section's torsion constant is its polar moment
        if J is None:
            deck.refuse(card, f"{card} {eid}: {prop.type} {prop.pid} of type {prop.beam_type}: its torsion constant is "
                              "not known here (give the section as a PBAR/PBEAM)")
        k1 = k2 = _section_shear_factor(prop)
        polar = rho * (I1 + I2) if prop.type == "PBEAML" else 0.0
    elif prop.type == "PBEAM":
        stations = [np.asarray(getattr(prop, name), float) for name in ("A", "i1", "i2", "i12", "j", "nsm")]
        if any(np.ptp(s) > 1e-12 * max(1.0, np.abs(s).max()) for s in stations):
            deck.refuse(card, f"{card} {eid}: PBEAM {prop.pid} varies along the beam: only one section is supported")
        A, I1, I2, I12, J, nsm = (float(s[0]) for s in stations)
        if any(float(getattr(prop, name, 0.0) or 0.0) != 0.0 for name in ("cwa", "cwb")):
            deck.refuse(card, f"{card} {eid}: PBEAM {prop.pid} has a warping constant: warping is not supported")
        k1, k2 = float(prop.k1 or 0.0), float(prop.k2 or 0.0)
        polar = rho * (I1 + I2) + float(prop.nsia or 0.0)
    else:
        deck.refuse(card, f"{card} {eid}: property {prop.type} {prop.pid} is not supported (PBAR, PBARL, PBEAM, or a "
                          "PBEAML of one section)")
    if abs(I12 or 0.0) > 0.0:
        deck.refuse(card, f"{card} {eid}: property {prop.pid} has I12 = {I12}: a product of inertia is not supported")
    return _vector([E, G, A or 0.0, I1 or 0.0, I2 or 0.0, J or 0.0, k1, k2, rho * (A or 0.0) + (nsm or 0.0), polar])


def _plane_stress(deck: _Deck, card: str, eid: int, mat) -> tuple[np.ndarray, np.ndarray]:
    """A shell material's in-plane 3 x 3 (strains u,x v,y u,y+v,x) and transverse shear 2 x 2."""
    if mat.type == "MAT1":
        E, nu = float(mat.e), float(mat.nu or 0.0)
        G = float(mat.g) if mat.g is not None else E / (2 * (1 + nu))
        c = E / (1 - nu * nu)
        return np.array([[c, c * nu, 0], [c * nu, c, 0], [0, 0, G]]), G * np.eye(2)
    if mat.type == "MAT8":
        e1, e2, nu12, g12 = float(mat.e11), float(mat.e22), float(mat.nu12), float(mat.g12)
        d = 1 - nu12 * nu12 * e2 / e1
        # pyNastran gives a blank G1Z/G2Z (NASTRAN: rigid) as 1e8: taken as G12, the in-plane one
        g1z, g2z = (g12 if float(g) == 1e8 else float(g) for g in (mat.g1z, mat.g2z))
        return (np.array([[e1 / d, nu12 * e2 / d, 0], [nu12 * e2 / d, e2 / d, 0], [0, 0, g12]]),
                np.diag([g1z, g2z]))
    if mat.type == "MAT2":
        G = np.array([[mat.G11, mat.G12, mat.G13], [mat.G12, mat.G22, mat.G23], [mat.G13, mat.G23, mat.G33]], float)
        return G, G[:2, :2].copy()
    deck.refuse(card, f"{card} {eid}: material {mat.type} {mat.mid} is not supported for shells (MAT1, MAT2, MAT8)")


def _shell_section(deck: _Deck, card: str, elem) -> np.ndarray:
    """A, D, S (material axes), mass per area and the drilling factor, as structure_core takes them."""
    eid, prop = elem.eid, elem.pid_ref
    if prop.type != "PSHELL":
        deck.refuse(card, f"{card} {eid}: property {prop.type} {prop.pid} is not supported (PSHELL)")
    if prop.mid4 not in (None, 0):
        deck.refuse(card, f"{card} {eid}: PSHELL {prop.pid} has MID4 (membrane-bending coupling): not supported")
    if float(getattr(elem, "zoffset", 0.0) or 0.0) != 0.0:
        deck.refuse(card, f"{card} {eid}: ZOFFS {elem.zoffset}: shell offsets are not supported")
    t = float(prop.t or 0.0)
    corner = [getattr(elem, f"T{i}", None) for i in range(1, len(elem.node_ids) + 1)]
    if any(c is not None for c in corner):
        values = {float(c) * (t if getattr(elem, "tflag", 0) == 1 else 1.0) for c in corner if c is not None}
        if len(values) > 1 or None in corner:
            deck.refuse(card, f"{card} {eid}: corner thicknesses {corner}: a varying thickness is not supported")
        t = values.pop()
    if not t > 0:
        deck.refuse(card, f"{card} {eid}: PSHELL {prop.pid} thickness {t} (must be > 0)")
    A, D, S, rho = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((2, 2)), 0.0
    if prop.mid1_ref is not None:
        G1, _ = _plane_stress(deck, card, eid, prop.mid1_ref)
        A, rho = t * G1, float(prop.mid1_ref.rho or 0.0)
    if prop.mid2_ref is not None:
        G2, shear2 = _plane_stress(deck, card, eid, prop.mid2_ref)
        D = float(prop.twelveIt3 if prop.twelveIt3 is not None else 1.0) * t**3 / 12 * G2
        rho = rho or float(prop.mid2_ref.rho or 0.0)
        if prop.mid3_ref is not None:
            S = float(prop.tst if prop.tst is not None else 0.833333) * t * _plane_stress(deck, card, eid, prop.mid3_ref)[1]
        else:  # NASTRAN's rigid transverse shear, approximated by the Mindlin plate's (module docstring)
            S = 5.0 / 6.0 * t * shear2
    drilling = 1e-6 * _param(deck.model, "K6ROT", 100.0)
    return _vector(np.concatenate([A.ravel(), D.ravel(), S.ravel(), [rho * t + float(prop.nsm or 0.0), drilling]]))


def _material_direction(elem) -> tuple[np.ndarray, float]:
    """CQUAD4's THETA (radians, from the G1-G2 side) or MCID (its x axis in basic)."""
    value = elem.theta_mcid
    if isinstance(value, int):
        return _vector(elem.theta_mcid_ref.beta()[0]), 0.0
    return np.zeros(3), np.radians(float(value or 0.0))


def _pins(*flags) -> int:
    bits = 0
    for end, flag in enumerate(flags):
        for c in components(flag):
            bits |= 1 << (6 * end + c - 1)
    return bits


def _check(status: int, error) -> None:
    if status != 0:
        raise CaseError(error.value.decode(errors="replace"))


def _add_elements(lib, handle, deck: _Deck, coupled: bool) -> None:
    error = ctypes.create_string_buffer(ERROR_SIZE)
    model, where = deck.model, f"[nastran] bdf = {str(deck.path)!r}: "
    for eid, elem in sorted(model.elements.items()):
        card = elem.type
        if card in ("CBAR", "CBEAM"):
            a, b = (deck.grid_row(card, eid, g) for g in elem.node_ids[:2])
            offt = getattr(elem, "offt", None) or "GGG"
            # the old integer form (field 9 "F": 1 the vector X, 2 the grid G0) is the vector's in GA's CD
            offt = "GGG" if isinstance(offt, int) else offt.upper()
            if card == "CBEAM" and (getattr(elem, "sa", 0) or getattr(elem, "sb", 0)):
                deck.refuse(card, f"CBEAM {eid}: warping scalar points SA/SB are not supported")
            if elem.g0:
                v = deck.positions[deck.grid_row(card, eid, elem.g0)] - deck.positions[a]
            else:
                v = deck.in_frame(card, eid, offt, 0, a, elem.x)
            wa = deck.in_frame(card, eid, offt, 1, a, elem.wa)
            wb = deck.in_frame(card, eid, offt, 2, b, elem.wb)
            section = _bar_section(deck, card, eid, elem.pid_ref)
            status = lib.aeroarma_fe_add_bar(handle, (where + card).encode(), eid, a, b, pointer(_vector(v)),
                                             pointer(_vector(wa)), pointer(_vector(wb)), pointer(section),
                                             _pins(elem.pa, elem.pb), int(coupled), error, ERROR_SIZE)
        elif card in ("CROD", "CONROD"):
            a, b = (deck.grid_row(card, eid, g) for g in elem.node_ids[:2])
            prop = elem if card == "CONROD" else elem.pid_ref
            E, G, rho = _material(deck, card, eid, prop)
            A, J, nsm = float(prop.A or 0.0), float(prop.j or 0.0), float(prop.nsm or 0.0)
            status = lib.aeroarma_fe_add_rod(handle, (where + card).encode(), eid, a, b,
                                             pointer(_vector([E, G, A, J, rho * A + nsm])), int(coupled), error,
                                             ERROR_SIZE)
        elif card in ("CELAS1", "CELAS2"):
            k = elem.pid_ref.k if card == "CELAS1" else elem.k
            status = _add_scalar(lib, handle, deck, elem, card, eid, float(k), False, error)
        elif card in ("CQUAD4", "CTRIA3"):
            grids = np.array([deck.grid_row(card, eid, g) for g in elem.node_ids], np.int64)
            direction, theta = _material_direction(elem)
            add = lib.aeroarma_fe_add_quad4 if card == "CQUAD4" else lib.aeroarma_fe_add_tria3
            status = add(handle, (where + card).encode(), eid, pointer(grids), pointer(_shell_section(deck, card, elem)),
                         pointer(direction), theta, int(coupled), error, ERROR_SIZE)
        elif card.startswith(("CDAMP", "CVISC")):
            continue  # dampers: no effect on real modes
        else:
            deck.refuse(card, f"{card} {eid}: this element is not supported (see docs/validation_nastran.md)")
        _check(status, error)
    for eid, mass in sorted(model.masses.items()):
        card = mass.type
        if card in ("CMASS1", "CMASS2"):
            value = mass.pid_ref.mass if card == "CMASS1" else mass.mass
            status = _add_scalar(lib, handle, deck, mass, card, eid, float(value), True, error)
        elif card == "CONM2":
            status = _add_conm2(lib, handle, deck, mass, eid, where, error)
        elif card == "CONM1":
            row = deck.grid_row(card, eid, mass.nid)
            lower = np.tril(np.asarray(mass.mass_matrix, float))  # pyNastran keeps the card's lower triangle
            matrix = lower + lower.T - np.diag(np.diag(lower))
            cid = int(mass.Cid())
            if cid:  # in the system's axes at the grid: u_cid = R^T u_basic
                coord = model.coords[cid]
                R = output_frames(coord, deck.positions[row:row + 1])[0].T
                turn = np.kron(np.eye(2), R)
                matrix = turn @ matrix @ turn.T
            status = lib.aeroarma_fe_add_grid_mass(handle, (where + card).encode(), eid, row,
                                                   pointer(_vector(matrix.ravel())), error, ERROR_SIZE)
        else:
            deck.refuse(card, f"{card} {eid}: this mass element is not supported (CONM1, CONM2, CMASS1, CMASS2)")
        _check(status, error)


def _add_scalar(lib, handle, deck: _Deck, elem, card: str, eid: int, value: float, is_mass: bool, error) -> int:
    g1, g2 = (list(elem.node_ids) + [None, None])[:2]
    a = deck.dof(card, eid, g1, elem.c1)
    b = deck.dof(card, eid, g2, elem.c2)
    if a < 0:
        a, b = b, -1
    if a < 0:
        deck.refuse(card, f"{card} {eid} connects no GRID")
    return lib.aeroarma_fe_add_scalar(handle, f"[nastran] bdf = {str(deck.path)!r}: {card}".encode(), eid, a, b, value,
                                      int(is_mass), error, ERROR_SIZE)


def _add_conm2(lib, handle, deck: _Deck, mass, eid: int, where: str, error) -> int:
    row = deck.grid_row("CONM2", eid, mass.nid)
    I = np.asarray(mass.I, float)
    inertia = np.array([[I[0], -I[1], -I[3]], [-I[1], I[2], -I[4]], [-I[3], -I[4], I[5]]])
    X = np.asarray(mass.X, float)
    cid = int(mass.Cid())
    if cid == -1:  # X is the centre of gravity in basic; the inertia is in basic
        offset = X - deck.positions[row]
    elif cid == 0:
        offset = X
    else:  # X and the inertia in the system's own rectangular axes (NASTRAN: even for a curvilinear CID)
        beta = mass.cid_ref.beta()  # rows: its axes in basic
        offset, inertia = beta.T @ X, beta.T @ inertia @ beta
    return lib.aeroarma_fe_add_point_mass(handle, (where + "CONM2").encode(), eid, row, float(mass.mass),
                                          pointer(_vector(offset)), pointer(_vector(inertia.ravel())), error,
                                          ERROR_SIZE)


def _subcase_value(model, subcase: int | None, name: str):
    cases = getattr(model, "subcases", {}) or {}
    for key in ([subcase] if subcase is not None else []) + sorted(k for k in cases if k != 0) + [0]:
        case = cases.get(key)
        if case is not None and case.has_parameter(name)[0]:
            return int(case[name][0]), key
    return None, (subcase if subcase is not None else 1)


def _constrained(deck: _Deck, spc_id: int | None) -> set[int]:
    model = deck.model
    held = set()
    for g in deck.grid_ids:
        for c in components(model.nodes[int(g)].ps):
            held.add(6 * deck.row[int(g)] + c - 1)
    if spc_id is None:
        return held
    pending, seen = [spc_id], set()
    while pending:
        sid = pending.pop()
        if sid in seen:
            continue
        seen.add(sid)
        for add in model.spcadds.get(sid, []):
            pending.extend(int(s) for s in add.sets)
        for card in model.spcs.get(sid, []):
            if card.type == "SPC1":
                pairs = [(n, card.components) for n in card.node_ids]
            elif card.type == "SPC":
                pairs = list(zip(card.node_ids, card.components))
            else:
                deck.refuse(card.type, f"{card.type} in SPC set {sid} is not supported (SPC, SPC1, SPCADD)")
            for node, comps in pairs:
                for c in components(comps):
                    held.add(6 * deck.grid_row(card.type, sid, node) + c - 1)
        if sid not in model.spcs and sid not in model.spcadds:
            deck.refuse("SPC", f"the case control's SPC = {spc_id} names set {sid}, which the deck does not define")
    return held


def _rigid_relation(deck: _Deck, card: str, eid: int, rows: list[int], independent: list[tuple[int, int]],
                    dependent: list[tuple[int, int]]):
    """The dependent DOFs of a rigid element as combinations of its independent ones."""
    modes = rigid_body_modes(deck.positions[rows], deck.axes[rows], deck.positions[rows[0]])
    local = {r: k for k, r in enumerate(rows)}
    pick = lambda pairs: [6 * local[r] + c - 1 for r, c in pairs]  # noqa: E731
    phi_n, phi_m = modes[pick(independent)], modes[pick(dependent)]
    if phi_n.shape[0] != 6 or np.linalg.matrix_rank(phi_n, tol=1e-9 * max(1.0, np.abs(phi_n).max())) < 6:
        deck.refuse(card, f"{card} {eid}: its {len(independent)} independent DOFs do not fix a rigid body (six "
                          "independent components are needed)")
    coefficients = phi_m @ np.linalg.inv(phi_n)
    g = lambda pairs: [6 * r + c - 1 for r, c in pairs]  # noqa: E731
    return g(independent), dict(zip(g(dependent), coefficients))


def _rigid_elements(deck: _Deck) -> list:
    out = []
    for eid, elem in sorted(deck.model.rigid_elements.items()):
        card = elem.type
        if card == "RBE2":
            n = deck.grid_row(card, eid, elem.gn)
            dependents = [deck.grid_row(card, eid, g) for g in elem.Gmi]
            rows = [n] + dependents
            independent = [(n, c) for c in range(1, 7)]
            dependent = [(m, c) for m in dependents for c in components(elem.cm)]
        elif card == "RBAR":
            a, b = (deck.grid_row(card, eid, g) for g in (elem.ga, elem.gb))
            rows = [a, b]
            independent = [(a, c) for c in components(elem.cna)] + [(b, c) for c in components(elem.cnb)]
            cma, cmb = components(elem.cma), components(elem.cmb)
            if not cma and not cmb:  # NASTRAN: every DOF not independent
                cma = [c for c in range(1, 7) if c not in components(elem.cna)]
                cmb = [c for c in range(1, 7) if c not in components(elem.cnb)]
            dependent = [(a, c) for c in cma] + [(b, c) for c in cmb]
        elif card == "RBE3":
            out.append(_rbe3_relation(deck, elem))
            continue
        else:
            deck.refuse(card, f"{card} {eid}: this rigid element is not supported (RBE2, RBAR, RBE3)")
        out.append((card, eid) + _rigid_relation(deck, card, eid, rows, independent, dependent))
    return out


def _rbe3_relation(deck: _Deck, elem):
    """RBE3: the reference grid's REFC components as the weighted least-squares rigid fit of the
    independent (grid, component) set: u_ref = (Phi^T W Phi)^-1 Phi^T W u_n."""
    card, eid = "RBE3", elem.eid
    if elem.Gmi:
        deck.refuse(card, f"RBE3 {eid}: UM (other dependent DOFs) is not supported")
    ref = deck.grid_row(card, eid, elem.refgrid)
    pairs, weights = [], []
    for weight, comps, grids in zip(elem.weights, elem.comps, elem.Gijs):
        for g in grids:
            row = deck.grid_row(card, eid, g)
            for c in components(comps):
                pairs.append((row, c))
                weights.append(float(weight))
    rows = sorted({r for r, _ in pairs})
    distances = np.linalg.norm(deck.positions[rows] - deck.positions[ref], axis=1)
    lc = float(distances.mean()) if distances.mean() > 0 else 1.0
    modes = rigid_body_modes(deck.positions[rows], deck.axes[rows], deck.positions[ref])
    local = {r: k for k, r in enumerate(rows)}
    phi = modes[[6 * local[r] + c - 1 for r, c in pairs]]
    w = np.array([wt * (lc**2 if c > 3 else 1.0) for (r, c), wt in zip(pairs, weights)])
    normal = phi.T @ (w[:, None] * phi)
    # the independent DOFs may fix only part of the rigid body (four grids' T3: plunge, pitch and
    # roll); the REFC components must lie in that part, and the fit is the minimum-norm one
    values, vectors = np.linalg.eigh(normal)
    free_motions = vectors[:, values <= 1e-9 * max(values.max(), 1e-300)]
    to_cd = np.kron(np.eye(2), deck.axes[ref].T)                   # basic (u, theta) -> the reference's CD
    dependent = components(elem.refc)
    undetermined = [c for c in dependent if np.abs(to_cd[c - 1] @ free_motions).max(initial=0.0) > 1e-9]
    if undetermined:
        deck.refuse(card, f"RBE3 {eid}: its independent DOFs do not determine the reference's component(s) "
                          f"{undetermined} (too few or collinear grids for them)")
    fit = to_cd @ np.linalg.pinv(normal, rcond=1e-9, hermitian=True) @ (phi.T * w)
    relation = {6 * ref + c - 1: fit[c - 1] for c in dependent}
    return card, eid, [6 * r + c - 1 for r, c in pairs], relation


def _method(deck: _Deck, method_id: int | None):
    """(lower, upper) omega^2, the number of modes at most, and the normalization (0 MASS, 1 MAX)."""
    model = deck.model
    if method_id is None or method_id not in model.methods:
        deck.refuse("EIGRL", f"the case control's METHOD = {method_id} names no EIGRL or EIGR card")
    m = model.methods[method_id]
    if m.type == "EIGRL":
        f1, f2, nd, ne = m.v1, m.v2, m.nd, None
    else:
        f1, f2, nd, ne = m.f1, m.f2, m.nd, m.ne
        if m.method in TRIDIAGONAL_METHODS and nd:  # these find every root; ND vectors, the lowest
            f1 = f2 = None
    norm = (m.norm or "MASS").upper()
    if norm not in ("MASS", "MAX"):
        deck.refuse(m.type, f"{m.type} {method_id}: NORM {norm!r} is not supported (MASS or MAX)")
    lower = -np.inf if f1 is None or f1 <= 0 else (2 * np.pi * f1) ** 2
    upper = np.inf if f2 is None or f2 <= 0 else (2 * np.pi * f2) ** 2
    count = int(nd or ne or 0) or None
    return lower, upper, count, 0 if norm == "MASS" else 1


def _param(model, name: str, default: float) -> float:
    card = model.params.get(name)
    return float(card.values[0]) if card is not None and card.values and card.values[0] is not None else default


def _skipped_and_refused(deck: _Deck) -> dict:
    skipped = {}
    for name, count in sorted(deck.model.card_count.items()):
        if name in UNSUPPORTED_CARDS:
            deck.refuse(name, f"{name} has structural effect and is not supported here (see docs/validation_nastran.md)")
        if name not in SUPPORTED_CARDS and name != "ENDDATA":
            skipped[name] = count
    return skipped


def rigid_mode_count(omega_squared: np.ndarray) -> int:
    """The modes below 1e-3 of the first elastic frequency (the lowest at or above 1e-3 of the
    highest found): the rigid-body modes.

    Parameters
    ----------
    omega_squared : ndarray
        The modes' eigenvalues, ascending.

    Returns
    -------
    int
    """
    f = np.sqrt(np.clip(omega_squared, 0.0, None))
    if not len(f) or f.max() == 0.0:
        return len(f)
    first_elastic = f[f >= 1e-3 * f.max()].min()
    return int(np.count_nonzero(f < 1e-3 * first_elastic))


def _check_suport(deck: _Deck, omega_squared: np.ndarray, suport: list) -> None:
    rigid = rigid_mode_count(omega_squared)
    if suport and rigid == len(omega_squared) and rigid <= len(suport):
        return  # only rigid modes asked for: nothing elastic to tell them from
    if suport and rigid != len(suport):
        why = ("a constraint holds the body in a freedom SUPORT declares free" if rigid < len(suport)
               else "a mechanism outside SUPORT (a freedom with no stiffness that SUPORT does not declare)")
        deck.refuse("SUPORT", f"SUPORT declares {len(suport)} rigid-body DOFs {suport}, but {rigid} modes are below 1e-3 "
                              f"of the first elastic frequency: {why}")
    if rigid:
        log.info("%s: %d rigid-body modes (below 1e-3 of the first elastic frequency)", deck.path.name, rigid)


def _suport_rigid_modes(deck: _Deck, data: np.ndarray, mass: np.ndarray, suport: list, normalization: int):
    """The rigid-body modes rebuilt from the SUPORT DOFs, as NASTRAN builds them: the k-th is the
    rigid motion with unit value at the k-th SUPORT DOF and zero at the others, made mass-orthogonal
    to the ones before it (Gram-Schmidt in SUPORT's order), at omega^2 = 0 exactly.

    The eigensolver's rigid modes are any mass-orthogonal basis of the same space (Phi^T M Phi =
    diag(mass)), so the new ones Psi = Phi A need no mass matrix: Psi^T M Psi = A^T diag(mass) A.
    """
    r = len(suport)
    flat = data.reshape(len(data), -1)                             # (modes, g-set)
    columns = [6 * deck.row[g] + c - 1 for g, c in suport]
    phi = flat[:r].T                                               # (g-set, r): the rigid subspace
    at_suport = phi[columns]                                       # (r, r)
    if np.linalg.cond(at_suport) > 1e10:
        deck.refuse("SUPORT", f"SUPORT DOFs {suport} do not fix the rigid-body motions (they are not independent)")
    A = np.linalg.inv(at_suport)                                   # unit at each SUPORT DOF
    gram = A.T @ np.diag(mass[:r]) @ A
    L = np.linalg.cholesky(gram)
    psi = phi @ A @ np.linalg.inv(L).T                             # mass-orthonormal, in SUPORT's order
    new_mass = np.ones(r)
    if normalization == 1:  # MAX: the largest component 1
        scale = psi[np.argmax(np.abs(psi), axis=0), np.arange(r)]
        psi, new_mass = psi / scale, 1.0 / scale**2
    else:
        psi *= np.sign(psi[np.argmax(np.abs(psi), axis=0), np.arange(r)])
    out = flat.copy()
    out[:r] = psi.T
    mass = mass.copy()
    mass[:r] = new_mass
    return out.reshape(data.shape), mass, np.zeros(r)


def solve_deck_modes(model, path: Path, subcase: int | None = None) -> DeckSolution:
    """The real modes of a cross-referenced deck (pyNastran BDF), solved by structure_core.

    Parameters
    ----------
    model : pyNastran BDF
        The deck, read with xref.
    path : Path
        Its file, for the messages.
    subcase : int, optional
        The subcase whose SPC and METHOD apply (None: the first that names them, else the global).

    Returns
    -------
    DeckSolution

    Raises
    ------
    CaseError
        For an unsupported card (named with its file and line), a bad reference or value, a
        mechanism or a mass matrix that is not positive definite.
    """
    deck = _Deck(model, path)
    skipped = _skipped_and_refused(deck)
    spc_id, case = _subcase_value(model, subcase, "SPC")
    method_id, _ = _subcase_value(model, subcase, "METHOD")
    lower, upper, count, normalization = _method(deck, method_id)
    G, free = constraint_matrix(len(deck.grid_ids), _constrained(deck, spc_id), _rigid_elements(deck), deck.labels,
                                f"[nastran] bdf = {str(path)!r}")
    lib = _core()
    error = ctypes.create_string_buffer(ERROR_SIZE)
    axes = np.ascontiguousarray(deck.axes.reshape(-1, 9))
    handle = lib.aeroarma_fe_create(len(deck.grid_ids), pointer(_vector(deck.positions)), pointer(axes), error,
                                    ERROR_SIZE)
    if not handle:
        raise CaseError(f"[nastran] bdf = {str(path)!r}: {error.value.decode(errors='replace')}")
    try:
        _add_elements(lib, handle, deck, _param(model, "COUPMASS", -1.0) > 0)
        n_free = G.shape[1]
        wanted = min(count or n_free, n_free)
        coo = G.tocoo()
        rows, cols = np.ascontiguousarray(coo.row, np.int64), np.ascontiguousarray(coo.col, np.int64)
        labels = "\n".join(deck.labels[int(d)] for d in free).encode()
        n_g = 6 * len(deck.grid_ids)
        omega2, mass, shapes = np.zeros(wanted), np.zeros(wanted), np.zeros((wanted, n_g))
        found, sizes = ctypes.c_long(0), np.zeros(3, np.int64)
        status = lib.aeroarma_fe_modes(handle, len(rows), pointer(rows),
                                       pointer(cols),
                                       pointer(_vector(coo.data)), n_free, labels, _param(model, "WTMASS", 1.0),
                                       wanted, lower, upper, normalization, pointer(omega2), pointer(mass),
                                       pointer(shapes), ctypes.byref(found),
                                       pointer(sizes), error, ERROR_SIZE)
        if status != 0:
            raise CaseError(f"[nastran] bdf = {str(path)!r}: {error.value.decode(errors='replace')}")
    finally:
        lib.aeroarma_fe_free(handle)
    n = found.value
    if n == 0:
        raise CaseError(f"[nastran] bdf = {str(path)!r}: METHOD {method_id} finds no mode in its range")
    data = shapes[:n].reshape(n, len(deck.grid_ids), 6)
    suport = [(int(g), c) for card in getattr(model, "suport", []) for g, cs in zip(card.node_ids, card.Cs)
              for c in components(cs)]
    _check_suport(deck, omega2[:n], suport)
    if suport and rigid_mode_count(omega2[:n]) == len(suport):
        data, mass[:n], omega2[:len(suport)] = _suport_rigid_modes(deck, data, mass[:n], suport, normalization)
    result = ResultModes(case, deck.grid_ids.copy(), data, omega2[:n].copy(), np.arange(1, n + 1), mass[:n].copy())
    solution = DeckSolution(result, n_free, int(sizes[0]), int(sizes[1]), int(sizes[2]), skipped, suport)
    log.info("%s: %r; skipped (no structural effect on real modes): %s", path.name, solution,
             ", ".join(f"{k} x{v}" for k, v in skipped.items()) or "nothing")
    return solution
