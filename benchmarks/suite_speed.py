"""The DP-2 scenario set (``scenarios/dp2``) in SIL-ST, as ``hil-bench suite`` runs it: in
parallel on all cores (one process per core), each run graded and its report drawn.

Prints one JSON line last: the wall seconds of the whole suite, the simulated seconds it
covered (the scenarios' durations) and their ratio, the cases and workers. Exits non-zero
if a case is BROKEN or not in SIL-ST: then the suite did not really run.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hil_bench.scenario import load_scenario  # noqa: E402
from hil_bench.suite import run_suite, scenario_files  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--folder", default=str(ROOT / "scenarios" / "dp2"), help="scenarios")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="processes")
    args = parser.parse_args()
    scenarios = [load_scenario(path) for path in scenario_files(args.folder)]
    not_st = [s.name for s in scenarios if s.kind.wall_clock or not s.kind.runs_st]
    if not_st:
        raise SystemExit(f"not the ST in process (SIL-ST): {', '.join(not_st)}")
    sim_s = sum(s.duration_s for s in scenarios)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        results = run_suite(scenarios, Path(tmp), workers=args.workers)
        wall_s = time.perf_counter() - start
    for case in results:
        print(f"{case.name}: {case.verdict} in {case.wall_s:.1f} s")
    verdicts = {case.name: case.verdict for case in results}
    print(json.dumps({"wall_s": round(wall_s, 2), "sim_s": sim_s,
                      "sim_s_per_wall_s": round(sim_s / wall_s, 1), "cases": len(results),
                      "workers": args.workers,
                      "backends": sorted({s.plc.backend for s in scenarios}),
                      "verdicts": verdicts}))  # fmt: skip
    broken = [name for name, verdict in verdicts.items() if verdict == "BROKEN"]
    if broken or len(results) != len(scenarios):
        raise SystemExit(f"the suite did not run: broken {', '.join(broken) or '-'}")


if __name__ == "__main__":
    main()
