"""The paper's case through the whole ``hil-bench run`` path in SIL-ST: ST on the soft-PLC
engine in process, recorder on, graded from its log; the report is not drawn.

Prints the real-time factor (``rtf``; ``backend`` names the soft-PLC's code generator,
the Python one, the only one so far), the same run's in SIL (``rtf_sil``: the Python
reference regulator instead of the ST), the peak resident memory of the process and the
size of the SIL-ST log, as one JSON line last. Run it at two durations to see that memory does not
grow with the run (``--sim-s 3600`` and ``--sim-s 7200``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hil_bench.scenario import load_scenario  # noqa: E402
from hil_bench.session import run_scenario  # noqa: E402
from plc.softplc.project import BACKEND  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sim-s", type=float, default=3600.0, help="simulated duration (s)")
    args = parser.parse_args()
    paper = load_scenario(ROOT / "scenarios" / "paper_beam_sea.yaml")
    runs = {}
    for target in ("softplc", "sil"):
        scenario = dataclasses.replace(paper, target=target, duration_s=args.sim_s)
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            result = run_scenario(scenario, Path(tmp) / "run", report=False)
            wall = time.perf_counter() - start
            log_mb = (result.folder / "log.csv").stat().st_size / 1e6
        print(f"{scenario.name} {target}: {args.sim_s:g} s in {wall:.1f} s wall, "
              f"verdict {result.verdict}")  # fmt: skip
        runs[target] = (wall, log_mb, result.verdict)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB
    wall, log_mb, verdict = runs["softplc"]
    print(json.dumps({"rtf": round(args.sim_s / wall, 1), "backend": BACKEND,
                      "rtf_sil": round(args.sim_s / runs["sil"][0], 1),
                      "peak_rss_mb": round(peak_mb, 1), "log_mb": round(log_mb, 1),
                      "sim_s": args.sim_s, "wall_s": round(wall, 2), "verdict": verdict,
                      "verdict_sil": runs["sil"][2]}))  # fmt: skip


if __name__ == "__main__":
    main()
