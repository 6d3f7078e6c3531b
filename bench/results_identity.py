"""Whether a change kept the results: the quick cases run into a folder, and two such folders compared
file by file, number by number (a refactoring must leave every number as it was).

    .venv/bin/python bench/results_identity.py run OUT      # the cases below, each into OUT/<name>
    .venv/bin/python bench/results_identity.py compare A B  # every JSON and CSV of A against B's

Compared: every *.json and *.csv below each case's folder (run.json, run.log, the PNGs and the FMUs
aside: they hold times, paths and GUIDs). In JSON the keys of times (`timing_s`, `seconds`, `cost`)
are left out; everything else must be equal to the last digit. Prints each difference and the
count; exits 1 when there is one. The cases are the piston and FE cases a run takes seconds on, and
a steady Euler solution (a few seconds); a CFD flutter case is too long for this check.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = {  # name: the command line after `aeroarma`
    "typical_section": ["flutter", "models/typical_section"],
    "typical_section_zoh": ["flutter", "models/typical_section", "--hold", "zoh", "--dt", "5e-4"],
    "typical_section_flap": ["ase", "models/typical_section_flap"],
    "cantilever_wing": ["flutter", "models/cantilever_wing"],
    "agard445_modes": ["modes", "models/agard445"],
    "nastran_plate_2mode": ["flutter", "models/nastran_plate_2mode"],
    "naca0012_transonic": ["steady", "models/naca0012_transonic"],
}
TIMES = {"timing_s", "seconds", "cost", "time_s", "elapsed_s"}


def run(out: Path) -> None:
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    for name, args in CASES.items():
        print(f"{name}: aeroarma {' '.join(args)}", flush=True)
        done = subprocess.run([sys.executable, "-m", "aeroarma", *args, "--out", str(out / name)], cwd=ROOT, env=env,
                              capture_output=True, text=True)
        if done.returncode != 0:
            print(f"  failed ({done.returncode}): {done.stderr.strip()[-300:]}")


def without_times(value):
    if isinstance(value, dict):
        return {k: without_times(v) for k, v in value.items() if k not in TIMES}
    if isinstance(value, list):
        return [without_times(v) for v in value]
    return value


def differences(a: Path, b: Path) -> list[str]:
    found = []
    files = sorted({p.relative_to(a) for p in a.rglob("*") if p.suffix in (".json", ".csv")} |
                   {p.relative_to(b) for p in b.rglob("*") if p.suffix in (".json", ".csv")})
    for rel in files:
        if rel.name == "run.json" or "previous" in rel.parts or "unfinished" in rel.parts:
            continue
        if not (a / rel).exists() or not (b / rel).exists():
            found.append(f"{rel}: only in {'B' if not (a / rel).exists() else 'A'}")
            continue
        if rel.suffix == ".json":
            left, right = (without_times(json.loads((x / rel).read_text())) for x in (a, b))
            if left != right:
                found.append(f"{rel}: {first_difference(left, right)}")
        elif (a / rel).read_bytes() != (b / rel).read_bytes():
            found.append(f"{rel}: the CSVs differ")
    return found


def first_difference(left, right, where: str = "") -> str:
    if isinstance(left, dict) and isinstance(right, dict):
        for key in sorted(set(left) | set(right)):
            if left.get(key) != right.get(key):
                return first_difference(left.get(key), right.get(key), f"{where}.{key}")
    if isinstance(left, list) and isinstance(right, list) and len(left) == len(right):
        for i, (x, y) in enumerate(zip(left, right)):
            if x != y:
                return first_difference(x, y, f"{where}[{i}]")
    return f"{where or '.'}: {str(left)[:80]} != {str(right)[:80]}"


def main() -> int:
    if len(sys.argv) == 3 and sys.argv[1] == "run":
        run(Path(sys.argv[2]).resolve())
        return 0
    if len(sys.argv) == 4 and sys.argv[1] == "compare":
        found = differences(Path(sys.argv[2]), Path(sys.argv[3]))
        for line in found:
            print(line)
        print(f"{len(found)} differences")
        return 1 if found else 0
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main())
