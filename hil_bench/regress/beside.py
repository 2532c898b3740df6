"""What this process does while the suite's workers start and run a regression's runs.

The suite's client only waits for the runs, so a thread of this process can work beside
them: it compiles each program the runs load once, into the compile cache they load it
from (each worker would otherwise compile a new version at its first run, all at once),
then makes the quasi-static studies.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Sequence
from typing import TypeVar

from hil_bench.regress.runs import PlannedRun

T = TypeVar("T")


def in_background(work: Callable[[], T]) -> Callable[[], T]:
    """``work`` started on a thread of its own (a daemon: Ctrl-C does not wait for it); the
    callable returned waits for its result and raises what it raised."""
    box: dict[str, object] = {}

    def target() -> None:
        try:
            box["result"] = work()
        except BaseException as exc:  # handed to the waiter, whatever it was
            box["error"] = exc

    thread = threading.Thread(target=target, name="regress-beside", daemon=True)
    thread.start()

    def result() -> T:
        thread.join()
        if "error" in box:
            raise box["error"]
        return box["result"]

    return result


def build_programs(runs: Sequence[PlannedRun]) -> None:
    """Compile each ST program of ``runs`` (by folder, dialect and backend) into the compile
    cache; one that does not compile is left to its runs to report."""
    from plc.softplc import StError, compile_st

    programs = {(str(r.scenario.st_path), r.scenario.plc.dialect, r.scenario.plc.backend)
                for r in runs if r.scenario.kind.runs_st}  # fmt: skip
    for st, dialect, backend in sorted(programs):
        with contextlib.suppress(StError):
            compile_st(st, dialect, backend)


def beside_runs(runs: Sequence[PlannedRun], study: Callable[[], T] | None) -> T | None:
    """:func:`build_programs` of ``runs``, then ``study`` if given: its result."""
    build_programs(runs)
    return None if study is None else study()
