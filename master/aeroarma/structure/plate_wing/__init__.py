"""``[structure] model = "plate_wing"``: a cantilever plate wing of finite elements as a structural
model (model.py): the MITC4 plate and its modes (plate.py), its structured mesh over a planform
(mesh.py), and what `aeroarma modes` writes of its modes (modes_files.py)."""

from .model import PLATE_WING, SECTIONS, PlateWingKind, WingModes, build_wing_modes, kept_deflections  # noqa: F401
