"""A scenario run in closed loop in fast time, and what it shows.

The regulator is the scenario's target: the Python reference (SIL) or the ST
program on the soft-PLC with its task timing (SIL-ST). The summary holds the
paper's design criteria: position error within Lpp/4 and heading error within
15° after a settling time.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from hil_bench.clock import FastClock, WallClock
from hil_bench.links import PlcLink, SilLink, SoftPlcLink
from hil_bench.runner import run
from hil_bench.scenario import Scenario
from plc.tags import TAGS_FILE, load_tags
from vessel_model import load_vessel

SETTLE_S = 300.0
HEADING_LIMIT_DEG = 15.0


@dataclass(frozen=True)
class LoopSummary:
    """Errors of the true low-frequency pose against the set-point, after settling."""

    target: str
    settle_s: float
    position_limit_m: float
    position_max_m: float
    position_mean_m: float
    position_p95_m: float
    heading_max_deg: float
    configs: dict[int, float]
    saturated_fraction: float
    power_max_kw: float
    simulated_s: float
    wall_s: float

    @property
    def passed(self) -> bool:
        """Both design criteria met."""
        return (
            self.position_max_m <= self.position_limit_m
            and self.heading_max_deg <= HEADING_LIMIT_DEG
        )


def open_link(scenario: Scenario, tags: list) -> tuple[PlcLink, FastClock]:
    """The link the scenario's target names, and the clock it runs on.

    In-process targets run in fast time; a network PLC runs on the wall clock (at
    the link's speed factor, agreed with a soft-PLC; 1 for a real AC500).
    """
    target = scenario.target
    if target == "sil":
        return SilLink(), FastClock()
    if target == "softplc":
        return SoftPlcLink(tags, scenario.plc), FastClock()
    opts = scenario.link
    period = scenario.dt_s / opts["speed"]
    timeout = {"timeout_s": opts["timeout_s"]} if "timeout_s" in opts else {}
    if target.startswith("modbus://"):
        from hil_bench.links.modbus import ModbusLink

        extra = {"word_order": opts["word_order"]} if "word_order" in opts else {}
        link = ModbusLink.from_url(target, tags, period_s=period, **timeout, **extra)
    else:
        from hil_bench.links.opcua import OpcUaLink

        names = {"security": "security", "certificate": "cert_path", "private_key": "key_path",
                 "server_certificate": "server_cert", "username": "username",
                 "password": "password"}  # fmt: skip
        extra = {names[k]: v for k, v in opts.items() if k in names}
        link = OpcUaLink.from_url(target, tags, period_s=period, **timeout, **extra)
    return link, WallClock(scenario.link["speed"])


def run_closed_loop(scenario: Scenario) -> LoopSummary:
    """Run ``scenario`` against its target and summarise it."""
    tags = load_tags(scenario.link.get("tags", TAGS_FILE))
    vessel = load_vessel(scenario.vessel, seed=scenario.environment.seed)
    vessel.set_state(list(scenario.initial_eta))
    vessel.set_environment(scenario.environment)
    link, clock = open_link(scenario, tags)
    n = max(1, math.ceil(scenario.duration_s / scenario.dt_s - 1e-9))
    rec = np.zeros((n, 7))
    row = [0]

    def observe(t, v, inputs, outputs) -> None:
        k = row[0]
        rec[k] = (t, *v.eta, outputs.get("GVL_IO.iFalConfig", 0),
                  outputs.get("GVL_IO.xAlmSaturation", 0), v.plant.bus_load_w.sum())  # fmt: skip
        row[0] = k + 1

    start = time.perf_counter()
    try:
        run(vessel, link, tags, scenario.duration_s, scenario.dt_s, scenario.setpoint, [observe],
            clock=clock)  # fmt: skip
    finally:
        link.close()
    wall = time.perf_counter() - start
    r = rec[: row[0]]
    settle = min(SETTLE_S, 0.5 * scenario.duration_s)
    after = r[r[:, 0] >= settle]
    sn, se, sh = scenario.setpoint
    pos = np.hypot(after[:, 1] - sn, after[:, 2] - se)
    head = np.degrees(np.abs((after[:, 3] - math.radians(sh) + math.pi) % (2 * math.pi) - math.pi))
    configs, counts = np.unique(after[:, 4].astype(int), return_counts=True)
    return LoopSummary(
        target=scenario.target,
        settle_s=settle,
        position_limit_m=vessel.params.tables.lpp_m / 4.0,
        position_max_m=float(pos.max()),
        position_mean_m=float(pos.mean()),
        position_p95_m=float(np.percentile(pos, 95)),
        heading_max_deg=float(head.max()),
        configs={int(c): float(k) / len(after) for c, k in zip(configs, counts, strict=True)},
        saturated_fraction=float(after[:, 5].mean()),
        power_max_kw=float(after[:, 6].max() / 1e3),
        simulated_s=float(r[-1, 0]),
        wall_s=wall,
    )
