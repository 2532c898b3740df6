"""Timeline events change what they say, at the time they say, on the real closed loop.

Each test writes a scenario, loads it, and runs the real vessel with the SIL or SIL-ST
link through :func:`hil_bench.runner.run` with a :class:`Timeline` manipulator and an
observer that keeps each step's values. An event at ``at_s`` takes effect at the step
that starts at ``at_s``: step ``k`` starts at ``k·dt``, so steps ``k < K = at_s/dt`` must
show nothing and steps ``k >= K`` the change.

Sensor tests use a copy of the PSV file with the sensor noise and bias set to zero, so
that every sample is the truth plus exactly what the fault adds.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from hil_bench.faults import Timeline
from hil_bench.links import SilLink, SoftPlcLink
from hil_bench.runner import Bench, run
from hil_bench.scenario import load_scenario
from plc.frames import FrameLayout, FrameView
from plc.tags import TAGS_FILE, load_tags
from vessel_model import load_vessel
from vessel_model.thrusters import S_ANGLE, S_N, S_PITCH, S_THRUST

ROOT = Path(__file__).resolve().parents[2]
PSV = ROOT / "vessel_model" / "data" / "psv.yaml"
TAGS = load_tags(TAGS_FILE)
LAYOUT = FrameLayout(TAGS)
DT = 0.05
BEAM_SEA = """
environment:
  wind: {speed_kn: 20, from_deg: 90}
  current: {speed_kn: 1.5, from_deg: 90}
  waves: {hs_m: 6.2, tp_s: 10.4, from_deg: 90, gamma: 3.3, slow_drift: false}
  seed: 1
"""


class Trace:
    """Observer keeping, for every step, copies of what the tests look at."""

    def __init__(self, bench: Bench) -> None:
        self.bench = bench
        self.rows: list[dict] = []

    def __call__(self, t_s, vessel, inputs, outputs) -> None:
        th, pl, sen = vessel.thrusters, vessel.plant, vessel.sensors
        self.rows.append(
            {
                "t": t_s,
                "s": th.s.copy(),
                "fault": th.fault.copy(),
                "lost": th.command_lost,
                "cmd": vessel.commands.values.copy(),
                "frame": sen.frame.values.copy(),
                "truth": sen.truth.copy(),
                "gen_online": pl.gen_online.copy(),
                "island": pl.island.copy(),
                "available_w": pl.bus_available_w.copy(),
                "operator": dict(self.bench.operator),
                "inputs": LAYOUT.named_inputs(inputs),
                "outputs": dict(FrameView(LAYOUT, outputs)),
                "wind_kn": vessel.environment.wind.speed_kn if vessel.environment.wind else 0.0,
                "current_kn": (
                    vessel.environment.current.speed_kn if vessel.environment.current else 0.0
                ),
                "wind_load": vessel.loads["wind"].copy(),
            }
        )

    def col(self, key: str) -> np.ndarray:
        return np.array([r[key] for r in self.rows])


class Result:
    def __init__(self, vessel, trace, log, scenario):
        self.vessel, self.trace, self.log, self.scenario = vessel, trace, log, scenario

    def at(self, at_s: float) -> int:
        """Index of the step that starts at ``at_s``."""
        k = round(at_s / self.scenario.dt_s)
        assert abs(k * self.scenario.dt_s - at_s) < 1e-9
        return k


def _quiet_vessel(folder: Path) -> Path:
    """The PSV file with every sensor's noise and bias zero (sensor = truth + fault)."""
    text = PSV.read_text(encoding="utf-8")
    text = re.sub(r"(noise_std\w*|bias_std\w*):\s*[\d.]+", r"\1: 0.0", text)
    text = text.replace("hydro_tables: psv_shipx_hydro.json",
                        f"hydro_tables: {PSV.parent / 'psv_shipx_hydro.json'}")  # fmt: skip
    path = folder / "quiet_psv.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def simulate(
    tmp_path: Path,
    timeline: str,
    *,
    duration_s: float = 30.0,
    environment: str = BEAM_SEA,
    link: str = "sil",
    quiet: bool = False,
) -> Result:
    vessel_line = f"vessel: {_quiet_vessel(tmp_path)}\n" if quiet else "vessel: psv\n"
    text = (
        f"name: fault_test\n{vessel_line}target: {link}\nduration_s: {duration_s}\n"
        f"dt_s: {DT}\n{environment}\n"
        f"setpoint: {{north_m: 0.0, east_m: 0.0, heading_deg: 0.0}}\n{timeline}"
    )
    path = tmp_path / "case.yaml"
    path.write_text(text, encoding="utf-8")
    sc = load_scenario(path)
    vessel = load_vessel(sc.vessel, seed=sc.environment.seed)
    vessel.set_state(list(sc.initial_eta))
    vessel.set_environment(sc.environment)
    plc = SilLink() if link == "sil" else SoftPlcLink(TAGS, sc.plc)
    bench = Bench(vessel, {})
    trace = Trace(bench)
    log: list[tuple[float, str, str]] = []
    run(
        vessel,
        plc,
        TAGS,
        sc.duration_s,
        sc.dt_s,
        sc.setpoint,
        [trace],
        manipulators=[Timeline(sc.timeline, lambda t, kind, detail: log.append((t, kind, detail)))],
        bench=bench,
    )
    return Result(vessel, trace, log, sc)


def _logged(res: Result, kind: str) -> list[float]:
    return [t for t, k, _ in res.log if k == kind]


def _lag_rate(x: float, target: float, dt: float, tc: float, rate: float) -> float:
    """First-order lag with a rate limit, written out from the thruster model's description."""
    dx = (1.0 - math.exp(-dt / tc)) * (target - x)
    return x + max(-rate * dt, min(rate * dt, dx))


# ------------------------------------------------------------------ thrusters
def test_thruster_trip_from_at_s_not_a_step_earlier(tmp_path):
    """az_ps trips at 20 s: identical to an intact run up to the step before, then its fault
    flag is set and its shaft runs down as the drive's lag and rate limit say."""
    at = 20.0
    res = simulate(
        tmp_path, f"timeline:\n  - {{at_s: {at}, event: thruster_trip, thruster: az_ps}}\n"
    )
    ref = simulate(tmp_path, "")
    k = res.at(at)
    i = res.vessel.thrusters.index("az_ps")
    s, s_ref = res.trace.col("s"), ref.trace.col("s")
    fault = res.trace.col("fault")[:, i, 0]
    assert not fault[:k].any()
    assert fault[k:].all()
    # nothing differs before the trip, to the bit; the first tripped step already differs
    np.testing.assert_array_equal(s[:k], s_ref[:k])
    assert s[k - 1, i, S_N] > 1.0, "az_ps should be running hard in the beam sea"
    assert s[k, i, S_N] < s_ref[k, i, S_N]
    # the shaft follows x' = clip(-x/T, ±rate) toward zero from the trip on
    p = res.vessel.params.thrusters[i]
    n = s[:, i, S_N]
    for j in range(k, k + 200):
        expected = _lag_rate(n[j - 1], 0.0, DT, p.speed_time_constant_s, p.speed_rate_rps_s)
        assert n[j] == pytest.approx(expected, rel=1e-9, abs=1e-12), j
    thrust = s[:, i, S_THRUST]
    assert np.all(np.diff(thrust[k - 1 :]) <= 1e-6), "thrust must only fall after the trip"
    assert thrust[k] < thrust[k - 1]
    assert abs(thrust[-1]) < 1e-3 * abs(thrust[k - 1])
    assert _logged(res, "thruster_trip") == [pytest.approx(at)]


def test_stuck_angle_holds_the_angle_while_the_command_moves(tmp_path):
    at = 8.0
    res = simulate(
        tmp_path, f"timeline:\n  - {{at_s: {at}, event: stuck_angle, thruster: az_sb}}\n"
    )
    ref = simulate(tmp_path, "")
    k = res.at(at)
    i = res.vessel.thrusters.index("az_sb")
    angle = res.trace.col("s")[:, i, S_ANGLE]
    ref_angle = ref.trace.col("s")[:, i, S_ANGLE]
    cmd = res.trace.col("cmd")[:, res.vessel.commands.index["az_sb_angle_sp_deg"]]
    assert res.trace.col("fault")[k:, i, 1].all() and not res.trace.col("fault")[:k, i, 1].any()
    np.testing.assert_array_equal(angle[:k], ref_angle[:k])
    assert np.all(angle[k:] == angle[k - 1]), "the angle must not move from the fault on"
    assert np.ptp(cmd[k:]) > 5.0, "the command should move for the test to mean anything"
    assert np.ptp(np.degrees(ref_angle[k:])) > 5.0, "an intact azimuth follows the command"


def test_stuck_pitch_holds_the_pitch_while_the_command_moves(tmp_path):
    at = 3.0
    res = simulate(tmp_path, f"timeline:\n  - {{at_s: {at}, event: stuck_pitch, thruster: bt1}}\n")
    k = res.at(at)
    i = res.vessel.thrusters.index("bt1")
    pitch = res.trace.col("s")[:, i, S_PITCH]
    cmd = res.trace.col("cmd")[:, res.vessel.commands.index["bt1_pitch_sp_pct"]]
    assert np.all(pitch[k:] == pitch[k - 1])
    assert np.ptp(cmd[k:]) > 5.0
    assert np.ptp(pitch[:k]) > 0.0


# ------------------------------------------------------------------ power plant
def test_generator_trip_takes_its_rating_off_line(tmp_path):
    """DG1 trips at 5 s: off line from that step; available power falls by its rating."""
    at = 5.0
    res = simulate(
        tmp_path, f"timeline:\n  - {{at_s: {at}, event: generator_trip, generator: DG1}}\n"
    )
    k = res.at(at)
    pp = res.vessel.params.power_plant
    g = [x.name for x in pp.generators].index("DG1")
    online = res.trace.col("gen_online")
    assert online[:k].all()
    assert not online[k:, g].any()
    assert online[k:, [j for j in range(len(pp.generators)) if j != g]].all()
    total_kw = sum(x.rated_kw for x in pp.generators)
    consumers_kw = sum(c.load_kw for c in pp.consumers)
    avail = res.trace.col("available_w")
    # one island over the closed tie: every section sees the plant's online rating less consumers
    np.testing.assert_allclose(avail[k - 1], 1e3 * (total_kw - consumers_kw))
    np.testing.assert_allclose(
        avail[k], 1e3 * (total_kw - pp.generators[g].rated_kw - consumers_kw)
    )
    np.testing.assert_allclose(avail[k - 1] - avail[k], 1e3 * pp.generators[g].rated_kw)
    assert _logged(res, "generator_trip") == [pytest.approx(at)]


def test_bus_tie_open_splits_the_islands(tmp_path):
    at = 5.0
    res = simulate(tmp_path, f"timeline:\n  - {{at_s: {at}, event: bus_tie_open, tie: tie_AB}}\n")
    k = res.at(at)
    pp = res.vessel.params.power_plant
    island = res.trace.col("island")
    assert np.all(island[:k] == island[0]) and island[0][0] == island[0][1]
    assert np.all(island[k:, 0] != island[k:, 1])
    avail = res.trace.col("available_w")[k]
    for b, bus in enumerate(pp.buses):
        gen = sum(x.rated_kw for x in pp.generators if x.bus == bus)
        cons = sum(c.load_kw for c in pp.consumers if c.bus == bus)
        assert avail[b] == pytest.approx(1e3 * (gen - cons))
    before = res.trace.col("available_w")[k - 1]
    whole = sum(x.rated_kw for x in pp.generators) - sum(c.load_kw for c in pp.consumers)
    np.testing.assert_allclose(before, 1e3 * whole)


# ------------------------------------------------------------------ sensors
def _sampled(res: Result, period_s: float = 1.0) -> np.ndarray:
    """Indices of the steps that end on a sample of a sensor of ``period_s``."""
    t = res.trace.col("t")
    return np.flatnonzero(np.abs(t / period_s - np.round(t / period_s)) < 1e-6)


def _chan(res: Result, name: str) -> int:
    return res.vessel.sensors.frame.index[name]


def test_sensor_jump_shows_at_the_first_sample_from_at_s(tmp_path):
    """pos1 jumps 10 m north at 12 s: pos1_north_m is the truth until then and the truth plus
    10 m from the first sample at 12 s on; pos1 east and pos2 stay on the truth."""
    at, size = 12.0, 10.0
    res = simulate(
        tmp_path,
        f"timeline:\n  - {{at_s: {at}, event: sensor_jump, sensor: pos1, "
        f"size: {{north_m: {size}}}}}\n",
        duration_s=20.0,
        quiet=True,
    )
    k = res.at(at)
    frame, truth = res.trace.col("frame"), res.trace.col("truth")
    n1, e1, n2 = (_chan(res, c) for c in ("pos1_north_m", "pos1_east_m", "pos2_north_m"))
    for j in _sampled(res):
        offset = frame[j, n1] - truth[j, n1]
        assert offset == pytest.approx(size if j >= k else 0.0, abs=1e-9), res.trace.rows[j]["t"]
        assert frame[j, e1] == pytest.approx(truth[j, e1], abs=1e-9)
        assert frame[j, n2] == pytest.approx(truth[j, n2], abs=1e-9)
    # what the PLC read at the step starting at at_s (sampled before that step) has the jump
    inputs = res.trace.col("inputs")
    assert inputs[k]["GVL_IO.rPosRef1North"] - inputs[k - 1]["GVL_IO.rPosRef1North"] == (
        pytest.approx(size, abs=0.5)
    )
    assert abs(inputs[k]["GVL_IO.rPosRef2North"] - inputs[k - 1]["GVL_IO.rPosRef2North"]) < 0.5
    assert _logged(res, "sensor_jump") == [pytest.approx(at)]


def test_sensor_drift_grows_at_its_rate(tmp_path):
    """pos1 drifts 0.25 m/s north and -0.1 m/s east from 5 s: offset = rate · (t − at_s)."""
    at, rate_n, rate_e = 5.0, 0.25, -0.1
    res = simulate(
        tmp_path,
        f"timeline:\n  - {{at_s: {at}, event: sensor_drift, sensor: pos1, "
        f"rate: {{north_m: {rate_n}, east_m: {rate_e}}}}}\n",
        duration_s=25.0,
        quiet=True,
    )
    t, frame, truth = res.trace.col("t"), res.trace.col("frame"), res.trace.col("truth")
    n1, e1 = _chan(res, "pos1_north_m"), _chan(res, "pos1_east_m")
    checked = 0
    for j in _sampled(res):
        elapsed = max(0.0, t[j] - at)
        assert frame[j, n1] - truth[j, n1] == pytest.approx(rate_n * elapsed, abs=1e-6), t[j]
        assert frame[j, e1] - truth[j, e1] == pytest.approx(rate_e * elapsed, abs=1e-6), t[j]
        checked += t[j] > at
    assert checked >= 19
    assert frame[-1, n1] - truth[-1, n1] == pytest.approx(rate_n * (25.0 - at), abs=1e-6)


def test_sensor_freeze_holds_the_value(tmp_path):
    """gyro1 freezes at 6 s: its heading stays at the last sample while the truth (and gyro2)
    move; its valid flag stays good (a frozen sensor does not know it)."""
    at = 6.0
    res = simulate(
        tmp_path,
        f"timeline:\n  - {{at_s: {at}, event: sensor_freeze, sensor: gyro1}}\n",
        duration_s=20.0,
        quiet=True,
    )
    k = res.at(at)
    frame, truth = res.trace.col("frame"), res.trace.col("truth")
    h1, h2, v1 = (_chan(res, c) for c in ("gyro1_heading_deg", "gyro2_heading_deg", "gyro1_valid"))
    assert np.all(frame[k:, h1] == frame[k - 1, h1])
    assert np.ptp(truth[k:, h1]) > 0.1, "the heading should move for the test to mean anything"
    assert np.ptp(frame[k:, h2]) > 0.1
    assert np.all(frame[:, v1] == 1.0)


def test_sensor_dropout_flags_bad_and_restore_brings_it_back(tmp_path):
    """pos2 drops out at 5 s (GGA quality 0, value held) and is restored at 12 s."""
    at, back = 5.0, 12.0
    res = simulate(
        tmp_path,
        f"timeline:\n  - {{at_s: {at}, event: sensor_dropout, sensor: pos2}}\n"
        f"  - {{at_s: {back}, event: sensor_restore, sensor: pos2}}\n",
        duration_s=20.0,
        quiet=True,
    )
    k, kb = res.at(at), res.at(back)
    frame, truth = res.trace.col("frame"), res.trace.col("truth")
    q2, n2, q1 = (_chan(res, c) for c in ("pos2_quality", "pos2_north_m", "pos1_quality"))
    assert np.all(frame[:k, q2] == 2.0)
    assert np.all(frame[k:kb, q2] == 0.0)
    assert np.all(frame[kb:, q2] == 2.0)
    assert np.all(frame[:, q1] == 2.0)
    assert np.all(frame[k:kb, n2] == frame[k - 1, n2])
    # restored at the step starting at 12 s, sampled then (the truth of the step before's end)
    assert frame[kb, n2] == pytest.approx(truth[kb - 1, n2], abs=1e-9)
    for j in _sampled(res):
        if j >= kb:
            assert frame[j, n2] == pytest.approx(truth[j, n2], abs=1e-9)
    inputs = res.trace.col("inputs")
    assert [r["GVL_IO.iPosRef2Quality"] for r in inputs[k - 1 : k + 1]] == [2.0, 0.0]
    assert _logged(res, "sensor_dropout") == [pytest.approx(at)]
    assert _logged(res, "sensor_restore") == [pytest.approx(back)]


@pytest.mark.parametrize("value", ["nan", "-inf"])
def test_sensor_nan_reaches_the_plc_and_raises_its_alarm(tmp_path, value):
    """pos1 reads NaN (or -inf), flagged good, from 10 s for 3 s, through the in-process
    soft-PLC link: the ST reads exactly that, raises posref1 (and nothing else of the
    sensors), keeps every REAL output finite, and has the live value back at 13 s."""
    at, lasting = 10.0, 3.0
    res = simulate(
        tmp_path,
        f"timeline:\n  - {{at_s: {at}, event: sensor_nan, sensor: pos1, value: '{value}', "
        f"duration_s: {lasting}}}\n",
        duration_s=20.0,
        link="softplc",
        quiet=True,
    )
    k, kb = res.at(at), res.at(at + lasting)
    bad = {"nan": math.nan, "-inf": -math.inf}[value]
    inputs, outputs = res.trace.col("inputs"), res.trace.col("outputs")
    for j in range(len(inputs)):
        for name in ("GVL_IO.rPosRef1North", "GVL_IO.rPosRef1East"):
            x = inputs[j][name]
            if k <= j < kb:
                assert x == bad or (math.isnan(bad) and math.isnan(x)), (j, name, x)
            else:
                assert math.isfinite(x), (j, name, x)
        assert inputs[j]["GVL_IO.iPosRef1Quality"] == 2.0  # flagged good throughout
        o = outputs[j]
        assert all(math.isfinite(v) for n, v in o.items() if n.startswith("GVL_IO.r")), j
        for alarm in ("PosRef2", "PosRefLost", "Gyro1", "Gyro2", "Wind", "Numeric"):
            assert not o[f"GVL_IO.xAlm{alarm}"], (j, alarm)
    alarm = [bool(o["GVL_IO.xAlmPosRef1"]) for o in outputs]
    assert not any(alarm[: k - 1]) and all(alarm[k + 2 : kb])  # a PLC cycle may lag
    assert _logged(res, "sensor_nan") == [pytest.approx(at)]


# ------------------------------------------------------------------ operator, weather
def test_setpoint_change_reaches_the_plc_at_at_s(tmp_path):
    at = 4.0
    res = simulate(
        tmp_path,
        f"timeline:\n  - {{at_s: {at}, event: setpoint, north_m: 12.5, heading_deg: 20}}\n",
        duration_s=8.0,
        link="softplc",
    )
    k = res.at(at)
    op, inputs = res.trace.col("operator"), res.trace.col("inputs")
    assert all(o["north_m"] == 0.0 and o["heading_deg"] == 0.0 for o in op[:k])
    assert all(o["north_m"] == 12.5 and o["heading_deg"] == 20.0 for o in op[k:])
    assert all(o["east_m"] == 0.0 for o in op)
    assert [r["GVL_IO.rSpNorth"] for r in inputs[k - 1 : k + 1]] == [0.0, 12.5]
    assert all(r["GVL_IO.rSpNorth"] == 12.5 and r["GVL_IO.rSpHeading"] == 20.0 for r in inputs[k:])
    assert res.log[-1][1:] == ("setpoint", "12.5 20")


def test_mode_standby_reaches_the_plc(tmp_path):
    """The operator selects standby at 4 s: the PLC's mode input goes 0 at that step and its
    active-mode output follows within two task cycles."""
    at = 4.0
    res = simulate(
        tmp_path,
        f"timeline:\n  - {{at_s: {at}, event: mode, mode: standby}}\n",
        duration_s=8.0,
        link="softplc",
    )
    k = res.at(at)
    inputs, outputs = res.trace.col("inputs"), res.trace.col("outputs")
    mode_in = np.array([r["GVL_IO.iModeCmd"] for r in inputs])
    active = np.array([r["GVL_IO.iModeActive"] for r in outputs])
    assert np.all(mode_in[:k] == 1.0) and np.all(mode_in[k:] == 0.0)
    assert np.all(active[k - 20 : k] == 1.0), "auto before the event"
    cycles = math.ceil(2 * res.scenario.plc.cycle_ms / 1e3 / DT)
    assert np.all(active[k + cycles :] != 1.0)
    first = k + int(np.argmax(active[k:] != 1.0))
    assert k <= first <= k + cycles
    assert _logged(res, "mode") == [pytest.approx(at)]


def test_environment_change_at_at_s(tmp_path):
    """The wind rises from 20 to 40 kn at 5 s; the current, not named, stays 1.5 kn; the wind
    load on the beam roughly quadruples (load ∝ V²)."""
    at = 5.0
    res = simulate(
        tmp_path,
        f"timeline:\n  - {{at_s: {at}, event: environment, wind: {{speed_kn: 40}}}}\n",
        duration_s=10.0,
    )
    k = res.at(at)
    wind = res.trace.col("wind_kn")
    assert np.all(wind[:k] == 20.0) and np.all(wind[k:] == 40.0)
    assert np.all(res.trace.col("current_kn") == 1.5)
    assert res.vessel.environment.wind.from_deg == 90.0
    y = res.trace.col("wind_load")[:, 1]
    ratio = np.mean(np.abs(y[k : k + 60])) / np.mean(np.abs(y[k - 60 : k]))
    assert 2.5 < ratio < 6.0
    assert _logged(res, "environment") == [pytest.approx(at)]


# ------------------------------------------------------------------ comms loss
def test_comms_loss_cuts_the_loop_and_trips_the_watchdog(tmp_path):
    """A 5 s comms loss at 10 s: thruster commands lost exactly for the steps starting in
    [10, 15) s, the PLC's heartbeat input frozen, the vessel's commands frozen while the
    PLC's outputs are still read, and the watchdog alarm after bench_watchdog_s."""
    at, duration = 10.0, 5.0
    watchdog_s = yaml.safe_load((ROOT / "plc" / "params.yaml").read_text())["supervision"][
        "bench_watchdog_s"
    ]
    res = simulate(
        tmp_path,
        f"timeline:\n  - {{at_s: {at}, event: comms_loss, duration_s: {duration}}}\n",
        duration_s=25.0,
        link="softplc",
    )
    k, kr = res.at(at), res.at(at + duration)
    lost = res.trace.col("lost")
    assert not lost[:k].any()
    assert lost[k:kr].all()
    assert not lost[kr:].any()
    inputs, outputs = res.trace.col("inputs"), res.trace.col("outputs")
    hb = np.array([r["GVL_IO.udiBenchHeartbeat"] for r in inputs])
    assert np.all(np.diff(hb[:k]) == 1.0)
    assert np.all(hb[k:kr] == hb[k - 1]), "the PLC keeps the last heartbeat it got"
    assert np.all(np.diff(hb[kr:]) == 1.0)
    assert hb[kr] == hb[k - 1] + 1
    # the vessel's commands stand still during the loss, and follow the PLC again after
    cmd = res.trace.col("cmd")
    rpm = res.vessel.commands.index["az_ps_rpm_sp"]
    assert np.all(cmd[k:kr, rpm] == cmd[k - 1, rpm])
    plc_rpm = np.array([r["GVL_IO.rAzPsRpmSp"] for r in outputs])
    np.testing.assert_allclose(cmd[kr:, rpm], plc_rpm[kr:])
    # watchdog: raised about bench_watchdog_s after the heartbeat stood still
    alarm = np.array([r["GVL_IO.xAlmWatchdog"] for r in outputs], dtype=float)
    assert not alarm[:k].any()
    first = int(np.argmax(alarm > 0.5))
    t_alarm = first * DT  # start time of the step whose outputs carry the alarm
    cycle_s = res.scenario.plc.cycle_ms / 1e3
    assert at + watchdog_s - DT - 1e-9 <= t_alarm <= at + watchdog_s + 2 * cycle_s + 1e-9
    assert alarm[first:kr].all()
    assert not alarm[-1], "the alarm clears once the heartbeat moves again"
    # the event log: the loss and its end, at those times
    kinds = [(kind, detail) for _, kind, detail in res.log]
    assert kinds == [("comms_loss", "5"), ("comms_restored", "")]
    assert [t for t, _, _ in res.log] == [pytest.approx(at), pytest.approx(at + duration)]


def test_two_events_at_one_time_both_apply_in_order(tmp_path):
    """Events at the same at_s take effect in the same step, logged in file order."""
    at = 3.0
    res = simulate(
        tmp_path,
        f"timeline:\n  - {{at_s: {at}, event: generator_trip, generator: DG4}}\n"
        f"  - {{at_s: 1.0, event: setpoint, east_m: 2.0}}\n"
        f"  - {{at_s: {at}, event: thruster_trip, thruster: bt2}}\n",
        duration_s=5.0,
    )
    k = res.at(at)
    assert [(round(t, 6), kind) for t, kind, _ in res.log] == [
        (1.0, "setpoint"),
        (at, "generator_trip"),
        (at, "thruster_trip"),
    ]
    i = res.vessel.thrusters.index("bt2")
    assert res.trace.col("fault")[k, i, 0] and not res.trace.col("fault")[k - 1, i, 0]
    assert not res.trace.col("gen_online")[k, 3] and res.trace.col("gen_online")[k - 1, 3]
