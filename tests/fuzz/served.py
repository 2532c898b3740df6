"""What the two server fuzzers share: the real soft-PLC serving on loopback, the sentinel
its inputs hold between examples, and the checks every example ends with."""

from __future__ import annotations

import asyncio
import contextlib
import time
from collections.abc import Iterator

from hypothesis import HealthCheck, settings

from plc.softplc.process import SoftPlc, SoftPlcConfig
from plc.tags import FROM_PLC, TO_PLC, load_tags

FUZZ = settings(
    derandomize=True,
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
TAGS = load_tags()
INPUTS = [t for t in TAGS if t.direction == TO_PLC]
OUTPUTS = [t for t in TAGS if t.direction == FROM_PLC]


def _sentinel(k: int, iec: str) -> float:
    return {"REAL": 1000.25 + k, "BOOL": 1.0, "INT": 100.0 + k, "UDINT": 70000.0 + k}[iec]


SENTINEL = {t.tag: _sentinel(k, t.iec_type) for k, t in enumerate(INPUTS)}
SENTINEL["GVL_IO.iModeCmd"] = 0.0  # the DP stays in standby


@contextlib.contextmanager
def serving(loop_thread, config: SoftPlcConfig) -> Iterator[SoftPlc]:
    """The soft-PLC running on ``loop_thread`` until the block ends."""
    plc = SoftPlc(config)
    run = asyncio.run_coroutine_threadsafe(plc.run(), loop_thread.loop)
    deadline = time.monotonic() + 30.0
    while not plc.servers:
        assert time.monotonic() < deadline and not run.done(), "the soft-PLC did not start"
        time.sleep(0.01)
    try:
        yield plc
    finally:
        plc.stop()
        run.result(timeout=30.0)


class Checks:
    """Counts every write into the PLC's image, and checks a well-behaved ``link``."""

    def __init__(self, plc: SoftPlc, link) -> None:
        self.plc = plc
        self.writes = 0
        write_inputs = plc.image.write_inputs

        def counted(values):
            self.writes += 1
            write_inputs(values)

        plc.image.write_inputs = counted  # every write into the image, whichever client
        self.link = link
        self.t = 0.0
        self.last_scans = 0
        self.well_behaved()

    def inputs(self) -> dict[str, float]:
        return self.plc.image.read(SENTINEL)

    def mark(self) -> tuple[int, int]:
        """(image writes, scans) before an example."""
        return self.writes, self.plc.task.stats.scans

    def well_behaved(self) -> dict[str, float]:
        """The bench's link writes the sentinel and reads fresh outputs (retried for 5 s)."""
        deadline = time.monotonic() + 5.0
        refused = getattr(self.link, "refused_writes", 0)
        while True:
            self.t += 0.05
            out = self.link.exchange(self.t, SENTINEL)
            if self.link.health.alive and out["SYS.udiScans"] > self.last_scans:
                break
            health = self.link.health
            assert time.monotonic() < deadline, f"the good client failed: {health.last_error}"
            time.sleep(0.02)
        assert getattr(self.link, "refused_writes", 0) == refused
        assert self.inputs() == SENTINEL
        assert out["SYS.xStopped"] == 0.0
        self.last_scans = out["SYS.udiScans"]
        return out

    def scanning_since(self, before: tuple[int, int], timeout_s: float) -> None:
        """The PLC has scanned since ``before``, and the link is still served."""
        deadline = time.monotonic() + timeout_s
        while self.plc.task.stats.scans <= before[1]:
            assert time.monotonic() < deadline, "the PLC stopped scanning"
            time.sleep(0.005)
        self.well_behaved()
