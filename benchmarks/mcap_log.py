"""What logging costs: `fleet run` with and without --mcap, 16 gliders, 4000 m, 1 trial logged (no collision checks).

    python benchmarks/mcap_log.py [--repeat 3]

Prints the whole-process wall time of each (best of --repeat) and the
difference, plus the log's size and message count.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "thesis" / "basic_kinematic.yaml"


def timed(extra: list[str], out: str) -> float:
    # collision checks off: sixteen bodies released at one point touch all the way down, and fcl would
    # time their contacts, not the log
    cmd = [sys.executable, "-m", "fleet", "run", str(SCENARIO), "--set", "fleet.glider.count=16",
           "--set", "collisions.enabled=false", "--trials", "1000", "--out", out, "-q", *extra]  # fmt: skip
    start = time.perf_counter()
    subprocess.run(cmd, check=True)
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as out:
        timed([], out)  # warm the compile cache
        plain = min(timed([], out) for _ in range(args.repeat))
        logged = min(timed(["--mcap"], out) for _ in range(args.repeat))
        from mcap.reader import make_reader

        with open(Path(out) / "run.mcap", "rb") as f:
            stats = make_reader(f).get_summary().statistics
        size = (Path(out) / "run.mcap").stat().st_size
    print(f"fleet run, 16 gliders x 1000 trials:          {plain:6.2f} s")
    print(f"  with --mcap (trial 0 logged at 1 Hz):      {logged:6.2f} s  (+{logged - plain:.2f} s, {logged / plain:.2f}x)")
    print(f"  run.mcap: {size / 1e6:.1f} MB, {stats.message_count} messages")


if __name__ == "__main__":
    main()
