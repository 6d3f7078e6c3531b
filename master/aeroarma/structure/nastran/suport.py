"""Rigid-body modes of a deck solved here: how many there are, SUPORT's check of that count, and the
modes rebuilt from SUPORT's DOFs as NASTRAN builds them."""

from __future__ import annotations

import logging

import numpy as np

from ..rigid_modes import rigid_mode_count
from .deck import Deck

__all__ = ["check_suport", "suport_rigid_modes"]

log = logging.getLogger(__name__)


def check_suport(deck: Deck, omega_squared: np.ndarray, suport: list) -> None:
    """SUPORT's DOFs must be as many as the rigid-body modes found (rigid_mode_count).

    Parameters
    ----------
    deck : Deck
        The deck.
    omega_squared : ndarray
        The modes found, ascending.
    suport : list of (int, int)
        SUPORT's (grid, component) pairs.

    Raises
    ------
    CaseError
        With both counts: fewer rigid modes (a constraint holds a declared freedom) or more (a
        mechanism outside SUPORT).
    """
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


def suport_rigid_modes(deck: Deck, data: np.ndarray, mass: np.ndarray, suport: list, normalization: int):
    """The rigid-body modes rebuilt from the SUPORT DOFs, as NASTRAN builds them: the k-th is the
    rigid motion with unit value at the k-th SUPORT DOF and zero at the others, made mass-orthogonal
    to the ones before it (Gram-Schmidt in SUPORT's order), at omega^2 = 0 exactly.

    The eigensolver's rigid modes are any mass-orthogonal basis of the same space (Phi^T M Phi =
    diag(mass)), so the new ones Psi = Phi A need no mass matrix: Psi^T M Psi = A^T diag(mass) A.
    
    Parameters
    ----------
    deck : Deck
        The deck.
    data : ndarray, shape (modes, grids, 6)
        The modes found (CD components), the rigid ones first.
    mass : ndarray
        Their generalized masses.
    suport : list of (int, int)
        SUPORT's (grid, component) pairs, as many as the rigid modes.
    normalization : int
        0 MASS, 1 MAX.

    Returns
    -------
    data : ndarray
        With the rigid modes replaced.
    mass : ndarray
        Their new generalized masses.
    omega_squared : ndarray
        Zeros, one per rigid mode.

    Raises
    ------
    CaseError
        If SUPORT's DOFs do not fix the rigid motions.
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
