"""The one interface every PLC link implements, and the one model of a PLC's health.

A network link keeps only its transport; what it makes of each exchange (fresh outputs,
a miss, a lost PLC, when to try connecting again, round trips, the last error) is
:class:`LinkHealth`'s, the same for every protocol:

- an exchange that fails, times out, finds no connection, or reads a PLC heartbeat that
  has stood still for longer than the grace (:func:`heartbeat_grace_s`) is a *miss*; the
  link then returns the last good outputs;
- ``miss_limit`` misses in a row (:data:`MISS_LIMIT`, settable in the scenario's ``link:``
  section) make the PLC *lost*: :attr:`LinkHealth.alive` False, :attr:`LinkHealth.losses`
  + 1; the next fresh outputs make it alive again;
- a failed connection attempt waits out a backoff before the next one, from
  :data:`BACKOFF_S` ``[0]`` doubling to ``[1]``, reset by a connection that works.

In-process links have :data:`NULL_HEALTH`, always alive.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Mapping
from typing import Protocol

import numpy as np

from plc.frames import FrameLayout
from plc.tags import FROM_PLC, Tag, TagRoles

MISS_LIMIT = 3
"""Misses in a row that lose the PLC, for every protocol."""
BACKOFF_S = (0.1, 2.0)
"""First and longest pause between connection attempts (s); it doubles after each failure."""
HEARTBEAT_GRACE_PERIODS = 1.5
"""A network link takes a PLC heartbeat that has not moved as a miss only once this many
exchange periods (or the exchange timeout, if longer) have passed since the last fresh
outputs. The PLC scans once a period; exchanges that come closer together (a late bench
catching up, back to back) find it between two scans, and a PLC that may answer as late
as the timeout may publish as late: that is lateness, not a silent PLC."""
COMMON_OPTIONS = ("period_s", "timeout_s", "miss_limit", "heartbeat_tag")
"""Options every network link's ``open_link`` takes, with :class:`LinkHealth`'s meaning."""
RTT_WINDOW = 65_536
"""Round trips kept for percentiles: the latest this many (a ring, so memory is bounded)."""


FROM_ROLES = "from_roles"
"""``heartbeat_tag`` default: the output whose ``role`` is ``plc_heartbeat``, if any."""


def heartbeat_of(tags: list[Tag], heartbeat_tag: str | None) -> str | None:
    """The PLC heartbeat output a link watches: ``heartbeat_tag``, or by role.

    Raises
    ------
    ValueError
        If ``heartbeat_tag`` names no output tag.
    """
    if heartbeat_tag == FROM_ROLES:
        return TagRoles.of(tags).plc_heartbeat
    if heartbeat_tag is not None and not any(
        t.tag == heartbeat_tag and t.direction == FROM_PLC for t in tags
    ):
        raise ValueError(f"heartbeat tag {heartbeat_tag} is not an output tag (None to go without)")
    return heartbeat_tag


class LinkError(RuntimeError):
    """A network link could not be set up, or its PLC disagrees with the tag file."""


def heartbeat_grace_s(period_s: float, timeout_s: float) -> float:
    """How long a standing PLC heartbeat is not yet a miss (s)."""
    return max(HEARTBEAT_GRACE_PERIODS * period_s, timeout_s)


class LinkHealth:
    """What a network link's exchanges say about its PLC.

    Parameters
    ----------
    period_s : float
        The bench's exchange period (wall s).
    timeout_s : float
        Budget of one exchange (wall s).
    miss_limit : int
        Misses in a row that lose the PLC.
    backoff_s : (float, float)
        First and longest pause between connection attempts (s).
    window : int
        Round trips kept for percentiles.

    Attributes
    ----------
    alive : bool
        The PLC answers with a moving heartbeat (False before the first connection and
        once lost).
    exchanges : int
        Exchanges so far.
    missed : int
        Exchanges that brought no fresh outputs.
    in_a_row : int
        Misses since the last fresh outputs.
    losses : int
        Times the PLC went from alive to lost.
    connections : int
        Connections made (the first, then every reconnection).
    rtt_s : float
        Round trip of the last exchange that got its answers (s); NaN before one.
    rtt_count : int
        Exchanges that got their answers.
    rtt_max_s : float
        The longest of them (s); NaN before one.
    last_error : str or None
        What the last failure was.
    """

    def __init__(
        self,
        period_s: float,
        timeout_s: float,
        miss_limit: int = MISS_LIMIT,
        backoff_s: tuple[float, float] = BACKOFF_S,
        window: int = RTT_WINDOW,
    ) -> None:
        if not period_s > 0 or not timeout_s > 0:
            raise ValueError(f"period_s and timeout_s must be positive: {period_s}, {timeout_s}")
        if int(miss_limit) != miss_limit or miss_limit < 1:
            raise ValueError(f"miss_limit must be a whole number >= 1, not {miss_limit}")
        first, longest = float(backoff_s[0]), float(backoff_s[1])
        if not 0 < first <= longest:
            raise ValueError(f"backoff_s must be (first, longest), 0 < first <= longest: "
                             f"{backoff_s}")  # fmt: skip
        self.period_s, self.timeout_s = float(period_s), float(timeout_s)
        self.miss_limit = int(miss_limit)
        self.backoff_s = (first, longest)
        self.grace_s = heartbeat_grace_s(self.period_s, self.timeout_s)
        self.alive = False
        self.exchanges = 0
        self.missed = 0
        self.in_a_row = 0
        self.losses = 0
        self.connections = 0
        self.rtt_s = math.nan
        self.rtt_count = 0
        self.rtt_max_s = math.nan
        self.last_error: str | None = None
        self._ring = array("d", bytes(8 * max(1, int(window))))
        self._beat: float | None = None
        self._fresh_at = -math.inf
        self._delay_s = first
        self._retry_at = -math.inf

    @property
    def reconnects(self) -> int:
        """Connections made after the first."""
        return max(0, self.connections - 1)

    # -- connections

    def connected(self) -> None:
        """A connection was made: the backoff starts again from its first pause."""
        self.connections += 1
        self._delay_s = self.backoff_s[0]
        self._retry_at = -math.inf

    def baseline(self, now: float, beat: float | None) -> None:
        """Outputs read at ``now`` (perf_counter s) outside an exchange, on connecting.

        ``beat`` is the PLC heartbeat read then (None without one): the next exchange's is
        compared with it. A baseline before any exchange (the link's opening read) makes
        the PLC alive: it answered.
        """
        self._beat = beat
        self._fresh_at = now
        if self.exchanges == 0:
            self.alive = True

    def connect_failed(self, now: float, error: str) -> float:
        """A connection attempt failed at ``now``: the pause before the next one (s)."""
        self.last_error = error
        delay = self._delay_s
        self._retry_at = now + delay
        self._delay_s = min(2.0 * delay, self.backoff_s[1])
        return delay

    def may_connect(self, now: float) -> bool:
        """Whether the backoff allows a connection attempt at ``now``."""
        return now >= self._retry_at

    # -- exchanges

    def answered(self, now: float, rtt_s: float, beat: float | None) -> bool | None:
        """An exchange that started at ``now`` got its answers after ``rtt_s``.

        Returns True for fresh outputs (take them), None for a heartbeat standing within
        the grace (between two scans: keep the last good outputs, no miss), False for a
        heartbeat standing past it (a miss, counted here).
        """
        self.rtt_s = rtt_s
        self._ring[self.rtt_count % len(self._ring)] = rtt_s
        self.rtt_count += 1
        if not rtt_s <= self.rtt_max_s:
            self.rtt_max_s = rtt_s
        if beat is not None and beat == self._beat:
            if now - self._fresh_at < self.grace_s:
                return None
            self.miss(f"PLC heartbeat stuck at {beat:.0f} for {self.in_a_row + 1} exchanges")
            return False
        self._beat = beat
        self._fresh_at = now
        self.in_a_row = 0
        self.alive = True
        return True

    def miss(self, error: str | None = None) -> bool:
        """One exchange without fresh outputs; ``error`` says why. True if it lost the PLC."""
        self.missed += 1
        self.in_a_row += 1
        if error is not None:
            self.last_error = error
        if self.in_a_row >= self.miss_limit and self.alive:
            self.alive = False
            self.losses += 1
            return True
        return False

    # -- round trips

    def round_trips(self) -> np.ndarray:
        """The latest round trips, oldest first (s)."""
        n, size = self.rtt_count, len(self._ring)
        ring = np.frombuffer(self._ring, dtype=float)
        if n <= size:
            return ring[:n].copy()
        k = n % size
        return np.concatenate((ring[k:], ring[:k]))

    def rtt_percentiles(self, *q: float) -> list[float]:
        """Percentiles (0..100) of :meth:`round_trips` (s); NaN when there are none."""
        data = self.round_trips()
        if data.size == 0:
            return [math.nan for _ in q]
        return [float(v) for v in np.percentile(data, q)]


class NullHealth:
    """The health of an in-process link: always alive, nothing missed, no round trips."""

    alive = True
    exchanges = missed = in_a_row = losses = connections = reconnects = rtt_count = 0
    rtt_s = rtt_max_s = math.nan
    last_error: str | None = None

    def round_trips(self) -> np.ndarray:
        """None: an in-process call has no round trip."""
        return np.empty(0)

    def rtt_percentiles(self, *q: float) -> list[float]:
        """NaN for each ``q``."""
        return [math.nan for _ in q]


NULL_HEALTH = NullHealth()
"""Shared by every in-process link (it never changes)."""


class NamedExchange:
    """``exchange(t_s, inputs) -> outputs`` by tag name, for tools and tests, over a network
    link's :meth:`PlcLink.exchange_frame` (the bench's own path, which names nothing).

    The link sets :attr:`layout`, its frames' layout, and ``_sent``, the input frame it last
    sent; names not given keep their values there.
    """

    layout: FrameLayout
    _sent: np.ndarray
    _checked: FrameLayout | None = None

    def exchange(self, t_s: float, inputs: Mapping[str, float]) -> dict[str, float]:
        """Exchange ``inputs`` by tag (any subset of the input tags); the outputs by tag.

        Raises
        ------
        KeyError
            For a name that is not an input tag of this link.
        """
        frame = self._sent.copy()
        slot = self.layout.input_slot
        for name, value in inputs.items():
            if name not in slot:
                raise KeyError(f"{name} is not an input tag of this link")
            frame[slot[name]] = value
        outputs = self.exchange_frame(t_s, frame, self.layout)  # type: ignore[attr-defined]
        return dict(zip(self.layout.outputs, outputs.tolist(), strict=True))

    def check_layout(self, layout: FrameLayout) -> None:
        """Refuse frames of another layout than the link's (checked once per layout).

        Raises
        ------
        ValueError
            If ``layout`` holds other tags, or in another order.
        """
        if layout is self._checked:
            return
        if (layout.inputs, layout.outputs) != (self.layout.inputs, self.layout.outputs):
            raise ValueError("the frame layout is not the link's tags'")
        self._checked = layout


class PlcLink(Protocol):
    """Feedback to the PLC, commands back.

    ``exchange_frame`` hands the PLC the bench's input frame at time ``t_s`` and returns
    the latest output frame the PLC has published by then (:mod:`plc.frames`); a PLC may
    be a cycle late, and that lateness is part of what is tested. ``health`` says whether
    the PLC is there (:class:`LinkHealth` for a network link, :data:`NULL_HEALTH` in
    process).
    """

    health: LinkHealth | NullHealth

    def exchange_frame(self, t_s: float, inputs: np.ndarray, layout: FrameLayout) -> np.ndarray:
        """Input frame in; the latest output frame out (the link's own: do not modify it;
        a new one is a new array)."""
        ...

    def close(self) -> None:
        """Release the link."""
        ...
