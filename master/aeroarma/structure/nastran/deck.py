"""A NASTRAN deck as structure_core sees it: its grids and their frames, the C entry points
(structure_core/fe_api.cpp through ctypes), and the card checks shared by the readers
(structure.nastran.deck_elements, deck_constraints)."""

from __future__ import annotations

import ctypes
import re
from functools import lru_cache
from pathlib import Path

import numpy as np

from ...errors import CaseError
from ...fmi.native import library, pointer as _pointer
from .frames import CYLINDRICAL, RECTANGULAR, SPHERICAL, output_frames

__all__ = ["ERROR_SIZE", "Deck", "card_location", "core", "vector", "pointer", "param"]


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
def core():
    """structure_core.so with its fe_api entry points' argument and result types (loaded once)."""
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
    lib.aeroarma_fe_reduced.argtypes = [ctypes.c_void_p, i, long_p, long_p, double_p, i, d, i, long_p, long_p, double_p,
                                        long_p, long_p, double_p, long_p] + tail
    lib.aeroarma_fe_add_quad4.argtypes = [ctypes.c_void_p, c, i, long_p, double_p, double_p, d, ctypes.c_int] + tail
    lib.aeroarma_fe_add_tria3.argtypes = lib.aeroarma_fe_add_quad4.argtypes
    lib.aeroarma_fe_add_grid_mass.argtypes = [ctypes.c_void_p, c, i, i, double_p] + tail
    for name in ("add_bar", "add_rod", "add_point_mass", "add_scalar", "add_quad4", "add_tria3", "add_grid_mass",
                 "reduced", "modes"):
        getattr(lib, f"aeroarma_fe_{name}").restype = ctypes.c_int
    return lib


def vector(values) -> np.ndarray:
    """A contiguous float array of `values`, for the C calls.

    Parameters
    ----------
    values : array_like

    Returns
    -------
    ndarray of float
    """
    return np.ascontiguousarray(values, dtype=float)


def pointer(array: np.ndarray):
    """A double* to a float array, a long* to an integer one (the array must outlive the call).

    Parameters
    ----------
    array : ndarray
        Contiguous, of float or int64.

    Returns
    -------
    ctypes pointer
    """
    return _pointer(array, ctypes.c_long if array.dtype.kind == "i" else ctypes.c_double)


class Deck:
    """The deck's grids and frames, and the card checks, shared by the element readers.

    Parameters
    ----------
    model : pyNastran BDF
        The cross-referenced deck.
    path : Path
        Its file, for the messages.

    Raises
    ------
    CaseError
        For a deck without GRIDs, or a CD system that is not rectangular, cylindrical or spherical.
    """

    def __init__(self, model, path: Path):
        self.model, self.path = model, path
        self.source = f"[nastran] bdf = {str(path)!r}"  # what every message about the deck starts with
        self.grid_ids = np.array(sorted(model.nodes), int)
        if not len(self.grid_ids):
            raise CaseError(f"{self.source}: no GRID cards")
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
        """Raise a CaseError naming the deck, the card, its file and line, and `why`.

        Parameters
        ----------
        card : str
            The card's name (its first occurrence is located).
        why : str
            What is wrong.

        Raises
        ------
        CaseError
            Always.
        """
        raise CaseError(f"{self.source}: {card} ({card_location(self.model, card)}): {why}")

    def grid_row(self, card: str, eid: int, grid) -> int:
        """The 0-based row of a GRID id.

        Parameters
        ----------
        card : str
            The card that refers to it, for the message.
        eid : int
            Its id.
        grid : int
            The GRID id.

        Returns
        -------
        int

        Raises
        ------
        CaseError
            If the deck does not define that GRID (a scalar point, a missing grid).
        """
        grid = int(grid)
        if grid not in self.row:
            self.refuse(card, f"{card} {eid} refers to GRID {grid}, which the deck does not define (a scalar point?)")
        return self.row[grid]

    def dof(self, card: str, eid: int, grid, component) -> int:
        """The g-set DOF of a scalar element's (grid, component), -1 for a grounded end.

        Parameters
        ----------
        card : str
            The element's card, for the message.
        eid : int
            Its id.
        grid : int or None
            The GRID id (None or 0: grounded).
        component : int
            1-6.

        Returns
        -------
        int

        Raises
        ------
        CaseError
            For a component outside 1-6 or a grid the deck does not define.
        """
        if grid in (None, 0):
            return -1
        c = int(component or 0)
        if not 1 <= c <= 6:
            self.refuse(card, f"{card} {eid}: component {component} at GRID {grid} (must be 1-6)")
        return 6 * self.grid_row(card, eid, grid) + c - 1

    def in_frame(self, card: str, eid: int, offt: str, position: int, grid_row: int, vector) -> np.ndarray:
        """A vector of a bar (OFFT character `position`: 0 the orientation vector, 1 and 2 the end
        offsets) in basic components: given in its grid's CD system (G) or the basic one (B).

        Parameters
        ----------
        card : str
            The bar's card, for the message.
        eid : int
            Its id.
        offt : str
            Its OFFT (three letters).
        position : int
            Which letter applies.
        grid_row : int
            The row of the grid whose CD system a G refers to.
        vector : array_like or None
            The vector as given (None: zero).

        Returns
        -------
        ndarray, shape (3,)

        Raises
        ------
        CaseError
            For an element-system offset (O) that is not zero.
        """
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


def param(model, name: str, default: float) -> float:
    """A PARAM's first value, or `default` without the card.

    Parameters
    ----------
    model : pyNastran BDF
        The deck.
    name : str
        The parameter (WTMASS).
    default : float
        Its value without the card.

    Returns
    -------
    float
    """
    card = model.params.get(name)
    return float(card.values[0]) if card is not None and card.values and card.values[0] is not None else default
