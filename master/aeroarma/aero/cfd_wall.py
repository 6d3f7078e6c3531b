"""A structure on a CFD wall: whether a case's [geometry] is a mesh of its structure, and the
structure's coordinates as shapes on the solver's wall.

A structural model supplies its geometry (`StructuralModelKind.geometry(sections)`, and the built
`ModalStructure.geometry`): a `RigidSection` (a typical section: meshed as a section of unit chord,
its wall moving in plunge and pitch) or a `WingSurface` (meshed as a half wing in metres, its modes
at the wall's points from `ModalStructure.surface_modes`). The volume mesh's motion of a moving-mesh
unit would be built here from the same two.
"""

from __future__ import annotations

import math
from functools import singledispatch

import numpy as np

from ..errors import CaseError
from ..geometry.bodies import HalfWing, RigidSection, UnitChordSection, WingSurface
from ..geometry.coordinate_files import is_section_file
from ..geometry.kinds import geometry_kind, geometry_kinds
from ..geometry.thickness import airfoil_code

__all__ = ["check_cfd_geometry", "cfd_wall", "wall_surface"]

# the [geometry] keys of a CFD half wing that must be the structure's planform
PLANFORM_KEYS = ("root_chord", "tip_chord", "semispan", "quarter_chord_sweep_deg")


def _kinds_of(body_type) -> str:
    """The registered [geometry] kinds of a body type, for messages: "'airfoil' or 'biconvex'"."""
    return " or ".join(repr(name) for name, kind in geometry_kinds().items() if kind.body_type is body_type)


def check_cfd_geometry(sections: dict, source: str, structure_kind) -> None:
    """Whether the case's [geometry] is a mesh of the structure's geometry.

    Parameters
    ----------
    sections : dict
        The case's validated sections ([geometry], [aerodynamics], the structure's).
    source : str
        The case file, for messages.
    structure_kind : StructuralModelKind
        The case's structural model, whose `geometry(sections)` the mesh must be of.

    Raises
    ------
    CaseError
        If the mesh is not of the structure's geometry.
    """
    body = structure_kind.geometry(sections)
    kind = geometry_kind(sections["geometry"]["kind"], source)
    _check(body, kind, sections, source)


@singledispatch
def _check(body, kind, sections: dict, source: str) -> None:
    raise CaseError(f"{source}: [structure] model = {sections['structure']['model']!r} has no geometry a CFD mesh "
                    f"can be made of")


@_check.register
def _(body: RigidSection, kind, sections: dict, source: str) -> None:
    """A 2D section of unit chord, without a flap (its hinge needs a split wall)."""
    if body.flapped:
        raise CaseError(f"{source}: [aerodynamics] unit = {sections['aerodynamics']['unit']!r} (a CFD mesh) does "
                        "not model a [flap] yet")
    if kind.body_type is not UnitChordSection:
        raise CaseError(f"{source}: [geometry] kind = {kind.name!r}: a typical section's CFD mesh is "
                        f"{_kinds_of(UnitChordSection)}")


@_check.register
def _(body: WingSurface, kind, sections: dict, source: str) -> None:
    """A half wing in metres; of the structure's own planform and airfoil when it has them."""
    if kind.body_type is not HalfWing:
        raise CaseError(f"{source}: [geometry] kind = {kind.name!r}: {body.what} CFD mesh is {_kinds_of(HalfWing)} "
                        f"(in metres)")
    if body.planform is None:
        return
    geometry, section = sections["geometry"], f"[{body.section}]"
    for key in PLANFORM_KEYS:
        value = getattr(body.planform, key)
        if not math.isclose(geometry[key], value, rel_tol=1e-9, abs_tol=1e-12):
            _differ(source, key, geometry[key], section, value)
    mesh, own = geometry["airfoil"], body.airfoil
    if is_section_file(mesh) or is_section_file(own):  # both resolved: the same file
        same = mesh == own
    else:
        same = airfoil_code(mesh) == airfoil_code(own)
    if not same:
        _differ(source, "airfoil", mesh, section, own)


def _differ(source: str, key: str, value, section: str, own) -> None:
    raise CaseError(f"{source}: [geometry] {key} = {value!r} but {section} {key} = {own!r}: the CFD half wing "
                    f"must be the structure's")


def wall_surface(solver) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A CFD solver's wall entries as surface points.

    Parameters
    ----------
    solver : EulerSolver
        The solver whose boundary entries are taken.

    Returns
    -------
    points, normals, wall : the wall entries' points and unit normals out of the fluid (into the
        body), and the mask of those entries among all boundary entries.
    """
    b, wall = solver.boundary, solver.wall_entries()
    area = np.linalg.norm(b.normal[wall], axis=1)
    return solver.mesh.points[b.node[wall]], b.normal[wall] / area[:, None], wall


def cfd_wall(structure, solver) -> tuple[np.ndarray, np.ndarray, float]:
    """The structure's coordinates as shapes on the solver's boundary entries.

    Parameters
    ----------
    structure : ModalStructure
        The built structure (its `geometry` and `surface_modes`).
    solver : EulerSolver
        The solver of a mesh of the structure's geometry (check_cfd_geometry).

    Returns
    -------
    phi, dnormal, length_scale : phi [m] and dnormal per unit coordinate, (entries, N, dim), zero
        off the wall (a symmetry plane and the far field stay put), and the metres of one mesh length.
    """
    return _wall(structure.geometry, structure, solver)


@singledispatch
def _wall(body, structure, solver):
    raise TypeError(f"no CFD wall for a structure of geometry {body!r}")


@_wall.register
def _(body: RigidSection, structure, solver):
    """Plunge and pitch on the 2D section at chord 1 (x, y as the section's x, z); one mesh length
    is the chord."""
    from ..cfd.unsteady import section_shapes
    phi, dnormal = section_shapes(solver, (body.pitch_axis, 0.0), scale=body.chord)
    return phi, dnormal, body.chord


@_wall.register
def _(body: WingSurface, structure, solver):
    """The modes at the wall's points of a half wing in metres (surface_modes)."""
    points, normals, wall = wall_surface(solver)
    on_phi, on_dnormal = structure.surface_modes(points, normals)
    shape = (len(wall), on_phi.shape[1], 3)
    phi, dnormal = np.zeros(shape), np.zeros(shape)
    phi[wall], dnormal[wall] = on_phi, on_dnormal
    return phi, dnormal, 1.0
