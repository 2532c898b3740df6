"""The ST regulator on the soft-PLC against the Python reference, scan by scan.

A scripted random walk of 10,000 scans drives both with the same inputs: the
vessel wandering around its set-point so that Eq. (6) visits its three
configurations, set-point and mode changes, position-reference jumps,
freezes and dropouts, gyro and wind-sensor failures, every degraded
allocation, and bench-heartbeat stalls. The outputs agree to float32
precision (relative 1e-5), or to the absolute tolerance a tag declares.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from plc.reference import Regulator
from plc.softplc import compile_st
from plc.softplc.tagged import TaggedProgram
from plc.tags import load_tags

SCANS = 10_000
CYCLE_S = 0.05
ANTENNA = ((10.0, -2.0), (10.0, 2.0))
THRUSTERS = ("AzPs", "AzSb", "Bt1", "Bt2")


def f32(x: float) -> float:
    """What a REAL input holds: the nearest float32."""
    return float(np.float32(x))


def _ready(k: int) -> tuple[bool, bool, bool, bool]:
    """Thruster availability by scan: every degraded allocation in turn."""
    plan = [
        (7000, 7400, (False, True, True, True)),  # port azimuth lost: 4
        (7400, 7800, (True, False, True, True)),  # starboard azimuth lost: 5
        (7800, 8200, (True, True, False, False)),  # no tunnels: 6
        (8200, 8400, (True, True, True, False)),  # one tunnel: 1-3 on the other
        (8400, 8600, (False, True, False, False)),  # one azimuth alone: 7
        (8600, 8800, (False, False, True, True)),  # tunnels alone: 8
        (8800, 8900, (False, False, False, False)),  # nothing: 0
    ]
    for lo, hi, ready in plan:
        if lo <= k < hi:
            return ready
    return True, True, True, True


def input_walk(seed: int = 7):
    """Yield (scan, inputs by tag) for the scripted walk."""
    rng = np.random.default_rng(seed)
    sp = [0.0, 0.0, 0.0]  # set-point north, east (m), heading (deg)
    offset = np.zeros(2)  # vessel off its set-point (m)
    psi_deg = 0.0
    held = {}
    wind_speed, wind_dir = 10.0, 90.0
    angle = [90.0, 0.0]
    hb = 0
    for k in range(SCANS):
        # where the vessel wanders: phases that call for sway either way, then surge
        target = {0: (0.0, 15.0), 1: (0.0, -15.0), 2: (20.0, 0.0), 3: (-20.0, 0.0)}[(k // 600) % 4]
        offset += 0.02 * (np.array(target) - offset) + rng.normal(0.0, 0.3, 2)
        if k == 1500:
            sp[0] = 30.0
        if k == 4000:
            sp[1] = -40.0
        if k == 6000:
            sp[2] = 350.0  # heading change across north
        psi_deg = (psi_deg + 0.02 * (((sp[2] - psi_deg + 180.0) % 360.0) - 180.0)
                   + rng.normal(0.0, 0.05)) % 360.0  # fmt: skip
        psi = math.radians(psi_deg)
        north, east = sp[0] + offset[0], sp[1] + offset[1]
        i = {}
        if k % 20 == 0:  # DGNSS at 1 Hz, held between samples
            for r, (ax, ay) in enumerate(ANTENNA, start=1):
                held[f"n{r}"] = north + math.cos(psi) * ax - math.sin(psi) * ay + rng.normal(0, 0.3)
                held[f"e{r}"] = east + math.sin(psi) * ax + math.cos(psi) * ay + rng.normal(0, 0.3)
        n1, e1, n2, e2 = held["n1"], held["e1"], held["n2"], held["e2"]
        if k >= 2500:
            n1 += 10.0  # reference 1 jumps by 10 m and stays off
        if 3000 <= k < 3200:
            n2, e2 = held.setdefault("frozen2", (n2, e2))  # reference 2 frozen
        i["rPosRef1North"], i["rPosRef1East"] = n1, e1
        i["rPosRef2North"], i["rPosRef2East"] = n2, e2
        i["iPosRef1Quality"] = 0 if 3500 <= k < 3700 else 2
        i["iPosRef2Quality"] = 2
        if k % 2 == 0:
            held["g1"] = (psi_deg + rng.normal(0, 0.05)) % 360.0
            held["g2"] = (psi_deg + rng.normal(0, 0.05)) % 360.0
        g1 = held.setdefault("gfrozen", held["g1"]) if 4500 <= k < 4700 else held["g1"]
        g2 = (held["g2"] + 4.0) % 360.0 if 5300 <= k < 5500 else held["g2"]
        i["rGyro1Heading"], i["xGyro1Valid"] = g1, True
        i["rGyro2Heading"], i["xGyro2Valid"] = g2, not 5000 <= k < 5200
        if k % 20 == 0 and not 5800 <= k < 6000:
            wind_speed = max(0.0, wind_speed + rng.normal(0.0, 0.5))
            wind_dir = (wind_dir + rng.normal(0.0, 5.0)) % 360.0
        i["rWindSpeed"], i["rWindDirRel"] = wind_speed, wind_dir
        i["xWindValid"] = not 5600 <= k < 5800
        ready = _ready(k)
        for t, ok in zip(THRUSTERS, ready, strict=True):
            i[f"r{t}Rpm"] = 100.0 if ok else 0.0
            i[f"r{t}Power"] = 1000.0 if ok else 0.0
            i[f"x{t}Ready"] = ok
            i[f"x{t}Running"] = ok
            i[f"x{t}Valid"] = True
        for a in range(2):
            angle[a] = (angle[a] + rng.normal(0.0, 2.0) + 180.0) % 360.0 - 180.0
        i["rAzPsAngle"], i["rAzSbAngle"] = angle
        i["rBt1Pitch"] = i["rBt2Pitch"] = 0.0
        i["iModeCmd"] = 0 if k < 200 or 6500 <= k < 6600 else 1
        i["rSpNorth"], i["rSpEast"], i["rSpHeading"] = sp
        if not (9000 <= k < 9100 or 9200 <= k < 9500):
            hb += 1  # the bench heartbeat, stalled twice
        i["udiBenchHeartbeat"] = hb
        yield (
            k,
            {f"GVL_IO.{name}": (f32(v) if isinstance(v, float) else v) for name, v in i.items()},
        )


@pytest.fixture(scope="module")
def tags():
    return {t.tag: t for t in load_tags()}


def test_st_matches_reference_over_10000_scans(tags):
    """Every output, every scan: relative 1e-5 or the tag's absolute tolerance."""
    st = TaggedProgram(compile_st("plc/st").instance("DP_MAIN", cycle_ms=50), tags.values())
    ref = Regulator()
    configs, alarms_seen = set(), set()
    worst: dict[str, tuple[float, int]] = {}
    for k, inputs in input_walk():
        got = st.step(inputs)
        want = ref.step(inputs)
        for name, w in want.items():
            g = got[name]
            if tags[name].iec_type in ("BOOL", "INT", "UDINT"):
                assert g == w, f"scan {k}: {name} ST {g} reference {w}"
                continue
            allowed = max(1e-5 * abs(w), tags[name].tolerance or 0.0, 1e-6)
            err = abs(g - w)
            assert err <= allowed, f"scan {k}: {name} ST {g} reference {w} (allowed {allowed:g})"
            if err > worst.get(name, (0.0, 0))[0]:
                worst[name] = (err, k)
        configs.add(want["GVL_IO.iFalConfig"])
        alarms_seen |= {n for n, v in want.items() if n.startswith("GVL_IO.xAlm") and v}
    # the walk covered what it claims to
    assert configs == set(range(9))
    for alarm in ("PosRef1", "PosRef2", "PosRefDisagree", "Gyro1", "Gyro2", "GyroDisagree",
                  "Wind", "Thruster", "Saturation", "Watchdog", "Position"):  # fmt: skip
        assert f"GVL_IO.xAlm{alarm}" in alarms_seen, alarm
