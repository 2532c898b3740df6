"""Speed of reading back and drawing an hour-long run folder.

Runs the paper's case for one simulated hour in SIL (a real run folder, 36 000 log rows),
then times ``read_run`` and ``write_report`` on it (best of ``--repeat``). The last line
printed is JSON: ``{"rows", "columns", "read_run_s", "write_report_s", "figures"}``. Exits
1 if the folder was not read whole (not every row, or the last time not the hour) or the
report lacks a figure.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import tempfile
import time
from pathlib import Path

from hil_bench.report import write_report
from hil_bench.report.pages import FIGURES
from hil_bench.runlog import read_run
from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "paper_beam_sea.yaml"


def best_of(repeat: int, fn) -> tuple[float, object]:
    """The shortest wall time of ``repeat`` calls of ``fn`` (s), and the last result."""
    best, out = math.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sim-s", type=float, default=3600.0, help="simulated seconds")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    scenario = dataclasses.replace(load_scenario(SCENARIO), target="sil", duration_s=args.sim_s)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "run"
        run_scenario(scenario, folder, report=False)
        read_s, run = best_of(args.repeat, lambda: read_run(folder))
        draw_s, page = best_of(args.repeat, lambda: write_report(run, Path(tmp)).read_text())
    rows = len(run.columns["t_s"])
    expected = round(args.sim_s / scenario.log_interval_s)
    figures = page.count("<figure")
    print(f"{rows} rows x {len(run.columns)} columns: read_run {read_s:.2f} s, "
          f"write_report {draw_s:.2f} s ({figures} figures)")  # fmt: skip
    print(json.dumps({"rows": rows, "columns": len(run.columns), "read_run_s": round(read_s, 3),
                      "write_report_s": round(draw_s, 3), "figures": figures}))  # fmt: skip
    whole = rows == expected and abs(float(run.columns["t_s"][-1]) - args.sim_s) < 1e-6
    return 0 if whole and figures >= len(FIGURES) else 1


if __name__ == "__main__":
    sys.exit(main())
