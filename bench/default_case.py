"""The default case end to end, after the build: `aeroarma flutter models/typical_section`.

Target: under 60 s on this 2-core machine. Prints the wall time of the whole command (a
fresh Python process, as a user runs it) and the per-stage timings the run reports in flutter.json.
"""

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).parents[1]


def main():
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "aeroarma", "flutter", str(ROOT / "models" / "typical_section"),
                        "--out", out], check=True, capture_output=True)
        wall = time.perf_counter() - start
        result = json.loads((Path(out) / "flutter.json").read_text())
    stages = ", ".join(f"{k} {v:.2f} s" for k, v in result["timing_s"].items())
    print(f"aeroarma flutter models/typical_section: {wall:.1f} s wall (target < 60 s)")
    print(f"  stages: {stages}")
    print(f"  flutter density: exact {result['flutter_density']['exact']:.6g}, "
          f"TM {result['flutter_density']['tm']:.6g}, ARMA {result['flutter_density']['arma']:.6g} kg/m^3")


if __name__ == "__main__":
    main()
