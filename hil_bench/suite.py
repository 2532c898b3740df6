"""Many scenarios in one go, as tasks on dask.distributed (:mod:`hil_bench.cluster`).

Each scenario is one task on the suite's cluster (an embedded LocalCluster, one
single-threaded worker process per core, or an existing scheduler), or all of them in
this process one after the other (``serial``). Targets of their own (in process, or a
soft-PLC each run starts) run side by side. Runs against a network PLC hold it one at a
time: a run takes the cluster-wide semaphore of the host its target occupies
(:meth:`~hil_bench.targets.Target.plc_host`) before it starts, waiting for it off the
worker's thread so that other scenarios run meanwhile; suites of other clients on the same
scheduler wait too.
"""

from __future__ import annotations

import dataclasses
import glob
import math
import os
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

from dpkit.yamlfile import ParameterError
from hil_bench.cluster import SERIAL, Cluster
from hil_bench.junit import INVALID, CaseResult
from hil_bench.scenario import Scenario
from hil_bench.session import run_scenario
from hil_bench.targets import BrokenRunError
from plc.softplc.errors import StError

PLC_SEMAPHORE = "hil-bench-plc-{host}"
"""The name of a network PLC's semaphore on the scheduler."""


class SuiteInterrupted(KeyboardInterrupt):
    """Ctrl-C during a suite; ``results`` holds the cases done, in the suite's order."""

    def __init__(self, results: list[CaseResult]) -> None:
        super().__init__()
        self.results = results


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


def invalid_case(name: str, source: str, target: str, exc: Exception) -> CaseResult:
    """An INVALID case: a scenario that could not be loaded, or whose ST could not be
    compiled; its message is ``exc``'s on one line, beginning with the scenario file."""
    message = " ".join(str(exc).split())
    if not message.startswith(source):
        message = f"{source}: {message}"
    return CaseResult(name, source, target, INVALID, 0.0, message)


def load_suite(
    files: Sequence[Path], load: Callable[[Path], Scenario]
) -> list[Scenario | CaseResult]:
    """Each of ``files`` as ``load`` reads it, in order; a file it refuses (a
    :class:`ParameterError`) is an INVALID case in its place, so that the others run."""
    out: list[Scenario | CaseResult] = []
    for path in files:
        try:
            out.append(load(path))
        except ParameterError as exc:
            out.append(invalid_case(path.stem, str(path), "", exc))
    return out


def case_of(
    scenario: Scenario,
    summary: dict,
    wall_s: float,
    folder: Path,
    span: tuple[float, float] = (math.nan, math.nan),
) -> CaseResult:
    """A graded run as a suite case: its verdict, the criteria it missed, and when it ran
    (``span``: start and end, s since the epoch)."""
    missed = ", ".join(r["name"] for r in summary["criteria"] if r["passed"] is False)
    return CaseResult(scenario.name, scenario.source, scenario.target, summary["verdict"],
                      wall_s, missed, str(folder), *span)  # fmt: skip


def run_case(
    scenario: Scenario, out: Path, speed: float | None = None, report: bool = True
) -> CaseResult:
    """Run one scenario of a suite into ``out`` (drawing its report if ``report``); a broken
    run, or a program that does not compile, is a result, not an exception."""
    began = time.time()
    start = time.perf_counter()
    try:
        result = run_scenario(scenario, out, speed=speed, report=report)
    except (ParameterError, StError) as exc:
        return invalid_case(scenario.name, scenario.source, scenario.target, exc)
    except BrokenRunError as exc:
        wall = time.perf_counter() - start
        return CaseResult(scenario.name, scenario.source, scenario.target, "BROKEN", wall,
                          str(exc), "", began, time.time())  # fmt: skip
    span = (began, time.time())
    return case_of(scenario, result.summary, time.perf_counter() - start, result.folder, span)


def run_task(
    scenario: Scenario, out: Path, speed: float | None, plc: str | None, report: bool = True
) -> CaseResult:
    """:func:`run_case` as a task on a worker, holding the semaphore of ``plc`` if given."""
    from distributed import Semaphore, rejoin, secede

    from plc.softplc.cli import quiet_protocol_libraries

    quiet_protocol_libraries()
    if plc is None:
        return run_case(scenario, out, speed, report)
    hold = Semaphore(max_leases=1, name=PLC_SEMAPHORE.format(host=plc))
    secede()  # the wait for the PLC leaves the worker's thread to other scenarios
    hold.acquire()
    try:
        rejoin()
        return run_case(scenario, out, speed, report)
    finally:
        hold.release()


def run_suite(
    scenarios: Sequence[Scenario | CaseResult],
    out: Path,
    speed: float | None = None,
    workers: int | None = None,
    on_done: Callable[[CaseResult], None] | None = None,
    scheduler: str | None = None,
    folders: Sequence[Path] | None = None,
    report: bool = True,
) -> list[CaseResult]:
    """Run ``scenarios`` into ``out/<k>-<name>`` (or ``folders``); the results in the order
    given.

    Parameters
    ----------
    scenarios : sequence of Scenario or CaseResult
        What to run; a :class:`CaseResult` in it (an INVALID case of :func:`load_suite`)
        is a result already, told to ``on_done`` first.
    speed : float, optional
        Real-time factor of every run (see :func:`~hil_bench.session.run_scenario`).
    workers : int, optional
        LocalCluster worker processes (default: one per core, at most one per scenario).
    on_done : callable, optional
        Told of each case as it finishes.
    scheduler : str, optional
        ``tcp://HOST:PORT`` of a running scheduler, or ``serial`` for this process;
        default: an embedded LocalCluster.
    folders : sequence of Path, optional
        The run folder of each scenario, in order (a campaign names them by the hash of
        their inputs); default ``out/<k>-<name>``.
    report : bool
        Draw each run's ``report.html`` (a campaign's runs draw none: ``hil-bench report``).

    Raises
    ------
    SuiteInterrupted
        On Ctrl-C, with the cases done; runs under way are stopped.
    """
    results: dict[int, CaseResult] = {}

    def folder(k: int) -> Path:
        if folders is not None:
            return Path(folders[k])
        return Path(out) / f"{k:02d}-{scenarios[k].name}"

    def done(k: int, case: CaseResult) -> None:
        if case.folder:  # as the caller named it (a worker was given it whole)
            case = dataclasses.replace(case, folder=str(folder(k)))
        results[k] = case
        if on_done is not None:
            on_done(case)

    def in_order() -> list[CaseResult]:
        return [results[k] for k in sorted(results)]

    pending = {k: s for k, s in enumerate(scenarios) if isinstance(s, Scenario)}
    for k, case in enumerate(scenarios):
        if isinstance(case, CaseResult):
            done(k, case)
    try:
        if scheduler == SERIAL:
            for k, s in pending.items():
                done(k, run_case(s, folder(k), speed, report))
        elif pending:
            _on_cluster(pending, folder, speed, workers, scheduler, done, report)
    except KeyboardInterrupt:
        raise SuiteInterrupted(in_order()) from None
    return in_order()


def _on_cluster(
    scenarios: dict[int, Scenario],
    folder: Callable[[int], Path],
    speed: float | None,
    workers: int | None,
    scheduler: str | None,
    done: Callable[[int, CaseResult], None],
    report: bool = True,
) -> None:
    """Every scenario ``k`` as a task in ``folder(k)``; ``done(k, case)`` as each finishes."""
    from distributed import KilledWorker, as_completed

    n_local = max(1, min(len(scenarios), workers or os.cpu_count() or 1))
    cluster = Cluster(scheduler, n_local)
    try:
        futures = {
            cluster.client.submit(
                run_task, s, folder(k).resolve(), speed, s.kind.plc_host(), report, pure=False,
                key=f"scenario-{k:02d}-{s.name}-{time.time_ns()}",
            ): k
            for k, s in scenarios.items()
        }  # fmt: skip
        for future in as_completed(futures):
            k = futures[future]
            try:
                case = future.result()
            except KilledWorker as exc:  # its worker died under it, again and again
                s = scenarios[k]
                case = CaseResult(s.name, s.source, s.target, "BROKEN", 0.0,
                                  f"the worker running it died: {exc}")  # fmt: skip
            done(k, case)
    finally:
        cluster.close()


def iter_cases(results: list[CaseResult]) -> Iterator[tuple[str, str, str, float, str]]:
    """Rows for the suite table."""
    for c in results:
        yield c.name, c.target, c.verdict, c.wall_s, c.folder or c.message
