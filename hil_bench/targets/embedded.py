"""``embedded``: the bench starts the soft-PLC as a child process on loopback, running the
scenario's ST with the scenario's task timing at ``plc.speed``, and talks OPC UA or Modbus
TCP to it (``link: protocol``; HIL on one machine)."""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from hil_bench.clock import FastClock
from hil_bench.links import PlcLink
from hil_bench.local_plc import SoftPlcExitError, softplc
from hil_bench.targets.base import BrokenRunError, Target
from hil_bench.targets.network import MISS_LIMIT_OPTION, TIMEOUT_S, NetworkTarget
from hil_bench.targets.options import LinkOption
from plc.tags import Tag

if TYPE_CHECKING:
    from hil_bench.scenario import Scenario

EMBEDDED_TIMEOUT_S = 0.1
"""Exchange timeout of the embedded soft-PLC's link (wall s): a loopback peer sharing the
CPU with the bench answers late now and then, which is lateness, not a dead PLC."""
PROTOCOLS = {"opcua": "OPC UA", "modbus": "Modbus TCP"}
PROTOCOL = LinkOption(
    "protocol", "text", "what the bench talks to the soft-PLC it starts: opcua (default) or "
    "modbus (a whole-image exchange about a seventh of OPC UA's here)", "opcua",
    choices=tuple(PROTOCOLS),
)  # fmt: skip


class EmbeddedTarget(NetworkTarget):
    kind = "embedded"
    by_url = False
    link_options = (
        *Target.link_options,
        dataclasses.replace(TIMEOUT_S, default=EMBEDDED_TIMEOUT_S,
                            doc=f"the budget of one exchange (wall s); default "
                            f"{EMBEDDED_TIMEOUT_S:g}"),
        MISS_LIMIT_OPTION,
        PROTOCOL,
    )  # fmt: skip
    bench_options = ("protocol",)
    runs_st = True
    runs_program = "this ST on the embedded soft-PLC"
    hashes_engine = True

    def default_speed(self, plc_speed: float) -> float:
        return plc_speed

    def plc_host(self) -> str | None:
        return None  # a soft-PLC of its own, on its own ports

    def describe(self, scenario: Scenario) -> str:
        return (f"ST program on the embedded soft-PLC over "
                f"{PROTOCOLS[scenario.link['protocol']]}, wall clock "
                f"×{scenario.link['speed']:g}")  # fmt: skip

    @contextlib.contextmanager
    def open(
        self, scenario: Scenario, tags: list[Tag], folder: Path, speed: float | None
    ) -> Iterator[tuple[PlcLink, FastClock]]:
        args = ["--config", str(_plc_config(scenario, folder)), "--st", str(scenario.st_path)]
        if "tags" in scenario.link:
            args += ["--tags", str(scenario.link["tags"])]
        log = folder / "softplc.log"  # its output; it ends with why it stopped
        modbus = scenario.link["protocol"] == "modbus"
        with contextlib.ExitStack() as stack:
            try:
                plc = stack.enter_context(softplc(*args, modbus=modbus, opcua=not modbus, log=log))
            except (SoftPlcExitError, TimeoutError) as exc:
                raise BrokenRunError(f"the embedded soft-PLC did not start: {exc}") from None
            if modbus:
                url = f"modbus://127.0.0.1:{plc['modbus']}"
            else:
                url = f"opc.tcp://127.0.0.1:{plc['opcua']}/dp"
            yield stack.enter_context(self._connect(scenario, tags, url))


def _plc_config(scenario: Scenario, folder: Path) -> Path:
    """The scenario's task timing and speed as a soft-PLC ``--config`` file in ``folder``."""
    task = {k: v for k, v in dataclasses.asdict(scenario.plc).items() if v is not None}
    task.pop("cpu", None)
    path = folder / "softplc.yaml"
    path.write_text(yaml.safe_dump({**task, "speed": scenario.link["speed"]}, sort_keys=False))
    return path
