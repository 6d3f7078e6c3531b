#!/usr/bin/env bash
# Leak check of every unit: builds the default case's FMUs, then runs bench/leak_driver.c (1000
# instantiate/step/state/serialize/free cycles with error paths, and 8 live instances, then
# FUZZ_SEQUENCES fuzzed call sequences: NaN, inf, 1e308, denormals, odd steps, states with flipped
# bytes and a state of another unit) under valgrind --leak-check=full. Run after `make test` (it uses
# .venv). Prints the fuzz figures and valgrind's summary per unit.
# usage: bash bench/leak_check.sh [FUZZ_SEQUENCES (default 2000)] [SEED (default 1)]
set -euo pipefail
cd "$(dirname "$0")/.."
sequences=${1:-2000}
seed=${2:-1}
if [ -n "${LEAK_WORK:-}" ]; then work=$LEAK_WORK; mkdir -p "$work"  # kept, to look into
else work=$(mktemp -d); trap 'rm -rf "$work"' EXIT; fi
.venv/bin/python - "$work" <<'PY'
import sys, zipfile
import numpy as np
from pathlib import Path
sys.path.insert(0, "tests")
from conftest import random_arx, random_structure
from aeroarma.aero.arma import arma_fmu
from aeroarma.aero.piston import piston_fmu
from aeroarma.aeroelastic.export import aeroelastic_fmu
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
         controller_fmu(0.5 * np.eye(2), np.ones((2, 3)), np.ones((1, 2)), np.ones((1, 3)), 1e-3, out, "leak"),
         aeroelastic_fmu(M, C, K, 1e-3, "foh", modal_coordinates(3), random_arx(3, 2, 3), [0.1, 0, 0], 0.9, out,
                         "leak", actuators, (["tip.deflection"], np.array([[1.0, 0.5, 0.2]]), {}, {}))]
from fmpy import read_model_description
for p in paths:
    zipfile.ZipFile(p).extractall(out / p.stem)
    # the Real value references, for the fuzzed sequences
    reals = [v.valueReference for v in read_model_description(str(p)).modelVariables if v.type == "Real"]
    (out / f"{p.stem}.reals").write_text(",".join(map(str, reals)))
PY
headers=$(.venv/bin/python -c "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))")
cc -O1 -g -I"$headers" bench/leak_driver.c -o "$work/leak_driver" -ldl
status=0
guid_of() { sed -n 's/.* guid="\([^"]*\)".*/\1/p' "$work/$1/modelDescription.xml" | head -1; }
for unit in structure arma piston controller aeroelastic; do
  dir="$work/$unit"
  guid=$(guid_of "$unit")
  foreign=arma; [ "$unit" = arma ] && foreign=structure  # a state of another unit's library
  echo "== $unit"
  if valgrind --leak-check=full --suppressions=bench/leak_check.supp --errors-for-leak-kinds=definite,indirect --error-exitcode=3 \
       --log-file="$work/$unit.valgrind" \
       "$work/leak_driver" "$dir/binaries/linux64/$unit.so" "file://$dir/resources" "$guid" 3 \
       "$(cat "$work/$unit.reals")" "$sequences" "$seed" \
       "$work/$foreign/binaries/linux64/$foreign.so" "file://$work/$foreign/resources" "$(guid_of $foreign)" \
       > "$work/$unit.out" 2>"$work/$unit.err"; then
    cat "$work/$unit.out"
    grep -E "in use at exit|definitely lost|indirectly lost|possibly lost|still reachable|suppressed:|ERROR SUMMARY" "$work/$unit.valgrind"
  else
    cat "$work/$unit.out" "$work/$unit.err" "$work/$unit.valgrind"
    status=1
  fi
done
exit $status
