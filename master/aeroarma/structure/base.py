"""The structural-model seam: what every structural model gives the procedure, and the registry.

A structural model has two faces:

- a `StructuralModelKind`, registered by name (the case's ``[structure] model``): the case sections
  it owns and checks, and how many generalized coordinates a case of it has, known before anything
  is computed;
- the `ModalStructure` it builds from a validated case (step 0): the modal matrices M, C, K, the
  coordinates' names and units, its geometry (geometry.bodies: what the aerodynamic side meshes and
  checks a mesh against), the mode shapes at any surface points (from which the aerodynamic side
  builds a CFD wall, aero.cfd_wall, and piston theory its wetted surface, aero.piston).

Both faces are aero-neutral: what a CFD mesh must be and how its wall moves is decided on the
aerodynamic side from the geometry and the surface modes. Adding a model is a module (or a
subpackage) that defines both, calls `register_structural_model`, and is imported by
structure/builtin.py (docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Protocol, runtime_checkable

import numpy as np

from ..fmi.build import modal_coordinates  # noqa: F401  (here too: the labels of a modal structure)
from ..registry import Registry

__all__ = ["StructuralModelKind", "ModalStructure", "ModesGrid", "ModesOutput", "MODELS", "register_structural_model", "unregister_structural_model",
           "structural_model",
           "structural_models", "modal_coordinates"]


@runtime_checkable
class ModalStructure(Protocol):
    """A built structure: M q'' + C q' + K q = f over its generalized coordinates."""

    coordinates: tuple  # per coordinate: (label, q unit, qdot unit, force unit, description)
    geometry: Any       # what it is to the aerodynamic side (geometry.bodies.RigidSection, WingSurface)
    # optional: total_mass [kg] (per unit span for a section), where the model knows it; a flutter
    # boundary matches the test's mass ratio with it (boundary.procedure.search_density)

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Generalized mass, damping and stiffness M, C, K (N x N)."""

    def surface_modes(self, points: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Displacement phi and normal change dnormal of every coordinate at surface points.

        Parameters
        ----------
        points : ndarray, shape (P, 3)
            Points on the structure's surface [m], x aft, y spanwise, z up.
        normals : ndarray, shape (P, 3)
            Their unit normals, out of the body (into the fluid).

        Returns
        -------
        phi : ndarray, shape (P, N, 3)
            The displacement of each point per unit of each coordinate [m per coordinate unit].
        dnormal : ndarray, shape (P, N, 3)
            The change of each unit normal per unit of each coordinate [1 per coordinate unit].
        """



@dataclass(frozen=True)
class ModesGrid:
    """A model's modes as `aeroarma modes` plots them.

    Parameters
    ----------
    xy : ndarray
        Points of the planform, (points, 2 or more): x, y first.
    w : ndarray
        The deflection at them, (points, modes).
    numbers, frequencies_hz : ndarray
        Each mode's number and frequency.
    selection : ndarray
        The 0-based indices of the kept modes.
    ylabel : str
        The y axis's label.
    continuous : bool
        Drawn as a field over the points (a mesh's nodes), or point by point (a model's grids).
    """

    xy: np.ndarray
    w: np.ndarray
    numbers: np.ndarray       # each mode's number
    frequencies_hz: np.ndarray
    selection: np.ndarray     # 0-based indices of the kept modes
    ylabel: str
    continuous: bool

    def __repr__(self) -> str:
        return f"ModesGrid({len(self.xy)} points, {self.w.shape[1]} modes, kept {self.selection.tolist()})"


@dataclass(frozen=True)
class ModesOutput:
    """What `aeroarma modes` writes of a model's modes (a registry entry's `modes_output`).

    Parameters
    ----------
    report : callable
        (structure) -> modes.json's content.
    write_files : callable
        (structure, folder) -> None, its data files (modes.vtu, surface_modes.vtu).
    grid : callable
        (structure) -> the ModesGrid that modes.png plots.
    """

    report: Callable[[Any], dict]
    write_files: Callable[[Any, Path], None]
    grid: Callable[[Any], ModesGrid]


class StructuralModelKind(Protocol):
    """A registered structural model: its case sections, checks and builder."""

    name: str
    sections: tuple[str, ...]  # the case sections it owns (validated by `validate_sections`)

    def validate_sections(self, raw: dict, source: str) -> dict[str, dict[str, Any]]:
        """Its sections of a parsed case, checked and with defaults filled in.

        Parameters
        ----------
        raw : dict
            The parsed case (section name -> table).
        source : str
            The case file, for the messages.

        Returns
        -------
        dict
            Section name -> its validated keys, one entry per section of `sections`.

        Raises
        ------
        CaseError
            If a key is missing, unknown or out of range.
        """

    def coordinate_count(self, sections: dict) -> int:
        """N: the generalized coordinates of the case's FMUs (commanded ones, a flap, included).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        int
        """

    def commanded_count(self, sections: dict) -> int:
        """How many of the N coordinates are commanded (move by an actuator, take no force).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        int
        """

    def check(self, sections: dict, source: str) -> None:
        """Checks across its sections (list sizes, selections, positions).

        Parameters
        ----------
        sections : dict
            The case's validated sections.
        source : str
            The case file, for the messages.

        Raises
        ------
        CaseError
            If the sections do not fit together.
        """

    def natural_frequencies_hz(self, sections: dict) -> np.ndarray | None:
        """The structure's natural frequencies if known before any computation.

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        ndarray or None
            The natural frequencies [Hz], or None if they are not known before the model is built.
        """

    def geometry(self, sections: dict):
        """What the structure is to the aerodynamic side, before it is built (geometry.bodies).

        A CFD [geometry] is checked against it (aero.cfd_wall.check_cfd_geometry).

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        geometry.bodies.RigidSection or geometry.bodies.WingSurface
        """

    def build(self, case) -> ModalStructure:
        """Step 0: the modal structure of a validated case.

        Parameters
        ----------
        case : case.Case
            The validated case.

        Returns
        -------
        ModalStructure
        """

    # Optional: what `aeroarma modes` writes of its modes (a model without it has none to report)
    modes_output: ModesOutput
    # Optional: whether its cases may have a trailing-edge [flap] (and [actuator], [control]:
    # ase/schema.py registers them for a model that takes a flap)
    takes_flap: bool

    # Optional, for the physical outputs of aeroelastic.fmu (structure/outputs.py): a model without
    # them has none by default and refuses an [outputs] section.
    def default_outputs(self, sections: dict) -> tuple:
        """The output points of a case without [outputs].

        Parameters
        ----------
        sections : dict
            The case's validated sections.

        Returns
        -------
        tuple of outputs.OutputPoint
        """

    def output_point_error(self, sections: dict, x: float, y: float) -> str | None:
        """Why the point (x, y) is not on the structure, or None if it is.

        Parameters
        ----------
        sections : dict
            The case's validated sections.
        x : float
            Chordwise position of the point [m], in the model's axes (x aft).
        y : float
            Spanwise position of the point [m].

        Returns
        -------
        str or None
        """


MODELS: Registry[StructuralModelKind] = Registry("structural model", "[structure] model",
                                                 "aeroarma.structure.builtin")
register_structural_model = MODELS.register
unregister_structural_model = MODELS.unregister
structural_models = MODELS.all
structural_model = MODELS.get
