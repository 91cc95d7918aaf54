"""What collision checking costs: 16 gliders x 1,000 trials, with and without it.

Runs ``fleet run`` as a whole process on scenarios/fleet/row_drop_120s.yaml
and row_drop_5s.yaml with 16 gliders, once with ``collisions.enabled`` and
once without, and prints the wall times and their ratio.

    python benchmarks/collisions.py
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def timed(scenario: Path, enabled: bool) -> tuple[float, dict]:
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "fleet", "run", str(scenario), "--trials", "1000", "--out", out, "-q",
               "--set", "fleet.glider.count=16", "--set", f"collisions.enabled={str(enabled).lower()}"]  # fmt: skip
        subprocess.run(cmd[:5] + ["--trials", "2"] + cmd[7:], check=True)  # compile cache
        start = time.perf_counter()
        subprocess.run(cmd, check=True)
        return time.perf_counter() - start, json.loads((Path(out) / "summary.json").read_text())


def main() -> None:
    print(f"{'16 gliders x 1000 trials':<28} {'no checks s':>11} {'checks s':>9} {'ratio':>6} {'contacts/trial':>15}")
    for name in ("row_drop_120s", "row_drop_5s"):
        path = ROOT / "scenarios" / "fleet" / f"{name}.yaml"
        off, _ = timed(path, False)
        on, s = timed(path, True)
        print(f"{name:<28} {off:11.2f} {on:9.2f} {on / off:6.2f} {s['collisions_per_trial']:15.2f}")


if __name__ == "__main__":
    main()
