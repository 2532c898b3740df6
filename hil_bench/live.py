"""The live view of a run: a rich panel on a terminal, plain progress lines elsewhere."""

from __future__ import annotations

import time
from collections import deque

from rich.console import Console, Group
from rich.live import Live
from rich.markup import escape
from rich.progress_bar import ProgressBar
from rich.table import Table

from hil_bench.criteria import RealtimeHeld
from hil_bench.recorder import setpoint_errors
from hil_bench.runner import Bench
from hil_bench.scenario import Scenario
from hil_bench.targets import mode_of
from vessel_model import Vessel

CHECK_EVERY_STEPS = 20


class LiveView:
    """Observer showing time, errors, thrust per thruster, link RTT, lateness and events.

    Parameters
    ----------
    console : Console
    duration_s : float
        The run's simulated duration.
    bench : Bench
        The run's set-point, link and step timing.
    refresh_s : float
        Wall time between redraws on a terminal (s); off a terminal a line is printed
        at every tenth of the run.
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
        self._behind = False
        self.events: deque[str] = deque(maxlen=5)
        self._steps = 0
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
            self._live.__exit__(*exc)
            self._live = None

    def event(self, t_s: float, kind: str, detail: str) -> None:
        """Show an event; off a terminal, print it at once."""
        text = escape(f"{t_s:7.1f} s  {kind} {detail}".rstrip())  # details are not markup
        self.events.append(text)
        if self._live is None and kind not in ("run_start", "run_end"):
            self.console.print(f"event {text}", highlight=False, soft_wrap=True)

    def __call__(self, t_s: float, vessel: Vessel, inputs: dict, outputs: dict) -> None:
        """Redraw now and then (cheap otherwise)."""
        self._steps += 1
        if self._steps % CHECK_EVERY_STEPS:
            return
        # a settled start's pre-roll (t <= 0) is not graded: its lag is not the run's
        behind = (
            t_s > 1e-6 and self.lag_max_s is not None and self.bench.lateness_s > self.lag_max_s
        )
        changed, self._behind = behind != self._behind, behind
        if self._live is not None:
            now = time.perf_counter()
            if now >= self._next_draw:
                self._next_draw = now + self.refresh_s
                self._live.update(self._panel(t_s, vessel), refresh=True)
        elif changed or t_s >= self._next_line_s - 1e-9:  # losing real time shows at once
            while self._next_line_s <= t_s + 1e-9:
                self._next_line_s += self.duration_s / 10.0
            self.console.print(self._line(t_s, vessel), highlight=False, soft_wrap=True)

    def _errors(self, vessel: Vessel) -> tuple[float, float]:
        return setpoint_errors(vessel.eta, self.bench.operator)

    def _rtt_ms(self) -> float:
        return 1e3 * self.bench.rtt_s

    def _line(self, t_s: float, vessel: Vessel) -> str:
        pos, head = self._errors(vessel)
        thrust = " ".join(
            f"{n} {s / 1e3:.0f}"
            for n, s in zip(vessel.thrusters.names, vessel.thrusters.s[:, 3], strict=True)
        )
        rtt = self._rtt_ms()
        rtt_text = f", rtt {rtt:.2f} ms" if rtt == rtt else ""
        return (
            f"t {t_s:7.1f}/{self.duration_s:g} s  position error {pos:5.2f} m, heading "
            f"error {head:+5.2f}°, thrust kN {thrust}{rtt_text}, lateness "
            f"{1e3 * self.bench.lateness_s:.2f} ms{self._schedule()}"
        )

    def _schedule(self) -> str:
        """What the schedule lag means, when it is beyond the bound."""
        if not self._behind:
            return ""
        return (f"; behind schedule by {self.bench.lateness_s:.2f} s, beyond the "
                f"{self.lag_max_s:.3g} s bound: real time lost, not a valid HIL run")  # fmt: skip

    def _panel(self, t_s: float, vessel: Vessel) -> Group:
        pos, head = self._errors(vessel)
        wall = time.perf_counter() - self._start
        table = Table(show_header=False, box=None, padding=(0, 2))
        table.add_column(style="bold")
        table.add_column(justify="right")
        table.add_row("simulated", f"{t_s:.1f} / {self.duration_s:g} s  ({t_s / wall:.0f}×)")
        table.add_row("position error", f"{pos:.2f} m")
        table.add_row("heading error", f"{head:+.2f}°")
        for name, s in zip(vessel.thrusters.names, vessel.thrusters.s, strict=True):
            table.add_row(f"thrust {name}", f"{s[3] / 1e3:.0f} kN")
        rtt = self._rtt_ms()
        table.add_row("link RTT", f"{rtt:.2f} ms" if rtt == rtt else "in process")
        table.add_row("lateness", f"{1e3 * self.bench.lateness_s:.2f} ms")
        if self._behind:
            table.add_row("[red]real time lost[/]",
                          f"[red]behind schedule by {self.bench.lateness_s:.2f} s[/]")  # fmt: skip
        link = "up" if self.bench.link_was_up else "[red]down (comms loss)[/]"
        table.add_row("link", link)
        for text in self.events:
            table.add_row("event", text)
        return Group(ProgressBar(total=self.duration_s, completed=t_s), table)


def lag_bound_s(scenario: Scenario, speed: float | None = None) -> float | None:
    """The ``realtime_held`` bound on the schedule lag of ``scenario`` on the wall clock (s),
    at ``speed`` (the link's by default); None for a fast-time run or with the criterion
    off."""
    held = scenario.criteria.get(RealtimeHeld.key)
    if not isinstance(held, RealtimeHeld) or mode_of(scenario.target) != "HIL":
        return None
    return held.lag_max_s(speed or scenario.link["speed"])
