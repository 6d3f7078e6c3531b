"""A registry of named parts (aerodynamic units, structural models), filled by registration."""

from __future__ import annotations

import importlib
from typing import Generic, TypeVar

from .errors import CaseError

__all__ = ["Registry"]

Entry = TypeVar("Entry")


class Registry(Generic[Entry]):
    """Entries by name; the built-in ones are those `builtin` (a module name) registers on import.

    Parameters
    ----------
    what : what an entry is, for messages ("aerodynamic unit").
    key : the case key that names an entry ("[aerodynamics] unit").
    builtin : the module (or modules) whose import registers the built-in entries.
    reserved : names an entry may not take.
    """

    def __init__(self, what: str, key: str, builtin: str | tuple[str, ...], reserved: tuple[str, ...] = ()):
        self.what, self.key, self.builtin, self.reserved = what, key, builtin, reserved
        self._entries: dict[str, Entry] = {}

    def register(self, entry: Entry) -> Entry:
        """Make `entry` available by its name (replacing one of the same name); returns it.

        Parameters
        ----------
        entry : Entry
            The entry; its ``name`` attribute is the name it is found by.

        Returns
        -------
        Entry
            `entry` itself (so that the method may decorate).

        Raises
        ------
        ValueError
            If the entry has no name (not a non-empty string) or a reserved one.
        """
        name = getattr(entry, "name", None)
        if not name or not isinstance(name, str):
            raise ValueError(f"a {self.what} needs a name, got {name!r}")
        if name in self.reserved:
            raise ValueError(f"{name!r} is the name of another unit of a run: choose another")
        self._entries[name] = entry
        return entry

    def unregister(self, name: str) -> None:
        """Remove an entry (a test's, a plugin's that is unloaded); an unknown name is ignored.

        Parameters
        ----------
        name : str
            The entry's name.
        """
        self._entries.pop(name, None)

    def all(self) -> dict[str, Entry]:
        """Every registered entry by name, the built-in ones included."""
        for module in (self.builtin,) if isinstance(self.builtin, str) else self.builtin:
            importlib.import_module(module)
        return dict(self._entries)

    def get(self, name: str, source: str = "") -> Entry:
        """The entry `name`; a CaseError naming the known ones otherwise.

        Parameters
        ----------
        name : str
            The entry's name, as the case file gives it.
        source : str, optional
            The case file, for the message.

        Returns
        -------
        Entry

        Raises
        ------
        CaseError
            If no entry has that name (the built-in ones are imported first).
        """
        entries = self.all()
        if name not in entries:
            raise CaseError(f"{source}: {self.key} = {name!r} must be one of {', '.join(map(repr, entries))}")
        return entries[name]

    def __repr__(self) -> str:
        return f"Registry({self.what}: {', '.join(self._entries) or 'none loaded yet'})"
