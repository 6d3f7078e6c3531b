"""Which modes of a structure are its rigid-body ones: the one line that tells them from the elastic
modes, for the deck solver's SUPORT check, the pre-flight checks and the flutter search
(aeroelastic.rigid_body).

A mode is rigid when its frequency is below RIGID_FRACTION of the first elastic one, the first
elastic being the lowest at or above RIGID_FRACTION of the highest. A structure whose frequencies
are all zero is all rigid.
"""

from __future__ import annotations

import numpy as np

__all__ = ["RIGID_FRACTION", "rigid_mask", "rigid_mode_count"]

RIGID_FRACTION = 1e-3


def rigid_mask(frequencies) -> np.ndarray:
    """The rigid-body modes among `frequencies` (any order, any unit of frequency).

    Parameters
    ----------
    frequencies : array_like
        The modes' frequencies, >= 0.

    Returns
    -------
    ndarray of bool
    """
    f = np.asarray(frequencies, float)
    if not f.size or f.max() == 0.0:
        return np.ones(f.shape, bool)
    first_elastic = f[f >= RIGID_FRACTION * f.max()].min()
    return f < RIGID_FRACTION * first_elastic


def rigid_mode_count(omega_squared) -> int:
    """How many of the modes are rigid-body modes (`rigid_mask` of their frequencies).

    Parameters
    ----------
    omega_squared : array_like
        The modes' eigenvalues [rad^2/s^2] (a rigid mode's round-off may be below zero).

    Returns
    -------
    int
    """
    return int(np.count_nonzero(rigid_mask(np.sqrt(np.clip(np.asarray(omega_squared, float), 0.0, None)))))
