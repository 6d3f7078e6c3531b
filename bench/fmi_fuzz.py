"""A long FMI fuzzing campaign over every unit (the fast part is tests/test_fmi_fuzz.py).

    .venv/bin/python bench/fmi_fuzz.py [--examples 2000] [--seed 0] [--length 80]

Builds the units of tests/test_fmi_fuzz.py (structure with foh, structure with a flap actuator and zoh,
arma, piston, controller), then runs Hypothesis over random call sequences of each (tests/fmi_fuzzing.py:
set and get with NaN, inf, 1e308 and denormals, doStep with odd sizes and points, reset, terminate, FMU
states with flipped bytes and states of another unit), and prints per unit the sequences, FMI calls,
values set (non-finite, huge or denormal among them), refusals, flipped and foreign states, and the
failures (invariant violations; Hypothesis shrinks the first to a minimal sequence, printed). Exit
status 1 if any failure.
"""

from __future__ import annotations

import argparse
import logging
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from hypothesis import HealthCheck, Phase, given, seed, settings  # noqa: E402

from aeroarma.fmi.cosim import CoSimUnit  # noqa: E402
from fmi_fuzzing import FuzzFailure, Stats, Target, sequences  # noqa: E402
from test_fmi_fuzz import UNITS, build_units  # noqa: E402


def campaign(target: Target, examples: int, length: int, random_seed: int) -> tuple[Stats, str | None]:
    stats = Stats()
    first: list[str] = []

    @seed(random_seed)
    @settings(max_examples=examples, database=None, deadline=None, derandomize=False,
              phases=[Phase.generate, Phase.shrink],
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(sequences(length))
    def run(ops):
        try:
            target.run(ops, stats)
        except FuzzFailure as failure:
            if not first:
                first.append(str(failure))
            raise

    try:
        run()
    except FuzzFailure as failure:  # the shrunk example
        return stats, str(failure)
    return stats, None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--examples", type=int, default=2000, help="call sequences per unit (default 2000)")
    parser.add_argument("--length", type=int, default=80, help="operations per sequence at most (default 80)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    logging.getLogger("aeroarma").setLevel(logging.CRITICAL)  # the units' refusals are counted, not printed
    total = Stats()
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        folders = build_units(Path(tmp))
        foreign = {name: CoSimUnit(folders[name], f"foreign-{name}").initialize() for name in ("arma", "structure")}
        print(f"FMI fuzzing: {args.examples} sequences per unit of up to {args.length} operations, seed {args.seed}")
        print(f"{'unit':<16}{'sequences':>10}{'calls':>10}{'steps':>9}{'values':>10}{'odd':>9}{'refused':>9}{'flipped':>9}"
              f"{'foreign':>9}{'failures':>9}{'time':>8}")
        for index, name in enumerate(UNITS):
            target = Target(folders[name], foreign["structure" if name == "arma" else "arma"])
            start = time.perf_counter()
            stats, failure = campaign(target, args.examples, args.length, args.seed + index)
            elapsed = time.perf_counter() - start
            target.close()
            total.add(stats)
            print(f"{name:<16}{stats.sequences:>10}{stats.calls:>10}{stats.steps:>9}{stats.values_set:>10}{stats.odd_values_set:>9}"
                  f"{stats.refused:>9}{stats.flipped_states:>9}{stats.foreign_states:>9}{stats.failures:>9}"
                  f"{elapsed:>7.1f}s")
            if failure:
                failed = True
                print(f"  first failure (shrunk):\n  {failure}")
        for unit in foreign.values():
            unit.free()
    print(f"{'all':<16}{total.sequences:>10}{total.calls:>10}{total.steps:>9}{total.values_set:>10}{total.odd_values_set:>9}"
          f"{total.refused:>9}{total.flipped_states:>9}{total.foreign_states:>9}{total.failures:>9}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
