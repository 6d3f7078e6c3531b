"""``[structure] model = "nastran"``: real modes read from a NASTRAN deck and its results as a
structural model (model.py), read by files.py (BDF and OP2 by pyNastran), f06.py (F06) and
frames.py (coordinate systems), and what `aeroarma modes` writes of them (modes_files.py)."""

from .model import NASTRAN, SECTIONS, NastranKind, NastranStructure, load_modes  # noqa: F401
