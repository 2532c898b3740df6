"""Speed of the DP regulator: the ST program on the soft-PLC against the Python reference.

Inputs are recorded from a fast-time closed loop of the paper's case (SIL,
wind, current and waves from 90°), so the scans see realistic traffic: the
allocation switching, saturation, the moving average filling. Each input
frame is then fed to a fresh ST instance and a fresh reference, and each
scan (write, scan, read) or step is timed; then to a SIL-ST link, one frame
per 50 ms cycle, timing the whole exchange (task, I/O image, one scan) as the
runner sees it. The compile is timed cold (an empty compile cache) and cached
(the second compile of the same sources). The soft-PLC has one backend, the
Python one, so ``st_scan_us_p50`` (the default backend) and
``st_scan_python_us_p50`` are the same figure. The last line printed is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from hil_bench.links import SilLink, SoftPlcLink
from hil_bench.runner import run
from hil_bench.scenario import load_scenario
from plc.reference import Regulator
from plc.softplc import compile_st
from plc.softplc.compile_cache import ENV_DIR
from plc.softplc.project import BACKEND
from plc.softplc.tagged import TaggedProgram
from plc.softplc.task import TaskConfig
from plc.tags import load_tags
from vessel_model import load_vessel

PAPER_CASE = load_scenario(
    Path(__file__).resolve().parents[1] / "scenarios" / "paper_beam_sea.yaml"
).environment
"""The paper's Section 5 environment, as its scenario file gives it."""


def record_inputs(seconds: float) -> list[dict[str, float]]:
    """PLC input frames of a SIL closed loop of the paper's case, one per scan."""
    tags = load_tags()
    vessel = load_vessel("psv", seed=1)
    vessel.set_environment(PAPER_CASE)
    frames: list[dict[str, float]] = []
    run(vessel, SilLink(), tags, seconds, 0.05, (0.0, 0.0, 0.0),
        [lambda t, v, i, o: frames.append(dict(i))])  # fmt: skip
    return frames


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sim-s", type=float, default=600.0, help="recorded simulated seconds")
    args = parser.parse_args()
    frames = record_inputs(args.sim_s)
    tags = load_tags()
    with tempfile.TemporaryDirectory() as cache:
        os.environ[ENV_DIR] = cache  # an empty compile cache: the first compile is cold
        t0 = time.perf_counter()
        compile_st("plc/st")
        t1 = time.perf_counter()
        project = compile_st("plc/st")
        t2 = time.perf_counter()
        del os.environ[ENV_DIR]
        if not any(Path(cache).glob("*.pickle")):
            raise SystemExit("the compile cache was not written: compile_cached_s timed nothing")
    compile_s, compile_cached_s = t1 - t0, t2 - t1
    st = TaggedProgram(project.instance("DP_MAIN", cycle_ms=50), tags)
    ref = Regulator()
    st_us = np.empty(len(frames))
    ref_us = np.empty(len(frames))
    clock = time.perf_counter
    for k, frame in enumerate(frames):
        a = clock()
        st.step(frame)
        b = clock()
        ref.step(frame)
        c = clock()
        st_us[k] = (b - a) * 1e6
        ref_us[k] = (c - b) * 1e6
    link = SoftPlcLink(tags, TaskConfig(cycle_ms=50))
    link_us = np.empty(len(frames))
    for k, frame in enumerate(frames):
        a = clock()
        link.exchange((k + 1) * 0.05, frame)
        link_us[k] = (clock() - a) * 1e6
    p50_st = float(np.percentile(st_us, 50))
    p50_ref = float(np.percentile(ref_us, 50))
    print(f"{len(frames)} scans of the paper's case; ST/reference p50 ratio {p50_st / p50_ref:.2f}")
    print(
        json.dumps(
            {
                "backend": BACKEND,
                "st_scan_us_p50": round(p50_st, 1),
                "st_scan_us_p99": round(float(np.percentile(st_us, 99)), 1),
                "st_scan_python_us_p50": round(p50_st, 1),
                "reference_step_us_p50": round(p50_ref, 1),
                "reference_step_us_p99": round(float(np.percentile(ref_us, 99)), 1),
                "st_exchange_us_p50": round(float(np.percentile(link_us, 50)), 1),
                "compile_s": round(compile_s, 3),
                "compile_cached_s": round(compile_cached_s, 3),
                "scans": len(frames),
            }
        )
    )


if __name__ == "__main__":
    main()
