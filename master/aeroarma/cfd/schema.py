"""The case sections of the Euler solver: the mesh ([geometry]), the numerics and the steady
iterations, shared by steady cases (cfd.steady) and by flutter cases through cfd.fmu (aero.cfd)."""

from __future__ import annotations

from ..enums import FLUXES, GRADIENTS, INNER_SOLVERS, PRECONDITIONERS
from ..geometry.kinds import known_geometry_kind
from ..schema import REQUIRED, Key, Number, in_range, non_negative, one_of, positive, positive_int

__all__ = ["CFD_GEOMETRY", "CFD_NUMERICS", "CFD_ITERATIONS"]

# The CFD sections, shared by steady cases (aeroarma steady) and by flutter cases whose aerodynamic
# unit is cfd.fmu.
CFD_GEOMETRY: dict[str, Key] = {
    "kind": (str, REQUIRED, known_geometry_kind),   # a registered kind (geometry.kinds)
    "airfoil": (str, "NACA 0012", None),              # airfoil, half_wing: the section
    "root_chord": (Number, 1.0, positive),            # half_wing [m]
    "tip_chord": (Number, 1.0, positive),
    "semispan": (Number, 1.0, positive),
    "quarter_chord_sweep_deg": (Number, 0.0, in_range(-80.0, 80.0)),
    "thickness": (Number, 0.05, in_range(0.001, 0.3)),  # biconvex: thickness / chord
    "wedge_angle_deg": (Number, 10.0, in_range(0.5, 30.0)),
    "surface_points": (int, 161, lambda x: (x >= 11, "must be >= 11")),
    "wall_size": (Number, 0.01, positive),             # chords
    "leading_edge_size": (Number, 0.0025, positive),
    "trailing_edge_size": (Number, 0.0025, positive),
    "farfield_chords": (Number, 25.0, lambda x: (x >= 1.5, "must be >= 1.5 chords")),  # half_wing: box margin
    "farfield_size": (Number, 2.0, positive),
    "growth": (Number, 1.12, lambda x: (1.0 < x <= 2.0, "must be in (1, 2]")),
}
CFD_NUMERICS: dict[str, Key] = {
    "flux": (str, "roe", one_of(*FLUXES)),
    "gradient": (str, "least_squares", one_of(*GRADIENTS)),
    "order": (int, 2, one_of(1, 2)),
    "entropy_fix": (Number, 0.05, in_range(0.0, 0.5)),
    "venkatakrishnan_k": (Number, 20.0, positive),
    "sweeps": (int, 4, in_range(1, 100)),
    "sweep_blocks": (int, 8, in_range(1, 1000000)),
    "inner_solver": (str, "auto", one_of("auto", *INNER_SOLVERS)),  # auto: by the mesh (solver.inner_solver_for)
    "krylov_dimension": (int, 20, in_range(1, 1000)),
    "krylov_forcing": (Number, 0.1, lambda x: (0.0 < x < 1.0, "must be in (0, 1)")),
    "krylov_preconditioner": (str, "upwind", one_of(*PRECONDITIONERS)),
    "krylov_lag": (int, 20, in_range(1, 1000000)),  # physical steps between linearizations of the preconditioner
}
CFD_ITERATIONS: dict[str, Key] = {
    "max_iterations": (int, 2000, positive_int),
    "orders": (Number, 8.0, positive),
    "cfl_start": (Number, 2.0, positive),
    "cfl_end": (Number, 100.0, positive),
    "cfl_growth": (Number, 1.1, lambda x: (x >= 1.0, "must be >= 1")),
    "freeze_limiter_orders": (Number, 3.0, non_negative),  # 0: never frozen
}
