"""aeroarma: CFD-based aeroelastic analysis with FMI co-simulation units and an identified ARMA surrogate.

The method is Gupta & Bach, AIAA Journal 45(12), 2007 (doi 10.2514/1.28647). The repository's
docs/design.md fixes the equations this package implements; docs/method.md says where each lives.
"""

__version__ = "0.1.0"
