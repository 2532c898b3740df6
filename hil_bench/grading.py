"""Grading a run against its criteria: the verdict and the rows of each criterion.

The :class:`Grader` takes the log's rows block by block, and the run's events, as the
recorder writes them or as they are read back from a run folder, so a finished run and
one that was killed are graded the same way. Each criterion (:mod:`hil_bench.criteria`) keeps
its own state; percentiles come from bounded sketches, so memory stays flat with
the run's length.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from hil_bench.criteria import Criteria, Log, Outages, Rows
from hil_bench.faults import FAULT_KINDS
from hil_bench.plc_cycle import RunCycle
from hil_bench.quantiles import QuantileSketch

PASSING = ("PASS", "XFAIL")
"""Verdicts of a run that did what its scenario says: met the criteria, or lost station
keeping where the scenario predicts it."""
TIMING = ("timing.lateness_ms", "timing.compute_ms", "timing.rtt_ms")


def first_fault_s(events: Sequence[tuple[float, str, str]]) -> float:
    """Time of the first fault event (s); 0 if there is none."""
    return min((t for t, kind, _ in events if kind in FAULT_KINDS), default=0.0)


class Grader:
    """Accumulates a run's log and grades it.

    Parameters
    ----------
    columns : sequence of str
        The log's column names, in order.
    criteria : Criteria
    vessel : mapping
        ``thrusters`` (``name``, ``kind``, ``max_rpm``) and ``generators`` (``name``,
        ``rated_kw``), as in ``run.json``.
    alarms : mapping
        Alarm name to its PLC tag.
    faults_from_s : float
        Expected alarms count from this time on (the first fault).
    speed : float, optional
        The wall-clock factor of a HIL run; None (fast time) leaves ``realtime_held``
        not graded.
    status : mapping, optional
        Runtime status name (``scans``, ``stopped``) to its PLC tag (the tag file's
        ``status:`` roles, ``run.json``'s ``roles.status``).
    """

    def __init__(
        self,
        columns: Sequence[str],
        criteria: Criteria,
        vessel: Mapping,
        alarms: Mapping[str, str],
        faults_from_s: float = 0.0,
        speed: float | None = None,
        status: Mapping[str, str] | None = None,
    ) -> None:
        col = {name: k for k, name in enumerate(columns)}
        self.criteria = criteria
        self.speed = speed
        status = dict(status or {})
        log = Log(col, vessel, alarms, criteria.settle_s, faults_from_s, speed, status)
        self._items = [c.fresh(log) for c in criteria.items]
        self._t = col["t_s"]
        self._alive = col.get("link.alive")
        self._missed = col.get("link.missed")
        self._link = Outages()
        self._missed_total = 0
        self._timing = {n: col[n] for n in TIMING if n in col}
        self._sketch = {n: QuantileSketch() for n in self._timing}
        self._cycle = RunCycle(col, status)
        self.rows = 0
        self.last_t_s = math.nan

    def feed(self, block: np.ndarray) -> None:
        """Take the next rows of the log (rows × columns)."""
        if not len(block):
            return
        t = block[:, self._t]
        self.rows += len(block)
        self.last_t_s = round(float(t[-1]), 6)
        rows = Rows(block, t, t >= self.criteria.settle_s - 1e-9)
        for c in self._items:
            c.feed(rows)
        if self._alive is not None:
            self._link.add(t, np.nan_to_num(block[:, self._alive], nan=1.0) > 0.5)
        if self._missed is not None and np.isfinite(block[-1, self._missed]):
            self._missed_total = int(block[-1, self._missed])
        for name, column in self._timing.items():
            self._sketch[name].add(block[:, column])
        self._cycle.feed(block)

    def event(self, t_s: float, kind: str, detail: str) -> None:
        """Take an event of the run (``events.csv``: time (s), kind, detail), as the bench
        logs it or as it is read back; the criteria that watch a PLC state count it."""
        for c in self._items:
            c.event(t_s, kind, detail)

    def result(self) -> tuple[str, list[dict]]:
        """The verdict and the criteria rows.

        Returns
        -------
        verdict : str
            ``PASS``; ``FAIL``; ``XFAIL`` when station keeping was lost as the
            scenario predicts (``expect: fail``) and everything else held; ``XPASS``
            when it was predicted lost and held. Rows not graded count neither way.
        rows : list of dict
            ``name``, ``limit``, ``value``, ``at_s`` (time of the worst value or the
            first breach), ``passed`` (None: not graded) and, where there is more to say,
            ``note``.
        """
        holds, rest = True, True
        rows: list[dict] = []
        for c in self._items:
            mine = c.rows()
            ok = all(r["passed"] is not False for r in mine)
            if c.station_keeping:
                holds &= ok
            else:
                rest &= ok
            rows += mine
        if self.criteria.expect == "fail":
            return ("XPASS" if holds else "XFAIL") if rest else "FAIL", rows
        return "PASS" if holds and rest else "FAIL", rows

    def link(self) -> dict[str, float | int | None]:
        """The PLC link's health from the log: exchanges that brought no fresh outputs
        (within the link's tolerance, the last good outputs stood), and the outages beyond
        it (the PLC declared lost, its commands not applied) with their total length (s)."""
        out = self._link
        dead_s = out.dead_s + (self.last_t_s - out.lost_at_s if out.lost_at_s is not None else 0.0)
        return {
            "missed_exchanges": self._missed_total,
            "losses": out.losses,
            "first_loss_s": out.first_s,
            "lost_s": round(dead_s, 6),
        }

    def timing(self) -> dict[str, float | None]:
        """Step lateness (the schedule lag), compute time, exchange round trip and PLC cycle
        figures (ms) from the log, and the wall-clock factor (None in fast time).

        Percentiles come from :class:`QuantileSketch` (within its 0.5 %); extremes and
        means are exact. The PLC's scans, overruns and cycle times are over the run
        (:class:`hil_bench.plc_cycle.RunCycle`), not since the PLC started.
        """

        def stat(name: str, how: str, q: float = 0.0) -> float | None:
            s = self._sketch.get(name)
            if s is None or not s.n:
                return None
            return {"max": s.high, "mean": s.mean(), "q": s.percentile(q)}[how]

        return {
            "speed": self.speed,
            "lateness_p99_ms": stat("timing.lateness_ms", "q", 99.0),
            "lateness_max_ms": stat("timing.lateness_ms", "max"),
            "compute_mean_ms": stat("timing.compute_ms", "mean"),
            "compute_p99_ms": stat("timing.compute_ms", "q", 99.0),
            "rtt_p50_ms": stat("timing.rtt_ms", "q", 50.0),
            "rtt_p99_ms": stat("timing.rtt_ms", "q", 99.0),
            **self._cycle.result(),
        }


def wallclock_speed(meta: Mapping) -> float | None:
    """The wall-clock factor of the run ``meta`` (``run.json``) describes; None in fast time."""
    return float(meta["link_speed"]) if meta.get("mode") == "HIL" else None
