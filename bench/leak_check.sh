#!/usr/bin/env bash
# Leak check of every unit: builds the default case's FMUs, then runs bench/leak_driver.c (1000
# instantiate/step/state/serialize/free cycles with error paths, and 8 live instances) under valgrind
# --leak-check=full. Run after `make test` (it uses .venv). Prints valgrind's summary per unit.
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
.venv/bin/python - "$work" <<'PY'
import sys, zipfile
import numpy as np
from pathlib import Path
sys.path.insert(0, "tests")
from conftest import random_arx, random_structure
from aeroarma.aero.arma import arma_fmu
from aeroarma.aero.piston import piston_fmu
from aeroarma.ase.controller import controller_fmu
from aeroarma.structure.actuators import Actuators
from aeroarma.structure.base import modal_coordinates
from aeroarma.structure.fmu import structure_fmu
from aeroarma.structure.typical_section import TypicalSection, COORDINATES
out = Path(sys.argv[1])
# two free coordinates and an actuated flap, so the command path and the limits run too
actuators = Actuators(2, 50.0, 0.7, 0.26, 3.5)
M, C, K = actuators.augment(*random_structure(2))
section = TypicalSection(0.5, -0.2, 0.4, 0.25, 10.0, 20.0, 80.0)
paths = [structure_fmu(M, C, K, 1e-3, "foh", modal_coordinates(3), out, "leak", actuators),
         arma_fmu(random_arx(3, 3, 3), [0, 0, 0], 0.9, 1e-3, modal_coordinates(3), out, "leak"),
         piston_fmu(section.surface_points(4), 2, 2.0, 340.29, 0.9, 1e-3, COORDINATES, out, "leak"),
         controller_fmu(0.5 * np.eye(2), np.ones((2, 3)), np.ones((1, 2)), np.ones((1, 3)), 1e-3, out, "leak")]
for p in paths:
    zipfile.ZipFile(p).extractall(out / p.stem)
PY
headers=$(.venv/bin/python -c "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))")
cc -O1 -g -I"$headers" bench/leak_driver.c -o "$work/leak_driver" -ldl
status=0
for unit in structure arma piston controller; do
  dir="$work/$unit"
  guid=$(sed -n 's/.* guid="\([^"]*\)".*/\1/p' "$dir/modelDescription.xml" | head -1)
  echo "== $unit"
  if valgrind --leak-check=full --suppressions=bench/leak_check.supp --errors-for-leak-kinds=definite,indirect --error-exitcode=3 \
       --log-file="$work/$unit.valgrind" \
       "$work/leak_driver" "$dir/binaries/linux64/$unit.so" "file://$dir/resources" "$guid" 3 2>/dev/null; then
    grep -E "in use at exit|definitely lost|indirectly lost|possibly lost|still reachable|suppressed:|ERROR SUMMARY" "$work/$unit.valgrind"
  else
    cat "$work/$unit.valgrind"
    status=1
  fi
done
exit $status
