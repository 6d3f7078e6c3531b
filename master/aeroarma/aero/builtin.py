"""The built-in aerodynamic units; importing this module registers them."""

from . import cfd, piston  # noqa: F401
