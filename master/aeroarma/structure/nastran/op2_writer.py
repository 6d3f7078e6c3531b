"""A real eigenvector OP2 written with pyNastran 1.4.1's OP2 writer, readable as eigenvectors.

pyNastran's ``RealEigenvectorArray.add_modal_case`` marks the table with the displacement table code
(1), so the file it writes reads back as displacements; the eigenvector code (7) is set here. The
writer writes single precision (the components are stored as float32, as NASTRAN's OP2s hold them)
and no eigenvalue (LAMA) table: the generalized masses of a file written here come from the deck's
EIGRL/EIGR normalization when read (structure.nastran.files).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["EIGENVECTOR_TABLE_CODE", "write_eigenvector_op2"]

EIGENVECTOR_TABLE_CODE = 7  # OUG tables: 1 displacement, 7 eigenvector


def write_eigenvector_op2(path: str | Path, grids, data, omega_squared, subcase: int = 1) -> np.ndarray:
    """Write real eigenvectors at GRIDs to an OP2 (table OUGV1, SORT1, little-endian).

    Parameters
    ----------
    path : str or Path
        The OP2 to write.
    grids : array_like of int, shape (G,)
        GRID ids.
    data : array_like, shape (R, G, 6)
        Translations and rotations of R modes in the grids' CD systems.
    omega_squared : array_like, shape (R,)
        Eigenvalues [rad^2/s^2].
    subcase : int, optional
        The subcase id.

    Returns
    -------
    ndarray of float32, shape (R, G, 6)
        The components as written.

    Raises
    ------
    ValueError
        If `data` is not of shape (R, G, 6) for the R eigenvalues and G grids.
    """
    from pyNastran.op2.op2 import OP2
    from pyNastran.op2.tables.oug.oug_eigenvectors import RealEigenvectorArray
    grids = np.asarray(grids, int)
    written = np.asarray(data, np.float32)
    omega_squared = np.asarray(omega_squared, float)
    if written.shape != (len(omega_squared), len(grids), 6):
        raise ValueError(f"eigenvector data of shape {written.shape}: ({len(omega_squared)}, {len(grids)}, 6) "
                         "expected")
    nodes = np.column_stack([grids, np.ones(len(grids), int)])  # (id, 1 = GRID)
    table = RealEigenvectorArray.add_modal_case("OUGV1", nodes, written, subcase, np.arange(1, len(omega_squared) + 1),
                                                omega_squared, np.sqrt(np.clip(omega_squared, 0, None)),
                                                is_sort1=True, is_msc=False)
    table.table_code = table.data_code["table_code"] = EIGENVECTOR_TABLE_CODE
    table.tCode = table.data_code["tCode"] = EIGENVECTOR_TABLE_CODE
    op2 = OP2(debug=None)
    op2.set_mode("nx")
    op2.eigenvectors[subcase] = table
    op2.write_op2(str(path), post=-1, endian=b"<", nastran_format="nx")
    return written
