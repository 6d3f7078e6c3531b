"""Aerodynamic units behind one protocol and registry (base.py): piston theory, the Euler CFD, the ARMA surrogate."""
