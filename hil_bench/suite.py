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

from dpkit.yamlfile import ParameterError
from hil_bench.junit import CaseResult
from hil_bench.scenario import Scenario
from hil_bench.session import run_scenario
from hil_bench.targets import BrokenRunError, mode_of


def scenario_files(pattern: str) -> list[Path]:
    """The scenario files a folder holds (``*.yaml``, in its subfolders too, as pytest
    searches), or that a glob matches, sorted.

    Raises
    ------
    ParameterError
        If nothing matches.
    """
    p = Path(pattern)
    files = sorted(p.rglob("*.yaml")) if p.is_dir() else sorted(Path(f) for f in glob.glob(pattern))
    if not files:
        raise ParameterError(f"{pattern}: no scenario files (*.yaml) there")
    return files


def case_of(scenario: Scenario, summary: dict, wall_s: float, folder: Path) -> CaseResult:
    """A graded run as a suite case: its verdict, and the criteria it missed."""
    missed = ", ".join(r["name"] for r in summary["criteria"] if r["passed"] is False)
    return CaseResult(scenario.name, scenario.source, scenario.target, summary["verdict"],
                      wall_s, missed, str(folder))  # fmt: skip


def run_case(scenario: Scenario, out: Path, speed: float | None = None) -> CaseResult:
    """Run one scenario of a suite into ``out``; a broken run is a result, not an exception."""
    start = time.perf_counter()
    try:
        result = run_scenario(scenario, out, speed=speed)
    except BrokenRunError as exc:
        wall = time.perf_counter() - start
        return CaseResult(scenario.name, scenario.source, scenario.target, "BROKEN", wall, str(exc))
    return case_of(scenario, result.summary, time.perf_counter() - start, result.folder)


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
    fast = [k for k, s in enumerate(scenarios) if mode_of(s.target) != "HIL" and speed is None]
    paced = [k for k in range(len(scenarios)) if k not in fast]
    results: dict[int, CaseResult] = {}

    def folder(k: int) -> Path:
        return out / f"{k:02d}-{scenarios[k].name}"

    def done(k: int, case: CaseResult) -> None:
        results[k] = case
        if on_done is not None:
            on_done(case)

    n = min(len(fast), workers or os.cpu_count() or 1)
    if n > 1:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(n, mp_context=ctx, initializer=_worker_init) as pool:
            futures = {pool.submit(run_case, scenarios[k], folder(k)): k for k in fast}
            for f in as_completed(futures):
                done(futures[f], f.result())
    else:
        paced = fast + paced
    for k in paced:
        done(k, run_case(scenarios[k], folder(k), speed))
    return [results[k] for k in sorted(results)]


def iter_cases(results: list[CaseResult]) -> Iterator[tuple[str, str, str, float, str]]:
    """Rows for the suite table."""
    for c in results:
        yield c.name, c.target, c.verdict, c.wall_s, c.folder or c.message
