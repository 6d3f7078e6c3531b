"""The wall-distance search's cost against the brute force, on the cases' own meshes
(cfd/wall_distance.py).

    python bench/wall_distance.py [CASE ...]

Default cases: models/typical_section_cfd (the NACA 0012 section, 2D) and models/agard445_flutter
(the half wing, 3D), meshed by gmsh as their runs mesh them. Prints per case the nodes and wall faces,
the search's seconds, the brute force's on 200 of the nodes scaled to all of them, their ratio, and
the largest difference from the brute force on those
200 (0: the same faces measured the same way).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "master"))
sys.path.insert(0, str(ROOT / "tests"))

from aeroarma.case import load_case  # noqa: E402
from aeroarma.cfd.steady import build_mesh  # noqa: E402
from aeroarma.cfd.wall_distance import wall_distance  # noqa: E402
from test_wall_distance import brute_force  # noqa: E402


def wall_faces(mesh) -> np.ndarray:
    """The coordinates of the mesh's wall faces (every tag whose kind is "wall")."""
    walls = [tag for name, tag in mesh.tags.items() if mesh.kinds[name] == "wall"]
    return mesh.points[mesh.faces[np.isin(mesh.face_tags, walls)]]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("cases", nargs="*", default=["models/typical_section_cfd", "models/agard445_flutter"])
    args = parser.parse_args()
    print("| case | nodes | wall faces | search [s] | brute force, scaled [s] | ratio | largest difference |")
    print("|---|---|---|---|---|---|---|")
    for case_dir in args.cases:
        mesh = build_mesh(load_case(ROOT / case_dir)["geometry"])
        faces = wall_faces(mesh)
        start = time.perf_counter()
        distance = wall_distance(mesh.points, faces)
        search = time.perf_counter() - start
        sample = np.random.default_rng(1).choice(len(mesh.points), 200, replace=False)
        start = time.perf_counter()
        exact = brute_force(mesh.points[sample], faces)
        brute = (time.perf_counter() - start) * len(mesh.points) / len(sample)
        difference = float(np.abs(distance[sample] - exact).max())
        print(f"| {Path(case_dir).name} | {len(mesh.points):,} | {len(faces):,} | {search:.2f} | {brute:.1f} | "
              f"{brute / search:.0f} | {difference:.1e} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
