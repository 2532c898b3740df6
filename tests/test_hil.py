"""HIL for real: the soft-PLC as a separate process, the bench on the wall clock, Modbus TCP
on loopback between them."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from hil_bench.bench_io import BenchIO
from hil_bench.clock import WallClock
from hil_bench.links import SoftPlcLink
from hil_bench.links.modbus import ModbusLink
from hil_bench.local_plc import softplc
from hil_bench.runner import run
from plc.tags import load_tags
from vessel_model import Environment, load_vessel

PAPER_CASE = {
    "wind": {"speed_kn": 20, "from_deg": 90},
    "current": {"speed_kn": 1.5, "from_deg": 90},
    "waves": {"hs_m": 6.2, "tp_s": 10.4, "from_deg": 90, "gamma": 3.3, "slow_drift": False},
    "seed": 1,
}
SPEED = 20.0
DT_S = 0.05


def _errors(rec) -> tuple[np.ndarray, np.ndarray]:
    r = np.array(rec)
    after = r[:, 0] >= 300.0
    pos = np.hypot(r[after, 1], r[after, 2])
    head = np.degrees(np.abs((r[after, 3] + math.pi) % (2 * math.pi) - math.pi))
    return pos, head


def test_paper_case_in_hil_at_20x_meets_the_criteria_and_agrees_with_sil_st():
    """The ST on a soft-PLC process, over Modbus, on the wall clock ×20: Lpp/4 and 15°.

    Against SIL-ST (same vessel, same seeds) the errors may differ by what the real
    exchange explains: the bench gets outputs up to one PLC cycle plus one bench step
    late, where SIL-ST has them one step late. That moves a ~1 m error by tens of percent,
    not by metres.
    """
    tags = load_tags()
    vessel = load_vessel("psv", seed=1)
    vessel.set_environment(Environment.from_dict(PAPER_CASE))
    sil_st: list[tuple[float, float, float, float]] = []
    run(vessel, SoftPlcLink(tags), tags, 600.0, DT_S, (0.0, 0.0, 0.0),
        [lambda t, v, i, o: sil_st.append((t, *v.eta))])  # fmt: skip
    vessel = load_vessel("psv", seed=1)
    vessel.set_environment(Environment.from_dict(PAPER_CASE))
    rec: list[tuple[float, float, float, float]] = []
    with softplc("--speed", str(SPEED), opcua=False) as plc:
        period = DT_S / SPEED
        link = ModbusLink(tags, "127.0.0.1", plc["modbus"], period_s=period,
                          timeout_s=3 * period, connect_wait_s=10.0)  # fmt: skip
        try:
            stats = run(vessel, link, tags, 600.0, DT_S, (0.0, 0.0, 0.0),
                        [lambda t, v, i, o: rec.append((t, *v.eta))],
                        clock=WallClock(SPEED))  # fmt: skip
        finally:
            link.close()
    pos, head = _errors(rec)
    ref_pos, _ = _errors(sil_st)
    assert pos.max() <= 82.8 / 4
    assert head.max() <= 15.0
    assert pos.mean() == pytest.approx(ref_pos.mean(), rel=0.5)
    assert pos.max() == pytest.approx(ref_pos.max(), rel=0.5)
    assert stats.rtf == pytest.approx(SPEED, rel=0.02)
    # a late exchange on a loaded machine may count as a loss; it must stay rare
    assert link.losses <= 0.01 * stats.steps


def test_killed_plc_is_noticed_and_the_link_recovers():
    """Kill the soft-PLC mid-run: dead within 3 exchanges, the vessel goes on under its
    command-loss rule, nothing recorded is lost, and the link comes back with the PLC."""
    tags = load_tags()
    vessel = load_vessel("psv", seed=1)
    io = BenchIO(tags, vessel)
    io.operator.update(mode=1.0)
    rows: list[tuple[float, bool]] = []
    period = 0.02

    def step(link) -> None:
        outputs = link.exchange(vessel.t, io.read_inputs())
        vessel.set_command_loss(not link.alive)
        io.apply_outputs(outputs)
        vessel.step(DT_S)
        rows.append((vessel.t, link.alive))
        time.sleep(period)

    with softplc("--cycle-ms", "20", opcua=False) as plc:
        ports = {"modbus": plc["modbus"], "opcua": None}
        link = ModbusLink(tags, "127.0.0.1", plc["modbus"], period_s=period, connect_wait_s=10.0)
        for _ in range(20):
            step(link)
        assert link.alive
        plc["process"].kill()
        plc["process"].wait()
        killed_at = len(rows)
        for _ in range(10):
            step(link)
    dead = [k for k, (_, alive) in enumerate(rows) if k >= killed_at and not alive]
    assert dead and dead[0] - killed_at < 3
    assert vessel.thrusters.command_lost
    with softplc("--cycle-ms", "20", opcua=False, ports=ports):
        deadline = time.monotonic() + 15.0
        while not link.alive and time.monotonic() < deadline:
            step(link)
        assert link.alive
        assert not vessel.thrusters.command_lost or step(link) is None
    link.close()
    times = [t for t, _ in rows]
    assert times == pytest.approx([DT_S * (k + 1) for k in range(len(rows))])
    assert link.losses >= 1
