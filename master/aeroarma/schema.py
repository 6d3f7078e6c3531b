"""The schema language of case files: a key is (type, default or REQUIRED, check), a section a dict
of keys; `validate_section` checks one section and fills its defaults.

Every check returns (ok, why); a failed one stops the load with a message naming the file, the
section, the key and the value. The sections themselves are declared where they belong: the
generic ones in case.py, each structural model's and each aerodynamic unit's with it.
"""

from __future__ import annotations

import difflib
import math
from typing import Any, Callable

from .errors import CaseError

__all__ = ["REQUIRED", "Number", "Key", "positive", "non_negative", "positive_int", "non_negative_int",
           "one_of", "each", "increasing", "in_range", "is_number", "finite_number", "positive_at_most", "MAX_INTEGER", "validate_section", "refuse_unknown"]

REQUIRED = object()


def positive(x):
    """Finite and > 0.

    Parameters
    ----------
    x : float
        The value checked.

    Returns
    -------
    tuple of (bool, str)
        Whether `x` passes, and the message if it does not.
    """
    return math.isfinite(x) and x > 0, "must be finite and > 0"


def non_negative(x):
    """Finite and >= 0.

    Parameters
    ----------
    x : float
        The value checked.

    Returns
    -------
    tuple of (bool, str)
        Whether `x` passes, and the message if it does not.
    """
    return math.isfinite(x) and x >= 0, "must be finite and >= 0"


def positive_int(x):
    """An integer > 0 (not a boolean).

    Parameters
    ----------
    x : object
        The value checked.

    Returns
    -------
    tuple of (bool, str)
        Whether `x` passes, and the message if it does not.
    """
    return isinstance(x, int) and not isinstance(x, bool) and x > 0, "must be a positive integer"


def non_negative_int(x):
    """An integer >= 0 (not a boolean).

    Parameters
    ----------
    x : object
        The value checked.

    Returns
    -------
    tuple of (bool, str)
        Whether `x` passes, and the message if it does not.
    """
    return isinstance(x, int) and not isinstance(x, bool) and x >= 0, "must be an integer >= 0"


def one_of(*choices):
    """One of the choices (an enumeration's names)."""
    return lambda x: (x in choices, f"must be one of {', '.join(map(repr, choices))}")


def each(check):
    """A non-empty list whose every element passes `check`.

    Parameters
    ----------
    check : callable
        The element check, returning (ok, why).

    Returns
    -------
    callable
        The list check, returning (ok, why); why names the first failing element.
    """
    def check_all(values):
        if not isinstance(values, list) or not values:
            return False, "must be a non-empty list"
        for v in values:
            ok, why = check(v)
            if not ok:
                return False, f"every element {why} (found {v!r})"
        return True, ""
    return check_all


def increasing(check):
    """A non-empty, strictly increasing list whose every element passes `check`.

    Parameters
    ----------
    check : callable
        The element check, returning (ok, why).

    Returns
    -------
    callable
        The list check, returning (ok, why).
    """
    def check_list(values):
        ok, why = each(check)(values)
        if ok and any(b <= a for a, b in zip(values, values[1:])):
            return False, "must be strictly increasing"
        return ok, why
    return check_list


def is_number(x) -> bool:
    """A real number (int or float), never a boolean (TOML's true is not 1).

    Parameters
    ----------
    x : object
        The value checked.

    Returns
    -------
    bool
    """
    return isinstance(x, Number) and not isinstance(x, bool)


def finite_number(check=None):
    """An element check: a finite number (not a boolean), passing `check` if given.

    A number beyond MAX_INTEGER in magnitude is refused too (it is taken for a typo).

    Parameters
    ----------
    check : callable, optional
        A further check of the number, returning (ok, why); its message comes first, since it says
        what the real limit is.

    Returns
    -------
    callable
        The check, returning (ok, why).
    """
    def check_element(x):
        if not is_number(x):
            return False, "must be a finite number"
        if isinstance(x, int) and abs(x) > MAX_INTEGER:  # before isfinite, which overflows on 10**400
            return False, f"must be at most {MAX_INTEGER:.0e} in magnitude"
        if not math.isfinite(x):
            return False, "must be a finite number"
        if check is not None:  # its own range, first: it says what the real limit is
            ok, why = check(x)
            if not ok:
                return False, why
        if abs(x) > MAX_INTEGER:
            return False, f"must be at most {MAX_INTEGER:.0e} in magnitude"
        return True, ""
    return check_element


def in_range(lo, hi):
    """Finite and within [lo, hi].

    Parameters
    ----------
    lo, hi : float
        The bounds, both included.

    Returns
    -------
    callable
        The check, returning (ok, why).
    """
    return lambda x: (math.isfinite(x) and lo <= x <= hi, f"must be in [{lo}, {hi}]")


Number = (int, float)
# TOML integers are unbounded; anything larger is a typo (and overflows a float or an array size)
MAX_INTEGER = 10**15


def positive_at_most(hi: float, what: str):
    """Finite, > 0 and <= hi.

    Parameters
    ----------
    hi : float
        The largest physical value of `what`.
    what : str
        What the limit is, for the message.

    Returns
    -------
    callable
        The check, returning (ok, why).
    """
    def check(x):
        if not (math.isfinite(x) and x > 0):
            return False, "must be finite and > 0"
        return x <= hi, f"must be <= {hi:g} ({what})"
    return check


def _too_large(value) -> bool:
    """An integer beyond MAX_INTEGER anywhere in a value (lists and tables included)."""
    if isinstance(value, bool):
        return False
    if isinstance(value, int):
        return abs(value) > MAX_INTEGER
    if isinstance(value, list):
        return any(_too_large(v) for v in value)
    if isinstance(value, dict):
        return any(_too_large(v) for v in value.values())
    return False
Key = tuple[Any, Any, Callable | None]  # (type, default or REQUIRED, check)


def _type_ok(value, expected) -> bool:
    if expected is Number:
        return isinstance(value, Number) and not isinstance(value, bool)
    if expected is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, expected)


# what a TOML value of each type is called in a message
_TYPE_NAMES = {int: "an integer", float: "a number", str: "a string", bool: "true or false", list: "a list",
               dict: "a table"}


def _type_name(expected) -> str:
    if expected is Number:
        return "a number"
    return _TYPE_NAMES.get(expected, f"of type {expected.__name__}")


def validate_section(name: str, keys: dict[str, Key], given, source: str) -> dict[str, Any]:
    """One section's keys: unknown, missing, mistyped or out-of-range values are errors; defaults filled.

    Parameters
    ----------
    name : str
        The section's name, for messages.
    keys : dict of str to Key
        The schema: each key's (type, default or REQUIRED, check).
    given : object
        The section as read from the case file (a dict, or an error).
    source : str
        The file it came from, for messages.

    Returns
    -------
    dict
        The section's values, defaults filled in; Number values as float.

    Raises
    ------
    CaseError
        If `given` is not a table, a key is unknown (with the closest known as a hint), a required
        key is missing, or a value is too large, of the wrong type or fails its check.
    """
    if not isinstance(given, dict):
        raise CaseError(f"{source}: {name} must be a [{name}] table")
    for key in given:
        if key not in keys:
            hint = difflib.get_close_matches(key, keys, n=1)
            raise CaseError(f"{source}: [{name}] unknown key {key!r}" + (f" (did you mean {hint[0]!r}?)" if hint else ""))
    values = {}
    for key, (expected, default, check) in keys.items():
        if key not in given:
            if default is REQUIRED:
                raise CaseError(f"{source}: [{name}] required key {key!r} is missing")
            values[key] = default
            continue
        value = given[key]
        if _too_large(value):
            raise CaseError(f"{source}: [{name}] {key} = {value!r:.40} is too large (integers up to {MAX_INTEGER:.0e})")
        if not _type_ok(value, expected):
            raise CaseError(f"{source}: [{name}] {key} = {value!r} must be {_type_name(expected)}")
        if check is not None:
            ok, why = check(value)
            if not ok:
                raise CaseError(f"{source}: [{name}] {key} = {value!r} {why}")
        values[key] = float(value) if expected is Number else value
    return values


def refuse_unknown(names, known, source: str, what: str = "section") -> None:
    """A name not among `known` is an error, with the closest known one as a hint.

    Parameters
    ----------
    names : iterable of str
        The names found.
    known : collection of str
        The names allowed.
    source : str
        The file they came from, for the message.
    what : str, optional
        What a name is, for the message ("section" by default).

    Raises
    ------
    CaseError
        For the first unknown name.
    """
    for name in names:
        if name not in known:
            hint = difflib.get_close_matches(name, known, n=1)
            raise CaseError(f"{source}: unknown {what} [{name}]" + (f" (did you mean [{hint[0]}]?)" if hint else ""))
