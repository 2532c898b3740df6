"""What the program instances of both backends share (see ``project`` and ``compiled``)."""

from __future__ import annotations

from .watchdog import Costs


class ScanCounts:
    """The scan budget's setter and the last scan's operation counts by name; a subclass
    has ``budget`` and ``last_scan_counts``, the counts as a tuple (binary, word, float)
    for the task's hot path."""

    def set_budget(self, limit_ms: float, costs: Costs | None) -> None:
        """Stop a scan past ``limit_ms``: of modelled time at ``costs`` (µs per binary,
        word and float operation), or of wall time if ``costs`` is None."""
        self.budget.limit_ms, self.budget.costs = limit_ms, costs

    @property
    def last_scan_ops(self) -> dict[str, int]:
        """Operations executed by the last scan, by category: binary, word, float."""
        return dict(zip(("binary", "word", "float"), self.last_scan_counts, strict=True))
