"""The Euler solver of cfd_core through its C interface (ctypes), and what the master computes from
its state: primitive variables, the pressure coefficient, forces and moments. Physical time steps
and the modal wall are in cfd/unsteady.py.

Non-dimensional variables: free-stream density 1, pressure 1/gamma (speed of sound 1), speed Mach;
lengths those of the mesh. So Cp = (p - 1/gamma) / (M^2 / 2).
"""

from __future__ import annotations

import ctypes
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..enums import (BOUNDARY_KINDS, FLOW_MODELS, FLUXES, GRADIENTS, INNER_SOLVERS, LIMITERS, PRECONDITIONERS,
                     TURBULENCE_MODELS)
from ..errors import CfdError
from ..fmi.native import library, pointer as _pointer
from .wall_distance import wall_distance

__all__ = ["Mesh", "SolverConfig", "Boundary", "EulerSolver", "failed_update", "inner_solver_for", "primitive", "pressure_coefficient",
           "sonic_pressure_coefficient", "CflRamp", "Convergence", "run"]

@dataclass
class Mesh:
    """A mesh of triangles or quadrilaterals in 2D, tetrahedra in 3D, with tagged boundary faces.

    The arrays are taken as they are (EulerSolver checks them, cfd_core builds the median dual from
    them); cfd.mesh makes them from gmsh and cfd.c_grid and cfd.flat_plate in numpy, their nodes
    renumbered by reverse Cuthill-McKee.

    Parameters
    ----------
    points : (n, dim) float array
        The node coordinates, dim 2 or 3, in mesh lengths (the unit the solver's lengths, areas
        and volumes are in: a chord of 1 for the 2D sections).
    elements : (ne, dim + 1) or, in 2D, (ne, 4) int array
        Node indices of each triangle or tetrahedron, or in 2D of each quadrilateral in order round
        it (a triangle among quadrilaterals with its last node repeated), all oriented alike (either
        sign of the signed measure, one for the whole mesh). Quadrilaterals are for steady solves only (cfd.fmu
        and the moving mesh are built on simplices).
    faces : (nf, dim) int array
        Node indices of each boundary face (an edge in 2D, a triangle in 3D); every face of the
        mesh's boundary must be among them, or the dual cells do not close.
    face_tags : (nf,) int array
        The boundary tag of each face.
    tags : dict of str to int
        Boundary name -> tag; the tags must be 0 .. len(tags) - 1.
    kinds : dict of str to str
        Boundary name -> its condition, "wall", "farfield" or "symmetry" (enums.BOUNDARY_KINDS); a
        name for every name of `tags`.
    """

    points: np.ndarray
    elements: np.ndarray
    faces: np.ndarray
    face_tags: np.ndarray
    tags: dict[str, int]
    kinds: dict[str, str]

    @property
    def dim(self) -> int:
        """The space dimension, 2 or 3 (the points' second axis)."""
        return self.points.shape[1]

    @property
    def quadrilateral(self) -> bool:
        """Whether the elements are 2D quadrilaterals (four nodes each) rather than simplices."""
        return self.dim == 2 and self.elements.shape[1] == 4

    def simplices(self) -> np.ndarray:
        """The elements as triangles or tetrahedra, for what interpolates linearly in an element
        (wall gradients, plots): each quadrilateral cut along its diagonal from node 0 to node 2, a
        triangle given with a repeated node once.

        Returns
        -------
        (ns, dim + 1) int array
        """
        if not self.quadrilateral:
            return self.elements
        q = self.elements
        second = q[q[:, 3] != q[:, 2]]
        return np.vstack([q[:, [0, 1, 2]], second[:, [0, 2, 3]]])

    def renumbered(self, order: np.ndarray) -> "Mesh":
        """The mesh with node k of the new numbering being node order[k] of this one.

        Parameters
        ----------
        order : (n,) int array
            A permutation of 0 .. n - 1 (not checked: a repeated or missing node gives a wrong
            mesh, not an error).

        Returns
        -------
        Mesh
            A new mesh: points permuted, elements and faces in the new indices; face_tags, tags
            and kinds shared with this one.
        """
        inverse = np.empty_like(order)
        inverse[order] = np.arange(len(order))
        return Mesh(self.points[order], inverse[self.elements], inverse[self.faces], self.face_tags, self.tags,
                    self.kinds)

    def __repr__(self) -> str:
        kind = "quadrilaterals" if self.quadrilateral else "elements"
        return (f"Mesh({self.dim}D, {len(self.points)} nodes, {len(self.elements)} {kind}, "
                f"boundaries {self.kinds})")


@dataclass
class SolverConfig:
    """The Euler solver's numerics and free stream (cfd_core's Config; the case's [numerics]).

    Non-dimensional free stream: density 1, pressure 1/gamma (speed of sound 1), speed `mach`.

    Parameters
    ----------
    flux : str, optional
        The numerical flux, "roe" or "hllc" (enums.FLUXES).
    gradient : str, optional
        The reconstruction's gradients, "least_squares" or "green_gauss" (enums.GRADIENTS).
    order : int, optional
        1 (first order, no reconstruction) or 2 (MUSCL on the primitive variables with
        Venkatakrishnan's limiter).
    entropy_fix : float, optional
        Harten's entropy fix of the Roe flux, delta as a fraction of |u_n| + c; >= 0 (checked by
        cfd_core when the solver is made).
    venkatakrishnan_k : float, optional
        The limiter's K (epsilon^2 = (K h)^3, h in mesh lengths); > 0 (checked by cfd_core).
    gamma : float, optional
        The ratio of specific heats.
    mach : float, optional
        The free-stream Mach number (the non-dimensional free-stream speed).
    alpha_deg : float, optional
        The incidence [deg]: the free stream in the x-y plane (2D) or the x-z plane (3D).
    sweeps : int, optional
        Symmetric block Gauss-Seidel sweeps per implicit iteration (per preconditioner
        application with newton_krylov).
    sweep_blocks : int, optional
        Blocks of consecutive nodes relaxed in parallel (Jacobi between them); the results do not
        depend on the number of threads, but do on this.
    inner_solver : str, optional
        "gauss_seidel" (the sweeps alone), "newton_krylov" (FGMRES on the second-order Jacobian,
        preconditioned by the sweeps) or "auto" (inner_solver_for the mesh, resolved when the
        EulerSolver is made).
    krylov_dimension : int, optional
        newton_krylov: FGMRES iterations (and basis vectors) per Newton step at most, in [1, 1000].
    krylov_forcing : float, optional
        newton_krylov: the first and largest Eisenstat-Walker forcing term (the linear
        tolerance), in (0, 1).
    krylov_preconditioner : str, optional
        newton_krylov: the first-order Jacobian the sweeps invert, "upwind" (the case's flux, by
        differences, stored per edge) or "rusanov" (formed on the fly).
    krylov_lag : int, optional
        Dual time stepping (cfd.unsteady): physical steps between linearizations of the upwind
        preconditioner, in [1, 1000000]; not used by steady iterations.
    model : str, optional
        "euler" (inviscid, slip walls), "navier_stokes" (laminar viscous flow, no-slip adiabatic
        walls) or "rans" (Reynolds-averaged, the turbulence model `turbulence`; enums.FLOW_MODELS).
    reynolds : float, optional
        A viscous model's free-stream Reynolds number on U_inf and one mesh length; > 0.
    temperature : float, optional
        A viscous model's free-stream static temperature [K] (Sutherland's law); > 0.
    prandtl : float, optional
        A viscous model's laminar Prandtl number; > 0.
    turbulence : str, optional
        "rans": the turbulence model, "sa" (Spalart-Allmaras in its SA-neg form).
    turbulent_prandtl : float, optional
        "rans": the turbulent Prandtl number (0.9); > 0.
    nu_tilde_ratio : float, optional
        "rans": the free stream's nu tilde over nu_inf (TMR's 3, fully turbulent); > 0.
    limiter : str, optional
        The reconstruction's limiter, "venkatakrishnan", "venkatakrishnan_wang" or "none"
        (unlimited second order; enums.LIMITERS). Venkatakrishnan's epsilon follows the cell size
        and limits a boundary layer's smooth profile in its flat cells; Wang's form takes it from
        each variable's range over the mesh (limiter_range_k of it), for viscous flow.
    limiter_range_k : float, optional
        "venkatakrishnan_wang": epsilon as a fraction of each variable's range; > 0.

    Raises
    ------
    ValueError
        If a choice is not one of its names, mach is not finite and > 0, gamma not finite and
        > 1, order not 1 or 2, sweeps or sweep_blocks not an integer >= 1, krylov_dimension or
        krylov_lag not an integer in its range, krylov_forcing not in (0, 1), or (a viscous
        model) reynolds, temperature or prandtl not finite and > 0.
    """

    flux: str = "roe"
    gradient: str = "least_squares"
    order: int = 2
    entropy_fix: float = 0.05
    venkatakrishnan_k: float = 20.0
    gamma: float = 1.4
    mach: float = 0.5
    alpha_deg: float = 0.0
    sweeps: int = 4
    sweep_blocks: int = 8
    inner_solver: str = "auto"
    krylov_dimension: int = 20
    krylov_forcing: float = 0.1
    krylov_preconditioner: str = "upwind"
    krylov_lag: int = 20  # dual time stepping: physical steps between linearizations of the upwind preconditioner
    model: str = "euler"
    reynolds: float = 0.0
    temperature: float = 288.15
    prandtl: float = 0.72
    turbulence: str = "sa"
    turbulent_prandtl: float = 0.9
    nu_tilde_ratio: float = 3.0
    limiter: str = "venkatakrishnan"
    limiter_range_k: float = 0.05

    def __post_init__(self):
        if self.flux not in FLUXES:
            raise ValueError(f"flux = {self.flux!r} must be one of {tuple(FLUXES)}")
        if self.gradient not in GRADIENTS:
            raise ValueError(f"gradient = {self.gradient!r} must be one of {tuple(GRADIENTS)}")
        if not (np.isfinite(self.mach) and self.mach > 0):
            raise ValueError(f"mach = {self.mach} must be > 0 (a non-physical free stream)")
        if self.order not in (1, 2):
            raise ValueError(f"order = {self.order} must be 1 or 2")
        if not (isinstance(self.sweeps, int) and self.sweeps >= 1):
            raise ValueError(f"sweeps = {self.sweeps} must be an integer >= 1")
        if not (isinstance(self.sweep_blocks, int) and self.sweep_blocks >= 1):
            raise ValueError(f"sweep_blocks = {self.sweep_blocks} must be an integer >= 1")
        if self.inner_solver != "auto" and self.inner_solver not in INNER_SOLVERS:
            raise ValueError(f"inner_solver = {self.inner_solver!r} must be one of {('auto',) + tuple(INNER_SOLVERS)}")
        if self.krylov_preconditioner not in PRECONDITIONERS:
            raise ValueError(f"krylov_preconditioner = {self.krylov_preconditioner!r} must be one of "
                             f"{tuple(PRECONDITIONERS)}")
        if not (isinstance(self.krylov_dimension, int) and 1 <= self.krylov_dimension <= 1000):
            raise ValueError(f"krylov_dimension = {self.krylov_dimension} must be an integer in [1, 1000]")
        if not (isinstance(self.krylov_lag, int) and 1 <= self.krylov_lag <= 1000000):
            raise ValueError(f"krylov_lag = {self.krylov_lag} must be an integer in [1, 1000000]")
        if not (0.0 < self.krylov_forcing < 1.0):
            raise ValueError(f"krylov_forcing = {self.krylov_forcing} must be in (0, 1)")
        if not (np.isfinite(self.gamma) and self.gamma > 1):
            raise ValueError(f"gamma = {self.gamma} must be > 1")
        if self.limiter not in LIMITERS:
            raise ValueError(f"limiter = {self.limiter!r} must be one of {tuple(LIMITERS)}")
        if not (np.isfinite(self.limiter_range_k) and self.limiter_range_k > 0):
            raise ValueError(f"limiter_range_k = {self.limiter_range_k} must be > 0")
        if self.model not in FLOW_MODELS:
            raise ValueError(f"model = {self.model!r} must be one of {tuple(FLOW_MODELS)}")
        if self.model == "rans" and self.turbulence not in TURBULENCE_MODELS:
            raise ValueError(f"turbulence = {self.turbulence!r} must be one of {tuple(TURBULENCE_MODELS)}")
        if self.model != "euler":
            for name in ("reynolds", "temperature", "prandtl") + (("turbulent_prandtl", "nu_tilde_ratio")
                                                                 if self.model == "rans" else ()):
                value = getattr(self, name)
                if not (np.isfinite(value) and value > 0):
                    raise ValueError(f"{name} = {value} must be > 0 for model {self.model!r}")

    def options(self) -> list[tuple[str, str | float]]:
        """The options cfd_core's Config takes, by name (all fields but the master's krylov_lag)."""
        return [(f.name, getattr(self, f.name)) for f in dataclasses.fields(self) if f.name != "krylov_lag"]


def _library():
    lib = library("cfd_core")
    c_double_p, c_long_p, c_int_p = (ctypes.POINTER(t) for t in (ctypes.c_double, ctypes.c_long, ctypes.c_int))
    c_char_pp = ctypes.POINTER(ctypes.c_char_p)
    lib.cfd_create.argtypes = [ctypes.c_int, ctypes.c_long, c_double_p, ctypes.c_long, c_long_p, ctypes.c_int, ctypes.c_long,
                               c_long_p, c_int_p, ctypes.c_int, c_int_p, ctypes.c_int, c_char_pp, c_char_pp,
                               c_double_p, ctypes.POINTER(ctypes.c_void_p), ctypes.c_char_p, ctypes.c_size_t]
    lib.cfd_iterate.argtypes = [ctypes.c_void_p, ctypes.c_double, c_double_p, c_int_p, c_long_p, c_int_p,
                                ctypes.c_char_p, ctypes.c_size_t]
    lib.cfd_residual_evaluations.argtypes = [ctypes.c_void_p]
    lib.cfd_residual_evaluations.restype = ctypes.c_long
    lib.cfd_explicit_step.argtypes = [ctypes.c_void_p, ctypes.c_double, c_double_p, c_int_p, c_long_p, ctypes.c_char_p,
                                      ctypes.c_size_t]
    lib.cfd_evaluate_residual.argtypes = [ctypes.c_void_p, c_double_p, ctypes.c_char_p, ctypes.c_size_t]
    lib.cfd_get_state.argtypes = [ctypes.c_void_p, c_double_p]
    lib.cfd_set_state.argtypes = [ctypes.c_void_p, c_double_p]
    lib.cfd_residual_norms.argtypes = [ctypes.c_void_p, c_double_p]
    lib.cfd_boundary_count.argtypes = [ctypes.c_void_p]
    lib.cfd_boundary_count.restype = ctypes.c_long
    lib.cfd_geometry.argtypes = [ctypes.c_void_p, c_double_p, c_long_p, c_int_p, c_double_p]
    lib.cfd_free.argtypes = [ctypes.c_void_p]
    lib.cfd_freeze_limiter.argtypes = [ctypes.c_void_p, ctypes.c_int]
    lib.cfd_set_wall_motion.argtypes = [ctypes.c_void_p, c_double_p, c_double_p, ctypes.c_char_p, ctypes.c_size_t]
    lib.cfd_set_wall_distance.argtypes = [ctypes.c_void_p, c_double_p, ctypes.c_char_p, ctypes.c_size_t]
    lib.cfd_variables.argtypes = [ctypes.c_void_p]
    lib.cfd_variables.restype = ctypes.c_int
    lib.cfd_memory_bytes.argtypes = [ctypes.c_void_p]
    lib.cfd_memory_bytes.restype = ctypes.c_long
    lib.cfd_get_limiter.argtypes = [ctypes.c_void_p, c_double_p]
    lib.cfd_set_limiter.argtypes = [ctypes.c_void_p, c_double_p]
    lib.cfd_dual_time_step.argtypes = [ctypes.c_void_p, ctypes.c_double, c_double_p, c_double_p, ctypes.c_double,
                                       ctypes.c_double, ctypes.c_double, ctypes.c_int, c_double_p, c_int_p, c_double_p,
                                       c_int_p, c_int_p, c_long_p, ctypes.c_char_p, ctypes.c_size_t]
    lib.cfd_advance_linearization.argtypes = [ctypes.c_long, c_double_p, ctypes.c_int, c_double_p, c_double_p,
                                              ctypes.c_char_p, ctypes.c_size_t]
    lib.cfd_modal_wall_create.argtypes = [ctypes.c_void_p, ctypes.c_int, c_int_p, ctypes.c_int, c_double_p,
                                          c_double_p, ctypes.POINTER(ctypes.c_void_p), ctypes.c_char_p,
                                          ctypes.c_size_t]
    lib.cfd_modal_wall_free.argtypes = [ctypes.c_void_p]
    lib.cfd_apply_modal_motion.argtypes = [ctypes.c_void_p, ctypes.c_void_p, c_double_p, c_double_p,
                                           ctypes.c_double, ctypes.c_int]
    lib.cfd_generalized_forces.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_double, c_double_p]
    lib.cfd_amplitude_limits.argtypes = [ctypes.c_void_p, ctypes.c_long, c_long_p, ctypes.c_long, c_long_p, c_int_p,
                                         ctypes.c_int, c_int_p, ctypes.c_int, c_double_p, c_double_p, ctypes.c_char_p,
                                         ctypes.c_size_t]
    return lib


@dataclass
class Boundary:
    """The dual mesh's boundary: per (node, tag) entry the outward area-weighted normal.

    A node on two boundaries (a half wing's root on the symmetry plane) has an entry for each tag. The entries' order is cfd_core's, the one every per-entry array of the solver uses
    (set_wall_motion, the modal wall's shapes).

    Parameters
    ----------
    node : (nb,) int array
        The entry's node.
    tag : (nb,) int array
        The entry's boundary tag (Mesh.tags).
    normal : (nb, dim) float array
        The outward normal of the node's part of the tag's faces, scaled by its area (a length in
        2D), in mesh lengths.
    """

    node: np.ndarray
    tag: np.ndarray
    normal: np.ndarray  # (nb, dim)


class EulerSolver:
    """The Euler solver on one mesh and free stream: steady iterations, and physical steps by dual time stepping.

    The state starts as the free stream everywhere. Vertex-centred on the median dual; the
    variables are non-dimensional (free-stream density 1 and speed of sound 1, lengths the mesh's).

    >>> solver = EulerSolver(mesh, SolverConfig(mach=2.0, alpha_deg=1.0))
    >>> history = run(solver, 200, CflRamp())

    Parameters
    ----------
    mesh : Mesh
        The mesh; kept as ``mesh`` (the solver's boundary entries refer to its nodes).
    config : SolverConfig
        The numerics and free stream; kept as ``config``, with inner_solver "auto" replaced by
        inner_solver_for(mesh.dim).

    Raises
    ------
    ValueError
        If the mesh's tags are not 0 .. len(tags) - 1.
    KeyError
        If a boundary name of the tags has no kind, or a kind is not one of enums.BOUNDARY_KINDS.
    CfdError
        If cfd_core refuses the mesh (a node index out of range, a degenerate or inverted element,
        a boundary face that is not on the mesh's boundary, a dual cell that does not close) or
        the configuration (entropy_fix < 0, venkatakrishnan_k <= 0, ...), naming the reason.

    Attributes
    ----------
    boundary : Boundary
        The dual mesh's boundary entries.
    volume : (n,) array
        The dual cells' volumes (areas in 2D), in mesh lengths.
    n_vars : int
        Conservative variables per node: dim + 2, and rho nu tilde after them for model "rans".
    wall_distance : (n,) array or None
        Model "rans": every node's distance to the nearest wall face, on the mesh at rest (handed
        to cfd_core, which SA's destruction reads); None otherwise.
    wall_normals, wall_points : (nb, dim) arrays
        The normals and points the wall forces use (boundary.normal and the entries' nodes'
        points until set_wall_motion turns or moves them).
    linear_iterations : int
        FGMRES iterations of every iterate so far.
    """

    def __init__(self, mesh: Mesh, config: SolverConfig):
        if config.inner_solver == "auto":
            config = dataclasses.replace(config, inner_solver=inner_solver_for(mesh.dim))
        self.mesh, self.config = mesh, config
        self._lib = _library()
        self._error = ctypes.create_string_buffer(1024)
        names = sorted(mesh.tags, key=mesh.tags.get)
        if [mesh.tags[n] for n in names] != list(range(len(names))):
            raise ValueError(f"boundary tags must be 0..{len(names) - 1}, got {mesh.tags}")
        kinds = np.array([BOUNDARY_KINDS[mesh.kinds[n]] for n in names], dtype=np.intc)
        self._arrays = [np.ascontiguousarray(mesh.points, float), np.ascontiguousarray(mesh.elements, np.int_),
                        np.ascontiguousarray(mesh.faces, np.int_), np.ascontiguousarray(mesh.face_tags, np.intc),
                        kinds]
        x, elements, faces, tags, kinds = self._arrays
        handle = ctypes.c_void_p()
        options = config.options()
        names = (ctypes.c_char_p * len(options))(*(name.encode() for name, _ in options))
        choices = (ctypes.c_char_p * len(options))(*(v.encode() if isinstance(v, str) else None for _, v in options))
        numbers = (ctypes.c_double * len(options))(*(0.0 if isinstance(v, str) else float(v) for _, v in options))
        status = self._lib.cfd_create(mesh.dim, len(x), _pointer(x, ctypes.c_double), len(elements),
                                      _pointer(elements, ctypes.c_long), elements.shape[1], len(faces), _pointer(faces, ctypes.c_long),
                                      _pointer(tags, ctypes.c_int), len(kinds), _pointer(kinds, ctypes.c_int),
                                      len(options), names, choices, numbers, ctypes.byref(handle), self._error,
                                      len(self._error))
        if status != 0:
            raise CfdError(f"cfd_core: {self._error.value.decode()}")
        self._handle = handle
        self.linear_iterations = 0
        self.n_vars = int(self._lib.cfd_variables(handle))
        self.volume = np.empty(len(x))
        count = self._lib.cfd_boundary_count(handle)
        node, tag, normal = np.empty(count, np.int_), np.empty(count, np.intc), np.empty((count, 3))
        self._lib.cfd_geometry(handle, _pointer(self.volume, ctypes.c_double), _pointer(node, ctypes.c_long),
                               _pointer(tag, ctypes.c_int), _pointer(normal, ctypes.c_double))
        self.boundary = Boundary(node, tag, normal[:, : mesh.dim])
        self.wall_normals = self.boundary.normal  # what the wall flux and forces use (transpiration turns them)
        self.wall_points = mesh.points[node]     # where the forces act (transpiration moves them)
        self.wall_distance = None
        if config.model == "rans":  # SA's destruction reads it: exact, to the wall's faces, on the mesh at rest
            wall_faces = mesh.faces[np.isin(mesh.face_tags, self._wall_tags())]
            self.wall_distance = wall_distance(mesh.points, mesh.points[wall_faces])
            if self._lib.cfd_set_wall_distance(handle, _pointer(self.wall_distance, ctypes.c_double), self._error,
                                               len(self._error)) != 0:
                raise CfdError(f"cfd_core: {self._error.value.decode()}")

    def __del__(self):
        handle = getattr(self, "_handle", None)
        if handle:
            self._lib.cfd_free(handle)
            self._handle = None

    def iterate(self, cfl: float) -> tuple[float, int, int]:
        """One implicit iteration in pseudo time with local time steps.

        With inner_solver "gauss_seidel", and with "newton_krylov" while the limiter is live at
        second order, the sweeps on the first-order Jacobian; with "newton_krylov" once the limiter
        is frozen (or at first order) a Newton-Krylov step. Its FGMRES iterations (0 for the
        sweeps) are added to `linear_iterations`.

        Parameters
        ----------
        cfl : float
            The pseudo-time CFL number (local steps dt_i = cfl V_i / the sum of spectral radii).

        Returns
        -------
        residual : float
            The density residual before the iteration: the root mean square over nodes of the
            density residual per unit dual volume.
        status : int
            0, or 1 if the update would make a state non-physical or non-finite (the state is then
            kept as it was). Newton-Krylov limits its step to a 20% change of density and pressure
            and halves it up to 4 times before reporting 1, and reports 1 too if FGMRES found no
            direction at all.
        bad_node : int
            The lowest node with a non-physical update, -1 when there is none (also when the
            status comes from FGMRES).

        Raises
        ------
        CfdError
            If cfd_core fails (its message).
        """
        residual, status, bad, linear = ctypes.c_double(), ctypes.c_int(), ctypes.c_long(), ctypes.c_int()
        if self._lib.cfd_iterate(self._handle, cfl, ctypes.byref(residual), ctypes.byref(status), ctypes.byref(bad),
                                 ctypes.byref(linear), self._error, len(self._error)) != 0:
            raise CfdError(f"cfd_core: {self._error.value.decode()}")
        self.linear_iterations += linear.value
        return residual.value, status.value, bad.value

    @property
    def residual_evaluations(self) -> int:
        """Evaluations of R since the solver was made (iterations, Jacobian products, checks)."""
        return int(self._lib.cfd_residual_evaluations(self._handle))

    def explicit_step(self, cfl: float) -> tuple[float, int, int]:
        """One forward-Euler step with local time steps (the explicit reference of the benchmark).

        Parameters
        ----------
        cfl : float
            The CFL number (dq_i = -cfl R_i / the sum of spectral radii); stable up to about 1 at
            first order.

        Returns
        -------
        residual, status, bad_node : float, int, int
            As iterate's: the density residual before the step, 1 if the step would make a state
            non-physical (the state is kept), the lowest such node (-1: none).

        Raises
        ------
        CfdError
            If cfd_core fails (its message).
        """
        residual, status, bad = ctypes.c_double(), ctypes.c_int(), ctypes.c_long()
        if self._lib.cfd_explicit_step(self._handle, cfl, ctypes.byref(residual), ctypes.byref(status),
                                       ctypes.byref(bad), self._error, len(self._error)) != 0:
            raise CfdError(f"cfd_core: {self._error.value.decode()}")
        return residual.value, status.value, bad.value

    @property
    def state(self) -> np.ndarray:
        """The conservative state, a copy: (n, dim + 2) per node [rho, rho u.., rho E],
        non-dimensional. Set it with an array of that shape (ValueError otherwise)."""
        q = np.empty((len(self.mesh.points), self.n_vars))
        self._lib.cfd_get_state(self._handle, _pointer(q, ctypes.c_double))
        return q

    @state.setter
    def state(self, q) -> None:
        q = np.ascontiguousarray(q, float)
        if q.shape != (len(self.mesh.points), self.n_vars):
            raise ValueError(f"state must have shape {(len(self.mesh.points), self.n_vars)}, got {q.shape}")
        self._lib.cfd_set_state(self._handle, _pointer(q, ctypes.c_double))

    def residual(self) -> np.ndarray:
        """R of the current state, (n, dim + 2): the net flux out of each dual cell."""
        r = np.empty((len(self.mesh.points), self.n_vars))
        if self._lib.cfd_evaluate_residual(self._handle, _pointer(r, ctypes.c_double), self._error,
                                           len(self._error)) != 0:
            raise CfdError(f"cfd_core: {self._error.value.decode()}")
        return r

    def set_wall_motion(self, normal, velocity, points=None) -> None:
        """Set the transpiration wall: the wall flux with turned normals and a wall velocity, the mesh at rest.

        The wall forces use the turned normals (wall_normals) and, if given, the moved points
        (wall_points: only where the forces act; the flow still sees the wall where the mesh has
        it). The arrays are copied by cfd_core; the setting holds until the next call.

        Parameters
        ----------
        normal : (entries, dim) array_like
            Per boundary entry (self.boundary's order) the turned, area-weighted outward normal, in
            mesh lengths (boundary.normal at rest); the rows of entries not on a wall are ignored.
        velocity : (entries, dim) array_like
            Per boundary entry the wall's velocity, non-dimensional (in units of a_inf); rows not
            on a wall are ignored.
        points : (entries, dim) array_like, optional
            Per boundary entry where its force acts, in mesh lengths (by default wall_points stays
            as it is). Not checked.

        Raises
        ------
        ValueError
            If normal or velocity does not have the shape of boundary.normal, or has a non-finite
            value.
        CfdError
            If the flow model has no-slip walls (a viscous model: its walls move with the mesh).
        """
        normal, velocity = (np.ascontiguousarray(a, float) for a in (normal, velocity))
        shape = self.boundary.normal.shape
        if normal.shape != shape or velocity.shape != shape:
            raise ValueError(f"wall normal and velocity must have shape {shape}, got {normal.shape}, {velocity.shape}")
        if not (np.all(np.isfinite(normal)) and np.all(np.isfinite(velocity))):
            raise ValueError("wall normal or velocity has non-finite values")
        if self._lib.cfd_set_wall_motion(self._handle, _pointer(normal, ctypes.c_double), _pointer(velocity, ctypes.c_double),
                                         self._error, len(self._error)) != 0:
            raise CfdError(f"cfd_core: {self._error.value.decode()}")
        self.wall_normals, self._wall_velocity = normal, velocity
        if points is not None:
            self.wall_points = np.asarray(points, float)

    @property
    def memory_bytes(self) -> int:
        """The solver's own arrays (the mesh's dual included), by their sizes."""
        return int(self._lib.cfd_memory_bytes(self._handle))

    def amplitude_limits(self, tag_motion, displacement) -> np.ndarray:
        """The moving mesh's amplitude limit of each mode: the largest |q_k| that keeps every element
        of this mesh positive when its nodes move by q_k times the mode's volume displacement
        (interpolated from the moving tags' by inverse-distance weighting, cfd_core/mesh_modes.hpp).

        Parameters
        ----------
        tag_motion : sequence of int
            Per boundary tag (in tag order) how its nodes move: 0 with the modes, 1 fixed, 2 in
            their plane.
        displacement : (entries, N, dim) array
            Per boundary entry the displacement per unit q_k, in mesh lengths (the moving tags'
            entries are read).

        Returns
        -------
        (N,) array
            The limits in q (1e12 where a mode inverts no element).

        Raises
        ------
        CfdError
            If no tag moves, a code is not 0, 1 or 2, or the mesh is of quadrilaterals (cfd_core's
            moving mesh is built on simplices).
        """
        _, elements, faces, tags, _ = self._arrays
        motion = np.ascontiguousarray(tag_motion, np.intc)
        d = np.ascontiguousarray(displacement, float)
        limits = np.empty(d.shape[1])
        if self._lib.cfd_amplitude_limits(self._handle, len(elements), _pointer(elements, ctypes.c_long), len(faces),
                                          _pointer(faces, ctypes.c_long), _pointer(tags, ctypes.c_int), len(motion),
                                          _pointer(motion, ctypes.c_int), d.shape[1], _pointer(d, ctypes.c_double),
                                          _pointer(limits, ctypes.c_double), self._error, len(self._error)) != 0:
            raise CfdError(f"cfd_core: {self._error.value.decode()}")
        return limits

    def freeze_limiter(self, frozen: bool = True) -> None:
        """Keep the limiter's values as they are, or resume updating them (see run's freeze_orders).

        A live limiter switching at smooth extrema or at a shock can hold the residual in a limit
        cycle; frozen, the scheme has a fixed point and Newton-Krylov can differentiate it.

        Parameters
        ----------
        frozen : bool, optional
            True keeps the present values; False updates them again at each residual evaluation.
        """
        self._lib.cfd_freeze_limiter(self._handle, int(frozen))

    @property
    def limiter(self) -> np.ndarray:
        """The limiter's values per node and primitive variable, (n, dim + 2)."""
        phi = np.empty((len(self.mesh.points), self.n_vars))
        self._lib.cfd_get_limiter(self._handle, _pointer(phi, ctypes.c_double))
        return phi

    @limiter.setter
    def limiter(self, phi) -> None:
        """Set the limiter's values (they stay frozen)."""
        phi = np.ascontiguousarray(phi, float)
        if phi.shape != (len(self.mesh.points), self.n_vars) or not np.all((phi >= 0) & (phi <= 1)):
            raise ValueError(f"limiter must have shape {(len(self.mesh.points), self.n_vars)} and values in [0, 1]")
        self._lib.cfd_set_limiter(self._handle, _pointer(phi, ctypes.c_double))

    def residual_norms(self) -> np.ndarray:
        """The last evaluated residual's norm per conservative variable (no new evaluation).

        Returns
        -------
        (dim + 2,) array
            Per variable [rho, rho u.., rho E] the root mean square over nodes of the residual per
            unit dual volume (the first is iterate's density residual), of the residual last
            evaluated: after a sweeps iteration its state before the update, after a Newton-Krylov
            one the state after it (EulerSolver.residual evaluates the present state's).
        """
        out = np.empty(self.n_vars)
        self._lib.cfd_residual_norms(self._handle, _pointer(out, ctypes.c_double))
        return out

    def _wall_tags(self) -> list[int]:
        return [self.mesh.tags[name] for name, kind in self.mesh.kinds.items() if kind == "wall"]

    def wall_entries(self) -> np.ndarray:
        """Mask of the boundary entries that lie on a wall."""
        return np.isin(self.boundary.tag, self._wall_tags())

    def primitive(self) -> np.ndarray:
        """The primitive variables of the present state, (n, dim + 2) per node [rho, u.., p],
        non-dimensional (free stream: rho 1, |u| mach, p 1/gamma); a turbulence model's variable
        is not among them (turbulence())."""
        return primitive(self.state[:, : self.mesh.dim + 2], self.config.gamma)

    def turbulence(self) -> np.ndarray | None:
        """Model "rans": SA's working variable nu tilde per node (n,), in the solver's units (a_inf
        and the mesh length: nu_inf = M / Re); None for the other models. (cfd_core stores rho nu
        tilde / nu_inf, the state's last column.)"""
        if self.n_vars == self.mesh.dim + 2:
            return None
        q = self.state
        return q[:, -1] / q[:, 0] * self.config.mach / self.config.reynolds


def primitive(q: np.ndarray, gamma: float = 1.4) -> np.ndarray:
    """The primitive variables of conservative ones (a perfect gas).

    Parameters
    ----------
    q : (n, dim + 2) array
        Per node [rho, rho u.., rho E], non-dimensional.
    gamma : float, optional
        The ratio of specific heats.

    Returns
    -------
    (n, dim + 2) array
        Per node [rho, u.., p], p = (gamma - 1) (rho E - rho |u|^2 / 2); not checked for rho or p
        > 0.
    """
    w = np.empty_like(q)
    w[:, 0] = q[:, 0]
    w[:, 1:-1] = q[:, 1:-1] / q[:, :1]
    w[:, -1] = (gamma - 1) * (q[:, -1] - 0.5 * np.sum(q[:, 1:-1] * w[:, 1:-1], axis=1))
    return w


def pressure_coefficient(p: np.ndarray, config: SolverConfig) -> np.ndarray:
    """The pressure coefficient of non-dimensional pressures, Cp = (p - 1/gamma) / (M^2 / 2).

    Parameters
    ----------
    p : array_like
        Pressures in the solver's units (free stream 1/gamma).
    config : SolverConfig
        The free stream (its gamma and mach).

    Returns
    -------
    array
        Cp, the shape of `p`.
    """
    return (p - 1.0 / config.gamma) / (0.5 * config.mach**2)


def sonic_pressure_coefficient(config: SolverConfig) -> float:
    """Cp where the isentropic flow from the free stream reaches Mach 1 (the sonic line of Cp plots).

    Parameters
    ----------
    config : SolverConfig
        The free stream (its gamma and mach).

    Returns
    -------
    float
        Cp* = 2 / (gamma M^2) (((2 + (gamma - 1) M^2) / (gamma + 1))^(gamma / (gamma - 1)) - 1);
        negative for a subsonic free stream, positive for a supersonic one.
    """
    g, M = config.gamma, config.mach
    return 2 / (g * M**2) * (((2 + (g - 1) * M**2) / (g + 1)) ** (g / (g - 1)) - 1)


def inner_solver_for(dim: int) -> str:
    """The inner solver of inner_solver = "auto", the faster of the two as measured on each kind of
    mesh (bench/cfd_inner_solvers.py, docs/benchmarks.md): Newton-Krylov on both, with its
    preconditioner's blocks linearized every krylov_lag steps (an unsteady step in 0.23 of the
    sweeps' time on the 2D typical section, 0.74 on the 33k-node 3D half wing, and the identification
    of models/cantilever_wing_cfd in 0.48). Kept as a function of the mesh so that a later measurement
    can choose by it again.

    Parameters
    ----------
    dim : int
        The mesh's dimension, 2 or 3 (not used at present: the same choice for both).

    Returns
    -------
    str
        The inner solver's name, "newton_krylov".
    """
    return "newton_krylov"


#: The largest pseudo-time CFL of Newton-Krylov's steady iterations (the switched evolution
#: relaxation's cap: beyond it the pseudo-time term no longer changes the Newton step).
NEWTON_CFL_LIMIT = 1e6


@dataclass
class CflRamp:
    """CFL growing geometrically from `start` by `growth` per iteration to `end`.

    Called with the iteration k (from 0) it gives min(end, start growth^k).

    Parameters
    ----------
    start : float, optional
        The CFL of iteration 0.
    end : float, optional
        The largest CFL (below `start`, it holds from the first iteration).
    growth : float, optional
        The factor per iteration, >= 1 (1: a constant CFL).

    Raises
    ------
    ValueError
        If start or end is not > 0, or growth is below 1.
    """

    start: float = 5.0
    end: float = 500.0
    growth: float = 1.2

    def __post_init__(self):
        if not (self.start > 0 and self.end > 0 and self.growth >= 1.0):
            raise ValueError(f"CflRamp(start={self.start}, end={self.end}, growth={self.growth}): start and end "
                             "must be > 0 and growth >= 1 (an end below the start holds the end from the first "
                             "iteration)")

    def __call__(self, iteration: int) -> float:
        # compared in logarithms: growth**iteration overflows a float after a few thousand iterations
        if self.growth > 1.0 and iteration * math.log(self.growth) >= math.log(self.end / self.start):
            return self.end
        return min(self.end, self.start * self.growth**iteration)


def failed_update(bad_node: int) -> str:
    """What a refused iteration of cfd_core reports: the node whose update was not physical, or, with no
    node (-1), Newton-Krylov's FGMRES finding no direction at all (no step was made to check).

    Parameters
    ----------
    bad_node : int
        The node cfd_core named, -1 for none.

    Returns
    -------
    str
    """
    return f"non-physical state at node {bad_node}" if bad_node >= 0 else "no Newton-Krylov step (FGMRES found no direction)"


@dataclass
class Convergence:
    """What a steady run did: the residual history and why it stopped.

    Parameters
    ----------
    residuals : list of float, optional
        The density residual of each iteration, before its update (EulerSolver.iterate's).
    stopped : str, optional
        Why the run stopped: "converged", "iteration limit", "non-physical state at node N in
        iteration K", "no Newton-Krylov step (FGMRES found no direction) in iteration K" or
        "non-finite residual in iteration K" ("" before it has).
    bad_node : int, optional
        With a non-physical state, the node iterate reported (-1 when the status came from FGMRES
        finding no direction); None otherwise.
    frozen_at : int, optional
        The iteration from which the limiter was frozen; None if it was not.
    frozen_by : str, optional
        "orders" (freeze_orders reached) or "stall" (no progress for stall_iterations); None if
        the limiter was not frozen.
    """

    residuals: list[float] = field(default_factory=list)
    stopped: str = ""
    bad_node: int | None = None
    frozen_at: int | None = None  # the iteration from which the limiter was frozen
    frozen_by: str | None = None  # "orders" (freeze_orders reached) or "stall" (no progress)

    @property
    def drop(self) -> float:
        """Orders of magnitude the density residual fell (from its largest early value)."""
        r = np.asarray(self.residuals)
        return float(np.log10(r[: max(1, min(5, len(r)))].max() / r[-1])) if len(r) and r[-1] > 0 else np.inf


def run(solver: EulerSolver, iterations: int, cfl: CflRamp, orders: float = 8.0, floor: float = 1e-14,
        progress=None, freeze_orders: float | None = 3.0, explicit: bool = False,
        stall_iterations: int | None = 1000) -> Convergence:
    """Iterate until the density residual has fallen `orders` orders (or below `floor`, round-off), or
    for `iterations`. A non-physical update stops the run with the node (the last good state kept).

    Once the residual has fallen freeze_orders orders the limiter is frozen, so that a limiter
    switching between iterations cannot hold the residual in a limit cycle; the solution then
    converges to the fixed point of the scheme with those limiter values. A limit cycle can set in
    before that: if the residual has not fallen 10% below its lowest value for stall_iterations
    iterations, counted from the sixth iteration (the start-up transient is skipped, as in
    Convergence.drop), the limiter is frozen there too. Neither freezing happens before the
    seventh iteration. With inner_solver "newton_krylov" the iterations before the freezing are the
    sweeps' (the solver does so: a live limiter is not differentiable) at the ramp's CFL; from it on
    Newton's (at first order all of them), at a CFL growing as the residual falls (switched
    evolution relaxation, Mulder & van Leer: the ramp's CFL where Newton took over times the
    residual's fall since, capped at NEWTON_CFL_LIMIT; at first order from the second iteration). Without the freezing (freeze_orders
    None) a second-order run with newton_krylov is the sweeps' throughout.

    Parameters
    ----------
    solver : EulerSolver
        The flow, iterated in place from its present state (its limiter frozen as above).
    iterations : int
        The most iterations.
    cfl : CflRamp
        The pseudo-time CFL by iteration (any callable of the iteration, from 0, to a CFL).
    orders : float, optional
        The fall of the density residual, in orders of magnitude (Convergence.drop), that counts
        as converged; checked from the seventh iteration on.
    floor : float, optional
        A density residual below which the run counts as converged at once (round-off).
    progress : callable, optional
        Called after each iteration as progress(iteration, residual, cfl) with the residual before
        it and the CFL it used.
    freeze_orders : float or None, optional
        The fall in orders at which the limiter is frozen; None never freezes it (the stall
        check included).
    explicit : bool, optional
        Forward-Euler steps (EulerSolver.explicit_step) instead of implicit iterations, for
        comparison; stable up to CFL 1 at first order, so the ramp should stay there.
    stall_iterations : int or None, optional
        Iterations without a 10% fall below the lowest residual after which the limiter is frozen;
        None: never.

    Returns
    -------
    Convergence
        The residual history, why the run stopped and when and why the limiter was frozen; the
        solver holds the state reached (on a non-physical update, the state before it).

    Raises
    ------
    CfdError
        If cfd_core fails in an iteration (its message).
    """
    history = Convergence()
    frozen = False
    lowest, lowest_at = math.inf, 5
    newton = solver.config.inner_solver == "newton_krylov" and not explicit
    newton_cfl = None  # (CFL, residual) where Newton took over
    for k in range(iterations):
        stalled = stall_iterations is not None and k - lowest_at >= stall_iterations
        if freeze_orders is not None and not frozen and k > 5 and (history.drop >= freeze_orders or stalled):
            solver.freeze_limiter(True)
            frozen = True
            history.frozen_at, history.frozen_by = k, "orders" if history.drop >= freeze_orders else "stall"
        step_cfl = cfl(k)
        if newton and (frozen or solver.config.order == 1) and history.residuals:
            # Newton-Krylov from the freezing on, its CFL by switched evolution relaxation (Mulder &
            # van Leer 1985): growing as the residual falls, towards Newton's method
            newton_cfl = newton_cfl or (step_cfl, history.residuals[-1])
            step_cfl = min(NEWTON_CFL_LIMIT, newton_cfl[0] * max(1.0, newton_cfl[1] / history.residuals[-1]))
        residual, status, bad = (solver.explicit_step if explicit else solver.iterate)(step_cfl)
        history.residuals.append(residual)
        if k >= 5 and residual < 0.9 * lowest:
            lowest, lowest_at = residual, k
        if progress is not None:
            progress(k, residual, step_cfl)
        if status:
            history.stopped, history.bad_node = f"{failed_update(bad)} in iteration {k}", bad
            return history
        if not np.isfinite(residual):
            history.stopped = f"non-finite residual in iteration {k}"
            return history
        if residual < floor or (k > 5 and history.drop >= orders):
            history.stopped = "converged"
            return history
    history.stopped = "iteration limit"
    return history
