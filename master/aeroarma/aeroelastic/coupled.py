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

__all__ = ["structure_state_space", "DiscreteStructure", "discretize_structure", "AeroStateSpace",
           "coupled_input", "coupled_matrix", "continuous_matrix", "discrete_to_continuous", "FlutterPoint",
           "flutter_from_growth", "discrete_flutter", "continuous_flutter", "root_locus", "structural_roots"]



def structure_state_space(M, C, K, force_input=None) -> tuple[np.ndarray, np.ndarray]:
    """Continuous A_s, B_s of M q'' + C q' + K q = P f (P = force_input, the identity by default)."""
    M, C, K = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (M, C, K))
    n = M.shape[0]
    P = np.eye(n) if force_input is None else np.asarray(force_input, float)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    B = np.vstack([np.zeros((n, P.shape[1])), Minv @ P])
    return A, B


@dataclass(frozen=True)
class DiscreteStructure:
    """x_s(k+1) = G x_s(k) + H0 f(k) + H1 f(k-1) + Hu u(k)."""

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

    force_input : P of M q'' + C q' + K q = P f + Bc u (the identity by default).
    command_input : Bc (N x nc), the commanded coordinates' input, held constant over a step.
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
    """Discrete aerodynamics per unit density: x(k+1) = G x + H u, fhat = C x + D u, u = T x_s."""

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
    """The command's input matrix of G_sa (state [x_s; f(k-1) (foh only); x_a]): only x_s feels u."""
    if structure.Hu is None:
        raise ValueError("the structure has no commanded coordinates: discretize it with command_input")
    others = (structure.n if structure.hold == "foh" else 0) + aero.G.shape[0]
    return np.vstack([structure.Hu, np.zeros((others, structure.Hu.shape[1]))])


def coupled_matrix(structure: DiscreteStructure, aero: AeroStateSpace, rho: float) -> np.ndarray:
    """G_sa at density rho, state [x_s; f(k-1) (foh only); x_a]."""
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
    """Continuous aeroelastic system of M q'' + C q' + K q = rho P (E q + D qdot) (P: force_input)."""
    P = np.eye(len(M)) if force_input is None else np.asarray(force_input, float)
    return structure_state_space(M, np.asarray(C) - rho * P @ np.asarray(D), np.asarray(K) - rho * P @ np.asarray(E))[0]


def discrete_to_continuous(z: np.ndarray, dt: float) -> np.ndarray:
    """s = ln(z) / dt (principal branch)."""
    return np.log(np.asarray(z, dtype=complex)) / dt


@dataclass(frozen=True)
class FlutterPoint:
    """The first density at which the system loses stability."""

    density: float
    frequency_hz: float
    method: str

    def __repr__(self) -> str:
        return f"FlutterPoint(density={self.density:.6g} kg/m^3, frequency={self.frequency_hz:.4g} Hz, {self.method})"


def flutter_from_growth(growth, densities, root_frequency, method: str, xtol: float = 1e-10,
                        parameter: str = "density", unit: str = "kg/m^3") -> FlutterPoint:
    """Smallest density where growth(rho) crosses zero upward: scan ``densities``, then Brent.

    growth : rho -> a number that is negative while stable (max Re s, or max |z| - 1).
    root_frequency : rho -> the frequency (Hz) of the critical root.
    parameter, unit : what is scanned, as the errors name it (a velocity search: "velocity", "m/s").
    """
    densities = np.asarray(densities, dtype=float)
    values = np.array([growth(r) for r in densities])
    if values[0] > 0:
        raise ValueError(f"already unstable at the lowest {parameter} {densities[0]:g} {unit} "
                         f"(growth {values[0]:.3g}): lower the start of the {parameter} range")
    crossing = np.nonzero(values > 0)[0]
    if crossing.size == 0:
        raise ValueError(f"no flutter up to {densities[-1]:g} {unit} (largest growth {values.max():.3g}): "
                         f"raise the end of the {parameter} range")
    i = crossing[0]
    rho = brentq(growth, densities[i - 1], densities[i], xtol=xtol, rtol=1e-14)
    return FlutterPoint(float(rho), float(root_frequency(rho)), method)


def discrete_flutter(matrix_at, densities, dt: float, method: str) -> FlutterPoint:
    """Flutter of a discrete system: the spectral radius of matrix_at(rho) reaches 1."""
    def growth(rho):
        return np.max(np.abs(np.linalg.eigvals(matrix_at(rho)))) - 1.0

    def frequency(rho):
        z = np.linalg.eigvals(matrix_at(rho))
        return abs(discrete_to_continuous(z[np.argmax(np.abs(z))], dt).imag) / (2 * np.pi)

    return flutter_from_growth(growth, densities, frequency, method)


def continuous_flutter(matrix_at, densities, method: str = "exact") -> FlutterPoint:
    """Flutter of a continuous system: the largest real part of an eigenvalue reaches 0."""
    def growth(rho):
        return np.max(np.linalg.eigvals(matrix_at(rho)).real)

    def frequency(rho):
        s = np.linalg.eigvals(matrix_at(rho))
        return abs(s[np.argmax(s.real)].imag) / (2 * np.pi)

    return flutter_from_growth(growth, densities, frequency, method)


def root_locus(matrix_at, densities) -> np.ndarray:
    """Eigenvalues of matrix_at(rho) for each density: shape (len(densities), size)."""
    return np.array([np.linalg.eigvals(matrix_at(r)) for r in densities])


def structural_roots(z: np.ndarray, dt: float, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Frequency and damping of the `count` least-damped oscillatory roots of a discrete system."""
    z = z[z.imag > 1e-12]
    from ..identification.damping import continuous_damping
    frequency, damping = continuous_damping(z, dt)
    keep = np.argsort(damping)[:count]
    order = keep[np.argsort(frequency[keep])]
    return frequency[order], damping[order]
