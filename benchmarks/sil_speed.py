"""The paper's case through the whole ``hil-bench run`` path in SIL-ST: ST on the soft-PLC
engine in process, recorder on, graded from its log; the report is not drawn.

Prints the real-time factor (``rtf``: the ST on the compiled backend, the default, over the
whole ``run_scenario`` call in a fresh process, numba's first start included), the factor
that run reports itself in its summary (``rtf_run``: from the vessel loaded to the log
closed), the same run's with the ST on the Python backend (``rtf_python_backend``) and in
SIL (``rtf_sil``: the Python reference regulator instead of the ST), the peak resident memory
of the process and the size of the SIL-ST log, as one JSON line last. Run it at two
durations to see that memory does not grow with the run (``--sim-s 3600`` and
``--sim-s 7200``).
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sim-s", type=float, default=3600.0, help="simulated duration (s)")
    args = parser.parse_args()
    paper = load_scenario(ROOT / "scenarios" / "paper_beam_sea.yaml")
    runs = {}
    for target, backend in (("softplc", "compiled"), ("softplc", "python"), ("sil", "-")):
        plc = dataclasses.replace(paper.plc, backend="python" if backend == "-" else backend)
        scenario = dataclasses.replace(paper, target=target, duration_s=args.sim_s, plc=plc)
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            result = run_scenario(scenario, Path(tmp) / "run", report=False)
            wall = time.perf_counter() - start
            log_mb = (result.folder / "log.csv").stat().st_size / 1e6
        print(f"{scenario.name} {target} ({backend}): {args.sim_s:g} s in {wall:.1f} s wall, "
              f"verdict {result.verdict}")  # fmt: skip
        runs[backend] = (wall, log_mb, result.verdict, result.summary["rtf"])
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB
    wall, log_mb, verdict, rtf_run = runs["compiled"]
    print(json.dumps({"rtf": round(args.sim_s / wall, 1), "rtf_run": round(rtf_run, 1),
                      "rtf_python_backend": round(args.sim_s / runs["python"][0], 1),
                      "rtf_sil": round(args.sim_s / runs["-"][0], 1),
                      "peak_rss_mb": round(peak_mb, 1), "log_mb": round(log_mb, 1),
                      "sim_s": args.sim_s, "wall_s": round(wall, 2), "verdict": verdict,
                      "verdict_sil": runs["-"][2]}))  # fmt: skip


if __name__ == "__main__":
    main()
