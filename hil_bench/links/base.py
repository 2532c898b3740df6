"""The one interface every PLC link implements."""

from __future__ import annotations

from typing import Protocol

HEARTBEAT_GRACE_PERIODS = 1.5
"""A network link takes a PLC heartbeat that has not moved as a miss only once this many
exchange periods (or the exchange timeout, if longer) have passed since the last fresh
outputs. The PLC scans once a period; exchanges that come closer together (a late bench
catching up, back to back) find it between two scans, and a PLC that may answer as late
as the timeout may publish as late: that is lateness, not a silent PLC."""


def heartbeat_grace_s(period_s: float, timeout_s: float) -> float:
    """How long a standing PLC heartbeat is not yet a miss (s)."""
    return max(HEARTBEAT_GRACE_PERIODS * period_s, timeout_s)


class PlcLink(Protocol):
    """Feedback to the PLC, commands back.

    ``exchange`` hands the PLC the bench's inputs at time ``t_s`` and returns the
    latest outputs the PLC has published by then; a PLC may be a cycle late,
    and that lateness is part of what is tested.
    """

    def exchange(self, t_s: float, inputs: dict[str, float]) -> dict[str, float]:
        """Inputs by tag in; latest outputs by tag out."""
        ...

    def close(self) -> None:
        """Release the link."""
        ...
