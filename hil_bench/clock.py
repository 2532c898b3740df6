"""Clocks for the runner: fast time (as fast as possible, or at a target real-time
factor) and the wall clock (absolute deadlines, sleep then spin, overruns counted).

Both wait for step k at ``k·dt / speed`` after the start: a late step never
shifts the ones after it.
"""

from __future__ import annotations

import time

from dpkit.pacer import DeadlinePacer


class FastClock:
    """No waiting, or paced to ``target_rtf`` simulated seconds per wall second."""

    def __init__(self, target_rtf: float | None = None) -> None:
        if target_rtf is not None and target_rtf <= 0:
            raise ValueError("target_rtf must be > 0")
        self.target_rtf = target_rtf
        self.pacer: DeadlinePacer | None = None

    def start(self, dt_s: float) -> None:
        """Tick 0 is now."""
        if self.target_rtf is not None:
            self.pacer = DeadlinePacer(dt_s / self.target_rtf)

    def wait(self) -> float:
        """Wait for the next step; returns its lateness (s)."""
        return self.pacer.wait_next() if self.pacer is not None else 0.0


class WallClock(FastClock):
    """Real time, or ``speed`` times faster (agreed with a soft-PLC run at the same factor)."""

    def __init__(self, speed: float = 1.0) -> None:
        super().__init__(target_rtf=speed)


def monotonic_s() -> float:
    """The wall time used for compute-time accounting (s)."""
    return time.perf_counter()
