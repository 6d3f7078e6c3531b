"""The airfoil a case names (its ``airfoil`` key): a formula's name ("NACA 0012") or a coordinate
file ("file:PATH"), as a thickness function or a read section, and its check."""

from __future__ import annotations

from pathlib import Path

from ..errors import CaseError
from .coordinate_files import FILE_PREFIX, is_section_file, read_section, resolved, section_file_path
from .thickness import formula_thickness

__all__ = ["airfoil_thickness", "airfoil_section", "check_airfoil"]


def airfoil_thickness(name: str):
    """The thickness function (x/c -> t/c) of an airfoil named like "NACA 0012" or "NACA 65A004", or
    of a coordinate file "file:PATH" (an absolute PATH: the case check resolves it).

    Parameters
    ----------
    name : str
        The airfoil value.
    """
    if is_section_file(name):
        return read_section(section_file_path(name, None)).thickness
    return formula_thickness(name)


def airfoil_section(airfoil: str, folder: Path | str | None = None):
    """The section an airfoil value names: a Section read from "file:PATH" (relative to `folder`,
    the case's), else the thickness function of a formula ("NACA 0012", "NACA 65A004").

    Parameters
    ----------
    airfoil : str
        The airfoil value.
    folder : Path or str, optional
        The case's folder, against which a relative PATH is read.
    """
    if is_section_file(airfoil):
        return read_section(section_file_path(airfoil, folder))
    return formula_thickness(airfoil)


def check_airfoil(geometry: dict, source: str) -> None:
    """The [geometry] airfoil is a known formula or a readable coordinate file; a file's path is
    resolved against the case's folder in place (as the NASTRAN files are), so that a mesh is built
    from it wherever the run starts.

    Parameters
    ----------
    geometry : dict
        The [geometry] section (its airfoil resolved in place).
    source : str
        The case file.

    Raises
    ------
    CaseError
        Naming the case file, the key and value, and for a coordinate file its line and value.
    """
    value = geometry["airfoil"]
    try:
        airfoil_section(value, Path(source).parent)
    except ValueError as error:  # a CaseError too
        other = "" if is_section_file(value) else f', or a coordinate file "{FILE_PREFIX}PATH"'
        raise CaseError(f"{source}: [geometry] airfoil = {value!r}: {error}{other}") from None
    geometry["airfoil"] = resolved(value, source)
