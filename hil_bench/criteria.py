"""The DP design criteria a run is graded against, one class each.

A criterion reads its own key of a scenario's ``criteria`` section (with its default),
feeds on the log block by block (:meth:`Criterion.feed`) and gives its rows of
``summary.json`` (:meth:`Criterion.rows`). A row is passed, failed, or *not graded*
(``passed`` null, with a ``note`` saying why: a fast-time run for ``realtime_held``, a
log without the column it needs); a row not graded counts neither way. A criterion
that watches a PLC state also sees the run's events (:meth:`Criterion.event`): the bench
saw every step, the log only every ``log_interval_s``. A cell without a number (NaN) where
a criterion needs a value is a damaged row, and fails it.

Adding a criterion is one class here, one entry in :data:`CRITERIA` (the order of the
rows) and its key in the README's criteria table.
"""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar

import numpy as np

from dpkit.yamlfile import ParameterError, Section
from hil_bench.quantiles import QuantileSketch
from plc.reference.params import load_parameters
from plc.softplc.task import TaskConfig
from plc.tags import Tag, TagRoles

SETTLE_S = 300.0
HEADING_LIMIT_DEG = 15.0
EXPECTS = ("pass", "fail")
LIMIT_MARGIN = 1.001
"""Set-points and loads may exceed their rating by this factor (float32 and rounding)."""
LATE_FRACTION = 0.01
"""Default share of log intervals that may hold a step later than one PLC task cycle."""
FAST_TIME = "not graded: fast time"


def number(value: Any) -> float:
    """``value`` as a float, if it is a number (not a bool, not text).

    Raises
    ------
    TypeError
        If it is not.
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"expected a number, got {value!r}")
    return float(value)


def alarm_tags(tags: list[Tag]) -> dict[str, str]:
    """Alarm name (``posref1``) to its output tag, from the tags' ``alarm:NAME`` roles."""
    return dict(TagRoles.of(tags).alarms)


# ----------------------------------------------------------------- what criteria see
@functools.cache
def bench_watchdog_s() -> float:
    """The regulator's watchdog of the bench heartbeat, in PLC time (s), from
    ``plc/params.yaml``: a bench that stands still longer is one the PLC declares lost."""
    return load_parameters().watchdog_s


@dataclass(frozen=True)
class Defaults:
    """What a criterion's default may depend on, when a scenario is read.

    Attributes
    ----------
    duration_s : float
    lpp_m : float
        The vessel's length between perpendiculars.
    alarms : mapping
        Alarm name to its tag (the tag file's ``alarm:`` roles).
    plc : TaskConfig
        The emulated PLC task (cycle and watchdog).
    settled : bool
        The run starts settled (a pre-roll before t = 0): nothing to wait for, ``settle_s``
        is 0 by default; else the smaller of 300 s and half the run.
    """

    duration_s: float
    lpp_m: float
    alarms: Mapping[str, str]
    plc: TaskConfig
    settled: bool = False


@dataclass(frozen=True)
class Log:
    """The log a criterion feeds on, and the run it comes from.

    Attributes
    ----------
    columns : mapping
        Column name to its index in a block.
    vessel : mapping
        ``thrusters`` (``name``, ``kind``, ``max_rpm``) and ``generators`` (``name``,
        ``rated_kw``), as in ``run.json``.
    alarms : mapping
        Alarm name to its PLC tag.
    settle_s : float
        Position and heading are graded from this time on (s).
    faults_from_s : float
        Expected alarms count from this time on (the first fault, s).
    speed : float or None
        The wall-clock factor of a HIL run (simulated s per wall s); None in fast time.
    status : mapping
        Runtime status name (``stopped``, ``scans``) to its PLC tag (``status:`` roles).
    """

    columns: Mapping[str, int]
    vessel: Mapping
    alarms: Mapping[str, str]
    settle_s: float = 0.0
    faults_from_s: float = 0.0
    speed: float | None = None
    status: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Rows:
    """One block of log rows: ``data`` (rows × columns), its times ``t`` (s) and
    ``settled`` (rows at or after ``settle_s``)."""

    data: np.ndarray
    t: np.ndarray
    settled: np.ndarray


def row(name: str, limit, value, at_s, passed: bool | None, note: str | None = None) -> dict:
    """A row of ``summary.json``; ``passed`` None is a row not graded (with its ``note``)."""
    value = float(value) if value is not None else math.nan
    out = {
        "name": name,
        "limit": limit,
        "value": value if math.isfinite(value) else None,
        "at_s": None if at_s is None else round(at_s, 6),
        "passed": None if passed is None else bool(passed),
    }
    if note is not None:
        out["note"] = note
    return out


def missing(name: str, column: str) -> dict:
    """The row of a criterion whose log has no ``column``."""
    return row(name, None, None, None, None, f"not graded: the log has no column {column}")


class Criterion:
    """One criterion: its setting (the value of its key), its feeding and its rows.

    Subclasses are dataclasses of their settings; :meth:`start` sets up the feeding state
    on a copy (:meth:`fresh`), so the scenario's criterion is never changed by grading.
    """

    key: ClassVar[str]
    station_keeping: ClassVar[bool] = False
    """Whether a miss means station keeping was lost (``expect: fail`` predicts those)."""

    @classmethod
    def read(cls, s: Section, d: Defaults) -> Criterion | None:
        """The criterion from its key of ``s`` (default if absent); None if switched off."""
        raise NotImplementedError

    @classmethod
    def from_value(cls, value: Any) -> Criterion | None:
        """The criterion from its value in ``run.json`` (as :meth:`value` wrote it)."""
        raise NotImplementedError

    def value(self) -> Any:
        """The setting as plain data, for ``run.json``."""
        raise NotImplementedError

    def fresh(self, log: Log) -> Criterion:
        """A copy ready to be fed ``log``."""
        out = copy.copy(self)
        out.start(log)
        return out

    def start(self, log: Log) -> None:
        """Pick the columns and zero the state."""
        raise NotImplementedError

    def feed(self, rows: Rows) -> None:
        """Take the next rows."""
        raise NotImplementedError

    def event(self, t_s: float, kind: str, detail: str) -> None:
        """See an event of the run at ``t_s`` (s), as ``events.csv`` has it; most
        criteria read the rows only."""

    def rows(self) -> list[dict]:
        """The rows of ``summary.json``."""
        raise NotImplementedError


class _Flag(Criterion):
    """A criterion switched on (``true``, the default) or off, with no setting."""

    @classmethod
    def read(cls, s: Section, d: Defaults) -> Criterion | None:
        return cls.from_value(s.flag(cls.key, True))

    @classmethod
    def from_value(cls, value: Any) -> Criterion | None:
        return cls() if value else None

    def value(self) -> Any:
        return True


# ------------------------------------------------------------- counting rows
class _Count:
    """How many rows a condition held, and when first."""

    def __init__(self) -> None:
        self.n = 0
        self.at_s: float | None = None

    def add(self, t: np.ndarray, on: np.ndarray) -> None:
        n = int(on.sum())
        if n and self.at_s is None:
            self.at_s = float(t[np.argmax(on)])
        self.n += n

    def row(self, name: str) -> dict:
        return row(name, None, self.n, self.at_s, self.n == 0)


def damaged_note(damaged: _Count) -> str:
    """The note of a criterion failed by its damaged rows (a NaN where it needs a value)."""
    return (f"{damaged.n} damaged rows (no number where a value is needed), first at "
            f"t = {damaged.at_s:g} s")  # fmt: skip


# ------------------------------------------------------------- station keeping
@dataclass
class _WorstValue(Criterion):
    """The largest absolute value of a log column after settling, against a limit."""

    limit: float
    column: ClassVar[str]
    max_limit: ClassVar[float | None] = None
    station_keeping: ClassVar[bool] = True

    @classmethod
    def default(cls, d: Defaults) -> float:
        raise NotImplementedError

    @classmethod
    def read(cls, s: Section, d: Defaults) -> Criterion | None:
        return cls(s.number(cls.key, cls.default(d), positive=True, max_value=cls.max_limit))

    @classmethod
    def from_value(cls, value: Any) -> Criterion | None:
        return cls(number(value))

    def value(self) -> Any:
        return self.limit

    def start(self, log: Log) -> None:
        self._k = log.columns.get(self.column)
        self._worst = -math.inf
        self._at_s: float | None = None
        self._settle_s = log.settle_s
        self._settled = 0
        self._damaged = _Count()

    def _values(self, rows: Rows) -> np.ndarray:
        """The settled rows' absolute values; a NaN among them is a damaged row."""
        if self._k is None:
            return np.empty(0)
        self._settled += int(rows.settled.sum())
        x = np.abs(rows.data[rows.settled, self._k])
        self._damaged.add(rows.t[rows.settled], np.isnan(x))
        return x

    def _row(self, value: float, at_s: float | None, ok: bool) -> dict:
        """The row of ``value``; failed, whatever it is, if a row was damaged."""
        if self._damaged.n:
            return row(self.key, self.limit, value, at_s, False, damaged_note(self._damaged))
        return row(self.key, self.limit, value, at_s, ok)

    def _unsettled(self) -> dict | None:
        """The row of a log without the column, or that never reached ``settle_s`` (a run
        stopped before): not graded, neither passed nor failed; None if it did."""
        if self._k is None:
            return missing(self.key, self.column)
        if self._settled:
            return None
        return row(self.key, self.limit, None, None, None,
                   f"not graded: the log ends before settle_s = {self._settle_s:g} s")  # fmt: skip

    def feed(self, rows: Rows) -> None:
        x = self._values(rows)
        if len(x) and np.isfinite(x).any():
            k = int(np.nanargmax(x))
            if x[k] > self._worst:
                self._worst, self._at_s = float(x[k]), float(rows.t[rows.settled][k])

    def rows(self) -> list[dict]:
        if (out := self._unsettled()) is not None:
            return [out]
        ok = math.isfinite(self._worst) and self._worst <= self.limit  # no number fails
        return [self._row(self._worst, self._at_s, ok)]


@dataclass
class PositionMax(_WorstValue):
    """``position_max_m``: the true low-frequency position error (m); Lpp/4 by default."""

    key: ClassVar[str] = "position_max_m"
    column: ClassVar[str] = "error.position_m"

    @classmethod
    def default(cls, d: Defaults) -> float:
        return d.lpp_m / 4.0


@dataclass
class PositionP95(PositionMax):
    """``position_p95_m``: the 95th percentile of the position error after settling (m),
    from a :class:`QuantileSketch` (within 0.5 %)."""

    key: ClassVar[str] = "position_p95_m"

    def start(self, log: Log) -> None:
        super().start(log)
        self._sketch = QuantileSketch()

    def feed(self, rows: Rows) -> None:
        self._sketch.add(self._values(rows))

    def rows(self) -> list[dict]:
        if (out := self._unsettled()) is not None:
            return [out]
        p95 = self._sketch.percentile(95.0)
        return [self._row(p95, None, math.isfinite(p95) and p95 <= self.limit)]


@dataclass
class HeadingMax(_WorstValue):
    """``heading_max_deg``: the heading error (deg); 15° by default."""

    key: ClassVar[str] = "heading_max_deg"
    column: ClassVar[str] = "error.heading_deg"
    max_limit: ClassVar[float | None] = 180.0

    @classmethod
    def default(cls, d: Defaults) -> float:
        return HEADING_LIMIT_DEG


# ------------------------------------------------------------------ the plant
@dataclass
class ThrustersWithinLimits(_Flag):
    """``thrusters_within_limits``: set-points within each thruster's range, and no
    generator loaded beyond its rating (log rows in breach); a row with no number in one
    of those columns is damaged, and fails it."""

    key: ClassVar[str] = "thrusters_within_limits"

    def start(self, log: Log) -> None:
        limits = []
        for th in log.vessel["thrusters"]:
            if th["kind"] == "azimuth":
                limits.append((f"cmd.{th['name']}_rpm_sp", th["max_rpm"]))
            else:
                limits.append((f"cmd.{th['name']}_pitch_sp_pct", 100.0))
        limits += [(f"power.{g['name']}_load_kw", g["rated_kw"]) for g in log.vessel["generators"]]
        self._missing = next((n for n, _ in limits if n not in log.columns), None)
        present = [(log.columns[n], lim * LIMIT_MARGIN) for n, lim in limits
                   if n in log.columns]  # fmt: skip
        self._k = [k for k, _ in present]
        self._limit = np.array([lim for _, lim in present])
        self._count = _Count()
        self._damaged = _Count()

    def feed(self, rows: Rows) -> None:
        x = rows.data[:, self._k]
        self._count.add(rows.t, (np.abs(x) > self._limit).any(axis=1))
        self._damaged.add(rows.t, np.isnan(x).any(axis=1))

    def rows(self) -> list[dict]:
        if self._missing is not None:  # a limit not checked is not a limit met
            return [missing(self.key, self._missing)]
        if self._damaged.n:
            return [row(self.key, None, self._count.n, self._count.at_s, False,
                        damaged_note(self._damaged))]  # fmt: skip
        return [self._count.row(self.key)]


def rises(on: np.ndarray, before: bool) -> np.ndarray:
    """Where the flags ``on`` of a block of rows go up, ``before`` being the last row's."""
    return on & ~np.concatenate(([before], on[:-1]))


@dataclass
class NoWatchdogTrip(_Flag):
    """``no_watchdog_trip``: neither the PLC's comms watchdog alarm (role ``alarm:watchdog``)
    rises nor its task stops (E2, role ``status:stopped``), at any time.

    The log rows show it (a row where the alarm rose, every row with the task stopped),
    and so do the events of every step between them: ``alarm_raised watchdog``,
    ``plc_mode safe`` (the regulator's mode of a lost bench heartbeat) and
    ``plc_stopped``. The value is the rows in breach plus the trips that only the events
    saw (one that rose and fell between two rows); a trip the events saw counts once
    with the first row after it that shows a rise.
    """

    key: ClassVar[str] = "no_watchdog_trip"

    def start(self, log: Log) -> None:
        self._alarm = log.columns.get(f"plc.{log.alarms.get('watchdog', '')}")
        self._stopped = log.columns.get(f"plc.{log.status.get('stopped', '')}")
        self._before: bool | None = None
        self._stopped_before = False
        self._last_t = -math.inf
        self._count = _Count()
        self._rises: list[tuple[float, float]] = []  # (previous row, row] of each rise row
        self._tripped: dict[str, bool] = {}  # by source: alarm, mode, stopped
        self._first_mode = True
        self._onsets: list[float] = []  # trips the events saw

    def feed(self, rows: Rows) -> None:
        """An alarm standing at the first row is the PLC's state before the bench connected
        (no heartbeat yet), not a trip."""
        block = rows.data
        trip = np.zeros(len(block), dtype=bool)
        rise = np.zeros(len(block), dtype=bool)
        if self._alarm is not None:
            on = np.nan_to_num(block[:, self._alarm]) > 0.5
            rise |= rises(on, self._before if self._before is not None else on[0])
            trip |= rise
            self._before = bool(on[-1])
        if self._stopped is not None:
            stopped = np.nan_to_num(block[:, self._stopped]) > 0.5
            rise |= rises(stopped, self._stopped_before)
            trip |= stopped
            self._stopped_before = bool(stopped[-1])
        self._count.add(rows.t, trip)
        previous = np.concatenate(([self._last_t], rows.t[:-1]))
        self._rises += zip(previous[rise].tolist(), rows.t[rise].tolist(), strict=True)
        self._last_t = float(rows.t[-1])

    def event(self, t_s: float, kind: str, detail: str) -> None:
        """A first ``plc_mode`` (the first step's) or ``alarm_standing`` is the PLC's state
        before the bench connected, not a trip."""
        was = any(self._tripped.values())
        if kind in ("alarm_standing", "alarm_raised", "alarm_cleared") and detail == "watchdog":
            self._tripped["alarm"] = kind != "alarm_cleared"
            was |= kind == "alarm_standing"
        elif kind == "plc_mode":
            self._tripped["mode"] = detail == "safe"
            was |= self._first_mode
            self._first_mode = False
        elif kind == "plc_stopped":
            self._tripped["stopped"] = True
        if not was and any(self._tripped.values()):
            self._onsets.append(t_s)

    def _unseen(self) -> list[float]:
        """The trips the events saw that no row's rise did (at most one each)."""
        left = sorted(self._onsets)
        for lo, hi in self._rises:
            seen = next((k for k, t in enumerate(left) if lo < t <= hi + 1e-9), None)
            if seen is not None:
                del left[seen]
        return left

    def rows(self) -> list[dict]:
        if self._alarm is None and not self._onsets:
            return [missing(self.key, "plc.<alarm:watchdog tag>")]
        n = self._count.n + len(self._unseen())
        at = min((t for t in (self._count.at_s, *self._onsets) if t is not None), default=None)
        return [row(self.key, None, n, at, n == 0)]


# ------------------------------------------------------------------ the link
@dataclass
class ValidCommands(_Flag):
    """``valid_commands``: no set-point from the PLC was NaN or infinite (the bench held the
    last good one); the value is how many were refused."""

    key: ClassVar[str] = "valid_commands"
    column: ClassVar[str] = "link.invalid_outputs"

    def start(self, log: Log) -> None:
        self._k = log.columns.get(self.column)
        self._total = 0.0
        self._first_s: float | None = None

    def feed(self, rows: Rows) -> None:
        if self._k is None:
            return
        x = np.nan_to_num(rows.data[:, self._k])  # a running count
        if x[-1] > self._total:
            if self._first_s is None:
                self._first_s = float(rows.t[np.argmax(x > 0)])
            self._total = float(x[-1])

    def rows(self) -> list[dict]:
        if self._k is None:
            return [missing(self.key, self.column)]
        return [row(self.key, None, self._total, self._first_s, self._total == 0)]


class Outages:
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


@dataclass
class PlcLinkHeld(_Flag):
    """``plc_link_held``: a network PLC was never lost (no run of missed exchanges beyond the
    link's tolerance); the value is how many times it was."""

    key: ClassVar[str] = "plc_link_held"
    column: ClassVar[str] = "link.alive"

    def start(self, log: Log) -> None:
        self._k = log.columns.get(self.column)
        self._outages = Outages()

    def feed(self, rows: Rows) -> None:
        if self._k is not None:
            self._outages.add(rows.t, np.nan_to_num(rows.data[:, self._k], nan=1.0) > 0.5)

    def rows(self) -> list[dict]:
        if self._k is None:
            return [missing(self.key, self.column)]
        n = self._outages.losses
        return [row(self.key, None, n, self._outages.first_s, n == 0)]


# ------------------------------------------------------------------ real time
@dataclass
class RealtimeHeld(Criterion):
    """``realtime_held``: a wall-clock (HIL) run kept its schedule, so the PLC never acted on
    inputs older than a real plant would give it.

    The bench's step k is due at ``k·dt / speed`` on the wall clock (absolute deadlines), so
    a step's lateness is how far the bench is behind its schedule; the PLC, keeping its own
    time, then reads a vessel ``lateness × speed`` of its time in the past. Two bounds, in
    the PLC's time:

    - ``lag_max_ms`` (default the regulator's watchdog of the bench heartbeat,
      ``supervision.bench_watchdog_s`` of ``plc/params.yaml``: 2000 ms): no step may lag
      more. A bench that far behind is one the PLC would declare dead (its heartbeat stood
      for the whole watchdog time), so whatever the PLC did then was not a test of the
      regulator against a live plant;
    - ``late_ms`` (default one task cycle): a log interval whose worst step lagged more
      than that fed the PLC at least one scan of stale inputs; at most ``late_fraction``
      (default 0.01) of the intervals may.

    Written ``true`` (the default: the bounds above), ``false``, or a mapping of any of
    ``lag_max_ms``, ``late_ms`` and ``late_fraction``. A fast-time run is not graded.
    """

    lag_max_ms: float
    late_ms: float
    late_fraction: float = LATE_FRACTION
    key: ClassVar[str] = "realtime_held"
    column: ClassVar[str] = "timing.lateness_ms"

    @classmethod
    def read(cls, s: Section, d: Defaults) -> Criterion | None:
        lag_ms = 1e3 * bench_watchdog_s()
        value = s.raw(cls.key, True)
        if isinstance(value, bool):
            return cls(lag_ms, float(d.plc.cycle_ms)) if value else None
        if not isinstance(value, dict):
            raise s.error(cls.key, f"expected true, false or a mapping, got {value!r}")
        m = s.section(cls.key)
        out = cls(
            m.number("lag_max_ms", lag_ms, positive=True),
            m.number("late_ms", float(d.plc.cycle_ms), positive=True),
            m.number("late_fraction", LATE_FRACTION, min_value=0.0, max_value=1.0),
        )
        m.done()
        return out

    @classmethod
    def from_value(cls, value: Any) -> Criterion | None:
        if not value:
            return None
        if not isinstance(value, dict):
            raise TypeError(f"expected a mapping or false, got {value!r}")
        return cls(**{k: number(v) for k, v in value.items()})

    def value(self) -> Any:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def lag_max_s(self, speed: float) -> float:
        """The bound on the schedule lag on the wall clock at ``speed`` (s)."""
        return 1e-3 * self.lag_max_ms / speed

    def start(self, log: Log) -> None:
        self._speed = log.speed
        self._k = log.columns.get(self.column)
        self._worst_ms = -math.inf  # wall clock
        self._at_s: float | None = None
        self._intervals = 0
        self._late = _Count()

    def feed(self, rows: Rows) -> None:
        if self._k is None or self._speed is None:
            return
        wall_ms = rows.data[:, self._k]
        ok = np.isfinite(wall_ms)
        if not ok.any():
            return
        k = int(np.nanargmax(wall_ms))
        if wall_ms[k] > self._worst_ms:
            self._worst_ms, self._at_s = float(wall_ms[k]), float(rows.t[k])
        self._intervals += int(ok.sum())
        self._late.add(rows.t, np.nan_to_num(wall_ms) * self._speed > self.late_ms)

    def rows(self) -> list[dict]:
        names = (self.key, f"{self.key} late_fraction")
        if self._speed is None:
            return [row(n, None, None, None, None, FAST_TIME) for n in names]
        if self._k is None or not self._intervals:
            return [missing(n, self.column) for n in names]
        at = f"at {self._speed:g}× real time"
        lag_s, limit_s = 1e-3 * self._worst_ms, self.lag_max_s(self._speed)
        share = self._late.n / self._intervals
        return [
            row(names[0], round(limit_s, 6), lag_s, self._at_s, lag_s <= limit_s,
                f"behind schedule by at most {lag_s:.3g} s {at}; bound {self.lag_max_ms:g} ms "
                "of PLC time (watchdog)"),
            row(names[1], self.late_fraction, share, self._late.at_s,
                share <= self.late_fraction,
                f"{self._late.n} of {self._intervals} log intervals had a step later than "
                f"{self.late_ms:g} ms of PLC time {at}"),
        ]  # fmt: skip


# ------------------------------------------------------------------ alarms
@dataclass
class ExpectedAlarms(Criterion):
    """``expected_alarms``: alarms (their ``alarm:NAME`` roles) the faults must raise after
    the first fault; one row each, 1 when raised. Only a rise counts, a row high after a
    row low (at or after the fault), or an ``alarm_raised NAME`` event (a rise the bench
    saw between two rows): an alarm standing before it, or already high in the log's
    first row, was raised by something else and says nothing of the fault."""

    names: tuple[str, ...] = ()
    key: ClassVar[str] = "expected_alarms"

    @classmethod
    def read(cls, s: Section, d: Defaults) -> Criterion | None:
        expected = s.raw(cls.key, [])
        if not isinstance(expected, list) or not all(isinstance(a, str) for a in expected):
            raise s.error(cls.key, f"expected a list of alarm names, got {expected!r}")
        for name in expected:
            if name.lower() not in d.alarms:
                known = ", ".join(sorted(d.alarms)) or "none (no tag has an alarm: role)"
                raise s.error(cls.key, f"no alarm {name!r} in the tag file; alarms are {known}")
        return cls(tuple(a.lower() for a in expected))

    @classmethod
    def from_value(cls, value: Any) -> Criterion | None:
        return cls(tuple(value or ()))

    def value(self) -> Any:
        return list(self.names)

    def start(self, log: Log) -> None:
        self._from_s = log.faults_from_s
        self._columns = {a: log.columns.get(f"plc.{log.alarms.get(a, '')}") for a in self.names}
        self._raised = {a: _Count() for a in self.names}
        self._high: dict[str, bool | None] = dict.fromkeys(self.names)  # the last row's
        self._reached = False  # a row at or after the fault
        self._event_at: dict[str, float] = {}  # the first alarm_raised after the fault

    def feed(self, rows: Rows) -> None:
        since = rows.t >= self._from_s - 1e-9
        self._reached |= bool(since.any())
        for name, k in self._columns.items():
            if k is not None and len(rows.t):
                high = np.nan_to_num(rows.data[:, k]) > 0.5
                before = np.empty_like(high)
                before[0] = high[0] if self._high[name] is None else self._high[name]
                before[1:] = high[:-1]
                self._high[name] = bool(high[-1])
                self._raised[name].add(rows.t, since & high & ~before)

    def event(self, t_s: float, kind: str, detail: str) -> None:
        if kind == "alarm_raised" and detail in self.names and t_s >= self._from_s - 1e-9:
            self._event_at.setdefault(detail, t_s)
            self._reached = True

    def rows(self) -> list[dict]:
        out = []
        for name, raised in self._raised.items():
            if self._columns[name] is None:
                out.append(missing(f"alarm {name}", f"plc.<alarm:{name} tag>"))
            elif not self._reached:  # stopped before the fault: it never happened
                out.append(row(f"alarm {name}", None, None, None, None,
                               f"not graded: the log ends before the first fault at "
                               f"{self._from_s:g} s"))  # fmt: skip
            else:
                seen = [t for t in (raised.at_s, self._event_at.get(name)) if t is not None]
                at = min(seen, default=None)
                out.append(row(f"alarm {name}", None, int(bool(seen)), at, bool(seen)))
        return out


CRITERIA: tuple[type[Criterion], ...] = (
    PositionMax,
    PositionP95,
    HeadingMax,
    ThrustersWithinLimits,
    NoWatchdogTrip,
    ValidCommands,
    PlcLinkHeld,
    RealtimeHeld,
    ExpectedAlarms,
)
"""Every criterion, in the order of its rows."""


# ------------------------------------------------------------------ the section
@dataclass(frozen=True)
class Criteria:
    """What a run must show: the criteria switched on, and when grading starts.

    Attributes
    ----------
    settle_s : float
        Time before position and heading are graded (s).
    expect : str
        ``pass``, or ``fail`` where the design predicts station keeping is lost
        (a single failure beyond the vessel's capability); the other criteria must still
        be met.
    items : tuple of Criterion
        The criteria switched on, in :data:`CRITERIA` order.
    """

    settle_s: float
    expect: str = "pass"
    items: tuple[Criterion, ...] = field(default_factory=tuple)

    def get(self, key: str) -> Criterion | None:
        """The criterion of ``key``, or None if it is off."""
        return next((c for c in self.items if c.key == key), None)

    def __contains__(self, key: str) -> bool:
        return self.get(key) is not None

    @property
    def expected_alarms(self) -> tuple[str, ...]:
        """The alarms the faults must raise."""
        alarms = self.get(ExpectedAlarms.key)
        return alarms.names if isinstance(alarms, ExpectedAlarms) else ()

    def to_dict(self) -> dict:
        """As plain data, for ``run.json``: each key as a scenario would write it."""
        out: dict[str, Any] = {"settle_s": self.settle_s, "expect": self.expect}
        for cls in CRITERIA:
            c = self.get(cls.key)
            out[cls.key] = c.value() if c is not None else False
        return out

    @classmethod
    def from_dict(cls, d: Any, where: str = "criteria") -> Criteria:
        """From ``run.json``'s ``criteria`` (``where`` names it in errors); a key it lacks
        (an older run) is a criterion off, and no ``expect`` is ``pass``.

        Raises
        ------
        ParameterError
            Naming ``where`` and the key of a value that is missing or of the wrong kind.
        """
        if not isinstance(d, Mapping):
            raise ParameterError(f"{where}: expected a mapping, got {d!r}")
        if "settle_s" not in d:
            raise ParameterError(f"{where}.settle_s: missing")
        expect = d.get("expect", "pass")
        if expect not in EXPECTS:
            raise ParameterError(f"{where}.expect: expected one of {', '.join(EXPECTS)}, "
                                 f"got {expect!r}")  # fmt: skip

        def read(key: str, how: Callable[[Any], Any]) -> Any:
            try:
                return how(d[key])
            except (TypeError, ValueError) as exc:
                raise ParameterError(f"{where}.{key}: {exc}") from None

        settle = read("settle_s", number)
        items = [read(k.key, k.from_value) for k in CRITERIA if k.key in d]
        return cls(settle, expect, tuple(c for c in items if c is not None))


def read_criteria(s: Section, d: Defaults) -> Criteria:
    """Read the ``criteria`` section, filling in the defaults.

    Raises
    ------
    ParameterError
        Naming the file, line and key of a bad value.
    """
    start_up_s = 0.0 if d.settled else min(SETTLE_S, 0.5 * d.duration_s)
    settle = s.number("settle_s", start_up_s, min_value=0.0)
    if settle >= d.duration_s:
        raise s.error("settle_s", f"{settle:g} s leaves nothing of a {d.duration_s:g} s run "
                      "to grade")  # fmt: skip
    expect = s.text("expect", "pass", choices=EXPECTS)
    items = tuple(c for c in (cls.read(s, d) for cls in CRITERIA) if c is not None)
    s.done()
    return Criteria(settle, expect, items)
