"""piston.fmu: first-order piston theory on the structure's wetted surface (fmus/piston), and where
that surface is for each structure.

Cheap, linear, and exact by construction against its closed form on the same surface (`exact_aero`):
the reference aerodynamics of the tests and quick looks, and the comparison every run computes.

The structural protocol is aero-neutral (a structure supplies its geometry and `surface_modes`);
piston theory's side of it is here:

- `piston_surface(structure, case)`: the wetted-surface quadrature piston.fmu takes (area, normal,
  phi, dnormal per point). Registered per structure type for the built-in models (the typical
  section's Gauss points split at its hinge, a plate wing's planform panels, a NASTRAN deck's CAERO1
  boxes); any other structure gets one from its geometry: a `RigidSection` without a flap a
  2-point Gauss quadrature of ``[aerodynamics] panels`` equal panels over its chord (x from
  mid-chord, z up, both faces), a `WingSurface` with a planform the panels of
  `geometry.planform.surface_points` (``[aerodynamics] chordwise_panels`` x ``spanwise_panels``),
  their modes from `surface_modes`.
- `exact_aero(structure, mach, speed_of_sound)`: the closed-form piston theory fa = rho (E q + D
  qdot) as (E, D), or None where a structure type has none registered (then TM through the case's
  unit is the run's reference).

A new structure type may register either with ``piston_surface.register(Type)`` or
``exact_aero.register(Type)`` (functools.singledispatch).
"""

from __future__ import annotations

from functools import singledispatch
from pathlib import Path

import numpy as np

from ..errors import CaseError
from ..fmi.build import FmuSpec, build_fmu, coordinate_labels
from ..geometry.airfoils import airfoil_thickness
from ..geometry.bodies import RigidSection, WingSurface
from ..geometry.planform import surface_points
from ..structure.nastran.model import NastranStructure
from ..structure.plate_wing.model import WingModes
from ..structure.section_model import SectionStructure
from ..structure.transfer import SurfaceModes
from ..structure.typical_section import piston_matrices as section_piston_matrices
from .base import AeroUnit, register_aero_unit

__all__ = ["piston_fmu", "piston_surface", "exact_aero", "piston_matrices", "PISTON"]


@singledispatch
def piston_surface(structure, case) -> dict[str, np.ndarray]:
    """The wetted-surface quadrature of piston.fmu for a built structure.

    Parameters
    ----------
    structure : ModalStructure
        The built structure (its `geometry` and `surface_modes`, or a registered type's own data).
    case : Case
        Its case (the [aerodynamics] panels).

    Returns
    -------
    dict of str to numpy.ndarray
        ``area`` (P,), ``normal`` (P, 3) out of the body, ``phi`` and ``dnormal`` (P, N, 3).

    Raises
    ------
    CaseError
        If the structure's geometry has no piston surface (a flapped rigid section, a wing surface
        without a planform) and its type registers none.
    """
    return _surface_of(structure.geometry, structure, case["aerodynamics"])


@singledispatch
def _surface_of(body, structure, aerodynamics: dict) -> dict[str, np.ndarray]:
    raise CaseError(f"no piston-theory surface for a structure of geometry {body!r}: register one with "
                    "aero.piston.piston_surface.register")


@_surface_of.register
def _(body: RigidSection, structure, aerodynamics: dict) -> dict[str, np.ndarray]:
    """2-point Gauss on equal panels over the chord, both faces (x from mid-chord, z up)."""
    if body.flapped:
        raise CaseError("no piston-theory surface for a flapped rigid section of a structure type that registers "
                        "none (the panels must be split at its hinge)")
    edges = np.linspace(-0.5 * body.chord, 0.5 * body.chord, aerodynamics["panels"] + 1)
    centres, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
    x = (centres[:, None] + half[:, None] * (np.array([-1.0, 1.0]) / np.sqrt(3.0))[None, :]).ravel()
    points = np.c_[np.r_[x, x], np.zeros(2 * len(x)), np.zeros(2 * len(x))]
    normal = np.zeros((2 * len(x), 3))
    normal[:len(x), 2], normal[len(x):, 2] = 1.0, -1.0
    phi, dnormal = structure.surface_modes(points, normal)
    return dict(area=np.r_[np.repeat(half, 2), np.repeat(half, 2)], normal=normal, phi=phi, dnormal=dnormal)


@_surface_of.register
def _(body: WingSurface, structure, aerodynamics: dict) -> dict[str, np.ndarray]:
    """The planform's panels of both faces (geometry.planform.surface_points)."""
    if body.planform is None:
        raise CaseError(f"no piston-theory surface for {body.what} structure without a planform: register one with "
                        "aero.piston.piston_surface.register")
    surface = surface_points(body.planform, airfoil_thickness(body.airfoil), aerodynamics["chordwise_panels"],
                             aerodynamics["spanwise_panels"])
    phi, dnormal = structure.surface_modes(surface["points"], surface["normal"])
    return dict(area=surface["area"], normal=surface["normal"], phi=phi, dnormal=dnormal)


@piston_surface.register
def _(structure: SectionStructure, case) -> dict[str, np.ndarray]:
    """The typical section's quadrature, its panels split at the flap's hinge (TypicalSection.surface_points)."""
    return structure.section.surface_points(case["aerodynamics"]["panels"], structure.hinge)


def _of_surface_modes(surface: SurfaceModes) -> dict[str, np.ndarray]:
    return dict(area=surface.area, normal=surface.normal, phi=surface.phi, dnormal=surface.dnormal)


@piston_surface.register
def _(structure: WingModes, case) -> dict[str, np.ndarray]:
    """The plate wing's modes on its planform's panels, carried there at step 0."""
    return _of_surface_modes(structure.surface)


@piston_surface.register
def _(structure: NastranStructure, case) -> dict[str, np.ndarray]:
    """The NASTRAN modes on the deck's CAERO1 boxes, carried there at step 0."""
    return _of_surface_modes(structure.surface)


def piston_matrices(surface: SurfaceModes, mach: float, speed_of_sound: float,
                    flow=(1.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """First-order piston theory on surface points, fa = rho (E q + D qdot), as piston.fmu computes it.

    Parameters
    ----------
    surface : SurfaceModes
        Points with their area, normal, phi and dnormal per mode.
    mach, speed_of_sound : float
        The free stream's Mach number and speed of sound [m/s].
    flow : sequence of float, optional
        The free stream's direction.

    Returns
    -------
    E, D : numpy.ndarray
        (N, N) each.
    """
    normal_shape = np.einsum("pc,pkc->pk", surface.normal, surface.phi)
    turn = np.einsum("c,pkc->pk", np.asarray(flow, float), surface.dnormal)
    S = normal_shape.T @ (surface.area[:, None] * turn)
    W = normal_shape.T @ (surface.area[:, None] * normal_shape)
    return speed_of_sound * mach * speed_of_sound * S, -speed_of_sound * W


@singledispatch
def exact_aero(structure, mach: float, speed_of_sound: float) -> tuple[np.ndarray, np.ndarray] | None:
    """Closed-form first-order piston theory of a built structure, fa = rho (E q + D qdot).

    Parameters
    ----------
    structure : ModalStructure
        The built structure.
    mach, speed_of_sound : float
        The free stream's Mach number and speed of sound [m/s].

    Returns
    -------
    (E, D) or None
        None for a structure type that registers no closed form.
    """
    return None


@exact_aero.register
def _(structure: SectionStructure, mach: float, speed_of_sound: float):
    # closed-form chord integrals, independent of the surface quadrature of piston.fmu
    return section_piston_matrices(structure.section, mach, speed_of_sound, structure.hinge)


@exact_aero.register(WingModes)
@exact_aero.register(NastranStructure)
def _(structure, mach: float, speed_of_sound: float):
    """Piston theory on the surface points of step 0 in closed form (the reference of piston.fmu)."""
    return piston_matrices(structure.surface, mach, speed_of_sound)


def piston_fmu(surface: dict, n: int, mach: float, speed_of_sound: float, rho: float, dt: float,
               coordinates, out_dir: Path, model_name: str) -> Path:
    """piston.fmu for a wetted surface (docs/design.md's normal velocity) at a free stream, in out_dir.

    The free stream is along +x.

    Parameters
    ----------
    surface : dict of str to ndarray
        The wetted-surface quadrature (`piston_surface`): ``area`` (P,) [m^2], ``normal`` (P, 3)
        out of the body, ``phi`` and ``dnormal`` (P, N, 3).
    n : int
        N, the number of generalized coordinates.
    mach : float
        The free-stream Mach number (the unit declares Mach >= 1).
    speed_of_sound : float
        The free stream's speed of sound a_inf [m/s].
    rho : float
        The free-stream density [kg/m^3] (the start value of the FMU's tunable rho).
    dt : float
        The FMU's step size [s].
    coordinates : sequence of tuple
        Per coordinate: (label, q unit, qdot unit, force unit, description).
    out_dir : Path
        The folder of the .fmu (created if missing).
    model_name : str
        The case's name, in the FMU's model name.

    Returns
    -------
    Path
        The written piston.fmu.
    """
    si_units, text = coordinate_labels(coordinates, ("q", "qdot", "fa"))
    si_units.update(rho="kg/m3", a_inf="m/s", mach="1")
    text.update(rho="free-stream density", mach="free-stream Mach number", a_inf="free-stream speed of sound")
    records = dict(N=n, points=len(surface["area"]), area=surface["area"], normal=surface["normal"],
                   phi=surface["phi"], dnormal=surface["dnormal"], flow_direction=[1.0, 0.0, 0.0], mach=mach,
                   a_inf=speed_of_sound, rho=rho)
    spec = FmuSpec("piston", records, dt, f"{model_name} piston theory",
                   "First-order piston theory on the wetted surface", si_units, text)
    return build_fmu(spec, out_dir)


def case_piston_fmu(model, out_dir: Path) -> Path:
    """piston.fmu of a case's model, at its training density, in out_dir/fmus."""
    flow = model.case["flow"]
    return piston_fmu(piston_surface(model.structure, model.case), model.n, flow["mach"], flow["speed_of_sound"],
                      flow["training_density"], model.dt, model.coordinates, Path(out_dir) / "fmus", model.case.name)


def check_case(sections: dict, source: str, structure_kind) -> None:
    """Piston theory is a supersonic theory: the pressure follows the local normal velocity only
    where disturbances cannot travel upstream, M > 1 (piston.fmu declares Mach >= 1 and refuses
    less). Every Mach number of the case is checked, those of a [boundary] too."""
    machs = [("[flow] mach", sections["flow"]["mach"])]
    if sections.get("boundary") is not None:
        machs += [("[boundary] mach", m) for m in sections["boundary"]["mach"]]
    for key, mach in machs:
        if not mach > 1.0:
            raise CaseError(f"{source}: {key} = {mach:g} with [aerodynamics] unit = \"piston\": piston theory needs a "
                            "supersonic flow, M > 1 (about 1.2 or more to be accurate); below, use unit = \"cfd\"")


PISTON = register_aero_unit(AeroUnit("piston", case_piston_fmu, check=check_case, closed_form=True,
                                     description="first-order piston theory on the wetted surface"))
