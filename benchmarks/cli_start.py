"""How long the command line takes to answer, as whole processes: ``hil-bench --help`` and
``hil-bench validate scenarios/paper_beam_sea.yaml`` (start-up, imports, the parse; for
validate, the scenario's files and its ST's check, from the compile cache after the first).

Prints each command's median wall time over ``--repeat`` runs (after one unmeasured run
that fills the caches) against the 0.5 s asked, and the median CPU time (user + system)
of the process, which a busy machine inflates less than the wall time, as one JSON line
last, with the machine's load average when it began.

The processes write Python's bytecode caches (``PYTHONDONTWRITEBYTECODE`` is left out of
their environment), as an installed command does: without them every start compiles every
module's source again.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 0.5
COMMANDS = {
    "help": ["--help"],
    "validate": ["validate", "scenarios/paper_beam_sea.yaml"],
}


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(args: list[str]) -> tuple[float, float]:
    """Wall and CPU time (s) of one ``hil-bench`` process with ``args``; it must exit 0."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    cpu = _children_cpu_s()
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "hil_bench.cli", *args], cwd=ROOT, check=True,
                   env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    return time.perf_counter() - start, _children_cpu_s() - cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5, help="measured runs of each command")
    args = parser.parse_args()
    out: dict[str, object] = {"load_1min": round(os.getloadavg()[0], 2)}
    for name, command in COMMANDS.items():
        timed(command)  # caches: bytecode, the compile cache, the OS's file cache
        wall, cpu = zip(*(timed(command) for _ in range(args.repeat)), strict=True)
        out[f"{name}_s"] = round(statistics.median(wall), 3)
        out[f"{name}_cpu_s"] = round(statistics.median(cpu), 3)
        print(f"hil-bench {' '.join(command)}: median {out[f'{name}_s']:.3f} s wall, "
              f"{out[f'{name}_cpu_s']:.3f} s CPU, of {args.repeat}")  # fmt: skip
    out["target_s"] = TARGET_S
    out["met"] = all(out[f"{name}_s"] <= TARGET_S for name in COMMANDS)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
