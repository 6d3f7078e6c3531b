"""The wall-distance search's cost against the brute force on the same points (cfd/wall_distance.py).

    python bench/wall_distance.py [--points N]

2D: 200,000 points around an ellipse of 4,000 segments; 3D: 200,000 points around a sphere of
about 20,000 triangles. Prints the search's seconds, the brute force's on 100 of the points scaled
to all of them, their ratio, and the largest difference on those 100 (0: the same faces measured
the same way).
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

from aeroarma.cfd.wall_distance import wall_distance  # noqa: E402
from test_wall_distance import brute_force, circle, sphere  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--points", type=int, default=200_000, help="points per case (default 200,000)")
    args = parser.parse_args()
    rng = np.random.default_rng(1)
    print("| case | wall faces | points | search [s] | brute force, scaled [s] | ratio | largest difference |")
    print("|---|---|---|---|---|---|---|")
    for name, faces, span in (("2D ellipse", circle(4000), 3.0), ("3D sphere", sphere(100), 2.5)):
        dim = faces.shape[1]
        points = rng.uniform(-span, span, (args.points, dim))
        start = time.perf_counter()
        distance = wall_distance(points, faces)
        search = time.perf_counter() - start
        sample = points[:100]
        start = time.perf_counter()
        exact = brute_force(sample, faces)
        brute = (time.perf_counter() - start) * len(points) / len(sample)
        difference = float(np.abs(distance[:100] - exact).max())
        print(f"| {name} | {len(faces):,} | {len(points):,} | {search:.2f} | {brute:.0f} | {brute / search:.0f} | "
              f"{difference:.1e} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
