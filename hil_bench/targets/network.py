"""A PLC on the network, named by URL: a real AC500 on the bench, or a soft-PLC process
(HIL). Each protocol is one kind (:mod:`.opcua`, :mod:`.modbus`) on this base."""

from __future__ import annotations

import contextlib
import socket
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import urlsplit

from dpkit.yamlfile import ParameterError
from hil_bench.clock import FastClock, WallClock
from hil_bench.links import LinkError, PlcLink, open_link
from hil_bench.links.base import MISS_LIMIT
from hil_bench.targets.base import BrokenRunError, Target
from hil_bench.targets.options import LinkOption
from plc.tags import Tag

if TYPE_CHECKING:
    from hil_bench.scenario import Scenario


TIMEOUT_S = LinkOption(
    "timeout_s", "number", "the budget of one exchange (wall s); default the exchange period",
    positive=True, max_value=60.0,
)  # fmt: skip
MISS_LIMIT_OPTION = LinkOption(
    "miss_limit", "integer", "misses in a row that lose the PLC", MISS_LIMIT, 1, 1000
)


class NetworkTarget(Target):
    """A PLC at the URL ``name``, on the wall clock at the link's speed."""

    mode = "HIL"
    wall_clock = True
    by_url = True
    link_options = (*Target.link_options, TIMEOUT_S, MISS_LIMIT_OPTION)
    runs_program = (
        "the PLC at {url}: its program cannot be read by the bench, so these are the "
        "bench's copy of the ST, which it may or may not run"
    )

    def plc_host(self) -> str | None:
        """The PLC's host by address: two ports of one host are one PLC (its Modbus and its
        OPC UA server), and a name is resolved, so ``localhost`` is ``127.0.0.1``."""
        host = (urlsplit(self.name).hostname or self.name).lower()
        try:
            return socket.gethostbyname(host)
        except OSError:  # unresolvable here: the run will say so; the name keys it meanwhile
            return host

    def describe(self, scenario: Scenario) -> str:
        return f"the PLC at {self.name}, wall clock ×{scenario.link['speed']:g}"

    def program(self, scenario: Scenario) -> tuple[Path, str, str]:
        folder, pattern, _ = super().program(scenario)
        return folder, pattern, self.runs_program.format(url=self.name)

    def open(self, scenario: Scenario, tags: list[Tag], folder: Path, speed: float | None):
        return self._connect(scenario, tags, self.name)

    @contextlib.contextmanager
    def _connect(
        self, scenario: Scenario, tags: list[Tag], url: str
    ) -> Iterator[tuple[PlcLink, FastClock]]:
        """The link to the PLC at ``url`` and the wall clock at the link's speed."""
        opts = {k: v for k, v in scenario.link.items() if k not in self.bench_options}
        # the PLC's heartbeat moves once a scan: exchanges that come oftener find it standing
        opts["period_s"] = max(scenario.dt_s, scenario.plc.cycle_ms / 1e3) / opts["speed"]
        try:
            link = open_link(url, tags, opts)
        except (ConnectionError, OSError) as exc:
            raise BrokenRunError(f"no PLC at {url}: {exc}") from None
        except LinkError as exc:  # an answer that is not the tag file's, or no answer
            raise BrokenRunError(f"the PLC at {url}: {exc}") from None
        except ValueError as exc:  # a URL or link option no link takes: bad input
            raise ParameterError(f"target {url}: {exc}") from None
        try:
            yield link, WallClock(scenario.link["speed"])
        finally:
            link.close()
