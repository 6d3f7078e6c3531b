"""The elements of a NASTRAN deck handed to structure_core: bars and beams (PBAR, PBARL, PBEAM,
PBEAML), rods, shells (PSHELL with MAT1, MAT2, MAT8), springs, masses (structure.nastran.deck_model's
docstring says what each card becomes)."""

from __future__ import annotations

import ctypes
import logging

import numpy as np

from ...errors import CaseError
from .constraints import components
from .deck import ERROR_SIZE, Deck, param, pointer, vector
from .frames import output_frames

__all__ = ["add_elements", "check_status", "SECTION_SHEAR_FACTORS"]

log = logging.getLogger(__name__)


def _material(deck: Deck, card: str, eid: int, prop):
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


def _bar_section(deck: Deck, card: str, eid: int, prop) -> np.ndarray:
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
    return vector([E, G, A or 0.0, I1 or 0.0, I2 or 0.0, J or 0.0, k1, k2, rho * (A or 0.0) + (nsm or 0.0), polar])


def _plane_stress(deck: Deck, card: str, eid: int, mat) -> tuple[np.ndarray, np.ndarray]:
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


def _shell_section(deck: Deck, card: str, elem) -> np.ndarray:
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
    drilling = 1e-6 * param(deck.model, "K6ROT", 100.0)
    return vector(np.concatenate([A.ravel(), D.ravel(), S.ravel(), [rho * t + float(prop.nsm or 0.0), drilling]]))


def _material_direction(elem) -> tuple[np.ndarray, float]:
    """CQUAD4's THETA (radians, from the G1-G2 side) or MCID (its x axis in basic)."""
    value = elem.theta_mcid
    if isinstance(value, int):
        return vector(elem.theta_mcid_ref.beta()[0]), 0.0
    return np.zeros(3), np.radians(float(value or 0.0))


def _pins(*flags) -> int:
    bits = 0
    for end, flag in enumerate(flags):
        for c in components(flag):
            bits |= 1 << (6 * end + c - 1)
    return bits


def check_status(status: int, error) -> None:
    """Raise a C call's message as a CaseError when it failed.

    Parameters
    ----------
    status : int
        The call's result (0: success).
    error : ctypes string buffer
        Its message.

    Raises
    ------
    CaseError
        If status is not 0.
    """
    if status != 0:
        raise CaseError(error.value.decode(errors="replace"))


def add_elements(lib, handle, deck: Deck, coupled: bool) -> None:
    """Hand every element and mass of the deck to structure_core's model.

    Parameters
    ----------
    lib : ctypes library
        deck.core().
    handle : int
        The model (aeroarma_fe_create's).
    deck : Deck
        The deck.
    coupled : bool
        PARAM COUPMASS > 0: coupled mass for bars, rods and shells.

    Raises
    ------
    CaseError
        For an unsupported element or property (with its file and line), or structure_core's
        message for a bad value.
    """
    error = ctypes.create_string_buffer(ERROR_SIZE)
    model, where = deck.model, f"{deck.source}: "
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
            status = lib.aeroarma_fe_add_bar(handle, (where + card).encode(), eid, a, b, pointer(vector(v)),
                                             pointer(vector(wa)), pointer(vector(wb)), pointer(section),
                                             _pins(elem.pa, elem.pb), int(coupled), error, ERROR_SIZE)
        elif card in ("CROD", "CONROD"):
            a, b = (deck.grid_row(card, eid, g) for g in elem.node_ids[:2])
            prop = elem if card == "CONROD" else elem.pid_ref
            E, G, rho = _material(deck, card, eid, prop)
            A, J, nsm = float(prop.A or 0.0), float(prop.j or 0.0), float(prop.nsm or 0.0)
            status = lib.aeroarma_fe_add_rod(handle, (where + card).encode(), eid, a, b,
                                             pointer(vector([E, G, A, J, rho * A + nsm])), int(coupled), error,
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
        check_status(status, error)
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
                                                   pointer(vector(matrix.ravel())), error, ERROR_SIZE)
        else:
            deck.refuse(card, f"{card} {eid}: this mass element is not supported (CONM1, CONM2, CMASS1, CMASS2)")
        check_status(status, error)


def _add_scalar(lib, handle, deck: Deck, elem, card: str, eid: int, value: float, is_mass: bool, error) -> int:
    g1, g2 = (list(elem.node_ids) + [None, None])[:2]
    a = deck.dof(card, eid, g1, elem.c1)
    b = deck.dof(card, eid, g2, elem.c2)
    if a < 0:
        a, b = b, -1
    if a < 0:
        deck.refuse(card, f"{card} {eid} connects no GRID")
    return lib.aeroarma_fe_add_scalar(handle, f"{deck.source}: {card}".encode(), eid, a, b, value,
                                      int(is_mass), error, ERROR_SIZE)


def _add_conm2(lib, handle, deck: Deck, mass, eid: int, where: str, error) -> int:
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
                                          pointer(vector(offset)), pointer(vector(inertia.ravel())), error,
                                          ERROR_SIZE)
