"""The soft-PLC process: its task on the wall clock behind an I/O image; its command line."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dpkit.pacer import DeadlinePacer
from hil_bench.clock import FastClock, WallClock
from plc.softplc.process import SoftPlc, SoftPlcConfig
from plc.softplc.task import TaskConfig

ROOT = Path(__file__).resolve().parents[2]


def _plc(**task) -> SoftPlc:
    return SoftPlc(SoftPlcConfig(task=TaskConfig(**task), modbus=None, opcua=None))


def test_client_writes_reach_the_program_and_outputs_the_image():
    """A write queued in the image is latched by the next scan; outputs and status come back."""
    plc = _plc(cycle_ms=50)
    plc.image.write_inputs({"GVL_IO.udiBenchHeartbeat": 7.0, "GVL_IO.iModeCmd": 0.0})
    plc.step(0.05)
    out = plc.image.read(["GVL_IO.udiPlcHeartbeat", "SYS.udiScans", "GVL_IO.iModeActive"])
    # the scan at 50 ms ran, but its outputs publish a few µs after it started
    assert out["SYS.udiScans"] == 1
    plc.step(plc.task.next_event_s())
    out = plc.image.read(["GVL_IO.udiPlcHeartbeat", "SYS.udiScans"])
    assert out["GVL_IO.udiPlcHeartbeat"] == 1
    assert plc.task.program.instance["GVL_IO.udiBenchHeartbeat"] == 7


def test_status_tags_follow_the_task_statistics():
    """SYS.* carry the task's scan count and cycle statistics, in ms."""
    plc = _plc(cycle_ms=50)  # the regulator's GVL_PAR.rCycleS: another is refused
    for k in range(1, 11):
        plc.step(k * 0.05 + 0.001)
    st = plc.task.stats
    out = plc.image.read(["SYS.udiScans", "SYS.rCycleMaxMs", "SYS.xStopped", "SYS.udiOverruns"])
    assert out["SYS.udiScans"] == st.scans == 10
    assert out["SYS.rCycleMaxMs"] == pytest.approx(st.exec_max_ms)
    assert out["SYS.xStopped"] is False
    assert out["SYS.udiOverruns"] == 0


def test_speed_factor_maps_wall_time_to_plc_time():
    """At speed k, one wall second is k PLC seconds."""
    plc = SoftPlc(SoftPlcConfig(speed=5.0, modbus=None, opcua=None))
    t0 = plc.wall_time(0.0)
    assert plc.plc_time(t0 + 2.0) == pytest.approx(10.0)
    assert plc.wall_time(10.0) == pytest.approx(t0 + 2.0)


def test_outputs_written_by_a_client_are_refused():
    """The image takes writes to inputs only, and then writes nothing."""
    plc = _plc()
    with pytest.raises(KeyError, match="rAzPsRpmSp"):
        plc.image.write_inputs({"GVL_IO.rSpNorth": 1.0, "GVL_IO.rAzPsRpmSp": 100.0})
    assert plc.image.read(["GVL_IO.rSpNorth"])["GVL_IO.rSpNorth"] == 0.0


class FakeClock:
    """Simulated time: reading it costs 1 µs, sleeping moves it on exactly."""

    def __init__(self) -> None:
        self.t = 100.0
        self.sleeps: list[float] = []

    def clock(self) -> float:
        self.t += 1e-6
        return self.t

    def sleep(self, seconds: float) -> None:
        self.sleeps.append(seconds)
        self.t += seconds


def test_pacer_does_not_drift_after_a_stall():
    """Tick k is due at t0 + k·period: a 35 ms stall is an overrun, not a shift of later ticks.

    On a simulated clock: after the stall the late ticks are taken at once, and tick 40
    still comes at t0 + 0.40 s (to the spin's 1 µs resolution).
    """
    fake = FakeClock()
    pacer = DeadlinePacer(0.01, clock=fake.clock, sleep=fake.sleep)
    for k in range(40):
        if k == 10:
            fake.t += 0.035  # the work before tick 11 took 35 ms
        pacer.wait_next()
    assert fake.t - pacer.t0 == pytest.approx(0.40, abs=2e-5)
    assert pacer.overruns == 3  # ticks 11, 12 and 13 were already past
    late = pacer.lateness_s()
    assert len(late) == 40
    assert late[10] == pytest.approx(0.025, abs=1e-5)  # tick 11: 35 ms of work, due 10 ms on
    assert np.all(late[14:] < 1e-5)


def test_pacer_sleeps_then_spins_the_last_stretch():
    """Each wait sleeps to 1.5 ms before the deadline and spins the rest (simulated clock)."""
    fake = FakeClock()
    pacer = DeadlinePacer(0.01, clock=fake.clock, sleep=fake.sleep)
    pacer.wait_next()
    assert fake.sleeps == [pytest.approx(0.01 - 0.0015, abs=1e-5)]
    assert pacer.lateness_s()[0] < 2e-6


def test_fast_clock_never_waits():
    """FastClock returns at once, with no pacer."""
    fast = FastClock()
    fast.start(0.1)
    assert fast.wait() == 0.0 and fast.pacer is None


def test_wall_clock_period_is_dt_over_speed():
    """At speed 10 a 0.1 s step is due every 10 ms of wall time."""
    paced = WallClock(speed=10.0)
    paced.start(0.1)
    assert paced.pacer.period_s == pytest.approx(0.01)


@pytest.mark.network
def test_process_serves_until_sigterm_and_exits_cleanly():
    """`python -m plc.softplc` with no servers runs its task until SIGTERM, then exits 0."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "plc.softplc", "--modbus", "off", "--opcua", "off",
         "--report-s", "0.2"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        # serving once its first status line is out (a loaded machine compiles slowly)
        first = [proc.stdout.readline() for _ in range(2)]
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=20)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    assert first[0].startswith("soft-PLC: DP_MAIN") and first[1].startswith("running")
    assert "running" in out and "scans" in out
    assert "Traceback" not in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--modbus", "nohostport"], "--modbus"),
        (["--opcua", "http://x"], "--opcua"),
        (["--cycle-ms", "0"], "--cycle-ms"),
        (["--speed", "0"], "--speed"),
        (["--tags", "no/such/tags.yaml"], "tags.yaml"),
    ],
)
def test_bad_options_exit_2_naming_them(args, message):
    """One clear error on stderr, status 2, no traceback."""
    out = subprocess.run([sys.executable, "-m", "plc.softplc", "--opcua", "off", *args],
                         cwd=ROOT, capture_output=True, text=True, timeout=60)  # fmt: skip
    assert out.returncode == 2, out.stdout + out.stderr
    assert message in out.stderr
    assert "Traceback" not in out.stderr


@pytest.mark.parametrize("speed", ["1e-300", "0", "nan", "5000"])
def test_a_config_files_speed_is_bound_as_the_option_is(tmp_path, speed):
    """The --config file's ``speed`` passed unchecked: 1e-300 overflowed the pacer."""
    config = tmp_path / "plc.yaml"
    config.write_text(f"cycle_ms: 50\nspeed: {speed}\n")
    out = subprocess.run([sys.executable, "-m", "plc.softplc", "--opcua", "off", "--modbus",
                          "off", "--config", str(config)],
                         cwd=ROOT, capture_output=True, text=True, timeout=60)  # fmt: skip
    assert out.returncode == 2, out.stdout + out.stderr
    assert f"{config}:2" in out.stderr and "speed" in out.stderr
    assert "Traceback" not in out.stderr
