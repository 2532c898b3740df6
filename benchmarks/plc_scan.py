"""Speed of the DP regulator: the ST program on the soft-PLC against the Python reference.

Inputs are recorded from a fast-time closed loop of the paper's case (SIL,
wind, current and waves from 90°), so the scans see realistic traffic: the
allocation switching, saturation, the moving average filling. Each input
frame is then fed to a fresh ST instance and a fresh reference, and each
scan (write, scan, read) or step is timed; then to a SIL-ST link, one frame
per 50 ms cycle, timing the whole exchange (task, I/O image, one scan) as the
runner sees it. ``st_scan_us_p50`` is the scan alone on the compiled backend (the
default), ``st_scan_python_us_p50`` on the Python one; ``st_step_*`` add writing the
inputs and reading the outputs through the tag conversion. The compile is timed cold
(an empty compile cache: parse, the Python and numba code, their C translation and the C
compiler, or numba's compile where the engine is numba), after an edit to one FB (a
constant of ``FB_FAL.st`` changed in a copy, the rest in the cache) and cached (a new
process loading it all from the cache). ``engine`` says what ran the scans (``C`` or
``numba``). The last line printed is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from hil_bench.links import SilLink, SoftPlcLink
from hil_bench.runner import run
from hil_bench.scenario import load_scenario
from plc.frames import FrameLayout
from plc.reference import Regulator
from plc.softplc import compile_st
from plc.softplc.compile_cache import ENV_DIR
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
    layout = FrameLayout(tags)
    frames: list[dict[str, float]] = []
    run(vessel, SilLink(), tags, seconds, 0.05, (0.0, 0.0, 0.0),
        [lambda t, v, i, o: frames.append(layout.named_inputs(i))])  # fmt: skip
    return frames


CACHED_COMPILE = """
import sys, time
from plc.softplc import compile_st
if sys.argv[1] == "numba":
    from plc.softplc.numba_helpers import _r32
    _r32(1.0)  # numba's own start-up, paid once by any process using it (the vessel's kernels)
t = time.perf_counter()
compile_st(sys.argv[2]).instance("DP_MAIN", cycle_ms=50)
print(time.perf_counter() - t)
"""
EDITED_FB = "FB_FAL.st"


def timed_compile(st: Path) -> tuple[float, str]:
    """Seconds to compile and instantiate the regulator in ``st`` on the compiled backend,
    and the engine that runs it."""
    t0 = time.perf_counter()
    project = compile_st(st)
    project.instance("DP_MAIN", cycle_ms=50)
    seconds = time.perf_counter() - t0
    if project.backend != "compiled":
        raise SystemExit(f"the compiled backend did not compile: {project.fallback}")
    return seconds, project.engine


def copy_of_st(folder: Path) -> Path:
    """A copy of ``plc/st`` in ``folder``."""
    st = folder / "st"
    st.mkdir()
    for path in Path("plc/st").glob("*.st"):
        (st / path.name).write_bytes(path.read_bytes())
    return st


def edit_one_fb(st: Path) -> None:
    """Change one REAL constant of :data:`EDITED_FB` in ``st``, as an engineer would."""
    path = st / EDITED_FB
    text = path.read_text(encoding="utf-8")
    edited = re.sub(r"REAL#(\d+)\.(\d+)", r"REAL#\1.\g<2>1", text, count=1)
    if edited == text:
        raise SystemExit(f"no REAL# constant to change in {EDITED_FB}")
    path.write_text(edited, encoding="utf-8")


def compile_times() -> dict[str, float | str]:
    """The compile of a copy of the regulator with an empty compile cache, again after an
    edit to one FB of it, and in a new process from the cache (seconds), with the engine."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, ENV_DIR: cache}
        os.environ[ENV_DIR] = cache
        st = copy_of_st(Path(cache))
        try:
            cold_s, engine = timed_compile(st)
            edit_one_fb(st)
            recompile_s, _ = timed_compile(st)
        finally:
            del os.environ[ENV_DIR]
        out = subprocess.run([sys.executable, "-c", CACHED_COMPILE, engine, str(st)], env=env,
                             check=True, capture_output=True, text=True).stdout  # fmt: skip
    return {"engine": engine, "compile_s": round(cold_s, 3),
            "recompile_one_pou_s": round(recompile_s, 3),
            "compile_cached_s": round(float(out.split()[-1]), 3)}  # fmt: skip


def timed_us(frames: list[dict], before, timed) -> np.ndarray:
    """Microseconds of ``timed(frame)`` for each frame, ``before(frame)`` untimed first."""
    us = np.empty(len(frames))
    clock = time.perf_counter
    for k, frame in enumerate(frames):
        before(frame)
        a = clock()
        timed(frame)
        us[k] = (clock() - a) * 1e6
    return us


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sim-s", type=float, default=600.0, help="recorded simulated seconds")
    args = parser.parse_args()
    frames = record_inputs(args.sim_s)
    tags = load_tags()
    compiles = compile_times()
    figures = {}
    for backend in ("compiled", "python"):
        project = compile_st("plc/st", backend=backend)
        instance = project.instance("DP_MAIN", cycle_ms=50)
        program = TaggedProgram(instance, tags)
        stepped = TaggedProgram(project.instance("DP_MAIN", cycle_ms=50), tags)
        figures[backend] = (
            timed_us(frames, program.write, lambda frame, scan=instance.scan: scan()),
            timed_us(frames, lambda frame: None, stepped.step),
        )
    ref = Regulator()
    ref_us = timed_us(frames, lambda frame: None, ref.step)
    link = SoftPlcLink(tags, TaskConfig(cycle_ms=50))
    layout = FrameLayout(tags)
    arrays = [np.array([frame[name] for name in layout.inputs]) for frame in frames]
    times = iter(range(1, len(frames) + 1))
    link_us = timed_us(arrays, lambda frame: None,
                       lambda a: link.exchange_frame(next(times) * 0.05, a, layout))  # fmt: skip

    def p(values: np.ndarray, q: float = 50) -> float:
        return round(float(np.percentile(values, q)), 2)

    scan, step = figures["compiled"]
    scan_py, step_py = figures["python"]
    p50_ref = p(ref_us)
    print(f"{len(frames)} scans of the paper's case; compiled scan p50 {p(scan)} us, "
          f"python {p(scan_py)} us, reference step {p50_ref} us")  # fmt: skip
    print(
        json.dumps(
            {
                "backend": link.backend,
                "st_scan_us_p50": p(scan),
                "st_scan_us_p99": p(scan, 99),
                "st_scan_python_us_p50": p(scan_py),
                "st_step_us_p50": p(step),
                "st_step_python_us_p50": p(step_py),
                "reference_step_us_p50": p50_ref,
                "reference_step_us_p99": p(ref_us, 99),
                "compiled_to_reference": round(p(scan) / p50_ref, 3),
                "python_to_reference": round(p(scan_py) / p50_ref, 3),
                "st_exchange_us_p50": p(link_us),
                **compiles,
                "scans": len(frames),
            }
        )
    )


if __name__ == "__main__":
    main()
