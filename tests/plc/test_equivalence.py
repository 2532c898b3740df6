"""The ST regulator on the soft-PLC against the Python reference, scan by scan.

A scripted random walk of 10,000 scans drives both with the same inputs: the
vessel wandering around its set-point so that Eq. (6) visits its three
configurations, set-point and mode changes, position-reference jumps,
freezes and dropouts, gyro and wind-sensor failures, every degraded
allocation, and bench-heartbeat stalls. The outputs agree to float32
precision (relative 1e-5), or to the absolute tolerance a tag declares.
"""

from __future__ import annotations

import pytest
from regulator_walk import input_walk

from plc.reference import Regulator
from plc.softplc.tagged import TaggedProgram
from plc.tags import load_tags


@pytest.fixture(scope="module")
def tags():
    return {t.tag: t for t in load_tags()}


def test_st_matches_reference_over_10000_scans(regulator, tags):
    """Every output, every scan: relative 1e-5 or the tag's absolute tolerance."""
    st = TaggedProgram(regulator.instance("DP_MAIN", cycle_ms=50), tags.values())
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
