"""Rigid-body modes in the flutter search: which roots are the free body's neutral motions.

A free-flying vehicle's structure has coordinates without stiffness (K_ii = 0). Without gravity
and at a fixed flight speed the linear aeroelastic system keeps, at every density, the roots of the
motions that change no incidence: a uniform translation (heave, and a steady climb with the pitch
that keeps the incidence at zero) is a double root at s = 0 (z = 1), a Jordan chain. Round-off in
the aerodynamic matrices (the spline of a uniform translation, an identified model's gain) splits
it into s = +-sqrt(eps): a growing root of 1e-5 /s that is no instability. These neutral roots are
left out of the stability margin: a root counts when |s| is at least `neutral_rate` = 1e-3 of the
slowest elastic mode's circular frequency, the same line that tells rigid from elastic modes
(structure.rigid_modes). A divergence (a real root growing with the
density) and the short-period and phugoid-like pairs cross that line as soon as they matter.

The reference flight condition is the steady flow at zero incidence of the undeflected vehicle, in
which no trim force is needed (gravity is not modelled): docs/decisions.md, "Free-flying vehicles".
"""

from __future__ import annotations

import numpy as np

from ..structure.rigid_modes import RIGID_FRACTION, rigid_mask

__all__ = ["NEUTRAL_FRACTION", "rigid_coordinates", "neutral_rate", "translation_count"]

NEUTRAL_FRACTION = RIGID_FRACTION  # of the slowest elastic circular frequency: below it a root is the body's


def rigid_coordinates(M: np.ndarray, K: np.ndarray) -> np.ndarray:
    """The coordinates without stiffness: those whose K row, scaled by their mass, is a rigid
    mode's (structure.rigid_modes.rigid_mask of sqrt(max |K_ij| / M_ii)).

    Parameters
    ----------
    M, K : ndarray, shape (N, N)
        Generalized mass and stiffness.

    Returns
    -------
    ndarray of bool, shape (N,)
    """
    row = np.abs(K).max(axis=1) / np.maximum(np.abs(np.diag(M)), 1e-300)
    return rigid_mask(np.sqrt(row))


def neutral_rate(M: np.ndarray, K: np.ndarray) -> float:
    """The |s| [1/s] below which a root is a neutral rigid-body motion; 0 without rigid modes.

    Parameters
    ----------
    M, K : ndarray, shape (N, N)
        Generalized mass and stiffness.

    Returns
    -------
    float
        NEUTRAL_FRACTION times the slowest elastic mode's circular frequency.
    """
    rigid = rigid_coordinates(M, K)
    if not rigid.any() or rigid.all():
        return 0.0
    elastic = ~rigid
    omega2 = np.linalg.eigvals(np.linalg.solve(M[np.ix_(elastic, elastic)], K[np.ix_(elastic, elastic)])).real
    return float(NEUTRAL_FRACTION * np.sqrt(max(omega2.min(), 0.0)))


def translation_count(structure, M: np.ndarray, K: np.ndarray) -> int:
    """Rigid coordinates that move the aerodynamic surface as a uniform translation (no normal
    turns): each adds neutral roots instead of a mode to a free response.

    Parameters
    ----------
    structure : ModalStructure
        The built structure; its ``surface`` (SurfaceModes) if it has one.
    M, K : ndarray, shape (N, N)
        Generalized mass and stiffness.

    Returns
    -------
    int
    """
    surface = getattr(structure, "surface", None)
    if surface is None or not hasattr(surface, "phi"):
        return 0
    count = 0
    for k in np.flatnonzero(rigid_coordinates(M, K)[: surface.phi.shape[1]]):
        phi, turn = surface.phi[:, k], surface.dnormal[:, k]
        size = np.abs(phi).max()
        if size > 0 and np.abs(phi - phi.mean(axis=0)).max() <= 1e-6 * size and np.abs(turn).max() <= 1e-6 * size:
            count += 1
    return count
