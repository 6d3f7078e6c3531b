"""The built-in structural models; importing this module registers them."""

from . import nastran, plate_wing, section_model  # noqa: F401
