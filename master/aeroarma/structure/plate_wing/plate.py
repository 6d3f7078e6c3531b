"""Finite-element modal analysis of plates: the C++ MITC4 assembly (structure_core) and ARPACK.

The element matrices come from ``structure_core.so`` (ctypes); scipy sums them into sparse K and M,
removes the clamped degrees of freedom and finds the lowest modes by shift-invert Lanczos
(``scipy.sparse.linalg.eigsh``). Degrees of freedom per node: w, bx, by (DOF 3 i + 0, 1, 2).
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh

from ...fmi.native import library, pointer as _pointer

__all__ = ["DOFS_PER_NODE", "Material", "PlateMesh", "assemble", "Modes", "solve_modes", "rectangular_mesh",
           "clamped_dofs"]

DOFS_PER_NODE = 3


@dataclass(frozen=True)
class Material:
    """An orthotropic lamina (1 = fibre direction); isotropic when E1 = E2 and G = E / (2 (1 + nu)).

    Parameters
    ----------
    E1 : float
        Young's modulus along the fibre [Pa].
    E2 : float
        Young's modulus across the fibre, in the plane [Pa].
    G12 : float
        In-plane shear modulus [Pa].
    G13 : float
        Transverse shear modulus in the 1-3 plane [Pa].
    G23 : float
        Transverse shear modulus in the 2-3 plane [Pa].
    nu12 : float
        Major in-plane Poisson's ratio.
    density : float
        Mass per unit volume [kg/m^3].
    """

    E1: float
    E2: float
    G12: float
    G13: float
    G23: float
    nu12: float
    density: float

    @classmethod
    def isotropic(cls, E: float, nu: float, density: float) -> "Material":
        """An isotropic material: E1 = E2 = E and every G = E / (2 (1 + nu)).

        Parameters
        ----------
        E : float
            Young's modulus [Pa].
        nu : float
            Poisson's ratio.
        density : float
            Mass per unit volume [kg/m^3].

        Returns
        -------
        Material
        """
        G = E / (2 * (1 + nu))
        return cls(E, E, G, G, G, nu, density)

    def as_array(self) -> np.ndarray:
        """The seven constants in structure_core's order: E1, E2, G12, G13, G23, nu12, density.

        Returns
        -------
        ndarray, shape (7,)
        """
        return np.array([self.E1, self.E2, self.G12, self.G13, self.G23, self.nu12, self.density])


@dataclass(frozen=True)
class PlateMesh:
    """Quadrilaterals (counter-clockwise) with the thickness at each node and a fibre angle per element.

    Parameters
    ----------
    nodes : ndarray, shape (n, 2)
        The nodes' x, y [m].
    quads : ndarray, shape (e, 4)
        Each element's node indices, counter-clockwise.
    thickness : ndarray, shape (n,)
        The plate's thickness at each node [m].
    fibre_angle : ndarray, shape (e,)
        Each element's fibre direction [rad], from x towards y.
    clamped : ndarray of bool, shape (n,)
        The nodes whose w, bx, by are fixed.
    """

    nodes: np.ndarray        # (n, 2) x, y [m]
    quads: np.ndarray        # (e, 4) node indices
    thickness: np.ndarray    # (n,) [m]
    fibre_angle: np.ndarray  # (e,) radians from x towards y
    clamped: np.ndarray      # (n,) bool: nodes whose w, bx, by are fixed

    def __repr__(self) -> str:
        return (f"PlateMesh({len(self.nodes)} nodes, {len(self.quads)} quads, "
                f"{DOFS_PER_NODE * int((~self.clamped).sum())} free DOFs)")


@lru_cache(maxsize=1)
def _library():
    f = library("structure_core").aeroarma_plate_assemble
    double_p, long_p = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_long)
    f.argtypes = [ctypes.c_long, double_p, double_p, ctypes.c_long, long_p, double_p, double_p,
                  long_p, long_p, double_p, double_p, ctypes.c_char_p, ctypes.c_size_t]
    f.restype = ctypes.c_int
    return f


def assemble(mesh: PlateMesh, material: Material, point_masses: dict[int, float] | None = None):
    """Sparse stiffness and mass matrices of the whole plate (all DOFs, nothing clamped yet).

    Parameters
    ----------
    mesh : PlateMesh
        The plate's elements.
    material : Material
        The lamina, the same in every element (its fibre turned by each element's fibre_angle).
    point_masses : dict of int to float, optional
        Lumped masses [kg] by node index, added to the node's w DOF only (no rotary inertia).

    Returns
    -------
    K, M : scipy.sparse.csr_matrix, shape (3 n, 3 n)
        Stiffness and mass matrices over the DOFs w, bx, by of every node (SI).

    Raises
    ------
    ValueError
        If fibre_angle does not have one value per element or thickness one per node, or
        structure_core's assembly fails (its message).
    """
    nodes = np.ascontiguousarray(mesh.nodes, dtype=float)
    quads = np.ascontiguousarray(mesh.quads, dtype=np.int64)
    thickness = np.ascontiguousarray(mesh.thickness, dtype=float)
    angles = np.ascontiguousarray(mesh.fibre_angle, dtype=float)
    if angles.shape != (len(quads),) or thickness.shape != (len(nodes),):
        raise ValueError(f"fibre_angle needs one value per element ({len(quads)}) and thickness one per node "
                         f"({len(nodes)}); got {angles.shape} and {thickness.shape}")
    n_entries = 144 * len(quads)
    rows, cols = np.empty(n_entries, np.int64), np.empty(n_entries, np.int64)
    k_values, m_values = np.empty(n_entries), np.empty(n_entries)
    error = ctypes.create_string_buffer(512)
    status = _library()(len(nodes), _pointer(nodes, ctypes.c_double), _pointer(thickness, ctypes.c_double),
                        len(quads), _pointer(quads, ctypes.c_long), _pointer(angles, ctypes.c_double),
                        _pointer(material.as_array(), ctypes.c_double), _pointer(rows, ctypes.c_long),
                        _pointer(cols, ctypes.c_long), _pointer(k_values, ctypes.c_double),
                        _pointer(m_values, ctypes.c_double), error, len(error))
    if status != 0:
        raise ValueError(f"plate assembly: {error.value.decode()}")
    size = DOFS_PER_NODE * len(nodes)
    K = sp.coo_matrix((k_values, (rows, cols)), shape=(size, size)).tocsr()
    M = sp.coo_matrix((m_values, (rows, cols)), shape=(size, size)).tolil()
    for node, mass in (point_masses or {}).items():
        M[DOFS_PER_NODE * node, DOFS_PER_NODE * node] += mass  # a lumped mass moves with w only
    return K, M.tocsr()


@dataclass(frozen=True)
class Modes:
    """Mass-normalized modes: shapes[:, k] over all DOFs (zero at clamped ones).

    Parameters
    ----------
    frequencies_hz : ndarray, shape (count,)
        Natural frequencies [Hz], ascending.
    omega_squared : ndarray, shape (count,)
        Their squared circular frequencies w^2 [rad^2/s^2].
    shapes : ndarray, shape (dofs, count)
        The mode shapes over all DOFs, scaled to unit generalized mass, each mode's largest
        deflection w positive.
    generalized_mass : ndarray, shape (count, count)
        phi^T M phi (the identity to round-off).
    generalized_stiffness : ndarray, shape (count, count)
        phi^T K phi (diag(omega_squared) to round-off).
    residual : ndarray, shape (count,)
        ||K phi - w^2 M phi|| / ||K phi|| per mode.
    """

    frequencies_hz: np.ndarray
    omega_squared: np.ndarray
    shapes: np.ndarray
    generalized_mass: np.ndarray
    generalized_stiffness: np.ndarray
    residual: np.ndarray  # ||K phi - w^2 M phi|| / ||K phi|| per mode

    def __repr__(self) -> str:
        return "Modes(" + ", ".join(f"{f:.4g}" for f in self.frequencies_hz) + " Hz)"


def _sign_convention(w: np.ndarray) -> np.ndarray:
    """+1 or -1 per mode (column of the deflections w) so that its largest deflection is positive:
    the first of the entries within 1e-6 of the largest, since a symmetric plate has mirror pairs."""
    size = np.abs(w)
    first = np.argmax(size >= (1 - 1e-6) * size.max(axis=0), axis=0)
    return np.sign(w[first, np.arange(w.shape[1])])


def solve_modes(K, M, clamped_dofs: np.ndarray, count: int) -> Modes:
    """The lowest `count` modes of K phi = w^2 M phi with the clamped DOFs removed.

    Shift-invert Lanczos about 0 (scipy's eigsh) from a fixed start vector, so the modes and their
    signs are the same run to run.

    Parameters
    ----------
    K : scipy.sparse matrix, shape (dofs, dofs)
        The stiffness matrix of all DOFs (`assemble`).
    M : scipy.sparse matrix, shape (dofs, dofs)
        The mass matrix of all DOFs.
    clamped_dofs : ndarray of int
        The DOFs held at zero (`clamped_dofs`).
    count : int
        How many modes.

    Returns
    -------
    Modes

    Raises
    ------
    ValueError
        For a model that is singular (no clamped DOF, a stiffness that cannot be factorized, or a
        zero-frequency mode: a rigid-body or mechanism mode, unsupported) or that has no more free
        DOFs than modes asked.
    """
    size = K.shape[0]
    if len(clamped_dofs) == 0:
        raise ValueError("the model is unsupported (no clamped node): its stiffness is singular")
    free = np.setdiff1d(np.arange(size), clamped_dofs)
    if count >= len(free):
        raise ValueError(f"{count} modes asked but the model has only {len(free)} free DOFs: refine the mesh")
    Kf, Mf = K[free][:, free].tocsc(), M[free][:, free].tocsc()
    # shift-invert about 0: the lowest modes converge first, and a factorization of the clamped K
    # that fails means a mechanism (an unsupported or disconnected part)
    scale = abs(Kf.diagonal()).max() / abs(Mf.diagonal()).max()
    try:
        # a fixed start vector: ARPACK's default is random, and so were the modes' signs
        values, vectors = eigsh(Kf, k=count, M=Mf, sigma=0.0, which="LM", v0=np.ones(len(free)))
    except RuntimeError as error:
        raise ValueError(f"the clamped stiffness cannot be factorized ({error}): the model is singular "
                         "(a part not connected to the clamped root?)") from None
    order = np.argsort(values)
    values, vectors = values[order], vectors[:, order]
    # a mechanism's w^2 sits at round-off (a few eps of the stiffest DOF); a very thin plate's first
    # bending mode can be 1e-13 of it and is still real
    if values[0] <= 1e-15 * scale:
        raise ValueError(f"the model is singular (a zero-frequency mode, w^2 = {values[0]:.3g}): it is not "
                         "supported (clamp the root)")
    mass = np.einsum("ik,ik->k", vectors, Mf @ vectors)
    vectors = vectors * _sign_convention(vectors[free % DOFS_PER_NODE == 0]) / np.sqrt(mass)
    Kphi, Mphi = Kf @ vectors, Mf @ vectors
    residual = np.linalg.norm(Kphi - Mphi * values, axis=0) / np.linalg.norm(Kphi, axis=0)
    shapes = np.zeros((size, count))
    shapes[free] = vectors
    return Modes(np.sqrt(values) / (2 * np.pi), values, shapes, vectors.T @ Mphi, vectors.T @ Kphi, residual)


def rectangular_mesh(a: float, b: float, nx: int, ny: int, thickness: float) -> PlateMesh:
    """A uniform nx x ny mesh of the rectangle [0, a] x [0, b], clamped along y = 0.

    Parameters
    ----------
    a : float
        The rectangle's length along x [m].
    b : float
        Its length along y [m].
    nx : int
        Elements along x.
    ny : int
        Elements along y.
    thickness : float
        The plate's uniform thickness [m].

    Returns
    -------
    PlateMesh
        With fibre angle 0 (along x) in every element.
    """
    x, y = np.meshgrid(np.linspace(0, a, nx + 1), np.linspace(0, b, ny + 1), indexing="ij")
    nodes = np.column_stack([x.ravel(), y.ravel()])
    index = np.arange((nx + 1) * (ny + 1)).reshape(nx + 1, ny + 1)
    quads = np.column_stack([index[:-1, :-1].ravel(), index[1:, :-1].ravel(), index[1:, 1:].ravel(),
                             index[:-1, 1:].ravel()])
    return PlateMesh(nodes, quads, np.full(len(nodes), thickness), np.zeros(len(quads)), nodes[:, 1] == 0.0)


def clamped_dofs(mesh: PlateMesh) -> np.ndarray:
    """The DOFs (w, bx, by) of the mesh's clamped nodes.

    Parameters
    ----------
    mesh : PlateMesh
        The plate's elements (its `clamped` nodes).

    Returns
    -------
    ndarray of int
        3 i, 3 i + 1, 3 i + 2 for each clamped node i, in node order.
    """
    nodes = np.nonzero(mesh.clamped)[0]
    return (DOFS_PER_NODE * nodes[:, None] + np.arange(DOFS_PER_NODE)[None, :]).ravel()
