"""Many scenarios in one go: fast-time runs in parallel on the available cores, wall-clock
runs one after the other."""

from __future__ import annotations

import glob
import multiprocessing
import os
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from hil_bench.junit import CaseResult
from hil_bench.scenario import Scenario
from hil_bench.session import run_scenario
from hil_bench.targets import BrokenRunError, mode_of
from vessel_model.yamlfile import ParameterError


def scenario_files(pattern: str) -> list[Path]:
    """The scenario files a folder holds (``*.yaml``), or that a glob matches, sorted.

    Raises
    ------
    ParameterError
        If nothing matches.
    """
    p = Path(pattern)
    files = sorted(p.glob("*.yaml")) if p.is_dir() else sorted(Path(f) for f in glob.glob(pattern))
    if not files:
        raise ParameterError(f"{pattern}: no scenario files (*.yaml) there")
    return files


def _failed(summary: dict) -> str:
    bad = [r["name"] for r in summary["criteria"] if not r["passed"]]
    return ", ".join(bad)


def run_case(scenario: Scenario, out: Path, speed: float | None = None) -> CaseResult:
    """Run one scenario of a suite into ``out``; a broken run is a result, not an exception."""
    start = time.perf_counter()
    try:
        result = run_scenario(scenario, out, speed=speed)
    except BrokenRunError as exc:
        wall = time.perf_counter() - start
        return CaseResult(scenario.name, scenario.source, scenario.target, "BROKEN", wall, str(exc))
    s = result.summary
    wall = time.perf_counter() - start
    return CaseResult(
        scenario.name,
        scenario.source,
        scenario.target,
        s["verdict"],
        wall,
        _failed(s),
        str(result.folder),
    )


def _worker_init() -> None:
    from plc.softplc.cli import quiet_protocol_libraries

    quiet_protocol_libraries()


def run_suite(
    scenarios: list[Scenario],
    out: Path,
    speed: float | None = None,
    workers: int | None = None,
    on_done: Callable[[CaseResult], None] | None = None,
) -> list[CaseResult]:
    """Run ``scenarios`` into ``out/<name>``, in the order given in the result.

    Fast-time (SIL and SIL-ST) runs share ``workers`` processes (one per core by
    default); HIL runs follow one at a time, since they hold the wall clock.
    """
    fast = [s for s in scenarios if mode_of(s.target) != "HIL" and speed is None]
    paced = [s for s in scenarios if s not in fast]
    results: dict[int, CaseResult] = {}

    def folder(s: Scenario) -> Path:
        return out / f"{scenarios.index(s):02d}-{s.name}"

    def done(s: Scenario, case: CaseResult) -> None:
        results[scenarios.index(s)] = case
        if on_done is not None:
            on_done(case)

    n = min(len(fast), workers or os.cpu_count() or 1)
    if n > 1:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(n, mp_context=ctx, initializer=_worker_init) as pool:
            futures = {pool.submit(run_case, s, folder(s)): s for s in fast}
            for f in as_completed(futures):
                done(futures[f], f.result())
    else:
        paced = fast + paced
    for s in paced:
        done(s, run_case(s, folder(s), speed))
    return [results[k] for k in sorted(results)]


def iter_cases(results: list[CaseResult]) -> Iterator[tuple[str, str, str, float, str]]:
    """Rows for the suite table."""
    for c in results:
        yield c.name, c.target, c.verdict, c.wall_s, c.folder or c.message
