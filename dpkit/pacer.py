"""Absolute-deadline pacing on the wall clock: sleep, then spin for the last stretch.

Tick k is due at t0 + k·period, whatever happened before: a late tick does
not shift the ones after it (no drift), and a tick that is already past when
it is asked for counts as an overrun and is taken at once. The pacer keeps
its own statistics: lateness of every tick and the overruns.
"""

from __future__ import annotations

import time

import numpy as np

SPIN_S = 0.0015
"""The last stretch before a deadline is spun, not slept: sleep is late by up to ~1.7 ms here."""


def wait_until(
    deadline: float, spin_s: float = SPIN_S, clock=time.perf_counter, sleep=time.sleep
) -> float:
    """Sleep, then spin the last ``spin_s``, until ``clock() >= deadline``.

    Returns the time it woke. A thread that shares its process with servers should
    spin little or not at all: a spinning thread holds the interpreter lock.
    """
    now = clock()
    if deadline - now > spin_s:
        sleep(deadline - now - spin_s)
        now = clock()
    while now < deadline:
        now = clock()
    return now


class DeadlinePacer:
    """Waits for tick k at ``t0 + k·period_s`` on ``time.perf_counter``.

    Parameters
    ----------
    period_s : float
        Wall-clock period of a tick.
    capacity : int
        Ticks whose lateness is kept (a ring); statistics cover the kept ones.
    clock, sleep : callable
        Time source (s) and sleep; the wall clock unless a test gives others.
    """

    def __init__(
        self, period_s: float, capacity: int = 1 << 16, clock=time.perf_counter, sleep=time.sleep
    ) -> None:
        if period_s <= 0.0:
            raise ValueError("period_s must be > 0")
        self.period_s = period_s
        self._clock = clock
        self._sleep = sleep
        self.t0 = clock()
        self.k = 0
        self.overruns = 0
        self._lateness = np.zeros(capacity)
        self._n = 0

    def restart(self) -> None:
        """Tick 0 is now."""
        self.t0 = self._clock()
        self.k = 0

    def deadline(self, k: int) -> float:
        """Wall time (perf_counter s) tick k is due."""
        return self.t0 + k * self.period_s

    def wait_next(self) -> float:
        """Wait for the next tick; returns its lateness (s). No allocation."""
        self.k += 1
        due = self.t0 + self.k * self.period_s
        now = self._clock()
        if now > due:
            self.overruns += 1  # the work since the last tick did not fit in the period
        else:
            now = wait_until(due, SPIN_S, self._clock, self._sleep)
        late = now - due
        self._lateness[self._n % self._lateness.size] = late
        self._n += 1
        return late

    def lateness_s(self) -> np.ndarray:
        """Lateness of the kept ticks (s), oldest first."""
        n = min(self._n, self._lateness.size)
        if self._n <= self._lateness.size:
            return self._lateness[:n].copy()
        cut = self._n % self._lateness.size
        return np.concatenate([self._lateness[cut:], self._lateness[:cut]])
