"""The constraints of a NASTRAN deck as one matrix: u_g = G u_f.

The g-set has six DOFs per grid (component c of grid row r is DOF 6 r + c - 1) in the grid's CD
system. What removes DOFs from it, as NASTRAN does:

- single-point constraints: GRID's permanent PS, and the SPC/SPC1 cards of the subcase's SPC set
  (through SPCADD); an enforced value is a constraint like any other for real modes;
- rigid elements (RBE2, RBAR): their dependent DOFs follow the independent ones rigidly. Each is
  the rigid body (u, theta) of its first grid carried to its grids' CD components; the independent
  DOFs must fix that body (their 6 x 6 part invertible), and the dependent ones are then
  Phi_m Phi_n^-1 u_n. A DOF dependent on another element's dependent DOF is followed through.

The f-set is what is left: neither constrained nor dependent. A DOF both constrained and dependent,
or dependent twice, is refused as NASTRAN refuses it.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ...errors import CaseError

__all__ = ["components", "rigid_body_modes", "constraint_matrix", "RIGID_ELEMENTS"]

RIGID_ELEMENTS = ("RBE2", "RBAR")


def components(value) -> list[int]:
    """NASTRAN's component digits as a sorted list of 1-6.

    Parameters
    ----------
    value : str, int or None
        A components field ("123456", 345; 0 or blank: none).

    Returns
    -------
    list of int
    """
    text = "" if value is None else str(value).strip()
    digits = sorted({int(c) for c in text if c in "123456"})
    return [] if text in ("", "0") else digits


def rigid_body_modes(positions: np.ndarray, axes: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """The g-set components at grids of a rigid body's motion (u, theta) about `origin`.

    Parameters
    ----------
    positions : ndarray, shape (n, 3)
        The grids' positions (basic).
    axes : ndarray, shape (n, 3, 3)
        Each grid's CD axes as columns (u_basic = R u_cd).
    origin : ndarray, shape (3,)
        The point whose translation is u.

    Returns
    -------
    ndarray, shape (6 n, 6)
        Row 6 i + c - 1: component c of grid i per unit (u1, u2, u3, theta1, theta2, theta3), basic.
    """
    rows = []
    for x, R in zip(positions, axes):
        d = x - origin
        cross = np.array([[0, d[2], -d[1]], [-d[2], 0, d[0]], [d[1], -d[0], 0]])  # theta x d = cross @ theta
        basic = np.block([[np.eye(3), cross], [np.zeros((3, 3)), np.eye(3)]])
        rows.append(np.kron(np.eye(2), R.T) @ basic)
    return np.vstack(rows)


def constraint_matrix(n_grids: int, constrained: set[int], rigid: list[tuple[str, int, list[int], np.ndarray]],
                      labels: list[str], source: str):
    """G with u_g = G u_f, and the f-set's g-set DOFs.

    Parameters
    ----------
    n_grids : int
        The g-set's grids (6 DOFs each).
    constrained : set of int
        The g-set DOFs held at zero (single-point constraints).
    rigid : list of (card, id, independent, relation)
        Per rigid element: its card name and id, the independent g-set DOFs, and the relation
        (dependent g-set DOFs as a dict DOF -> coefficients over `independent`).
    labels : list of str
        Every g-set DOF's name ("GRID 7 component 4"), for the messages.
    source : str
        The deck, for the messages.

    Returns
    -------
    G : scipy.sparse.csc_matrix, shape (6 n_grids, F)
    free : ndarray of int, shape (F,)
        The f-set's g-set DOFs, ascending.

    Raises
    ------
    CaseError
        For a DOF dependent twice, or both dependent and constrained, or a dependency cycle.
    """
    dependent: dict[int, dict[int, float]] = {}
    owner: dict[int, str] = {}
    for card, eid, independent, relation in rigid:
        for dof, coefficients in relation.items():
            if dof in dependent:
                raise CaseError(f"{source}: {card} {eid}: {labels[dof]} is already dependent ({owner[dof]}): a DOF "
                                "can be dependent on one rigid element only")
            if dof in constrained:
                raise CaseError(f"{source}: {card} {eid}: {labels[dof]} is dependent and also constrained by an SPC "
                                "or a GRID's PS: NASTRAN refuses this too")
            summed: dict[int, float] = {}
            for i, c in zip(independent, coefficients):  # RBE3 may list a DOF in two weight groups
                summed[i] = summed.get(i, 0.0) + c
            dependent[dof] = {i: c for i, c in summed.items() if c != 0.0}
            owner[dof] = f"{card} {eid}"

    resolved: dict[int, dict[int, float]] = {}

    def resolve(dof: int, path: tuple[int, ...]) -> dict[int, float]:
        if dof in resolved:
            return resolved[dof]
        if dof in path:
            raise CaseError(f"{source}: {owner[dof]}: a cycle of rigid elements through {labels[dof]}")
        total: dict[int, float] = {}
        for i, c in dependent[dof].items():
            for j, cj in (resolve(i, path + (dof,)) if i in dependent else {i: 1.0}).items():
                total[j] = total.get(j, 0.0) + c * cj
        resolved[dof] = total
        return total

    n = 6 * n_grids
    free = np.array([d for d in range(n) if d not in dependent and d not in constrained], int)
    column = {int(d): k for k, d in enumerate(free)}
    rows, cols, values = list(free), list(range(len(free))), [1.0] * len(free)
    for dof in dependent:
        for j, c in resolve(dof, ()).items():
            if j in column:  # an independent DOF held at zero drops out
                rows.append(dof)
                cols.append(column[j])
                values.append(c)
    G = sp.csc_matrix((values, (rows, cols)), shape=(n, len(free)))
    return G, free
