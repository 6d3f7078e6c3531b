"""The package's native libraries (the units' and the cores'), found and loaded in one place.

CMake installs them into aeroarma/binaries/<platform>/ when the package is built; the FMU builder
copies a unit's library into its FMU, and the ctypes bindings (cfd.solver, structure.plate_wing.plate) load
them through `library`.
"""

from __future__ import annotations

import ctypes
from functools import lru_cache
from pathlib import Path

import numpy as np

__all__ = ["PLATFORM", "BINARIES", "unit_library", "library", "pointer"]

PLATFORM = "linux64"
BINARIES = Path(__file__).resolve().parent.parent / "binaries" / PLATFORM


def unit_library(name: str) -> Path:
    """The installed native library ``name``.so (a unit's, or structure_core's, cfd_core's).

    Parameters
    ----------
    name : str
        The library's name, without .so.

    Returns
    -------
    Path
        Under BINARIES.

    Raises
    ------
    FileNotFoundError
        If the package was not built and installed (the library is missing).
    """
    path = BINARIES / f"{name}.so"
    if not path.exists():
        raise FileNotFoundError(f"unit library {path} is missing: is the package built and installed?")
    return path


@lru_cache(maxsize=None)
def library(name: str) -> ctypes.CDLL:
    """The loaded library ``name`` (once per process); its binding declares the argument types."""
    return ctypes.CDLL(str(unit_library(name)))


def pointer(array: np.ndarray, ctype):
    """A ctypes pointer to a contiguous numpy array's data (the array must outlive the call).

    Parameters
    ----------
    array : numpy.ndarray
        A contiguous array.
    ctype : ctypes type
        The element type (ctypes.c_double).

    Returns
    -------
    ctypes pointer
    """
    return array.ctypes.data_as(ctypes.POINTER(ctype))
