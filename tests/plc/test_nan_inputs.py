"""A NaN or an infinity on any REAL input: the ST and the reference reject it like a failed
sensor, raise that input's alarm, keep every output finite, and recover as after any
rejection once finite values return.

The expected alarm of each input is an independent table here; the recovery time is
the parameter file's (a rejected reference comes back after its recovery time of good
values, a thruster as soon as its feedback is good again). The vessel holds station
at the origin heading 030; the estimate must stay within noise of that truth.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from plc.reference import Regulator
from plc.reference.allocation import ForceAllocation
from plc.reference.control import MovingAverage, ReferenceFilter
from plc.reference.measurement import LowPass2, real_finite
from plc.reference.params import load_parameters
from plc.softplc import compile_st
from plc.softplc.tagged import TaggedProgram
from plc.tags import load_tags

ROOT = Path(__file__).resolve().parents[2]
ST_DIR = ROOT / "plc" / "st"
P = load_parameters()
CYCLE_S = P.cycle_s
HEADING_DEG = 30.0
ANTENNA = ((10.0, -2.0), (10.0, 2.0))  # body x, y (m), as plc/params.yaml
THRUSTERS = ("AzPs", "AzSb", "Bt1", "Bt2")
AUTO_FROM = 10
BAD_FROM = 300  # first scan with a bad value
RUN_SCANS = 40  # a run of bad values: 2 s
BAD_VALUES = {"nan": math.nan, "+inf": math.inf, "-inf": -math.inf}


def _scans(seconds: float) -> int:
    return round(seconds / CYCLE_S)


# Each REAL input the measurement handling takes: the alarm a bad value must raise, and the
# scans of good values after which that alarm clears (0: at the first good scan).
EXPECTED = {
    "rPosRef1North": ("xAlmPosRef1", _scans(P.pos_recover_s)),
    "rPosRef1East": ("xAlmPosRef1", _scans(P.pos_recover_s)),
    "rPosRef2North": ("xAlmPosRef2", _scans(P.pos_recover_s)),
    "rPosRef2East": ("xAlmPosRef2", _scans(P.pos_recover_s)),
    "rGyro1Heading": ("xAlmGyro1", _scans(P.gyro_recover_s)),
    "rGyro2Heading": ("xAlmGyro2", _scans(P.gyro_recover_s)),
    "rWindSpeed": ("xAlmWind", _scans(P.gyro_recover_s)),
    "rWindDirRel": ("xAlmWind", _scans(P.gyro_recover_s)),
    **{
        f"r{t}{sig}": ("xAlmThruster", 0)
        for t in THRUSTERS
        for sig in ("Rpm", "Angle" if t.startswith("Az") else "Pitch", "Power")
    },
}
SENSOR_ALARMS = sorted({alarm for alarm, _ in EXPECTED.values()} | {
    "xAlmPosRefLost", "xAlmPosRefDisagree", "xAlmGyroLost", "xAlmGyroDisagree", "xAlmNumeric",
})  # fmt: skip
"""Alarms that a bad value on one input must leave off, except its own."""


def station_inputs(n_scans: int, seed: int = 3):
    """Yield (scan, inputs by tag name without the GVL prefix): station keeping with noise.

    DGNSS at 1 Hz and gyros at 10 Hz, held between samples; a gusting wind sensor at
    1 Hz; every thruster running and ready, its azimuth angles wandering.
    """
    rng = np.random.default_rng(seed)
    psi = math.radians(HEADING_DEG)
    held: dict[str, float] = {}
    for k in range(n_scans):
        if k % 20 == 0:
            for r, (ax, ay) in enumerate(ANTENNA, start=1):
                held[f"n{r}"] = math.cos(psi) * ax - math.sin(psi) * ay + rng.normal(0.0, 0.3)
                held[f"e{r}"] = math.sin(psi) * ax + math.cos(psi) * ay + rng.normal(0.0, 0.3)
            held["ws"] = 12.0 + rng.normal(0.0, 0.5)
            held["wd"] = 40.0 + rng.normal(0.0, 3.0)
        if k % 2 == 0:
            held["g1"] = HEADING_DEG + rng.normal(0.0, 0.05)
            held["g2"] = HEADING_DEG + rng.normal(0.0, 0.05)
        i = {
            "rPosRef1North": held["n1"], "rPosRef1East": held["e1"], "iPosRef1Quality": 2,
            "rPosRef2North": held["n2"], "rPosRef2East": held["e2"], "iPosRef2Quality": 2,
            "rGyro1Heading": held["g1"], "xGyro1Valid": True,
            "rGyro2Heading": held["g2"], "xGyro2Valid": True,
            "rWindSpeed": held["ws"], "rWindDirRel": held["wd"], "xWindValid": True,
            "iModeCmd": 1 if k >= AUTO_FROM else 0,
            "rSpNorth": 0.0, "rSpEast": 0.0, "rSpHeading": HEADING_DEG,
            "udiBenchHeartbeat": k + 1,
        }  # fmt: skip
        for t in THRUSTERS:
            azimuth = t.startswith("Az")
            i[f"r{t}Rpm"] = 100.0 + rng.normal(0.0, 1.0)
            i[f"r{t}Angle" if azimuth else f"r{t}Pitch"] = rng.normal(0.0, 20.0 if azimuth else 5.0)
            i[f"r{t}Power"] = 800.0 + rng.normal(0.0, 10.0)
            i[f"x{t}Ready"] = i[f"x{t}Running"] = i[f"x{t}Valid"] = True
        yield k, i


@pytest.fixture(scope="module")
def tags():
    return load_tags()


def _f32(x: float) -> float:
    return float(np.float32(x))


def run_both(project, tags, bad: dict[int, dict[str, float]], n_scans: int):
    """Run the ST and the reference side by side; ``bad`` overrides inputs by scan.

    Returns the outputs of each by scan: two lists of dicts keyed without the prefix.
    """
    st = TaggedProgram(project.instance("DP_MAIN", cycle_ms=50), tags)
    ref = Regulator()
    got_st, got_ref = [], []
    for k, i in station_inputs(n_scans):
        i.update(bad.get(k, {}))
        frame = {f"GVL_IO.{n}": _f32(v) if isinstance(v, float) else v for n, v in i.items()}
        got_st.append({n[7:]: v for n, v in st.step(frame).items()})
        got_ref.append({n[7:]: v for n, v in ref.step(frame).items()})
    return got_st, got_ref


def _check(outputs: list[dict], alarm: str, first: int, last: int, recover_n: int, who: str):
    """The alarm on exactly from ``first`` until ``recover_n`` good scans after ``last``;
    every other sensor alarm off; every REAL output finite; the estimate on station."""
    clear_at = last + max(recover_n, 1)
    for k, o in enumerate(outputs):
        where = f"{who} scan {k}"
        for name, v in o.items():
            if name.startswith("r"):
                assert math.isfinite(v), f"{where}: {name} = {v}"
        if k < AUTO_FROM + 1:
            continue
        want = first <= k < clear_at
        assert bool(o[alarm]) == want, f"{where}: {alarm} {bool(o[alarm])}, want {want}"
        for other in SENSOR_ALARMS:
            if other != alarm:
                assert not o[other], f"{where}: {other} raised by a bad value on another input"
        assert math.hypot(o["rEstNorth"], o["rEstEast"]) < 1.5, f"{where}: estimate off station"
        head_err = (o["rEstHeading"] - HEADING_DEG + 180.0) % 360.0 - 180.0
        assert abs(head_err) < 0.5, f"{where}: heading estimate {o['rEstHeading']}"
        assert o["iModeActive"] == 1, f"{where}: left auto"


CASES = [
    pytest.param(tag, label, run, id=f"{tag}-{label}-{'run' if run else 'single'}")
    for tag in EXPECTED
    for label in BAD_VALUES
    for run in (False, True)
]


@pytest.mark.parametrize("tag,label,run", CASES)
def test_a_bad_value_raises_its_alarm_and_nothing_goes_nan(regulator, tags, tag, label, run):
    alarm, recover_n = EXPECTED[tag]
    last = BAD_FROM + (RUN_SCANS - 1 if run else 0)
    bad = {k: {tag: BAD_VALUES[label]} for k in range(BAD_FROM, last + 1)}
    n_scans = last + recover_n + 40
    got_st, got_ref = run_both(regulator, tags, bad, n_scans)
    _check(got_st, alarm, BAD_FROM, last, recover_n, "ST")
    _check(got_ref, alarm, BAD_FROM, last, recover_n, "reference")


def test_bad_values_on_every_input_at_once_then_recovery(regulator, tags):
    """NaN, +inf and -inf in turn on all of them for 2 s: every sensor alarm and the lost
    alarms rise, the estimate dead-reckons, no output goes NaN; all clear afterwards."""
    last = BAD_FROM + RUN_SCANS - 1
    values = list(BAD_VALUES.values())
    bad = {k: {t: values[(k + j) % 3] for j, t in enumerate(EXPECTED)}
           for k in range(BAD_FROM, last + 1)}  # fmt: skip
    n_scans = last + max(n for _, n in EXPECTED.values()) + 40
    for who, outputs in zip(
        ("ST", "reference"), run_both(regulator, tags, bad, n_scans), strict=True
    ):
        for k, o in enumerate(outputs):
            for name, v in o.items():
                if name.startswith("r"):
                    assert math.isfinite(v), f"{who} scan {k}: {name} = {v}"
            if BAD_FROM <= k <= last:
                for a in ("xAlmPosRef1", "xAlmPosRef2", "xAlmPosRefLost", "xAlmGyro1",
                          "xAlmGyro2", "xAlmGyroLost", "xAlmWind", "xAlmThruster"):  # fmt: skip
                    assert o[a], f"{who} scan {k}: {a} not raised"
                # no thruster usable: no thrust
                for sp in ("rAzPsThrustSp", "rAzSbThrustSp", "rBt1ThrustSp", "rBt2ThrustSp"):
                    assert o[sp] == 0.0, f"{who} scan {k}: {sp} = {o[sp]}"
            assert not o["xAlmNumeric"], f"{who} scan {k}: an internal state went non-finite"
        end = outputs[-1]
        assert not any(end[a] for a in SENSOR_ALARMS), f"{who}: not recovered"
        assert math.hypot(end["rEstNorth"], end["rEstEast"]) < 1.5


@pytest.mark.parametrize("tag", ["rSpNorth", "rSpEast", "rSpHeading"])
@pytest.mark.parametrize("label", list(BAD_VALUES))
def test_a_bad_operator_setpoint_leaves_the_last_in_force(regulator, tags, tag, label):
    """The reference keeps following the last set-point; xAlmNumeric on for those scans."""
    last = BAD_FROM + RUN_SCANS - 1
    bad = {k: {tag: BAD_VALUES[label]} for k in range(BAD_FROM, last + 1)}
    for who, outputs in zip(
        ("ST", "reference"), run_both(regulator, tags, bad, last + 20), strict=True
    ):
        for k, o in enumerate(outputs):
            for name, v in o.items():
                if name.startswith("r"):
                    assert math.isfinite(v), f"{who} scan {k}: {name} = {v}"
            if k > AUTO_FROM:
                assert bool(o["xAlmNumeric"]) == (BAD_FROM <= k <= last), f"{who} scan {k}"
                # the set-point in force is the station: the reference stays near it
                assert math.hypot(o["rRefNorth"], o["rRefEast"]) < 1.5, f"{who} scan {k}"
                head = (o["rRefHeading"] - HEADING_DEG + 180.0) % 360.0 - 180.0
                assert abs(head) < 0.5, f"{who} scan {k}"


# ------------------------------------------------ internal states, defence in depth
GUARD_PROGRAM = """PROGRAM GUARDS
VAR
    fbLp : FB_LowPass2;
    fbRef : FB_RefFilter;
    fbAvg : FB_MovingAverage;
    fbFal : FB_FAL;
    arTau : ARRAY[1..3] OF REAL;
    axReady : ARRAY[1..4] OF BOOL := [TRUE, TRUE, FALSE, FALSE];   (* azimuths steer *)
    arAngleFb : ARRAY[1..2] OF REAL;
    rIn : REAL;
    rGain : REAL;
    arSp : ARRAY[1..3] OF REAL;
    arStart : ARRAY[1..3] OF REAL;
    arSample : ARRAY[1..3] OF REAL;
END_VAR
    fbLp(rIn := rIn, rGain := rGain, xReset := FALSE, xWrap := FALSE);
    fbRef(arSetpoint := arSp, arStart := arStart, xReset := FALSE);
    fbAvg(arSample := arSample, xReset := FALSE);
    fbFal(arTau := arTau, axReady := axReady, arAngleFb := arAngleFb, xReset := FALSE);
END_PROGRAM
"""


@pytest.fixture(scope="module")
def guards(tmp_path_factory):
    """The regulator's blocks called directly, past DP_MAIN's input checks."""
    d = tmp_path_factory.mktemp("guards")
    for f in ST_DIR.glob("*.st"):
        shutil.copy(f, d)
    (d / "GUARDS.st").write_text(GUARD_PROGRAM)
    return compile_st(d)


def test_low_pass_holds_on_a_bad_input_and_restarts_on_a_bad_state(guards):
    st = guards.instance("GUARDS", cycle_ms=50)
    ref = LowPass2()
    st["rGain"] = 0.5
    st["rIn"] = 4.0
    st.scan()
    ref.update(4.0, 0.5)
    assert (st["fbLp.rX1"], st["fbLp.rX2"]) == (ref.x1, ref.x2) == (2.0, 1.0)  # by hand
    st["rIn"] = math.nan
    st.scan()
    ref.update(math.nan, 0.5)
    assert st["fbLp.xFault"] and ref.fault
    assert (st["fbLp.rX1"], st["fbLp.rX2"]) == (ref.x1, ref.x2) == (2.0, 1.0)  # held
    st["rIn"], st["rGain"] = 6.0, math.nan  # a gain that makes the states NaN
    st.scan()
    ref.update(6.0, math.nan)
    assert st["fbLp.xFault"] and ref.fault
    assert (st["fbLp.rX1"], st["fbLp.rX2"]) == (ref.x1, ref.x2) == (6.0, 6.0)  # at rest at rIn
    st["rGain"] = 0.5
    st.scan()
    ref.update(6.0, 0.5)
    assert not st["fbLp.xFault"] and not ref.fault


def test_reference_filter_restarts_at_the_vessel_on_a_bad_step(guards):
    st = guards.instance("GUARDS", cycle_ms=50)
    ref = ReferenceFilter()
    start = (5.0, -3.0, 0.25)
    for k in range(3):
        st[f"arStart[{k + 1}]"] = start[k]
        st[f"arSp[{k + 1}]"] = 0.0
    st["arSp[1]"] = math.inf  # past DP_MAIN's check on the operator's set-point
    st.scan()
    ref.update(math.inf, 0.0, 0.0, P, start=start)
    assert st["fbRef.xFault"] and ref.fault
    want = [_f32(x) for x in start]
    assert [st[f"fbRef.arPos[{k}]"] for k in (1, 2, 3)] == want
    assert [st[f"fbRef.arVel[{k}]"] for k in (1, 2, 3)] == [0.0, 0.0, 0.0]
    assert ref.pos == list(start) and ref.vel == [0.0, 0.0, 0.0]


def test_moving_average_counts_a_bad_sample_as_zero(guards):
    st = guards.instance("GUARDS", cycle_ms=50)
    ref = MovingAverage()
    per_bin = _scans(P.average_bin_s)
    n_bins = round(P.average_window_s / P.average_bin_s)
    samples = [10.0] * per_bin
    samples[3] = math.nan
    for k, x in enumerate(samples):
        st["arSample[1]"] = x
        st.scan()
        ref.update((x, 0.0, 0.0), P)
        assert bool(st["fbAvg.xFault"]) == ref.fault == (k == 3)
    # one bin of (per_bin - 1) tens and a zero, over the window's bins
    want = 10.0 * (per_bin - 1) / per_bin / n_bins
    assert st["fbAvg.arOut[1]"] == pytest.approx(want, rel=1e-6)
    assert ref.out[0] == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_allocation_gives_no_thrust_for_a_demand_that_is_no_number(guards, bad):
    """A good demand, then one with a bad sway: no thrust at all, the azimuth angles kept
    from the good demand, xFault; the good demand again allocates again."""
    st = guards.instance("GUARDS", cycle_ms=50)
    ref = ForceAllocation()
    ready = (True, True, False, False)  # no tunnels: both azimuths steer (configuration 6)
    good = (100.0, 60.0, 2000.0)
    angles: list[float] = []
    for tau, want_fault in ((good, False), ((100.0, bad, 2000.0), True), (good, False)):
        for k in range(3):
            st[f"arTau[{k + 1}]"] = tau[k]
        st.scan()
        ref.update(tau, ready, (0.0, 0.0), P)
        assert bool(st["fbFal.xFault"]) == ref.fault == want_fault
        thrusts = [st["fbFal.arAzThrust[1]"], st["fbFal.arAzThrust[2]"],
                   st["fbFal.arBtThrust[1]"], st["fbFal.arBtThrust[2]"]]  # fmt: skip
        assert all(math.isfinite(x) for x in thrusts)
        assert all(math.isfinite(x) for x in (*ref.az_thrust, *ref.bt_thrust, *ref.angle))
        got = [st["fbFal.arAngle[1]"], st["fbFal.arAngle[2]"]]
        if want_fault:
            assert thrusts == [0.0] * 4 and [*ref.az_thrust, *ref.bt_thrust] == [0.0] * 4
            assert got == angles and ref.angle == pytest.approx(angles, abs=1e-5)  # kept
        else:
            assert any(abs(a) > 0.01 for a in got)  # the good demand steers
            assert ref.angle == pytest.approx(got, abs=1e-5)
            assert max(thrusts) > 10.0
            angles = got


# ------------------------------------------------ the engine's IEEE semantics
IEEE_PROGRAM = """PROGRAM IEEE
VAR
    rX : REAL;
    xFinite : BOOL;
    xEq : BOOL;
    xNe : BOOL;
    xLt : BOOL;
    xLe : BOOL;
    xGt : BOOL;
    xGe : BOOL;
    rAbs : REAL;
END_VAR
    xFinite := FC_IsFinite(rX);
    xEq := rX = rX;
    xNe := rX <> rX;
    xLt := rX < REAL#1.0;
    xLe := rX <= REAL#1.0;
    xGt := rX > REAL#1.0;
    xGe := rX >= REAL#1.0;
    rAbs := ABS(rX);
END_PROGRAM
"""
F32_MAX = float(np.finfo(np.float32).max)


@pytest.fixture(scope="module")
def ieee(tmp_path_factory):
    """FC_IsFinite of the regulator's sources, called from the IEEE program (compiled once)."""
    d = tmp_path_factory.mktemp("ieee")
    shutil.copy(ST_DIR / "FC_IsFinite.st", d)
    (d / "IEEE.st").write_text(IEEE_PROGRAM)
    return compile_st(d)


@pytest.mark.parametrize(
    "x",
    [0.0, -0.0, 1.0, -2.5, 1e-45, F32_MAX, -F32_MAX, 3.4028235e38, 3.5e38, -1e39,
     math.inf, -math.inf, math.nan, -math.nan,
     2.0**128 - 2.0**103, math.nextafter(2.0**128 - 2.0**103, 0.0)],  # the rounding edge
)  # fmt: skip
def test_fc_isfinite_and_nan_comparisons_are_ieee_float32(ieee, x):
    """FC_IsFinite on the engine (and the reference's real_finite of the float) is numpy's
    isfinite of the float32 the REAL holds; every
    ordered comparison with NaN is FALSE, NaN <> NaN is TRUE; ABS keeps NaN and infinity."""
    prog = ieee.instance("IEEE", cycle_ms=50)
    prog["rX"] = x
    prog.scan()
    with np.errstate(over="ignore"):
        r = np.float32(x)  # what the REAL holds: beyond the largest float32 it is infinite
    assert prog["xFinite"] == bool(np.isfinite(r)) == real_finite(x)  # the reference's too
    want = {"xEq": r == r, "xNe": r != r, "xLt": r < 1, "xLe": r <= 1, "xGt": r > 1,
            "xGe": r >= 1}  # fmt: skip
    assert {k: prog[k] for k in want} == {k: bool(v) for k, v in want.items()}
    a = prog["rAbs"]
    assert (math.isnan(a) and math.isnan(r)) or a == abs(float(r))
