"""Time ``hil-bench regress`` on the default scenarios (the DP-2 set and the paper's case,
SIL-ST, the compiled ST backend) with the quasi-static polar, as a whole process each:

- ``one_seed_s``: BASE ``plc/st`` and NEW a copy of it with a comment added (other
  software, so both campaigns run: each version compiles and runs every scenario; the
  comment names the moment, so that NEW is new to the compile cache, as a real change
  is), 1 seed;
- ``three_seeds_s``: the same with ``--seeds 3``, into a fresh folder;
- ``base_on_disk_s``: the one-seed regression again with another NEW (a second comment)
  into the first folder, where BASE's runs and study are on disk: only NEW's run
  (``runs_base_on_disk`` counts the runs it made; BASE's run again if the soft-PLC engine
  changed in between, as its hash is an input).

Each must exit 0 (a comment changes no behaviour); the script exits 1 otherwise. The
targets (issue 23, 2 cores): 180 s, 360 s and half of ``one_seed_s``. Prints one JSON line
last, with the load averages at the start and at the end (other work on the machine
slows every run).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGETS_S = {"one_seed_s": 180.0, "three_seeds_s": 360.0}


def commented_copy(folder: Path, text: str) -> Path:
    """plc/st with ``text`` and the time (ns) as a comment at the end of DP_MAIN.st."""
    shutil.copytree(ROOT / "plc" / "st", folder)
    main = folder / "DP_MAIN.st"
    comment = f"(* {text}, {time.time_ns()} *)\n"
    main.write_text(main.read_text(encoding="utf-8") + comment, encoding="utf-8")
    return folder


def regress(new: Path, out: Path, *extra: str) -> tuple[float, int]:
    """Wall time (s) and exit status of one regression of ``new`` against plc/st."""
    start = time.perf_counter()
    run = subprocess.run(
        [sys.executable, "-m", "hil_bench.cli", "regress", "plc/st", str(new), "--out", str(out),
         *extra],
        cwd=ROOT, capture_output=True, text=True, env={**os.environ, "COLUMNS": "1000"},
    )  # fmt: skip
    wall = time.perf_counter() - start
    if run.returncode != 0:
        print(run.stdout[-2000:], run.stderr[-2000:], file=sys.stderr)
    return wall, run.returncode


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", help="regress --workers (default: one per core)")
    args = parser.parse_args()
    extra = ["--workers", args.workers] if args.workers else []
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as scratch:
        tmp = Path(scratch)
        first = commented_copy(tmp / "new1", "a comment: no behaviour")
        second = commented_copy(tmp / "new2", "another comment")
        one, s1 = regress(first, tmp / "out1", *extra)
        before = len(list((tmp / "out1" / "runs").iterdir()))
        three, s3 = regress(first, tmp / "out3", "--seeds", "3", *extra)
        reuse, s2 = regress(second, tmp / "out1", *extra)
        ran = len(list((tmp / "out1" / "runs").iterdir())) - before
    load = os.getloadavg()
    result = {
        "one_seed_s": round(one, 1),
        "three_seeds_s": round(three, 1),
        "base_on_disk_s": round(reuse, 1),
        "base_on_disk_fraction": round(reuse / one, 2),
        "runs_one_seed": before,
        "runs_base_on_disk": ran,
        "exit_statuses": [s1, s3, s2],
        "targets_s": {**TARGETS_S, "base_on_disk_s": round(one / 2, 1)},
        "met": one <= TARGETS_S["one_seed_s"] and three <= TARGETS_S["three_seeds_s"]
        and reuse <= one / 2,
        "cores": os.cpu_count(),
        "load_avg_at_start_1_5_15": [round(x, 2) for x in load_before],
        "load_avg_1_5_15": [round(x, 2) for x in load],
    }  # fmt: skip
    print(json.dumps(result))
    return 0 if [s1, s3, s2] == [0, 0, 0] else 1


if __name__ == "__main__":
    sys.exit(main())
