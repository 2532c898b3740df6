"""The reference regulator scan by scan (Regulator.step) and in closed loop with the vessel.

Independent answers: scan counts from the parameter file (round(t / cycle)), the
heartbeat's modulo-2³² count, the antenna positions of a pose rotated by hand, and
the vessel model's own true position, heading and thruster states (vessel.eta,
vessel.thrusters.s) in fast-time runs through hil_bench.runner with the SIL link.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hil_bench.links.sil import SilLink
from hil_bench.runner import run
from plc.frames import FrameLayout, FrameView
from plc.reference import Regulator, load_parameters
from plc.tags import load_tags
from vessel_model import DEFAULT_DT_S, Environment, load_vessel
from vessel_model.thrusters import S_ANGLE, S_THRUST

P = load_parameters()
G = "GVL_IO."
WD_N = round(P.watchdog_s / P.cycle_s)  # 40
HOLD_N = round(P.watchdog_hold_s / P.cycle_s)  # 200
SETPOINTS = ("rAzPsRpmSp", "rAzSbRpmSp", "rBt1PitchSp", "rBt2PitchSp",
             "rAzPsThrustSp", "rAzSbThrustSp", "rBt1ThrustSp", "rBt2ThrustSp")  # fmt: skip


class Bench:
    """PLC inputs for a vessel at a fixed pose, with sensors that keep moving a little.

    DGNSS updates at 1 Hz and gyros at 10 Hz, each with a ±1 cm / ±0.01° dither so that
    no reference freezes; the thrusters follow their angle set-points at once.
    """

    def __init__(self, north=0.0, east=0.0, heading_deg=0.0, mode=1, sp=None) -> None:
        self.pose = [north, east, heading_deg]
        self.mode = mode
        self.sp = list(sp) if sp is not None else [north, east, heading_deg]
        self.k = 0
        self.hb = 0
        self.hb_frozen = False
        self.jump = [0.0, 0.0]  # extra north on each DGNSS (m)
        self.out: dict[str, float] = {}

    def antenna(self, i: int) -> tuple[float, float]:
        n, e, h = self.pose
        c, s = math.cos(math.radians(h)), math.sin(math.radians(h))
        ax, ay = P.antenna_m[i]
        return n + c * ax - s * ay, e + s * ax + c * ay

    def inputs(self) -> dict[str, float]:
        k = self.k
        d_pos = 0.01 * (1 if (k // 20) % 2 else -1)
        d_deg = 0.01 * (1 if (k // 2) % 2 else -1)
        i: dict[str, float] = {}
        for r in (0, 1):
            n, e = self.antenna(r)
            i[f"{G}rPosRef{r + 1}North"] = n + d_pos + self.jump[r]
            i[f"{G}rPosRef{r + 1}East"] = e - d_pos
            i[f"{G}iPosRef{r + 1}Quality"] = 2
        for g in (1, 2):
            i[f"{G}rGyro{g}Heading"] = (self.pose[2] + d_deg) % 360.0
            i[f"{G}xGyro{g}Valid"] = True
        i[G + "rWindSpeed"] = 8.0 + d_pos
        i[G + "rWindDirRel"] = 90.0 + 10 * d_pos
        i[G + "xWindValid"] = True
        for t in ("AzPs", "AzSb", "Bt1", "Bt2"):
            steer = "Angle" if t.startswith("Az") else "Pitch"
            i[f"{G}r{t}Rpm"] = 100.0
            i[f"{G}r{t}{steer}"] = self.out.get(f"{G}r{t}{steer}Sp", 0.0)
            i[f"{G}r{t}Power"] = 100.0
            for flag in ("Ready", "Running", "Valid"):
                i[f"{G}x{t}{flag}"] = True
        i[G + "iModeCmd"] = self.mode
        i[G + "rSpNorth"], i[G + "rSpEast"], i[G + "rSpHeading"] = self.sp
        if not self.hb_frozen:
            self.hb = (self.hb + 1) % 2**32
        i[G + "udiBenchHeartbeat"] = self.hb
        return i

    def scan(self, reg: Regulator) -> dict[str, float]:
        self.out = reg.step(self.inputs())
        self.k += 1
        return self.out


def test_inputs_cover_the_regulator_tags() -> None:
    inputs, _ = Regulator.tags()
    assert set(Bench().inputs()) == set(inputs)


def test_standby_gives_zero_setpoints() -> None:
    reg = Regulator()
    bench = Bench(sp=(15.0, -10.0, 20.0))  # auto, off the set-point: thrust is asked for
    for _ in range(200):
        out = bench.scan(reg)
    assert out[G + "iModeActive"] == 1
    assert max(abs(out[G + k]) for k in SETPOINTS) > 10.0
    bench.mode = 0
    for _ in range(100):
        out = bench.scan(reg)
        assert out[G + "iModeActive"] == 0
        for k in SETPOINTS:
            assert out[G + k] == 0.0, k
        assert out[G + "rTauX"] == out[G + "rTauY"] == out[G + "rTauN"] == 0.0
    # the estimate still runs in standby
    assert out[G + "rEstNorth"] == pytest.approx(0.0, abs=0.1)


def test_heartbeat_counts_scans_and_wraps_at_2_32() -> None:
    reg = Regulator()
    bench = Bench()
    for k in range(1, 50):
        assert bench.scan(reg)[G + "udiPlcHeartbeat"] == k
    reg.heartbeat = 2**32 - 3
    seen = [bench.scan(reg)[G + "udiPlcHeartbeat"] for _ in range(4)]
    assert seen == [2**32 - 2, 2**32 - 1, 0, 1]


def test_bench_watchdog_alarm_hold_zero_and_resume() -> None:
    reg = Regulator()
    bench = Bench(sp=(15.0, -10.0, 20.0))
    for _ in range(300):
        out = bench.scan(reg)
    assert not out[G + "xAlmWatchdog"]
    bench.hb_frozen = True  # the next scans see the same heartbeat as the last one
    for k in range(1, WD_N):
        out = bench.scan(reg)
        assert not out[G + "xAlmWatchdog"], k
    held = {key: out[G + key] for key in SETPOINTS}
    assert max(abs(v) for v in held.values()) > 10.0
    # the WD_N-th scan with an unchanged heartbeat (watchdog_s after its last change)
    out = bench.scan(reg)
    assert out[G + "xAlmWatchdog"]
    assert out[G + "iModeActive"] == 2
    # set-points held while in alarm; zero on the HOLD_N-th scan in alarm
    for k in range(2, HOLD_N):
        out = bench.scan(reg)
        assert out[G + "xAlmWatchdog"]
        for key, v in held.items():
            assert out[G + key] == v, (k, key)
    out = bench.scan(reg)
    for key in SETPOINTS:
        assert out[G + key] == 0.0, key
    for _ in range(50):
        out = bench.scan(reg)
        assert all(out[G + key] == 0.0 for key in SETPOINTS)
    bench.hb_frozen = False
    out = bench.scan(reg)
    assert not out[G + "xAlmWatchdog"]
    assert out[G + "iModeActive"] == 1
    assert max(abs(out[G + k]) for k in SETPOINTS) > 10.0


def test_watchdog_alarm_counts_from_the_last_change() -> None:
    """A heartbeat that moves every WD_N − 1 scans never raises the alarm."""
    reg = Regulator()
    bench = Bench()
    for k in range(10 * WD_N):
        bench.hb_frozen = k % (WD_N - 1) != 0
        assert not bench.scan(reg)[G + "xAlmWatchdog"]


def test_position_reference_jump_alarm_and_estimate_on_the_other() -> None:
    reg = Regulator()
    bench = Bench(north=30.0, east=-20.0, heading_deg=45.0)
    for _ in range(400):
        out = bench.scan(reg)
    assert not out[G + "xAlmPosRef1"] and not out[G + "xAlmPosRef2"]
    assert out[G + "rEstNorth"] == pytest.approx(30.0, abs=0.05)
    while bench.k % 20 != 0:  # the jump arrives with a DGNSS update
        bench.scan(reg)
    bench.jump[0] = 10.0
    n_recover = round(P.pos_recover_s / P.cycle_s)
    for k in range(round(30.0 / P.cycle_s)):
        out = bench.scan(reg)
        if k < n_recover:
            assert out[G + "xAlmPosRef1"], k
        assert not out[G + "xAlmPosRef2"]
        assert not out[G + "xAlmPosRefLost"]
        assert out[G + "rEstNorth"] == pytest.approx(30.0, abs=0.05)  # ref 2's position
        assert out[G + "rEstEast"] == pytest.approx(-20.0, abs=0.05)
    # back within its own limits ref 1 still disagrees by 10 m: the alarm says so
    assert out[G + "xAlmPosRefDisagree"]


def test_auto_from_the_first_scan_starts_the_reference_at_the_vessel() -> None:
    reg = Regulator()
    bench = Bench(north=100.0, east=50.0, heading_deg=30.0)  # set-point = pose
    for _ in range(5):
        out = bench.scan(reg)
    assert out[G + "iModeActive"] == 1
    assert out[G + "rRefNorth"] == pytest.approx(100.0, abs=0.5)
    assert out[G + "rRefEast"] == pytest.approx(50.0, abs=0.5)
    assert out[G + "rRefHeading"] == pytest.approx(30.0, abs=0.5)
    assert not out[G + "xAlmPosition"]


def test_standby_then_auto_starts_the_reference_at_the_vessel() -> None:
    reg = Regulator()
    bench = Bench(north=100.0, east=50.0, heading_deg=30.0, mode=0)
    for _ in range(5):
        bench.scan(reg)
    bench.mode = 1
    for _ in range(5):
        out = bench.scan(reg)
    assert out[G + "iModeActive"] == 1
    assert out[G + "rRefNorth"] == pytest.approx(100.0, abs=0.5)
    assert out[G + "rRefEast"] == pytest.approx(50.0, abs=0.5)
    assert out[G + "rRefHeading"] == pytest.approx(30.0, abs=0.5)


# ------------------------------------------------------------- closed loop
def _closed_loop(duration_s, setpoint, env=None, start=None, every=1):
    vessel = load_vessel("psv")
    if env is not None:
        vessel.set_environment(Environment.from_dict(env))
    if start is not None:
        vessel.set_state(start)
    rows = []
    layout = FrameLayout(load_tags())

    def observe(t, v, inputs, frame):
        outputs = FrameView(layout, frame)
        k = round(t / DEFAULT_DT_S)
        if k % every == 0:
            s = v.thrusters.s
            ps = v.thrusters.index("az_ps")
            rows.append(
                (t, *v.eta, outputs[G + "iFalConfig"], s[ps, S_ANGLE], s[ps, S_THRUST],
                 outputs[G + "rAzPsAngleSp"])
            )  # fmt: skip

    run(vessel, SilLink(), load_tags(), duration_s, DEFAULT_DT_S, setpoint, [observe])
    return vessel, np.array(rows)


@pytest.fixture(scope="module")
def calm_step():
    return _closed_loop(600.0, (20.0, 0.0, 0.0))


def test_calm_setpoint_step_arrives_without_overshoot(calm_step) -> None:
    _, r = calm_step
    t, north, east, psi = r[:, 0], r[:, 1], r[:, 2], r[:, 3]
    arrived = np.flatnonzero(np.abs(north - 20.0) <= 2.0)
    assert arrived.size and t[arrived[0]] < 180.0  # a few minutes
    # the step's overshoot: the peak of the first excursion past the set-point
    past = np.flatnonzero(north > 20.0)
    first = past[0]
    back = np.flatnonzero(north[first:] < 20.0)
    assert back.size
    peak = north[first : first + back[0]].max()
    assert peak - 20.0 <= 3.0
    assert np.abs(east).max() < 3.0
    assert np.degrees(np.abs(psi)).max() < 3.0


def test_calm_station_keeping_after_arrival_stays_within_3_m(calm_step) -> None:
    _, r = calm_step
    t, north = r[:, 0], r[:, 1]
    arrived = np.flatnonzero(np.abs(north - 20.0) <= 2.0)[0]
    assert np.abs(north[arrived:] - 20.0).max() <= 3.0, t[np.argmax(north)]


BEAM = {
    "wind": {"speed_kn": 20, "from_deg": 90},
    "current": {"speed_kn": 1.5, "from_deg": 90},
    "waves": {"hs_m": 6.2, "tp_s": 10.4, "from_deg": 90, "gamma": 3.3, "slow_drift": False},
    "seed": 1,
}


def test_paper_beam_case_holds_position_with_port_azimuth_to_starboard() -> None:
    vessel, r = _closed_loop(900.0, (0.0, 0.0, 0.0), env=BEAM, every=4)
    lpp = vessel.params.tables.lpp_m
    late = r[r[:, 0] >= 300.0]
    offset = np.hypot(late[:, 1], late[:, 2])
    assert offset.max() <= lpp / 4.0
    assert np.degrees(np.abs(late[:, 3])).max() <= 15.0
    cfg = late[:, 4]
    assert np.mean(cfg == 2) >= 0.95  # port azimuth across, pushing to starboard
    in2 = late[cfg == 2]
    assert np.all(np.abs(in2[:, 7] - 90.0) < 1.0)  # its angle set-point
    # the vessel model's own port azimuth: turned to starboard, and pushing that way
    true_angle = np.degrees(in2[:, 5])
    assert np.median(np.abs(true_angle - 90.0)) < 2.0
    assert np.mean(in2[:, 6] * np.sin(in2[:, 5])) > 100e3  # N, to starboard
    # the environment pushes to port (from 90°): the mean thrust balances it
    loads = vessel.mean_environment_loads(vessel.environment, 0.0)
    assert loads[1] < -500e3


def test_auto_from_start_away_from_origin_holds_position() -> None:
    _, r = _closed_loop(
        120.0, (100.0, 50.0, 30.0), start=[100.0, 50.0, math.radians(30.0)], every=20
    )
    err = np.hypot(r[:, 1] - 100.0, r[:, 2] - 50.0)
    assert err.max() < 5.0
