"""Structural models behind one protocol (base.py): the typical section and the FE plate wing."""
