"""The live view's rendered text, read back from rich's own recording console: the link's
state (up, stale, lost since t, back) from a real :class:`LinkHealth`, the PLC's mode from
its ``plc_mode`` events, every event as it comes (``plc_lost`` and ``plc_back``, which the
recorder raises, included) and the simulated time on a line of its own above the progress
bar (issue 12, case 3)."""

from __future__ import annotations

import csv
import re
import threading
import time
from types import SimpleNamespace

import pytest
from liveruns import SPEED, events_of, scenario_file, wait_for_rows
from rich.console import Console
from tcpproxy import TcpProxy

from hil_bench.links.base import LinkHealth
from hil_bench.live import CHECK_EVERY_STEPS, LiveView
from hil_bench.local_plc import softplc
from hil_bench.recorder import Recorder
from hil_bench.runner import Bench
from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario
from plc.frames import FrameLayout
from plc.tags import load_tags
from vessel_model import load_vessel

PERIOD_S, TIMEOUT_S, MISS_LIMIT = 0.1, 0.05, 3
DURATION_S = 300.0
OPERATOR = {"mode": 1.0, "north_m": 0.0, "east_m": 0.0, "heading_deg": 0.0}


@pytest.fixture
def vessel():
    return load_vessel("psv", seed=1)


def _bench(vessel) -> tuple[Bench, LinkHealth]:
    """A bench on a network link's health, connected and answered once (alive)."""
    health = LinkHealth(PERIOD_S, TIMEOUT_S, miss_limit=MISS_LIMIT)
    health.connected()
    health.baseline(0.0, 0.0)
    return Bench(vessel, dict(OPERATOR), link=SimpleNamespace(health=health)), health


def _console(terminal: bool) -> Console:
    return Console(record=True, width=200, force_terminal=terminal, color_system=None)


def _steps(view: LiveView, vessel, t0_s: float, n: int, dt_s: float = 0.1) -> float:
    """``n`` steps of the view from ``t0_s``; the last step's time."""
    t_s = t0_s
    for k in range(n):
        t_s = t0_s + k * dt_s
        view(t_s, vessel, {}, {})
    return t_s


def _row(console: Console, name: str) -> str:
    """The value of the panel's row ``name`` as last drawn (the recording holds every
    frame; it drops the cursor moves between them)."""
    return re.findall(rf"^ *{name} {{2,}}(.*\S)", console.export_text(clear=False), re.M)[-1]


def _events(console: Console) -> list[str]:
    """The event lines printed, in order."""
    return re.findall(r"event +(\d+\.\d s .*\S)", console.export_text(clear=False))


def test_link_up_stale_lost_since_t_and_back_on_a_terminal(vessel):
    """The panel's link row follows the health's exchanges: fresh outputs are ``up`` with
    their round trip; two misses in a row (fewer than the three that lose the PLC) are
    ``stale`` with no round trip; the third loses it, ``lost since t = 12.3 s`` (the step
    where the view saw it go) naming the last error; fresh outputs again are ``up``."""
    bench, health = _bench(vessel)
    console = _console(terminal=True)
    view = LiveView(console, DURATION_S, bench, refresh_s=0.0)
    with view:
        health.answered(0.1, 0.00125, 1.0)  # fresh outputs after 1.25 ms
        _steps(view, vessel, 0.0, CHECK_EVERY_STEPS)
        assert (_row(console, "link"), _row(console, "link RTT")) == ("up", "1.25 ms")

        health.miss("timed out")
        health.miss("timed out")
        _steps(view, vessel, 2.0, CHECK_EVERY_STEPS)
        assert _row(console, "link") == "stale: no fresh outputs for 2 exchanges (lost at 3)"
        assert _row(console, "link RTT") == "none (no answer)"  # not the 1.25 ms of before

        assert health.miss("timed out")  # the third in a row loses the PLC
        _steps(view, vessel, 12.3, 1)  # one step: the view redraws at once when it goes
        assert _row(console, "link") == "lost since t = 12.3 s: timed out"
        assert _row(console, "link RTT") == "none (no answer)"

        _steps(view, vessel, 12.4, CHECK_EVERY_STEPS)  # still lost: the time it went stays
        assert _row(console, "link") == "lost since t = 12.3 s: timed out"

        health.answered(20.0, 0.002, 2.0)  # the heartbeat moved: fresh outputs again
        _steps(view, vessel, 20.0, 1)
        assert (_row(console, "link"), _row(console, "link RTT")) == ("up", "2.00 ms")


def test_mode_from_plc_mode_events_and_kept_as_last_read_when_lost(vessel):
    """The mode row names what the last ``plc_mode`` event said (standby, then auto); with
    the PLC lost it is the last mode read, and says so."""
    bench, health = _bench(vessel)
    console = _console(terminal=True)
    view = LiveView(console, DURATION_S, bench, refresh_s=0.0)
    with view:
        _steps(view, vessel, 0.0, CHECK_EVERY_STEPS)
        assert _row(console, "PLC mode") == "not reported (yet)"
        view.event(0.0, "plc_mode", "standby")
        _steps(view, vessel, 2.0, CHECK_EVERY_STEPS)
        assert _row(console, "PLC mode") == "standby"
        view.event(4.0, "plc_mode", "auto")
        _steps(view, vessel, 4.0, CHECK_EVERY_STEPS)
        assert _row(console, "PLC mode") == "auto"
        for _ in range(MISS_LIMIT):
            health.miss("connection refused")
        _steps(view, vessel, 8.0, 1)
        assert _row(console, "PLC mode") == "auto (last read before the loss)"
    assert _events(console) == ["0.0 s  plc_mode standby", "4.0 s  plc_mode auto"]


def test_recorder_events_reach_the_view_as_they_happen(tmp_path, vessel):
    """``plc_lost`` and ``plc_back`` are raised inside the recorder; through its echo the
    view prints each at once, as the events file records it, in the same order and with
    the same times (0.1 s steps: lost at step 124, t = 12.4 s; back at step 200, 20.0 s).
    The run's own start is not printed."""
    bench, health = _bench(vessel)
    console = _console(terminal=True)
    view = LiveView(console, DURATION_S, bench, refresh_s=0.0)
    recorder = Recorder(tmp_path, vessel, load_tags(), bench, echo=view.event)
    layout = FrameLayout(load_tags())
    lost_printed_at = None
    with view:
        recorder.event(0.0, "run_start", "target modbus://127.0.0.1:1502")
        for k in range(250):
            t_s = k * 0.1
            if 122 <= k <= 124:  # three misses in a row, the third at step 124
                health.miss("[timed out] reading registers 200..266")  # no markup
            elif k == 200:
                health.answered(t_s, 0.001, 5.0)
            recorder(t_s, vessel, layout.input_frame(), layout.output_frame())
            if lost_printed_at is None and _events(console):
                lost_printed_at = k  # printed by the recorder's step, before the view's
            view(t_s, vessel, {}, {})
    recorder.close()
    with open(tmp_path / "events.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))[1:]
    assert [(r[0], r[1]) for r in rows] == [("0", "run_start"), ("12.4", "plc_lost"),
                                            ("20", "plc_back")]  # fmt: skip
    assert rows[1][2].startswith("[timed out] reading registers 200..266")
    assert _events(console) == [f"12.4 s  plc_lost {rows[1][2]}",
                                "20.0 s  plc_back fresh outputs again"]  # fmt: skip
    assert lost_printed_at == 124
    assert _row(console, "link") == "up"


def test_simulated_time_has_its_own_line_above_the_progress_bar(vessel):
    """While the bar is drawn, the simulated time is a line of its own, and the bar's line
    holds the bar only (rich's bar ends no line: what came after it shared its line). The
    last frame is the run's last step (152.0 s), though the view redrew last at 151.9 s."""
    bench, _ = _bench(vessel)
    console = _console(terminal=True)
    view = LiveView(console, DURATION_S, bench, refresh_s=0.0)
    with view:
        _steps(view, vessel, 150.0, CHECK_EVERY_STEPS + 1)  # redrawn at 151.9 s, ends at 152
    frames = re.findall(r"simulated t = (.*)\n(.*)\n(.*)\n", console.export_text())
    assert frames, "no panel drawn"
    sim, bar, after = frames[-1]
    assert re.fullmatch(r"152\.0 / 300 s( +\(\d+× wall clock\))? *", sim)
    assert frames[0][0].startswith("151.9 / 300 s")  # the one redraw during the steps
    assert re.fullmatch(r"━+╸? *", bar)  # color_system None: the done part only
    done = 2 * bar.count("━") + bar.count("╸")  # in half cells
    assert done == int(2 * 200 * 152.0 / DURATION_S)
    assert after.split() == ["link", "up"]


def test_off_a_terminal_lines_say_link_and_mode_and_a_loss_at_once(vessel):
    """Off a terminal (a pipe, CI) each progress line names the link and mode; losing the
    PLC prints a line at once, not at the next tenth of the run, and every event is a
    line of its own."""
    bench, health = _bench(vessel)
    console = _console(terminal=False)
    view = LiveView(console, DURATION_S, bench)
    with view:
        view.event(0.0, "plc_mode", "auto")
        health.answered(0.0, 0.0015, 1.0)
        _steps(view, vessel, 0.0, CHECK_EVERY_STEPS)  # t = 0 is the first tenth's line
        for _ in range(MISS_LIMIT):
            health.miss("connection reset")
        view.event(5.0, "plc_lost", "connection reset; commands not applied")
        _steps(view, vessel, 5.0, 1)
    lines = console.export_text().splitlines()
    assert lines[0].startswith("event     0.0 s  plc_mode auto")
    assert "link up, mode auto," in lines[1] and "rtt 1.50 ms" in lines[1]
    assert lines[2] == "event     5.0 s  plc_lost connection reset; commands not applied"
    assert lines[3].startswith("t     5.0/300 s  link lost since t = 5.0 s: connection reset, "
                               "mode auto (last read before the loss),")  # fmt: skip
    assert "rtt none (no answer)" in lines[3]
    assert len(lines) == 4


@pytest.mark.slow
@pytest.mark.wallclock
def test_a_run_whose_plc_stalls_shows_lost_and_back_as_the_events_file_has_them(tmp_path):
    """A real run over Modbus against a soft-PLC at x5 behind a loopback proxy that stalls
    for 1.5 s (7.5 s simulated, far beyond three exchanges) and heals: the view, off a
    terminal, prints ``plc_lost`` and ``plc_back`` at the times ``events.csv`` holds, a
    progress line at once saying ``lost since`` that same time, and the mode auto."""
    with softplc("--speed", str(SPEED), opcua=False) as plc:
        proxy = TcpProxy(plc["modbus"])
        try:
            path = scenario_file(tmp_path, f"modbus://127.0.0.1:{proxy.port}", duration_s=40.0,
                                 link=", timeout_s: 0.1")  # fmt: skip
            scenario, out = load_scenario(path), tmp_path / "run"
            console = _console(terminal=False)
            box: dict = {}

            def go() -> None:
                view = lambda bench: LiveView(console, scenario.duration_s, bench)  # noqa: E731
                try:
                    box["result"] = run_scenario(scenario, out, view=view, report=False)
                except BaseException as exc:  # handed to the test
                    box["error"] = exc

            thread = threading.Thread(target=go)
            thread.start()
            wait_for_rows(out, 100)
            proxy.stall()
            time.sleep(1.5)
            proxy.heal()
            thread.join(120)
        finally:
            proxy.close()
    assert "error" not in box, box.get("error")
    recorded = [(t, k) for t, k, _ in events_of(out) if k in ("plc_lost", "plc_back")]
    assert [k for _, k in recorded][:2] == ["plc_lost", "plc_back"]
    text = console.export_text()
    shown = re.findall(r"^event +(\S+) s  (plc_lost|plc_back)", text, re.M)
    assert [k for _, k in shown] == [k for _, k in recorded]
    for (shown_t, _), (t_s, _) in zip(shown, recorded, strict=True):  # 0.1 s shown, 6 digits
        assert abs(float(shown_t) - t_s) <= 0.05 + 1e-9
    lost_at = shown[0][0]
    progress = [line for line in text.splitlines() if line.startswith("t ")]
    lost_lines = [line for line in progress if " link lost since t = " in line]
    assert lost_lines and all(f"lost since t = {lost_at} s" in line for line in lost_lines)
    assert lost_lines[0].startswith(f"t {float(lost_at):7.1f}/40 s")  # at once, not later
    assert re.search(r"^event +\S+ s  plc_mode auto$", text, re.M)
    assert ", mode auto," in progress[-1] and " link up," in progress[-1]
