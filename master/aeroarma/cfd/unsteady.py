"""Physical time steps of the Euler solver (dual time stepping, BDF2) and the modal wall that drives
them: the transpiration wall of docs/design.md from generalized coordinates, and the generalized forces.

Non-dimensional, as the solver: free-stream density 1, speed of sound 1, the mesh's lengths; so a
time in seconds is t a_inf / L for a mesh length unit of L metres.

>>> wall = ModalWall(solver, phi, dnormal)          # shapes per boundary entry, (entries, modes, dim)
>>> flow = TimeMarching(solver)                     # from the solver's (steady) state
>>> wall.apply(q, qdot); report = flow.step(dt)     # the wall at t_{n+1}, then the step to it
>>> fa = wall.generalized_forces()
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from ..errors import CfdDivergence, CfdError
from ..fmi.native import pointer as _pointer
from ..geometry.rigid_motion import plunge_and_pitch
from .solver import EulerSolver, failed_update

__all__ = ["InnerControls", "StepReport", "TimeMarching", "ModalWall", "section_shapes"]


@dataclass(frozen=True)
class InnerControls:
    """The inner (pseudo-time) iterations of one physical step.

    Parameters
    ----------
    cfl : float, optional
        Pseudo-time CFL (the physical term bounds the operator, so it may be large).
    tolerance : float, optional
        Stop once the unsteady density residual fell by this factor from the step's first.
    floor : float, optional
        ... or fell below this (a flow at rest: round-off would never meet the tolerance).
    max_iterations : int, optional
        The cap; a step that reaches it is reported as not converged.

    Raises
    ------
    ValueError
        If cfl, tolerance or floor is not finite and > 0, or max_iterations is not an integer >= 1.
    """

    cfl: float = 1000.0
    tolerance: float = 1e-2
    floor: float = 1e-10
    max_iterations: int = 30

    def __post_init__(self):
        for name in ("cfl", "tolerance", "floor"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"inner {name} = {value} must be > 0")
        if not (isinstance(self.max_iterations, int) and self.max_iterations >= 1):
            raise ValueError(f"inner max_iterations = {self.max_iterations} must be an integer >= 1")


@dataclass(frozen=True)
class StepReport:
    """What one physical step did: inner iterations, the first and last unsteady residual, and its
    cost: FGMRES iterations (newton_krylov) and evaluations of the residual.

    Parameters
    ----------
    iterations : int
        The inner iterations taken.
    first_residual : float
        The unsteady density residual of the first inner iteration.
    last_residual : float
        That of the last.
    converged : bool
        Whether the inner iterations met the tolerance or the floor before the cap.
    linear_iterations : int, optional
        The FGMRES iterations (newton_krylov; 0 otherwise).
    residual_evaluations : int, optional
        The evaluations of the residual over the step.
    """

    iterations: int
    first_residual: float
    last_residual: float
    converged: bool
    linear_iterations: int = 0
    residual_evaluations: int = 0

    def __repr__(self):
        state = "converged" if self.converged else "NOT converged"
        return (f"StepReport({self.iterations} inner iterations, residual {self.first_residual:.3e} -> "
                f"{self.last_residual:.3e}, {state})")


class TimeMarching:
    """Physical steps of one solver from its current state by BDF2. The flow is taken to have been at
    rest before (q_nm1 = q_n, an exact history for a steady start, as in cfd.fmu); at_rest=False
    makes the first step BDF1 instead.

    The time history is (q_n, q_nm1), with the flow Newton-Krylov's preconditioner is linearized at
    (the start's, then the committed flow every `krylov_lag` steps, as in cfd.fmu); `levels` gets and
    sets them (a deep copy), so a caller can roll back or restart exactly.

    Parameters
    ----------
    solver : EulerSolver
        The solver, marched in place from its present state.
    at_rest : bool, optional
        Whether the flow was at rest before (q_nm1 = q_n: BDF2 from the first step), else the first
        step is BDF1.
    """

    def __init__(self, solver: EulerSolver, at_rest: bool = True):
        self.solver = solver
        self.current = solver.state
        self.previous: np.ndarray | None = self.current.copy() if at_rest else None  # None: BDF1 next
        self.steps = 0
        self.linearization, self.steps_since_linearization = self.current.copy(), ctypes.c_double(0.0)

    def __repr__(self):
        return f"TimeMarching({self.steps} steps, {len(self.current)} nodes)"

    @property
    def levels(self):
        return (self.steps, self.current.copy(), None if self.previous is None else self.previous.copy(),
                self.linearization.copy(), self.steps_since_linearization.value)

    @levels.setter
    def levels(self, value):
        """(steps, q_n, q_nm1 or None[, linearization, steps since it]); without the last two the
        linearization is q_n, as at a start."""
        self.steps, current, previous, *linearization = value
        self.current = np.array(current, float)
        self.previous = None if previous is None else np.array(previous, float)
        flow, since = linearization if linearization else (self.current, 0.0)
        self.linearization, self.steps_since_linearization = np.array(flow, float), ctypes.c_double(since)
        self.solver.state = self.current

    def step(self, dt: float, controls: InnerControls = InnerControls()) -> StepReport:
        """Advance by dt (the wall motion must already be set for the new time).

        Parameters
        ----------
        dt : float
            The physical step in the solver's units (t a_inf / L for a mesh length of L metres).
        controls : InnerControls, optional
            The inner iterations.

        Returns
        -------
        StepReport

        Raises
        ------
        CfdDivergence
            If an inner iteration reached a non-physical state (the state of the previous step is
            kept).
        CfdError
            If cfd_core reports an error.
        """
        solver = self.solver
        iterations, converged, status, bad = (ctypes.c_int * 2)(), ctypes.c_int(), ctypes.c_int(), ctypes.c_long()
        residuals = np.zeros(2)
        evaluations = solver.residual_evaluations
        previous = self.previous
        q_n = np.ascontiguousarray(self.current)
        q_nm1 = None if previous is None else np.ascontiguousarray(previous)
        if solver._lib.cfd_dual_time_step(
                solver._handle, dt, _pointer(q_n, ctypes.c_double),
                None if q_nm1 is None else _pointer(q_nm1, ctypes.c_double), controls.cfl, controls.tolerance,
                controls.floor, controls.max_iterations, _pointer(self.linearization, ctypes.c_double), iterations,
                _pointer(residuals, ctypes.c_double),
                ctypes.byref(converged), ctypes.byref(status), ctypes.byref(bad), solver._error,
                len(solver._error)) != 0:
            raise CfdError(f"cfd_core: {solver._error.value.decode()}")
        if status.value:
            solver.state = self.current
            raise CfdDivergence(f"physical step {self.steps + 1}: {failed_update(bad.value)} in inner "
                                f"iteration {iterations[0]} (residual {residuals[1]:.3e}); the state of step "
                                f"{self.steps} is kept")
        self.previous, self.current = self.current, solver.state
        self.steps += 1
        if solver._lib.cfd_advance_linearization(self.current.size, _pointer(self.current, ctypes.c_double),
                                                 solver.config.krylov_lag, _pointer(self.linearization, ctypes.c_double),
                                                 ctypes.byref(self.steps_since_linearization), solver._error,
                                                 len(solver._error)) != 0:
            raise CfdError(f"cfd_core: {solver._error.value.decode()}")
        return StepReport(iterations[0], float(residuals[0]), float(residuals[1]), bool(converged.value),
                          iterations[1], solver.residual_evaluations - evaluations)


class ModalWall:
    """The walls' modal shapes on one solver's boundary entries.

    Entries that are not on a wall are ignored.

    Parameters
    ----------
    solver : EulerSolver
        The solver whose boundary entries (solver.boundary) the shapes follow.
    phi : array_like, shape (entries, modes, dim)
        Displacement per unit generalized coordinate: in mesh lengths for `apply`'s default
        velocity_scale of 1 (qdot per unit of the solver's time), or in metres with velocity_scale
        1 / a_inf (qdot per second), as cfd.harmonic and aero.cfd_wall give it. The generalized
        forces are per unit of this displacement.
    dnormal : array_like, shape (entries, modes, dim)
        Change of the unit outward normal per unit coordinate.

    Raises
    ------
    ValueError
        If phi and dnormal do not have that shape.
    CfdError
        If cfd_core refuses the shapes: no modes, or a value that is not finite.
    """

    def __init__(self, solver: EulerSolver, phi, dnormal):
        phi, dnormal = (np.ascontiguousarray(a, float) for a in (phi, dnormal))
        entries, dim = solver.boundary.normal.shape
        if phi.ndim != 3 or phi.shape[0] != entries or phi.shape[2] != dim or dnormal.shape != phi.shape:
            raise ValueError(f"phi and dnormal must have shape ({entries}, modes, {dim}), got {phi.shape} and "
                             f"{dnormal.shape}")
        self.solver, self.modes = solver, phi.shape[1]
        self.phi, self.dnormal = phi, dnormal
        walls = np.array([solver.mesh.tags[n] for n, kind in solver.mesh.kinds.items() if kind == "wall"], np.intc)
        handle = ctypes.c_void_p()
        if solver._lib.cfd_modal_wall_create(solver._handle, len(walls), _pointer(walls, ctypes.c_int), self.modes,
                                             _pointer(phi, ctypes.c_double), _pointer(dnormal, ctypes.c_double),
                                             ctypes.byref(handle), solver._error, len(solver._error)) != 0:
            raise CfdError(f"cfd_core: {solver._error.value.decode()}")
        self._handle = handle

    def __del__(self):
        handle = getattr(self, "_handle", None)
        if handle:
            self.solver._lib.cfd_modal_wall_free(handle)
            self._handle = None

    def __repr__(self):
        return f"ModalWall({self.modes} modes on {int(self.solver.wall_entries().sum())} wall entries)"

    def _coordinates(self, values, name):
        values = np.ascontiguousarray(values, float).reshape(-1)
        if values.shape != (self.modes,) or not np.all(np.isfinite(values)):
            raise ValueError(f"{name} must be {self.modes} finite values, got {values}")
        return values

    def apply(self, q, qdot, velocity_scale: float = 1.0, renormalize: bool = False) -> None:
        """Set the solver's wall to the position q and velocity qdot (velocity_scale times sum phi qdot).

        Per wall entry the area-weighted normal A0 (n0 + sum_k q_k dnormal_k) and the velocity
        velocity_scale sum_k phi_k qdot_k.

        Parameters
        ----------
        q : array_like, shape (modes,)
            The generalized coordinates.
        qdot : array_like, shape (modes,)
            Their rates.
        velocity_scale : float, optional
            The factor that makes sum phi qdot a velocity in the solver's units (a_inf): 1 for phi
            in mesh lengths and qdot per unit of the solver's time, 1 / a_inf [s/m] for phi in
            metres and qdot per second.
        renormalize : bool, optional
            Scale each turned normal back to the undeformed face's area A0.

        Raises
        ------
        ValueError
            If q or qdot is not `modes` finite values.
        """
        q, qdot = self._coordinates(q, "q"), self._coordinates(qdot, "qdot")
        self.solver._lib.cfd_apply_modal_motion(self.solver._handle, self._handle, _pointer(q, ctypes.c_double),
                                                _pointer(qdot, ctypes.c_double), velocity_scale, int(renormalize))

    def generalized_forces(self) -> np.ndarray:
        """fa_k = - sum over the wall of (p - p_inf) A0 (n0 . phi_k), from the solver's state.

        A0 n0 is the undeformed face, or on a moving mesh the face as it is now.

        Returns
        -------
        ndarray, shape (modes,)
            The generalized forces in the solver's units.
        """
        fa = np.empty(self.modes)
        self.solver._lib.cfd_generalized_forces(self.solver._handle, self._handle, self.solver.config.gamma,
                                                _pointer(fa, ctypes.c_double))
        return fa


def section_shapes(solver: EulerSolver, pivot, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Plunge (down) and pitch (nose up about `pivot`) of a 2D section, per boundary entry: phi and
    dnormal of shape (entries, 2, 2), per unit h and per radian (geometry.rigid_motion). The section
    lies in the x-y plane, x aft, y up, so its (x, y) are the motion's (x, z); nose up turns the
    section clockwise.

    Parameters
    ----------
    solver : EulerSolver
        A 2D solver.
    pivot : tuple
        (x, y) of the pitch axis in mesh lengths.
    scale : float
        The units of the pitch's phi per mesh length (the metres of a chord).
    """
    if solver.mesh.dim != 2:
        raise ValueError("section_shapes is for 2D sections")
    b = solver.boundary
    unit = b.normal / np.linalg.norm(b.normal, axis=1, keepdims=True)
    in_plane = [0, 2]  # the x and z of the motion are the mesh's x and y
    points, normals = np.zeros((len(b.node), 3)), np.zeros((len(b.node), 3))
    points[:, in_plane], normals[:, in_plane] = solver.mesh.points[b.node], unit
    phi, dnormal = plunge_and_pitch(points, normals, pivot, scale)
    return phi[..., in_plane], dnormal[..., in_plane]
