"""Capability study speed: the quasi-static polar and a time-domain campaign on Dask.

1. Quasi-static: 36 headings, intact and every redundancy group (and worst), both
   allocations (optimal, regulator), DNV-ST-0111 Table 2-1. Target: 10 s.
2. Time-domain: SIL-ST trials of the ST regulator on an embedded LocalCluster (one
   single-threaded worker per core), intact and worst, one seed, ``--td-duration-s`` trials
   at ``--td-headings-step``. The full polar (36 headings, 20-minute trials) is the issue's
   15-minute target (``--full``; ``td_wall_s`` is its wall time); the default here is every
   90° so that it finishes in minutes. Its trials per minute per worker give the scaling
   to a cluster.

Exit status: 0; 1 if a study wrote no result, a trial count is zero or a notation is
missing (the timing would not be of a real study). The last line printed is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from hil_bench.cli import main as hil_bench


def _study(out: Path, *args: str) -> tuple[float, dict]:
    t0 = time.perf_counter()
    status = hil_bench(["capability", *args, "--out", str(out)])
    wall_s = time.perf_counter() - t0
    path = out / "capability.json"
    if status != 0 or not path.exists():
        sys.exit(f"capability {' '.join(args)}: exit {status}, no capability.json")
    return wall_s, json.loads(path.read_text())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--td-headings-step", type=float, default=90.0)
    ap.add_argument("--full", action="store_true",
                    help="the full time-domain polar: 36 headings (step 10)")  # fmt: skip
    ap.add_argument("--td-duration-s", type=float, default=1200.0)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", type=Path, help="keep the studies here (default: a temp folder)")
    args = ap.parse_args()
    if args.full:
        args.td_headings_step = 10.0
    root = args.out or Path(tempfile.mkdtemp(prefix="capability-bench-"))
    cases = "intact,worst,bus_A,bus_B"
    qs_s = 0.0
    notation = {}
    for alloc in ("optimal", "regulator"):
        wall_s, doc = _study(root / f"qs_{alloc}", "--allocation", alloc, "--cases", cases)
        qs_s += wall_s
        notation[alloc] = doc["notation"]["text"]
    td = root / "td"
    td_s, doc = _study(
        td, "--method", "time-domain", "--cases", "intact,worst", "--headings-step",
        str(args.td_headings_step), "--duration-s", str(args.td_duration_s),
        "--workers", str(args.workers), "--overlay", str(root / "qs_regulator/capability.json"),
    )  # fmt: skip
    trials = list(doc["runs"])
    ran = [t for t in trials if (td / t["folder"] / "summary.json").exists()]
    if not trials or len(ran) != len(trials) or not doc["notation"]:
        print("time-domain campaign incomplete", file=sys.stderr)
        return 1
    result = {
        "qs_polar_s": round(qs_s, 2),
        "qs_headings": 36,
        "qs_cases": cases.split(","),
        "qs_allocations": ["optimal", "regulator"],
        "notation_qs": notation,
        "td_wall_s": round(td_s, 1),
        "td_trials": len(trials),
        "td_headings": len(doc["headings_deg"]),
        "td_trial_duration_s": args.td_duration_s,
        "td_workers": args.workers,
        "td_trials_per_min_per_worker": round(len(trials) / (td_s / 60.0) / args.workers, 2),
        "notation_td": doc["notation"]["text"],
        "td_numbers": {c: doc["cases"][c]["number"] for c in ("intact", "worst")},
        "qs_numbers_same_headings": {
            c: [
                json.loads((root / "qs_regulator/capability.json").read_text())["cases"][c][
                    "number"
                ][int(h // 10)]
                for h in doc["headings_deg"]
            ]
            for c in ("intact", "worst")
        },
        "folder": str(root),
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
