"""The scan budget: a scan that runs past its watchdog time stops, wherever it loops.

The generated code's loops pay their work (iterations) into the down-counter ``_TICK``:
a FOR its iteration count on entry (each iteration instead if an EXIT or RETURN can leave
it early; a FOR nest that cannot run more than :data:`TICK_WORK` iterations in all pays
nothing), a WHILE or REPEAT each iteration. When the counter runs out,
:meth:`ScanBudget.check` weighs the scan so far against the budget: the modelled time of
its operation counts (a unit of work costs at least one WORD operation, the loop's jump,
so even an empty loop runs the budget out), or the wall time since the scan began. A
scan past the budget raises :class:`~plc.softplc.errors.StWatchdogError` at the loop
that noticed. Counts are exact when checked, so a scan within budget never stops; one
slightly over it may finish first (checks come every :data:`TICK_WORK` units of work),
and then the task's watchdog sees its execution time as usual.
"""

from __future__ import annotations

import time

from .errors import StWatchdogError
from .runtime import Faults, Site
from .values import unpack_ops

CPU_US_PER_OP = {"PM591": {"binary": 0.002, "word": 0.004, "float": 0.004}}
"""Processing time per instruction (µs), AC500 PM59x (the paper's PM591)."""

TICK_WORK = 1024
"""Units of loop work (iterations) between two checks of the budget."""

Costs = tuple[float, float, float]
"""Per-operation times (µs) of the binary, word and float counters."""


class ScanWatchdogError(Exception):
    """A compiled scan's loop ran it past its budget (site in ``K[SITE]``)."""


def cpu_costs(cpu: str) -> Costs:
    """The per-operation times (µs) of ``cpu``, a key of :data:`CPU_US_PER_OP`."""
    costs = CPU_US_PER_OP[cpu]
    return costs["binary"], costs["word"], costs["float"]


def modelled_us(counts: tuple[int, int, int], costs: Costs) -> float:
    """Modelled execution time (µs) of (binary, word, float) operation counts."""
    return counts[0] * costs[0] + counts[1] * costs[1] + counts[2] * costs[2]


class ScanBudget:
    """The watchdog of one program instance's scans (``_watch`` in its namespace).

    Parameters
    ----------
    ns
        The instance's namespace: ``_OPS``, ``_TICK`` and ``_watch`` live there.
    faults
        The compiled project's sites (a loop's site says where it is).
    limit_ms
        The budget of one scan (ms).
    costs
        Per-operation times (µs) for modelled time, or None for wall time.
    """

    def __init__(self, ns: dict, faults: Faults, limit_ms: float, costs: Costs | None) -> None:
        self._ns = ns
        self._faults = faults
        self.limit_ms = limit_ms
        self.costs = costs
        self._work = 0
        self._start_s = 0.0
        ns["_TICK"] = TICK_WORK
        ns["_watch"] = self.check

    def begin(self) -> None:
        """A scan starts: its work and time count from zero."""
        self._ns["_TICK"] = TICK_WORK
        self._work = 0
        if self.costs is None:
            self._start_s = time.perf_counter()

    def spent_ms(self) -> float:
        """What the scan has used of its budget so far (ms)."""
        if self.costs is None:
            return (time.perf_counter() - self._start_s) * 1000.0
        ops_us = modelled_us(unpack_ops(self._ns["_OPS"]), self.costs)
        return max(ops_us, self._work * self.costs[1]) / 1000.0

    def check(self, site_id: int) -> None:
        """Called by a loop when ``_TICK`` runs out; raises past the budget."""
        ns = self._ns
        self._work += TICK_WORK - ns["_TICK"]
        ns["_TICK"] = TICK_WORK
        if self.spent_ms() <= self.limit_ms:
            return
        raise watchdog_error(self._faults.sites[site_id], self.limit_ms, self.costs)


def watchdog_error(site: Site, limit_ms: float, costs: Costs | None) -> StWatchdogError:
    """The error of a scan stopped past ``limit_ms`` at the loop of ``site``."""
    clock = "wall-clock" if costs is None else "modelled"
    return StWatchdogError(
        f"scan ran past its watchdog budget of {limit_ms:g} ms ({clock}) in a "
        f"{site.what} of {site.pou}",
        site.pou,
        site.pos.file,
        site.pos.line,
        site.pos.column,
    )
