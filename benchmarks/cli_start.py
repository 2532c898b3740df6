"""How long the command line takes to answer, as whole processes: ``hil-bench --help`` and
``hil-bench validate scenarios/paper_beam_sea.yaml`` (start-up, imports, the parse; for
validate, the scenario's files and its ST's check, from the compile cache after the first).

Prints each command's median wall time over ``--repeat`` runs (after one unmeasured run
that fills the caches) against the 0.5 s asked, as one JSON line last.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 0.5
COMMANDS = {
    "help_s": ["--help"],
    "validate_s": ["validate", "scenarios/paper_beam_sea.yaml"],
}


def wall_s(args: list[str]) -> float:
    """Wall time (s) of one ``hil-bench`` process with ``args``; it must exit 0."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "hil_bench.cli", *args], cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5, help="measured runs of each command")
    args = parser.parse_args()
    out: dict[str, object] = {}
    for key, command in COMMANDS.items():
        wall_s(command)  # caches: the compile cache, the OS's file cache
        times = [wall_s(command) for _ in range(args.repeat)]
        out[key] = round(statistics.median(times), 3)
        print(f"hil-bench {' '.join(command)}: median {out[key]:.3f} s of {args.repeat}")
    out["target_s"] = TARGET_S
    out["met"] = all(out[k] <= TARGET_S for k in COMMANDS)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
