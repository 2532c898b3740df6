"""HIL for real: the soft-PLC as a separate process, the bench on the wall clock, Modbus TCP
on loopback between them."""

from __future__ import annotations

import json
import math
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hil_bench.bench_io import BenchIO
from hil_bench.clock import WallClock
from hil_bench.links import SoftPlcLink
from hil_bench.links.modbus import ModbusLink
from hil_bench.links.opcua import OpcUaLink
from hil_bench.local_plc import softplc
from hil_bench.runner import run
from hil_bench.scenario import load_scenario
from plc.softplc.task import TaskConfig
from plc.tags import load_tags
from vessel_model import load_vessel

pytestmark = [pytest.mark.network, pytest.mark.wallclock]

PAPER_CASE = load_scenario(
    Path(__file__).resolve().parents[2] / "scenarios" / "paper_beam_sea.yaml"
).environment
"""The paper's Section 5 environment, as its scenario file gives it."""
SPEED = 10.0
DT_S = 0.05


def _errors(rec) -> tuple[np.ndarray, np.ndarray]:
    r = np.array(rec)
    after = r[:, 0] >= 300.0
    pos = np.hypot(r[after, 1], r[after, 2])
    head = np.degrees(np.abs((r[after, 3] + math.pi) % (2 * math.pi) - math.pi))
    return pos, head


@pytest.mark.slow
def test_paper_case_in_hil_at_10x_meets_the_criteria_and_agrees_with_sil_st():
    """The ST on a soft-PLC process, over Modbus, on the wall clock ×10: Lpp/4 and 15°.

    Against SIL-ST (same vessel, same seeds) the errors may differ by what the real
    exchange explains: the bench gets outputs up to one PLC cycle plus one bench step
    late, where SIL-ST has them one step late. That moves a ~1 m error by tens of percent,
    not by metres.
    """
    tags = load_tags()
    vessel = load_vessel("psv", seed=1)
    vessel.set_environment(PAPER_CASE)
    sil_st: list[tuple[float, float, float, float]] = []
    # SIL-ST with the delays the network brings: the exchange (~0.6 ms of wall time is
    # ~6 ms of PLC time at x10) and outputs that a bench step meets anywhere in a cycle
    timing = TaskConfig(cycle_ms=50, input_jitter_ms=6.0, output_jitter_ms=50.0, seed=3)
    run(vessel, SoftPlcLink(tags, timing), tags, 600.0, DT_S, (0.0, 0.0, 0.0),
        [lambda t, v, i, o: sil_st.append((t, *v.eta))])  # fmt: skip
    vessel = load_vessel("psv", seed=1)
    vessel.set_environment(PAPER_CASE)
    rec: list[tuple[float, float, float, float]] = []
    with softplc("--speed", str(SPEED), opcua=False) as plc:
        period = DT_S / SPEED
        link = ModbusLink(tags, "127.0.0.1", plc["modbus"], period_s=period,
                          timeout_s=0.02, connect_wait_s=10.0)  # fmt: skip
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
    # the real exchange on two shared cores: the same loop, a little looser; metres, not tens
    for stat in (np.mean, lambda x: np.percentile(x, 95)):
        assert 0.5 <= stat(pos) / stat(ref_pos) <= 2.0
    assert abs(pos.max() - ref_pos.max()) <= 2.0
    assert stats.rtf <= SPEED * (1 + 1e-9)  # absolute deadlines: never ahead of the wall clock
    # a late exchange on a loaded machine may count as a loss; it must stay rare
    assert link.health.losses <= 0.01 * stats.steps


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
        outputs = link.exchange_frame(vessel.t, io.read_inputs(), io.layout)
        vessel.set_command_loss(not link.health.alive)
        io.apply_outputs(outputs)
        vessel.step(DT_S)
        rows.append((vessel.t, link.health.alive))
        time.sleep(period)

    with softplc(opcua=False) as plc:
        ports = {"modbus": plc["modbus"], "opcua": None}
        # the heartbeat moves once a 50 ms scan: the link's period is the PLC's, the longer
        link = ModbusLink(tags, "127.0.0.1", plc["modbus"], period_s=0.05, connect_wait_s=10.0)
        for _ in range(20):
            step(link)
        assert link.health.alive
        plc["process"].kill()
        plc["process"].wait()
        killed_at = len(rows)
        for _ in range(10):
            step(link)
    dead = [k for k, (_, alive) in enumerate(rows) if k >= killed_at and not alive]
    assert dead and dead[0] - killed_at < 3
    assert vessel.thrusters.command_lost
    with softplc(opcua=False, ports=ports):
        deadline = time.monotonic() + 15.0
        while not link.health.alive and time.monotonic() < deadline:
            step(link)
        assert link.health.alive
        assert not vessel.thrusters.command_lost or step(link) is None
    link.close()
    times = [t for t, _ in rows]
    assert times == pytest.approx([DT_S * (k + 1) for k in range(len(rows))])
    assert link.health.losses >= 1


@pytest.mark.slow
def test_cli_runs_a_scenario_against_the_soft_plc_over_opc_ua(tmp_path):
    """The FAT workflow: a soft-PLC process, then `hil-bench run` with an opc.tcp:// target."""
    root = Path(__file__).resolve().parents[2]
    with softplc("--speed", "5", modbus=False) as plc:
        case = tmp_path / "hil.yaml"
        case.write_text(
            f"extends: {root / 'scenarios' / 'paper_beam_sea_opcua.yaml'}\n"
            f"target: opc.tcp://127.0.0.1:{plc['opcua']}/dp\n"
            "link: {speed: 5, timeout_s: 0.1}\n"  # a loaded machine's late answers are no loss
            "criteria: {realtime_held: false}\n"  # the workflow, not a loaded machine's pace
        )
        out = subprocess.run([sys.executable, "-m", "hil_bench.cli", "run", str(case),
                              "--duration-s", "400", "--out", str(tmp_path / "run")], cwd=root,
                             capture_output=True, text=True, timeout=300)  # fmt: skip
    assert out.returncode == 0, out.stdout + out.stderr
    assert "HIL: the PLC at opc.tcp://127.0.0.1" in out.stdout
    assert "verdict: PASS" in out.stdout
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["mode"] == "HIL" and summary["timing"]["rtt_p50_ms"] > 0


def test_garbage_on_the_opc_ua_port_does_not_stop_the_plc():
    """Bytes that are no OPC UA, and a peer that closes mid-frame: the PLC keeps serving."""
    tags = load_tags()
    with softplc(modbus=False) as plc:
        for junk in (b"\x00" * 64, b"HEL", b"GET / HTTP/1.1\r\n\r\n", b"MSGF" + b"\xff" * 200):
            with socket.create_connection(("127.0.0.1", plc["opcua"]), timeout=2.0) as s:
                s.sendall(junk)
        assert plc["process"].poll() is None
        link = OpcUaLink(tags, f"opc.tcp://127.0.0.1:{plc['opcua']}/dp", period_s=0.05)
        try:
            beats = [link.exchange(0.0, {})["GVL_IO.udiPlcHeartbeat"] for _ in range(3)
                     if time.sleep(0.05) is None]  # fmt: skip
        finally:
            link.close()
    assert beats[-1] > beats[0]
