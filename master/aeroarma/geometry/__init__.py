"""Shapes, below the aerodynamic and structural models that share them: airfoil sections by formula
(thickness.py) and from coordinate files (coordinate_files.py), the airfoil a case names
(airfoils.py), wing planforms (planform.py) and the kinds of a case's [geometry] (kinds.py)."""
