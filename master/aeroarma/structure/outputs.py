"""The physical outputs of aeroelastic.fmu: a case's [outputs] section (named points of the structure
and the quantities wanted there), checked against the structure, and the matrix Y that gives them
from the generalized coordinates, y = Y q, from the mode shapes.

Each point is a table ``[outputs.<name>]`` with ``x``, ``y`` [m] (the structural model's axes: x aft,
y spanwise, z up; for the typical section x from mid-chord and y = 0) and ``quantities``:

- ``deflection`` [m]: the displacement along z (up) of the structure's mid-surface at the point;
- ``twist`` [rad]: its rotation about the spanwise axis y, positive nose up (for a wing, minus the
  chordwise slope of the deflection; for the section, the pitch, plus the flap's rotation aft of
  its hinge).

The FMU variable of a quantity at a point is ``<name>.<quantity>`` (tip_leading_edge.deflection).
Without an [outputs] section a structural model may name its own points (`default_outputs`); a
model that cannot say whether a point lies on it (`output_point_error`) takes no [outputs].
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..errors import CaseError
from ..schema import REQUIRED, Number, each, one_of, validate_section

__all__ = ["QUANTITIES", "OutputPoint", "validate_outputs", "check_output_points", "case_outputs", "output_matrix"]

# quantity -> (SI unit, description)
QUANTITIES = {
    "deflection": ("m", "vertical deflection (along z, up) at the point"),
    "twist": ("rad", "twist (rotation about the spanwise axis y, positive nose up) at the point"),
}
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")  # an identifier: the first part of a structured FMI name
LARGEST_COORDINATE = 1e6  # m: a point beyond is a typo


def _coordinate(x):
    ok = math.isfinite(x) and abs(x) <= LARGEST_COORDINATE
    return ok, f"must be a finite position in metres, |x| <= {LARGEST_COORDINATE:g}"


def _distinct_quantities(values):
    ok, why = each(one_of(*QUANTITIES))(values)
    if ok and len(set(values)) != len(values):
        return False, "must not repeat a quantity"
    return ok, why


POINT_KEYS = {
    "x": (Number, REQUIRED, _coordinate),
    "y": (Number, 0.0, _coordinate),
    "quantities": (list, list(QUANTITIES), _distinct_quantities),
}


@dataclass(frozen=True)
class OutputPoint:
    """A named point of the structure and the quantities wanted there.

    Parameters
    ----------
    name : str
        The point's name, an identifier: the first part of its FMU variables' names.
    x : float
        Chordwise position [m] in the structural model's axes (x aft; for the typical section from
        mid-chord).
    y : float
        Spanwise position [m] (0 for the typical section).
    quantities : tuple of str
        The quantities wanted there, keys of QUANTITIES ("deflection", "twist").
    """

    name: str
    x: float
    y: float
    quantities: tuple[str, ...]

    def variables(self) -> list[str]:
        """The FMU variables of this point: <name>.<quantity>."""
        return [f"{self.name}.{quantity}" for quantity in self.quantities]


def validate_outputs(raw, source: str) -> tuple[OutputPoint, ...] | None:
    """A case's [outputs] section checked for its form (the points' place is `check_output_points`'s).

    Parameters
    ----------
    raw : dict or None
        The parsed section (point name -> table of x, y, quantities), or None.
    source : str
        The case file, for the messages.

    Returns
    -------
    tuple of OutputPoint or None
        The points in the section's order, or None if the case has no [outputs].

    Raises
    ------
    CaseError
        Naming the file, the point's table, the key and the value.
    """
    if raw is None:
        return None
    if not isinstance(raw, dict):
        raise CaseError(f"{source}: outputs must be an [outputs] table")
    points = []
    for name, table in raw.items():
        if not NAME.match(name) or len(name) > 40:
            raise CaseError(f"{source}: [outputs] point name {name!r} must be an identifier of up to 40 characters "
                            "(a letter or '_', then letters, digits, '_'): it names the FMU's variables")
        if not isinstance(table, dict):
            raise CaseError(f"{source}: [outputs] {name} = {table!r} must be a table [outputs.{name}] with x, y and "
                            "quantities")
        section = f"outputs.{name}"
        values = validate_section(section, POINT_KEYS, table, source)
        points.append(OutputPoint(name, values["x"], values["y"], tuple(values["quantities"])))
    return tuple(points)


def check_output_points(sections: dict, source: str, kind) -> None:
    """Every point of [outputs] lies on the structure, as its structural model says.

    Parameters
    ----------
    sections : dict
        The validated sections (their "outputs" from `validate_outputs`).
    source : str
        The case file, for the messages.
    kind : structure.base.StructuralModelKind
        The structural model's registry entry (its `output_point_error`).

    Raises
    ------
    CaseError
        Naming the file, the point's table and its coordinates, and why it is off the structure; or
        if the case has output points and the model has no `output_point_error`.
    """
    points = sections.get("outputs")
    if not points:
        return
    where = getattr(kind, "output_point_error", None)
    if where is None:
        raise CaseError(f"{source}: [outputs]: [structure] model = {kind.name!r} cannot place output points")
    for point in points:
        why = where(sections, point.x, point.y)
        if why:
            raise CaseError(f"{source}: [outputs.{point.name}] x = {point.x:g}, y = {point.y:g} m is off the "
                            f"structure: {why}")


def case_outputs(sections: dict, kind) -> tuple[OutputPoint, ...]:
    """The case's output points, or its structural model's default ones (none if it has none).

    Parameters
    ----------
    sections : dict
        The validated sections.
    kind : structure.base.StructuralModelKind
        The structural model's registry entry (its optional `default_outputs`).

    Returns
    -------
    tuple of OutputPoint
    """
    if sections.get("outputs") is not None:
        return sections["outputs"]
    default = getattr(kind, "default_outputs", None)
    return tuple(default(sections)) if default is not None else ()


def output_matrix(structure, points) -> tuple[list[str], np.ndarray, dict[str, str], dict[str, str]]:
    """The physical outputs y = Y q of a built structure at the points.

    Parameters
    ----------
    structure : structure.base.ModalStructure
        The built structure (its coordinates and surface_modes).
    points : iterable of OutputPoint
        The output points.

    Returns
    -------
    names : list of str
        The FMU variables, <point>.<quantity>, in order.
    Y : ndarray, shape (len(names), N)
        Deflection [m] and twist [rad] per unit of each coordinate, from the mode shapes at the
        point (phi_z and the rotation about y, the x component of the normal change of an upward
        normal).
    si_units, descriptions : dict
        Variable name -> SI unit, and -> text.
    """
    points = list(points)
    n = len(structure.coordinates)
    if not points:
        return [], np.zeros((0, n)), {}, {}
    xyz = np.array([[p.x, p.y, 0.0] for p in points])
    phi, dnormal = structure.surface_modes(xyz, np.tile([0.0, 0.0, 1.0], (len(points), 1)))
    names, rows, si_units, text = [], [], {}, {}
    for i, point in enumerate(points):
        for quantity in point.quantities:
            name = f"{point.name}.{quantity}"
            names.append(name)
            rows.append(phi[i, :, 2] if quantity == "deflection" else dnormal[i, :, 0])
            si_units[name] = QUANTITIES[quantity][0]
            text[name] = f"{QUANTITIES[quantity][1]} {point.name} (x = {point.x:g} m, y = {point.y:g} m)"
    return names, np.array(rows), si_units, text
