"""A scripted random walk of the regulator's inputs, scan by scan (see ``input_walk``).

It drives the ST regulator against the Python reference (``tests/plc/test_equivalence.py``)
and the compiled ST backend against the Python one (``tests/plc/softplc/test_backends.py``).
"""

from __future__ import annotations

import math

import numpy as np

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
