"""The PLC's task statistics over a run, from the runtime status tags the log recorded.

A PLC reports its task statistics since it started: the scan and overrun counters and the
running minimum, mean and maximum of the scan time. A run covers only part of that (the
PLC may have run for hours before, or through the bench's pre-roll). Over the run:

- scans and overruns are the counters' increase from the run's first row to its last;
- the mean scan time is the increase of the total scan time (mean × scans) divided by the
  increase of the scans, so scans before the run do not count;
- minimum and maximum are the PLC's running extremes, their minimum and maximum over the
  run's rows (a running extreme may have been set before the run).

A counter that falls between two rows is a PLC that restarted: from that row on, its
value is what it counted since the restart. (A UDINT counter wraps at 2**32: 6.8 years of
50 ms scans.) The status tags are looked up by role (``status:<name>`` in the tag file,
``roles.status`` in ``run.json``), never by name.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

STATUS = ("scans", "overruns", "cycle_min_ms", "cycle_mean_ms", "cycle_max_ms")
"""Status roles (``status:<name>``) the statistics come from."""


def status_tags(meta: Mapping) -> dict[str, str]:
    """Status name (``scans``) to its tag, as ``run.json`` (``meta``) records the roles."""
    return dict(meta.get("roles", {}).get("status", {}) or {})


def status_columns(status: Mapping[str, str], columns: Mapping[str, object]) -> dict[str, str]:
    """Status name to its log column (``plc.<tag>``), for the statuses that were logged."""
    return {n: f"plc.{tag}" for n, tag in status.items() if f"plc.{tag}" in columns}


def _increments(before: float, values: np.ndarray, restarted: np.ndarray) -> np.ndarray:
    """How much a since-start total grew at each row: the difference to the row before
    (``before`` for the first), or the value itself where the PLC restarted."""
    previous = np.concatenate(([before], values[:-1]))
    return np.where(restarted, values, values - previous)


class RunCycle:
    """Accumulates the PLC's task statistics over a run's log, block by block.

    Parameters
    ----------
    columns : mapping
        Log column name to its index in a block.
    status : mapping
        Status name (``scans``, ``cycle_mean_ms``, ...) to its PLC tag.
    """

    def __init__(self, columns: Mapping[str, int], status: Mapping[str, str]) -> None:
        logged = status_columns(status, columns)
        self._k = {name: columns[logged[name]] for name in STATUS if name in logged}
        self._last: tuple[float, float, float] | None = None  # scans, overruns, total_ms
        self.scans = 0
        self.overruns = 0
        self.total_ms = 0.0
        self.min_ms = np.inf
        self.max_ms = -np.inf

    def feed(self, block: np.ndarray) -> None:
        """Take the next rows of the log (rows × columns)."""
        k = self._k
        if "scans" not in k or not len(block):
            return
        scans = block[:, k["scans"]]
        ran = np.isfinite(scans)
        if "cycle_mean_ms" in k:
            ran &= np.isfinite(block[:, k["cycle_mean_ms"]])
        rows = block[ran]
        if not len(rows):
            return
        scans = rows[:, k["scans"]]
        overruns = rows[:, k["overruns"]] if "overruns" in k else np.zeros(len(rows))
        overruns = np.nan_to_num(overruns)
        mean = rows[:, k["cycle_mean_ms"]] if "cycle_mean_ms" in k else np.zeros(len(rows))
        total = mean * scans
        first = self._last or (scans[0], overruns[0], total[0])
        restarted = scans < np.concatenate(([first[0]], scans[:-1]))
        self.scans += int(_increments(first[0], scans, restarted).sum())
        self.overruns += int(_increments(first[1], overruns, restarted).sum())
        self.total_ms += float(_increments(first[2], total, restarted).sum())
        self._last = (scans[-1], overruns[-1], total[-1])
        scanned = rows[scans > 0]  # a PLC that has not scanned reports a minimum of 0
        if "cycle_min_ms" in k and np.isfinite(scanned[:, k["cycle_min_ms"]]).any():
            self.min_ms = min(self.min_ms, float(np.nanmin(scanned[:, k["cycle_min_ms"]])))
        if "cycle_max_ms" in k and np.isfinite(scanned[:, k["cycle_max_ms"]]).any():
            self.max_ms = max(self.max_ms, float(np.nanmax(scanned[:, k["cycle_max_ms"]])))

    def result(self) -> dict[str, float | int | None]:
        """``plc_scans``, ``plc_overruns`` (counts), ``plc_cycle_min_ms``,
        ``plc_cycle_mean_ms``, ``plc_cycle_max_ms`` over the run; None for what the log
        does not say."""
        k, seen = self._k, self._last is not None
        return {
            "plc_scans": self.scans if seen else None,
            "plc_overruns": self.overruns if seen and "overruns" in k else None,
            "plc_cycle_min_ms": self.min_ms if np.isfinite(self.min_ms) else None,
            "plc_cycle_mean_ms": (
                self.total_ms / self.scans if self.scans and "cycle_mean_ms" in k else None
            ),
            "plc_cycle_max_ms": self.max_ms if np.isfinite(self.max_ms) else None,
        }


def interval_mean_ms(scans: np.ndarray, mean_ms: np.ndarray) -> np.ndarray:
    """The mean scan time (ms) over each log interval, from the PLC's scan counter and its
    mean since start at each row; NaN at the first row, where no scan ran, and where a row
    has no status."""
    out = np.full(len(scans), np.nan)
    ok = np.flatnonzero(np.isfinite(scans) & np.isfinite(mean_ms))
    if len(ok) < 2:
        return out
    s, total = scans[ok], mean_ms[ok] * scans[ok]
    restarted = np.concatenate(([False], s[1:] < s[:-1]))
    d_scans = _increments(s[0], s, restarted)
    d_total = _increments(total[0], total, restarted)
    with np.errstate(invalid="ignore", divide="ignore"):
        out[ok] = np.where(d_scans > 0, d_total / d_scans, np.nan)
    return out
