"""The case sections of the Euler solver: the mesh ([geometry]), the numerics and the steady
iterations, shared by steady cases (cfd.steady) and by flutter cases through cfd.fmu (aero.cfd)."""

from __future__ import annotations

from ..enums import FLOW_MODELS, FLUXES, GRADIENTS, INNER_SOLVERS, LIMITERS, PRECONDITIONERS, TURBULENCE_MODELS
from ..errors import CaseError
from ..geometry.kinds import known_geometry_kind
from ..schema import REQUIRED, Key, Number, in_range, non_negative, one_of, positive, positive_int

__all__ = ["CFD_GEOMETRY", "CFD_NUMERICS", "CFD_ITERATIONS", "CFD_VISCOUS_FLOW", "check_viscous_flow"]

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
    # airfoil: wall layers for a viscous flow (0: none), their growth and total thickness [chords]
    "layer_spacing": (Number, 0.0, non_negative),
    "layer_ratio": (Number, 1.15, lambda x: (1.0 < x <= 2.0, "must be in (1, 2]")),
    "layer_thickness": (Number, 0.05, positive),
    # airfoil: "unstructured" (gmsh's triangles, with layer_ above) or "c_grid" (cfd.c_grid: a
    # structured C-grid with the wake cut; surface_points, wall_spacing, farfield_chords)
    "grid": (str, "unstructured", one_of("unstructured", "c_grid")),
    "wake_nodes": (int, 81, lambda x: (x >= 3, "must be >= 3")),  # c_grid: along the cut, TE included
    # c_grid: its own cells or each cut in two (cfd.c_grid: why quadrilaterals)
    "cells": (str, "quadrilaterals", one_of("quadrilaterals", "triangles")),
    # flat_plate: TMR's domain (cfd.flat_plate), the plate's length, the nodes and first spacings
    "plate_length": (Number, 2.0, positive),
    "plate_nodes": (int, 97, lambda x: (x >= 3, "must be >= 3")),
    "upstream_nodes": (int, 25, lambda x: (x >= 3, "must be >= 3")),
    "normal_nodes": (int, 81, lambda x: (x >= 3, "must be >= 3")),  # and c_grid's: wall (or cut) to far field
    "wall_spacing": (Number, 5e-6, positive),   # the first interval off the wall
    "edge_spacing": (Number, 1e-4, positive),   # the first interval either side of the leading edge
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
    "limiter": (str, "venkatakrishnan", one_of(*LIMITERS)),  # "none" or "venkatakrishnan_wang" for viscous flow (decisions.md)
    "limiter_range_k": (Number, 0.05, positive),  # venkatakrishnan_wang: epsilon / the variable's range
}
CFD_ITERATIONS: dict[str, Key] = {
    "max_iterations": (int, 2000, positive_int),
    "orders": (Number, 8.0, positive),
    "cfl_start": (Number, 2.0, positive),
    "cfl_end": (Number, 100.0, positive),
    "cfl_growth": (Number, 1.1, lambda x: (x >= 1.0, "must be >= 1")),
    "freeze_limiter_orders": (Number, 3.0, non_negative),  # 0: never frozen
}

# [flow]'s viscous keys (a steady case's): the model and the free stream's Reynolds number (per mesh
# length, on U_inf), static temperature and the gas's Prandtl numbers (cfd_core's Config)
CFD_VISCOUS_FLOW: dict[str, Key] = {
    "model": (str, "euler", one_of(*FLOW_MODELS)),
    "turbulence": (str, "sa", one_of(*TURBULENCE_MODELS)),
    "reynolds": (Number, 0.0, non_negative),      # per mesh length; > 0 for a viscous model
    "temperature": (Number, 288.15, positive),    # [K]
    "prandtl": (Number, 0.72, positive),
    "turbulent_prandtl": (Number, 0.9, positive),
    "nu_tilde_ratio": (Number, 3.0, positive),    # the free stream's nu tilde / nu (TMR: 3)
}


def check_viscous_flow(flow: dict, source: str) -> None:
    """A viscous model's [flow] needs its Reynolds number.

    Parameters
    ----------
    flow : dict
        The validated [flow].
    source : str
        The case file.

    Raises
    ------
    CaseError
        For a viscous model with reynolds = 0 (not given).
    """
    if flow["model"] != "euler" and not flow["reynolds"] > 0:
        raise CaseError(f"{source}: [flow] model = {flow['model']!r} needs reynolds > 0 (the free stream's "
                        f"Reynolds number per mesh length), got {flow['reynolds']}")
