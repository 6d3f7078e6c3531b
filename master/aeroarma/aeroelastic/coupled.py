"""Coupled aeroelastic matrices, built from the same data as the FMUs but independently of them.

Structure (docs/design.md): x_s = [q; qdot], x_s(k+1) = G x_s(k) + H0 f(k) + H1 f(k-1) + Hu u(k) (H1 = 0
for the zero-order hold; Hu the commanded coordinates' input, u held over the step), discretized with scipy's matrix exponential (a second path to the Eigen one in
structure.fmu). An aerodynamic model in discrete state space (x_a(k+1) = Ga x_a + Ha u, fhat = Ca x_a +
Da u, fa = rho fhat) with input u = T x_s (q for the ARMA surrogate, [q; qdot] for a quasi-steady unit
such as piston theory) closes the loop:

    state [x_s; f(k-1) (first-order hold only); x_a],  f(k) = rho (Ca x_a + Da T x_s)

The flutter density is the smallest rho at which a root of G_sa leaves the unit circle. With
commanded coordinates, G_sa has the input Hu (the aeroservoelastic design model, see ase.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

from ..enums import HOLDS
from ..identification.damping import counted_poles

__all__ = ["structure_state_space", "DiscreteStructure", "discretize_structure", "AeroStateSpace",
           "coupled_input", "coupled_matrix", "continuous_matrix", "discrete_to_continuous", "FlutterPoint",
           "flutter_from_growth", "discrete_flutter", "continuous_flutter", "root_locus", "structural_roots"]



def structure_state_space(M, C, K, force_input=None) -> tuple[np.ndarray, np.ndarray]:
    """Continuous A_s, B_s of M q'' + C q' + K q = P f (P = force_input, the identity by default).

    Parameters
    ----------
    M, C, K : array_like, shape (N, N)
        The generalized mass, damping and stiffness matrices.
    force_input : array_like, shape (N, m), optional
        P, the force's input matrix (the identity by default).

    Returns
    -------
    A : numpy.ndarray, shape (2N, 2N)
        The state matrix of x_s = [q; qdot].
    B : numpy.ndarray, shape (2N, m)
        The force's input matrix.
    """
    M, C, K = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (M, C, K))
    n = M.shape[0]
    P = np.eye(n) if force_input is None else np.asarray(force_input, float)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    B = np.vstack([np.zeros((n, P.shape[1])), Minv @ P])
    return A, B


@dataclass(frozen=True)
class DiscreteStructure:
    """x_s(k+1) = G x_s(k) + H0 f(k) + H1 f(k-1) + Hu u(k).

    Parameters
    ----------
    G : numpy.ndarray, shape (2N, 2N)
        The state transition over one step.
    H0, H1 : numpy.ndarray, shape (2N, m)
        The inputs of this step's and the previous step's force (H1 = 0 for the zero-order hold).
    dt : float
        The step [s].
    hold : str
        "zoh" or "foh", how the force is held over a step.
    Hu : numpy.ndarray, shape (2N, nc), optional
        The commanded coordinates' input (None: no commanded coordinates).
    """

    G: np.ndarray
    H0: np.ndarray
    H1: np.ndarray
    dt: float
    hold: str
    Hu: np.ndarray | None = None  # 2N x nc (None: no commanded coordinates)

    @property
    def n(self) -> int:
        return self.H0.shape[1]

    def __repr__(self) -> str:
        return f"DiscreteStructure(N={self.n}, dt={self.dt:g} s, hold={self.hold!r})"


def discretize_structure(M, C, K, dt: float, hold: str = "foh", force_input=None,
                         command_input=None) -> DiscreteStructure:
    """Exact discretization by one matrix exponential of the augmented system (never A^-1).

    Parameters
    ----------
    M, C, K : array_like, shape (N, N)
        The generalized mass, damping and stiffness matrices.
    dt : float
        The step [s], > 0.
    hold : str, optional
        "foh" (the default: the force linear over the step) or "zoh" (constant).
    force_input : array_like, shape (N, m), optional
        P of M q'' + C q' + K q = P f + Bc u (the identity by default).
    command_input : array_like, shape (N, nc), optional
        Bc, the commanded coordinates' input, held constant over a step.

    Returns
    -------
    DiscreteStructure

    Raises
    ------
    ValueError
        If `hold` is not one of HOLDS or `dt` is not positive.
    """
    if hold not in HOLDS:
        raise ValueError(f"hold must be one of {tuple(HOLDS)}, got {hold!r}")
    if not dt > 0:
        raise ValueError(f"dt must be positive, got {dt}")
    A, B = structure_state_space(M, C, K, force_input)
    n, m = B.shape
    Bu = (np.zeros((n, 0)) if command_input is None else
          structure_state_space(M, C, K, np.asarray(command_input, float))[1])
    nc = Bu.shape[1]
    # exp([[A, B, Bu, 0], [0, 0, 0, I], [0, 0, 0, 0], [0, 0, 0, 0]] dt): the last block is the force's rate
    Z = np.zeros((n + 2 * m + nc, n + 2 * m + nc))
    Z[:n, :n], Z[:n, n:n + m], Z[:n, n + m:n + m + nc] = A * dt, B * dt, Bu * dt
    Z[n:n + m, n + m + nc:] = np.eye(m) * dt
    E = expm(Z)
    H, Hu, R = E[:n, n:n + m], E[:n, n + m:n + m + nc], E[:n, n + m + nc:] / dt
    Hu = Hu if command_input is not None else None
    if hold == "zoh":
        return DiscreteStructure(E[:n, :n], H, np.zeros((n, m)), dt, hold, Hu)
    # f(t_k + s) = f(k) + s (f(k) - f(k-1)) / dt
    return DiscreteStructure(E[:n, :n], H + R, -R, dt, hold, Hu)


@dataclass(frozen=True)
class AeroStateSpace:
    """Discrete aerodynamics per unit density: x(k+1) = G x + H u, fhat = C x + D u, u = T x_s.

    Parameters
    ----------
    G : numpy.ndarray, shape (na, na)
        The aerodynamic state's transition.
    H : numpy.ndarray, shape (na, nu)
        Its input matrix.
    C : numpy.ndarray, shape (N, na)
        The force per unit density from the state.
    D : numpy.ndarray, shape (N, nu)
        The force per unit density from the input.
    T : numpy.ndarray, shape (nu, 2N)
        The input from the structure's state x_s = [q; qdot].
    """

    G: np.ndarray
    H: np.ndarray
    C: np.ndarray
    D: np.ndarray
    T: np.ndarray

    @classmethod
    def quasi_steady(cls, E, D) -> "AeroStateSpace":
        """fa = rho (E q + D qdot): no aerodynamic state (piston theory)."""
        E, D = np.asarray(E, float), np.asarray(D, float)
        n = E.shape[0]
        return cls(np.zeros((0, 0)), np.zeros((0, 2 * n)), np.zeros((n, 0)), np.hstack([E, D]),
                   np.eye(2 * n))

    @classmethod
    def from_arx(cls, G, H, C, D) -> "AeroStateSpace":
        """The ARMA surrogate: input q only."""
        n = np.asarray(D).shape[1]
        return cls(np.asarray(G), np.asarray(H), np.asarray(C), np.asarray(D),
                   np.hstack([np.eye(n), np.zeros((n, n))]))


def coupled_input(structure: DiscreteStructure, aero: AeroStateSpace) -> np.ndarray:
    """The command's input matrix of G_sa (state [x_s; f(k-1) (foh only); x_a]): only x_s feels u.

    Parameters
    ----------
    structure : DiscreteStructure
        Discretized with command_input.
    aero : AeroStateSpace
        The aerodynamic model.

    Returns
    -------
    numpy.ndarray

    Raises
    ------
    ValueError
        If the structure has no commanded coordinates.
    """
    if structure.Hu is None:
        raise ValueError("the structure has no commanded coordinates: discretize it with command_input")
    others = (structure.n if structure.hold == "foh" else 0) + aero.G.shape[0]
    return np.vstack([structure.Hu, np.zeros((others, structure.Hu.shape[1]))])


def coupled_matrix(structure: DiscreteStructure, aero: AeroStateSpace, rho: float) -> np.ndarray:
    """G_sa at density rho, state [x_s; f(k-1) (foh only); x_a].

    Parameters
    ----------
    structure : DiscreteStructure
        The discrete structure.
    aero : AeroStateSpace
        The aerodynamic model per unit density.
    rho : float
        The density [kg/m^3].

    Returns
    -------
    numpy.ndarray
    """
    n, na = structure.n, aero.G.shape[0]
    F_s = rho * aero.D @ aero.T  # f(k) = F_s x_s + F_a x_a
    F_a = rho * aero.C
    G, H0, H1 = structure.G, structure.H0, structure.H1
    if structure.hold == "zoh":
        return np.block([[G + H0 @ F_s, H0 @ F_a],
                         [aero.H @ aero.T, aero.G]])
    return np.block([[G + H0 @ F_s, H1, H0 @ F_a],
                     [F_s, np.zeros((n, n)), F_a],
                     [aero.H @ aero.T, np.zeros((na, n)), aero.G]])


def continuous_matrix(M, C, K, E, D, rho: float, force_input=None) -> np.ndarray:
    """Continuous aeroelastic system of M q'' + C q' + K q = rho P (E q + D qdot) (P: force_input).

    Parameters
    ----------
    M, C, K : array_like, shape (N, N)
        The generalized mass, damping and stiffness matrices.
    E, D : array_like, shape (m, N)
        The quasi-steady aerodynamic force per unit density from q and from qdot.
    rho : float
        The density [kg/m^3].
    force_input : array_like, shape (N, m), optional
        P (the identity by default).

    Returns
    -------
    numpy.ndarray, shape (2N, 2N)
        The state matrix of [q; qdot].
    """
    P = np.eye(len(M)) if force_input is None else np.asarray(force_input, float)
    return structure_state_space(M, np.asarray(C) - rho * P @ np.asarray(D), np.asarray(K) - rho * P @ np.asarray(E))[0]


def discrete_to_continuous(z: np.ndarray, dt: float) -> np.ndarray:
    """s = ln(z) / dt (principal branch).

    Parameters
    ----------
    z : array_like
        Discrete roots.
    dt : float
        The step [s].

    Returns
    -------
    numpy.ndarray of complex
        The continuous roots [1/s].
    """
    return np.log(np.asarray(z, dtype=complex)) / dt


@dataclass(frozen=True)
class FlutterPoint:
    """The first density at which the system loses stability.

    Parameters
    ----------
    density : float
        The flutter density [kg/m^3] (a velocity [m/s] for a velocity search).
    frequency_hz : float
        The frequency of the critical root there [Hz].
    method : str
        What found it, for messages and results.
    """

    density: float
    frequency_hz: float
    method: str

    def __repr__(self) -> str:
        return f"FlutterPoint(density={self.density:.6g} kg/m^3, frequency={self.frequency_hz:.4g} Hz, {self.method})"


def flutter_from_growth(growth, densities, root_frequency, method: str, xtol: float = 1e-10,
                        parameter: str = "density", parameter_unit: str = "kg/m^3") -> FlutterPoint:
    """Smallest density where growth(rho) crosses zero upward: scan ``densities``, then Brent.

    Parameters
    ----------
    growth : callable
        rho -> a number that is negative while stable (max Re s, or max abs(z) - 1).
    densities : array_like
        The scan, increasing.
    root_frequency : callable
        rho -> the frequency (Hz) of the critical root.
    method : str
        The FlutterPoint's method.
    xtol : float, optional
        Brent's absolute tolerance.
    parameter, parameter_unit : str, optional
        What is scanned, as the errors name it (a velocity search: "velocity", "m/s").

    Returns
    -------
    FlutterPoint

    Raises
    ------
    ValueError
        If the system is unstable at the first density, or stable up to the last.
    """
    densities = np.asarray(densities, dtype=float)
    values = np.array([growth(r) for r in densities])
    if values[0] > 0:
        raise ValueError(f"already unstable at the lowest {parameter} {densities[0]:g} {parameter_unit} "
                         f"(growth {values[0]:.3g}): lower the start of the {parameter} range")
    crossing = np.nonzero(values > 0)[0]
    if crossing.size == 0:
        raise ValueError(f"no flutter up to {densities[-1]:g} {parameter_unit} (largest growth {values.max():.3g}): "
                         f"raise the end of the {parameter} range")
    i = crossing[0]
    rho = brentq(growth, densities[i - 1], densities[i], xtol=xtol, rtol=1e-14)
    return FlutterPoint(float(rho), float(root_frequency(rho)), method)


def counted(s: np.ndarray, neutral_rate: float) -> np.ndarray:
    """The roots that count for stability: |s| >= neutral_rate (aeroelastic.rigid_body: below it a
    root is a free body's neutral motion).

    Parameters
    ----------
    s : ndarray of complex
        Continuous roots [1/s].
    neutral_rate : float
        The line [1/s]; 0 counts every root.

    Returns
    -------
    ndarray of bool
    """
    return np.abs(s) >= neutral_rate


def discrete_flutter(matrix_at, densities, dt: float, method: str, neutral_rate: float = 0.0) -> FlutterPoint:
    """Flutter of a discrete system: the spectral radius of matrix_at(rho) reaches 1.

    Parameters
    ----------
    matrix_at : callable
        rho -> the system matrix (G_sa).
    densities : array_like
        The scan [kg/m^3], increasing.
    dt : float
        The step [s], for the frequency of the root of largest modulus.
    method : str
        The FlutterPoint's method.
    neutral_rate : float, optional
        Roots with |ln z| / dt below it are left out (a free body's neutral motions,
        identification.damping.counted_poles).

    Returns
    -------
    FlutterPoint

    Raises
    ------
    ValueError
        As flutter_from_growth.
    """
    def roots(rho):
        z = np.linalg.eigvals(matrix_at(rho))
        return z[counted_poles(z, dt, neutral_rate)]

    def growth(rho):
        return np.max(np.abs(roots(rho))) - 1.0

    def frequency(rho):
        z = roots(rho)
        return abs(discrete_to_continuous(z[np.argmax(np.abs(z))], dt).imag) / (2 * np.pi)

    return flutter_from_growth(growth, densities, frequency, method)


def continuous_flutter(matrix_at, densities, method: str = "exact", neutral_rate: float = 0.0) -> FlutterPoint:
    """Flutter of a continuous system: the largest real part of an eigenvalue reaches 0.

    Parameters
    ----------
    matrix_at : callable
        rho -> the continuous system matrix.
    densities : array_like
        The scan [kg/m^3], increasing.
    method : str, optional
        The FlutterPoint's method ("exact").
    neutral_rate : float, optional
        Roots with |s| below it are left out (a free body's neutral motions, `counted`).

    Returns
    -------
    FlutterPoint

    Raises
    ------
    ValueError
        As flutter_from_growth.
    """
    def roots(rho):
        s = np.linalg.eigvals(matrix_at(rho))
        return s[counted(s, neutral_rate)]

    def growth(rho):
        return np.max(roots(rho).real)

    def frequency(rho):
        s = roots(rho)
        return abs(s[np.argmax(s.real)].imag) / (2 * np.pi)

    return flutter_from_growth(growth, densities, frequency, method)


def root_locus(matrix_at, densities) -> np.ndarray:
    """Eigenvalues of matrix_at(rho) for each density: shape (len(densities), size).

    Parameters
    ----------
    matrix_at : callable
        rho -> the system matrix.
    densities : iterable of float
        The densities [kg/m^3].

    Returns
    -------
    numpy.ndarray of complex
    """
    return np.array([np.linalg.eigvals(matrix_at(r)) for r in densities])


def structural_roots(z: np.ndarray, dt: float, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Frequency and damping of the `count` least-damped oscillatory roots of a discrete system.

    Only roots with Im z > 0 count (one of each conjugate pair; real roots are left out).

    Parameters
    ----------
    z : numpy.ndarray of complex
        The discrete system's eigenvalues.
    dt : float
        The step [s].
    count : int
        How many roots to keep (fewer if there are fewer).

    Returns
    -------
    frequency : numpy.ndarray
        [Hz], increasing.
    damping : numpy.ndarray
        The damping ratios, in the same order.
    """
    z = z[z.imag > 1e-12]
    from ..identification.damping import continuous_damping
    frequency, damping = continuous_damping(z, dt)
    keep = np.argsort(damping)[:count]
    order = keep[np.argsort(frequency[keep])]
    return frequency[order], damping[order]
