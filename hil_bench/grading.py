"""Grading a run against its criteria: the verdict and a metric per criterion.

The :class:`Grader` takes the log's rows block by block, as the recorder writes
them or as they are read back from a run folder, so a finished run and one that
was killed are graded the same way, and memory stays flat with the run's length
(only the errors after settling and the step timing are kept, as float32).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from hil_bench.criteria import Criteria
from hil_bench.faults import FAULT_KINDS

PASSING = ("PASS", "XFAIL")
"""Verdicts of a run that did what its scenario says: met the criteria, or lost station
keeping where the scenario predicts it."""
STATION_KEEPING = ("position_max_m", "position_p95_m", "heading_max_deg")
LIMIT_MARGIN = 1.001
"""Set-points and loads may exceed their rating by this factor (float32 and rounding)."""


def first_fault_s(events: Sequence[tuple[float, str, str]]) -> float:
    """Time of the first fault event (s); 0 if there is none."""
    return min((t for t, kind, _ in events if kind in FAULT_KINDS), default=0.0)


class _Series:
    """A column's values kept as float32, in growing chunks."""

    def __init__(self) -> None:
        self.parts: list[np.ndarray] = []

    def add(self, x: np.ndarray) -> None:
        x = x[np.isfinite(x)]
        if len(x):
            self.parts.append(x.astype(np.float32))

    def values(self) -> np.ndarray:
        return np.concatenate(self.parts) if self.parts else np.empty(0, np.float32)


class _Worst:
    """The largest value seen and when."""

    def __init__(self) -> None:
        self.value = -math.inf
        self.at_s: float | None = None

    def add(self, t: np.ndarray, x: np.ndarray) -> None:
        if len(x) and np.isfinite(x).any():
            k = int(np.nanargmax(x))
            if x[k] > self.value:
                self.value, self.at_s = float(x[k]), float(t[k])


class _Count:
    """How many samples a condition held, and when first."""

    def __init__(self) -> None:
        self.n = 0
        self.at_s: float | None = None

    def add(self, t: np.ndarray, on: np.ndarray) -> None:
        n = int(on.sum())
        if n and self.at_s is None:
            self.at_s = float(t[np.argmax(on)])
        self.n += n


class _Outages:
    """Spans where a flag is off: how many, the first start, and their total length (s)."""

    def __init__(self) -> None:
        self.losses = 0
        self.first_s: float | None = None
        self.dead_s = 0.0
        self.lost_at_s: float | None = None
        self._before = True

    def add(self, t: np.ndarray, on: np.ndarray) -> None:
        prev = np.concatenate(([self._before], on[:-1]))
        for k in np.flatnonzero(on != prev):
            if on[k]:
                self.dead_s += float(t[k]) - self.lost_at_s
                self.lost_at_s = None
            else:
                self.losses += 1
                self.lost_at_s = float(t[k])
                if self.first_s is None:
                    self.first_s = self.lost_at_s
        self._before = bool(on[-1])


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
    """

    def __init__(
        self,
        columns: Sequence[str],
        criteria: Criteria,
        vessel: Mapping,
        alarms: Mapping[str, str],
        faults_from_s: float = 0.0,
    ) -> None:
        col = {name: k for k, name in enumerate(columns)}
        self.criteria = criteria
        self.faults_from_s = faults_from_s
        self._t = col["t_s"]
        self._pos = col["error.position_m"]
        self._head = col["error.heading_deg"]
        limits = []
        for th in vessel["thrusters"]:
            name = (
                f"cmd.{th['name']}_rpm_sp"
                if th["kind"] == "azimuth"
                else (f"cmd.{th['name']}_pitch_sp_pct")
            )
            limits.append((name, th["max_rpm"] if th["kind"] == "azimuth" else 100.0))
        limits += [(f"power.{g['name']}_load_kw", g["rated_kw"]) for g in vessel["generators"]]
        self._limits = [(col[n], lim * LIMIT_MARGIN) for n, lim in limits if n in col]
        self._watchdog = col.get(f"plc.{alarms.get('watchdog', '')}")
        self._stopped = col.get("plc.SYS.xStopped")
        self._invalid = col.get("link.invalid_outputs")
        self._alive = col.get("link.alive")
        self._missed = col.get("link.missed")
        self._watchdog_before: bool | None = None
        self._alarms = {a: col.get(f"plc.{alarms[a]}") for a in criteria.expected_alarms}
        self._timing = {
            n: col[n]
            for n in ("timing.lateness_ms", "timing.compute_ms", "timing.rtt_ms")
            if n in col
        }
        self._maxima = {
            n: col[n] for n in ("plc.SYS.rCycleMaxMs", "plc.SYS.udiOverruns") if n in col
        }
        self.rows = 0
        self.last_t_s = math.nan
        self._errors = (_Series(), _Series())
        self._worst = (_Worst(), _Worst())
        self._violations = _Count()
        self._tripped = _Count()
        self._invalid_total = 0.0
        self._invalid_first_s: float | None = None
        self._link = _Outages()
        self._missed_total = 0
        self._raised = {a: _Count() for a in criteria.expected_alarms}
        self._series = {n: _Series() for n in self._timing}
        self._max = dict.fromkeys(self._maxima, -math.inf)

    def feed(self, block: np.ndarray) -> None:
        """Take the next rows of the log (rows × columns)."""
        if not len(block):
            return
        t = block[:, self._t]
        self.rows += len(block)
        self.last_t_s = round(float(t[-1]), 6)
        after = t >= self.criteria.settle_s - 1e-9
        ta = t[after]
        for k, column in enumerate((self._pos, self._head)):
            x = np.abs(block[after, column])
            self._errors[k].add(x)
            self._worst[k].add(ta, x)
        bad = np.zeros(len(t), dtype=bool)
        for column, limit in self._limits:
            bad |= np.abs(np.nan_to_num(block[:, column])) > limit
        self._violations.add(t, bad)
        self._tripped.add(t, self._trips(block))
        if self._invalid is not None:  # a running count of set-points not applied
            x = np.nan_to_num(block[:, self._invalid])
            if x[-1] > self._invalid_total:
                if self._invalid_first_s is None:
                    self._invalid_first_s = float(t[np.argmax(x > 0)])
                self._invalid_total = float(x[-1])
        if self._alive is not None:
            self._link.add(t, np.nan_to_num(block[:, self._alive], nan=1.0) > 0.5)
        if self._missed is not None and np.isfinite(block[-1, self._missed]):
            self._missed_total = int(block[-1, self._missed])
        since = t >= self.faults_from_s - 1e-9
        for name, column in self._alarms.items():
            if column is not None:
                self._raised[name].add(t, since & (np.nan_to_num(block[:, column]) > 0.5))
        for name, column in self._timing.items():
            self._series[name].add(block[:, column])
        for name, column in self._maxima.items():
            x = block[:, column]
            if np.isfinite(x).any():
                self._max[name] = max(self._max[name], float(np.nanmax(x)))

    def _trips(self, block: np.ndarray) -> np.ndarray:
        """Samples where the watchdog alarm rises, or the PLC task is stopped.

        An alarm standing at the first sample is the PLC's state before the bench
        connected (no heartbeat yet), not a trip.
        """
        trip = np.zeros(len(block), dtype=bool)
        if self._watchdog is not None:
            on = np.nan_to_num(block[:, self._watchdog]) > 0.5
            before = self._watchdog_before if self._watchdog_before is not None else on[0]
            trip |= on & ~np.concatenate(([before], on[:-1]))
            self._watchdog_before = bool(on[-1])
        if self._stopped is not None:
            trip |= np.nan_to_num(block[:, self._stopped]) > 0.5
        return trip

    def result(self) -> tuple[str, list[dict]]:
        """The verdict and the criteria rows.

        Returns
        -------
        verdict : str
            ``PASS``; ``FAIL``; ``XFAIL`` when station keeping was lost as the
            scenario predicts (``expect: fail``) and everything else held; ``XPASS``
            when it was predicted lost and held.
        rows : list of dict
            ``name``, ``limit``, ``value``, ``at_s`` (time of the worst value) and
            ``passed``.
        """
        c = self.criteria
        pos, head = self._worst
        p95 = self._errors[0].values()
        p95 = float(np.percentile(p95, 95)) if len(p95) else math.nan
        rows = [
            _row("position_max_m", c.position_max_m, pos.value, pos.at_s),
            _row("position_p95_m", c.position_p95_m, p95, None),
            _row("heading_max_deg", c.heading_max_deg, head.value, head.at_s),
        ]
        if c.thrusters_within_limits:
            rows.append(
                _row(
                    "thrusters_within_limits",
                    None,
                    self._violations.n,
                    self._violations.at_s,
                    self._violations.n == 0,
                )
            )
        if c.no_watchdog_trip:
            rows.append(
                _row(
                    "no_watchdog_trip",
                    None,
                    self._tripped.n,
                    self._tripped.at_s,
                    self._tripped.n == 0,
                )
            )
        if c.valid_commands:
            n = self._invalid_total
            rows.append(_row("valid_commands", None, n, self._invalid_first_s, n == 0))
        if c.plc_link_held:
            losses = self._link.losses
            rows.append(_row("plc_link_held", None, losses, self._link.first_s, losses == 0))
        for name, raised in self._raised.items():
            rows.append(_row(f"alarm {name}", None, int(raised.n > 0), raised.at_s, raised.n > 0))
        return _verdict(rows, c.expect), rows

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
        """Step lateness, exchange round trip and PLC cycle figures (ms) from the log."""

        def stat(name: str, fn) -> float | None:
            x = self._series[name].values() if name in self._series else np.empty(0)
            return float(fn(x)) if len(x) else None

        def peak(name: str) -> float | None:
            x = self._max.get(name, -math.inf)
            return x if math.isfinite(x) else None

        return {
            "lateness_p99_ms": stat("timing.lateness_ms", lambda x: np.percentile(x, 99)),
            "lateness_max_ms": stat("timing.lateness_ms", np.max),
            "compute_mean_ms": stat("timing.compute_ms", np.mean),
            "rtt_p50_ms": stat("timing.rtt_ms", np.median),
            "rtt_p99_ms": stat("timing.rtt_ms", lambda x: np.percentile(x, 99)),
            "plc_cycle_max_ms": peak("plc.SYS.rCycleMaxMs"),
            "plc_overruns": peak("plc.SYS.udiOverruns"),
        }


def _row(name: str, limit, value, at_s, passed: bool | None = None) -> dict:
    value = float(value) if value is not None else math.nan
    if passed is None:  # a limit on a worst value; no value (nothing after settling) fails
        passed = math.isfinite(value) and value <= limit
    return {
        "name": name,
        "limit": limit,
        "value": value if math.isfinite(value) else None,
        "at_s": None if at_s is None else round(at_s, 6),
        "passed": bool(passed),
    }


def _verdict(rows: list[dict], expect: str) -> str:
    holds = all(r["passed"] for r in rows if r["name"] in STATION_KEEPING)
    rest = all(r["passed"] for r in rows if r["name"] not in STATION_KEEPING)
    if expect == "fail":
        return ("XPASS" if holds else "XFAIL") if rest else "FAIL"
    return "PASS" if holds and rest else "FAIL"
