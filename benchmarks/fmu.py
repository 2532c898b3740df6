"""The paper's case as FMUs under libcosim: both FMUs and the OSP system structure built from
the scenario (timed), then run through libcosimpy for the whole case, against the bench's own
SIL-ST run of the same case in the same process (``sil_speed.py``'s rtf: the whole
``hil-bench run`` path, the ST on the compiled backend).

Prints the co-simulation's real-time factor (``rtf_cosim``, its first step, which compiles
the ST, left out: ``init_s``), the SIL-ST run's (``rtf_sil_st``), their ratio (target >= 0.5),
the build time of both FMUs (``build_s``, target <= 30 s), the process's CPU time per step of
the co-simulation and the machine's load averages, as one JSON line last.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hil_bench.fmu.build import Sources  # noqa: E402
from hil_bench.fmu.osp import OSP_FILE, build_system  # noqa: E402
from hil_bench.scenario import load_scenario  # noqa: E402
from hil_bench.session import run_scenario  # noqa: E402

PAPER = ROOT / "scenarios" / "paper_beam_sea.yaml"


def sil_st_rtf(sim_s: float) -> float:
    """The paper's case on SIL-ST through ``hil-bench run``'s path, as sil_speed.py runs it."""
    paper = load_scenario(PAPER)
    scenario = dataclasses.replace(paper, target="softplc", duration_s=sim_s)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = run_scenario(scenario, Path(tmp) / "run", report=False)
        wall = time.perf_counter() - start
    print(f"SIL-ST: {sim_s:g} s in {wall:.1f} s wall, verdict {result.verdict}")
    return sim_s / wall


def cosim(folder: Path, sim_s: float, dt_s: float) -> tuple[float, float, float]:
    """Run the system structure in ``folder`` for ``sim_s``: (init s, rtf, CPU us per step)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_osp_config_file(str(folder / OSP_FILE))
    try:
        start = time.perf_counter()
        assert execution.step(1)  # initialises both FMUs: the PLC's ST compiles (or is cached)
        init = time.perf_counter() - start
        steps = round(sim_s / dt_s) - 1
        start, cpu = time.perf_counter(), time.process_time()
        assert execution.step(steps)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    finally:
        del execution
        gc.collect()  # the FMUs are freed while Python runs, not at its exit
    return init, steps * dt_s / wall, 1e6 * cpu / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sim-s", type=float, default=1200.0,
                        help="simulated duration (s): the paper's whole case")  # fmt: skip
    args = parser.parse_args()
    src = dataclasses.replace(Sources.of_scenario(PAPER), duration_s=args.sim_s)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        build_system(Path(tmp), src)
        build_s = time.perf_counter() - start
        print(f"built both FMUs and {OSP_FILE} in {build_s:.1f} s")
        init_s, rtf_cosim, cpu_us = cosim(Path(tmp), args.sim_s, src.dt_s)
    print(f"libcosim: {args.sim_s:g} s at rtf {rtf_cosim:.1f} (first step {init_s:.1f} s)")
    rtf_sil_st = sil_st_rtf(args.sim_s)
    print(json.dumps({"rtf_cosim": round(rtf_cosim, 1), "rtf_sil_st": round(rtf_sil_st, 1),
                      "ratio": round(rtf_cosim / rtf_sil_st, 3), "ratio_target": 0.5,
                      "build_s": round(build_s, 1), "build_target_s": 30.0,
                      "init_s": round(init_s, 1), "cpu_us_per_step": round(cpu_us),
                      "sim_s": args.sim_s,
                      "load": [round(x, 2) for x in os.getloadavg()]}))  # fmt: skip


if __name__ == "__main__":
    main()
