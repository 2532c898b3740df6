"""The live view of a run: a rich panel on a terminal, plain progress lines elsewhere.

Both say where the run is in simulated time (a line of its own, apart from the progress
bar), the link's state (:func:`link_state`), the PLC's mode (its ``plc_mode`` events, read
from the tag of role ``status:mode``) and every event as it comes, printed above the panel.
"""

from __future__ import annotations

import math
import time

from rich.console import Console, Group
from rich.live import Live
from rich.markup import escape
from rich.progress_bar import ProgressBar
from rich.table import Table
from rich.text import Text

from hil_bench.criteria import RealtimeHeld
from hil_bench.links.base import LinkHealth, NullHealth
from hil_bench.recorder import setpoint_errors
from hil_bench.runner import Bench
from hil_bench.scenario import Scenario
from vessel_model import Vessel

CHECK_EVERY_STEPS = 20
QUIET_EVENTS = ("run_start", "run_end")
"""Events the view does not print: the run's own start and end are already on screen."""


def link_state(health: LinkHealth | NullHealth, cut: bool, lost_at_s: float | None) -> str:
    """The link as an engineer needs it: ``in process``, ``cut`` (a comms-loss fault),
    ``up``, ``stale`` (misses in a row, fewer than lose the PLC) or ``lost since t``.

    Parameters
    ----------
    health : LinkHealth or NullHealth
    cut : bool
        The timeline cuts the control path now.
    lost_at_s : float or None
        Simulated time the PLC was lost at (s), if known.
    """
    if cut:
        return "cut (comms loss fault): commands not applied"
    if isinstance(health, NullHealth):
        return "in process"
    if not health.alive:
        since = "" if lost_at_s is None else f" since t = {lost_at_s:.1f} s"
        why = f": {health.last_error}" if health.last_error else ""
        return f"lost{since}{why}"
    if health.in_a_row:
        return (f"stale: no fresh outputs for {health.in_a_row} exchanges "
                f"(lost at {health.miss_limit})")  # fmt: skip
    return "up"


def rtt_text(health: LinkHealth | NullHealth) -> str:
    """The round trip of the last exchange, only while it is the latest news: a link with
    misses since its last fresh outputs has no fresh round trip to show."""
    if isinstance(health, NullHealth):
        return "in process"
    if not health.alive or health.in_a_row or not math.isfinite(health.rtt_s):
        return "none (no answer)"
    return f"{1e3 * health.rtt_s:.2f} ms"


class LiveView:
    """Observer showing time, link, mode, errors, thrust, link RTT, lateness and events.

    Parameters
    ----------
    console : Console
    duration_s : float
        The run's simulated duration.
    bench : Bench
        The run's set-point, link and step timing.
    refresh_s : float
        Wall time between redraws on a terminal (s); off a terminal a line is printed
        at every tenth of the run, and at once when the link's state changes.
    lag_max_s : float, optional
        The ``realtime_held`` bound on the schedule lag of a wall-clock run (s): beyond it
        the view says at once how far behind schedule the bench is.
    """

    def __init__(
        self,
        console: Console,
        duration_s: float,
        bench: Bench,
        refresh_s: float = 0.25,
        lag_max_s: float | None = None,
    ) -> None:
        self.console = console
        self.duration_s = duration_s
        self.bench = bench
        self.refresh_s = refresh_s
        self.lag_max_s = lag_max_s
        self.mode: str | None = None
        """The PLC's mode as its last ``plc_mode`` event named it."""
        self._behind = False
        self._alive = True
        self._lost_at_s: float | None = None
        self._state = ""
        self._steps = 0
        self._t_s = math.nan  # the last step seen, and its vessel: drawn at the end
        self._vessel: Vessel | None = None
        self._next_draw = 0.0
        self._next_line_s = 0.0
        self._live: Live | None = None
        self._start = time.perf_counter()

    def __enter__(self) -> LiveView:
        self._start = time.perf_counter()
        if self.lag_max_s is not None:
            self.console.print(f"real time: graded (realtime_held); no step may lag its "
                               f"schedule by more than {1e3 * self.lag_max_s:.3g} ms",
                               highlight=False)  # fmt: skip
        if self.console.is_terminal:
            self._live = Live(console=self.console, auto_refresh=False, transient=False)
            self._live.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        if self._live is not None:
            if self._vessel is not None:  # the run as it ended, not as last redrawn
                self._live.update(self.panel(self._t_s, self._vessel), refresh=True)
            self._live.__exit__(*exc)
            self._live = None

    def event(self, t_s: float, kind: str, detail: str) -> None:
        """Print an event as it comes (above the panel, on a terminal)."""
        if kind == "plc_mode":
            self.mode = detail
        if kind in QUIET_EVENTS:
            return
        text = f"{t_s:7.1f} s  {kind} {detail}".rstrip()
        self.console.print(Text(f"event {text}"), highlight=False, soft_wrap=True)

    def __call__(self, t_s: float, vessel: Vessel, inputs: dict, outputs: dict) -> None:
        """Follow the link every step; redraw now and then (cheap otherwise)."""
        alive = self.bench.peer_alive
        flipped = alive != self._alive
        if flipped:  # the recorder's plc_lost or plc_back of this step
            self._alive = alive
            self._lost_at_s = None if alive else t_s
        self._t_s, self._vessel = t_s, vessel
        self._steps += 1
        if self._steps % CHECK_EVERY_STEPS and not flipped:
            return
        # a settled start's pre-roll (t <= 0) is not graded: its lag is not the run's
        behind = (
            t_s > 1e-6 and self.lag_max_s is not None and self.bench.lateness_s > self.lag_max_s
        )
        state = self._link()
        changed = behind != self._behind or state.partition(":")[0] != self._state
        self._behind, self._state = behind, state.partition(":")[0]
        if self._live is not None:
            now = time.perf_counter()
            if now >= self._next_draw or changed:
                self._next_draw = now + self.refresh_s
                self._live.update(self.panel(t_s, vessel), refresh=True)
        elif changed or t_s >= self._next_line_s - 1e-9:  # losing real time or link shows at once
            while self._next_line_s <= t_s + 1e-9:
                self._next_line_s += self.duration_s / 10.0
            self.console.print(Text(self.line(t_s, vessel)), highlight=False, soft_wrap=True)

    def _link(self) -> str:
        bench = self.bench
        return link_state(bench.health, not bench.link_was_up, self._lost_at_s)

    def _mode(self) -> str:
        if self.mode is None:
            return "not reported (yet)"
        return self.mode if self._alive else f"{self.mode} (last read before the loss)"

    def _simulated(self, t_s: float) -> str:
        wall_s = time.perf_counter() - self._start
        pace = f"  ({t_s / wall_s:.0f}× wall clock)" if wall_s > 0 and t_s > 0 else ""
        return f"simulated t = {t_s:.1f} / {self.duration_s:g} s{pace}"

    def line(self, t_s: float, vessel: Vessel) -> str:
        """One progress line (off a terminal)."""
        pos, head = setpoint_errors(vessel.eta, self.bench.operator)
        thrust = " ".join(
            f"{n} {s / 1e3:.0f}"
            for n, s in zip(vessel.thrusters.names, vessel.thrusters.s[:, 3], strict=True)
        )
        return (
            f"t {t_s:7.1f}/{self.duration_s:g} s  link {self._link()}, mode {self._mode()}, "
            f"position error {pos:5.2f} m, heading error {head:+5.2f}°, thrust kN {thrust}, "
            f"rtt {rtt_text(self.bench.health)}, lateness "
            f"{1e3 * self.bench.lateness_s:.2f} ms{self._schedule()}"
        )

    def _schedule(self) -> str:
        """What the schedule lag means, when it is beyond the bound."""
        if not self._behind:
            return ""
        return (f"; behind schedule by {self.bench.lateness_s:.2f} s, beyond the "
                f"{self.lag_max_s:.3g} s bound: real time lost, not a valid HIL run")  # fmt: skip

    def panel(self, t_s: float, vessel: Vessel) -> Group:
        """The terminal panel: simulated time, progress bar, then a table, link first."""
        pos, head = setpoint_errors(vessel.eta, self.bench.operator)
        table = Table(show_header=False, box=None, padding=(0, 2))
        table.add_column(style="bold")
        table.add_column()
        state = self._link()
        table.add_row("link", escape(state) if state == "up" else f"[red]{escape(state)}[/]")
        table.add_row("PLC mode", escape(self._mode()))
        table.add_row("link RTT", rtt_text(self.bench.health))
        table.add_row("lateness", f"{1e3 * self.bench.lateness_s:.2f} ms")
        if self._behind:
            table.add_row("[red]real time lost[/]",
                          f"[red]behind schedule by {self.bench.lateness_s:.2f} s[/]")  # fmt: skip
        table.add_row("position error", f"{pos:.2f} m")
        table.add_row("heading error", f"{head:+.2f}°")
        for name, s in zip(vessel.thrusters.names, vessel.thrusters.s, strict=True):
            table.add_row(f"thrust {escape(name)}", f"{s[3] / 1e3:.0f} kN")
        # rich's bar ends no line of its own: in a grid row, what follows starts a new one
        bar = Table.grid(expand=True)
        bar.add_row(ProgressBar(total=self.duration_s, completed=max(0.0, t_s)))
        return Group(Text(self._simulated(t_s)), bar, table)


def lag_bound_s(scenario: Scenario, speed: float | None = None) -> float | None:
    """The ``realtime_held`` bound on the schedule lag of ``scenario`` on the wall clock (s),
    at ``speed`` (the link's by default); None for a fast-time run or with the criterion
    off."""
    held = scenario.criteria.get(RealtimeHeld.key)
    if not isinstance(held, RealtimeHeld) or not scenario.kind.wall_clock:
        return None
    return held.lag_max_s(speed or scenario.link["speed"])
