"""The soft-PLC as a process on the network: its task on the wall clock, its I/O image
served over Modbus TCP and OPC UA at once.

The task runs in its own thread, paced against absolute deadlines (it sleeps
to each deadline and does not spin: a spinning thread would hold the
interpreter lock the servers need). It wakes for every scan and for every
output publication still in flight, takes the input writes the servers queued
(each stamped with the time it came in), runs the scans due, and publishes
outputs and status into the I/O image. The servers run in the asyncio loop of
the main thread. With a speed factor k, PLC time runs k times faster than the
wall clock.
"""

from __future__ import annotations

import asyncio
import contextlib
import gc
import logging
import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from dpkit.pacer import wait_until
from plc import ST_DIR
from plc.cycle import check_program_cycle
from plc.softplc.image import IoImage
from plc.softplc.project import compile_st
from plc.softplc.tagged import TaggedProgram
from plc.softplc.task import PlcTask, TaskConfig
from plc.tags import TAGS_FILE, check_against_program, load_tags

_log = logging.getLogger(__name__)

COMM_FAULTS = "SYS.udiCommFaults"
"""The runtime status tag of :attr:`SoftPlc.comm_faults` (role ``status:comm_faults``)."""


@dataclass
class SoftPlcConfig:
    """Everything a soft-PLC process is started with."""

    st_path: Path = ST_DIR
    tags_path: Path = TAGS_FILE
    program: str = "DP_MAIN"
    task: TaskConfig = field(default_factory=TaskConfig)
    speed: float = 1.0
    modbus: tuple[str, int] | None = ("127.0.0.1", 5020)
    word_order: str = "big"
    opcua: str | None = "opc.tcp://127.0.0.1:4840/dp"
    opcua_options: dict = field(default_factory=dict)
    report_s: float = 5.0


class SoftPlc:
    """One soft-PLC: program, task and I/O image; :meth:`run` serves it until stopped."""

    def __init__(self, config: SoftPlcConfig) -> None:
        if config.speed <= 0:
            raise ValueError("speed must be > 0")
        self.config = config
        self.tags = load_tags(config.tags_path)
        project = compile_st(config.st_path, config.task.dialect, config.task.backend)
        if project.fallback:
            _log.warning("the compiled ST backend does not take this program (%s): "
                         "the Python backend runs it", project.fallback)  # fmt: skip
        self.backend = project.backend
        """The ST backend running the scans (``python`` where the compiled one refused)."""
        self.engine = project.engine
        """What runs them: ``C``, ``numba`` or ``python``."""
        instance = project.instance(config.program, cycle_ms=config.task.cycle_ms)
        check_against_program(self.tags, instance.variables(), where=str(config.tags_path))
        check_program_cycle(instance, config.task.cycle_ms, "cycle_ms (--cycle-ms)")
        self.task = PlcTask(TaggedProgram(instance, self.tags), config.task)
        self.image = IoImage(self.tags)
        self.image.publish({**self.task.read_outputs(0.0), **self.task.status()})
        self._stop = threading.Event()
        self._t0 = time.perf_counter()
        self.on_publish = None  # called (in the task thread) after each publication
        self.servers: list = []
        """The protocol servers, while :meth:`run` serves."""

    @property
    def comm_faults(self) -> int:
        """Requests the servers failed to answer inside themselves (not refused as the
        protocol says: failed)."""
        return sum(getattr(s, "failures", 0) for s in self.servers)

    def plc_time(self, wall_s: float) -> float:
        """PLC time (s) of a ``time.perf_counter`` instant."""
        return (wall_s - self._t0) * self.config.speed

    def wall_time(self, plc_s: float) -> float:
        """``time.perf_counter`` instant of a PLC time (s)."""
        return self._t0 + plc_s / self.config.speed

    def step(self, now_plc_s: float) -> None:
        """Bring the task up to ``now_plc_s``: queue client writes, scan, publish."""
        task = self.task
        for came_in, frame in self.image.take_inputs():
            task.write_inputs(self.plc_time(came_in), frame)
        task.advance(now_plc_s)
        self.image.publish({
            **task.read_outputs(now_plc_s),
            **task.status(now_plc_s),
            COMM_FAULTS: self.comm_faults % 4294967296,
        })  # fmt: skip
        if self.on_publish is not None:
            self.on_publish()

    def run_task(self) -> None:
        """The task thread: wake at every due event on the wall clock until stopped."""
        self._t0 = time.perf_counter()
        while not self._stop.is_set() and not self.task.stats.stopped:
            due = self.task.next_event_s()
            wait_until(self.wall_time(due), spin_s=0.0)  # the servers share the GIL
            self.step(due)
        # after an E2 stop the safe outputs stay published, from the watchdog's firing on
        if self.task.stats.stopped:
            wait_until(self.wall_time(self.task.stats.stopped_at_s), spin_s=0.0)
            self.image.publish({**self.task.read_outputs(float("inf")), **self.task.status()})

    def stop(self) -> None:
        """Ask the task thread (and :meth:`run`) to finish."""
        self._stop.set()

    async def run(self, report=None) -> None:
        """Start the servers and the task; serve until :meth:`stop` or a signal."""
        servers = self.servers = await self._start_servers()
        # The compiled program, the grammar and the address space are half a million objects
        # that live as long as the process: a full collection over them takes ~140 ms, and
        # scans and answers stop meanwhile (the bench sees the heartbeat stand). Kept out of
        # the collector, only what the serving allocates is collected, in microseconds.
        gc.collect()
        gc.freeze()
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            with contextlib.suppress(NotImplementedError, RuntimeError):
                loop.add_signal_handler(sig, self.stop)
        opcua = next((s for s in servers if hasattr(s, "sync_outputs")), None)
        published = asyncio.Event()
        if opcua is not None:
            self.on_publish = lambda: loop.call_soon_threadsafe(published.set)
        syncer = asyncio.create_task(self._sync(opcua, published))
        thread = threading.Thread(target=self.run_task, name="plc-task", daemon=True)
        thread.start()
        last_report = time.monotonic()
        try:
            while not self._stop.is_set():
                await asyncio.sleep(0.1)
                if report is not None and time.monotonic() - last_report >= self.config.report_s:
                    last_report = time.monotonic()
                    report(self)
        finally:
            self._stop.set()
            thread.join(timeout=5.0)
            syncer.cancel()
            for server in servers:
                await server.stop()

    async def _sync(self, opcua, published: asyncio.Event) -> None:
        """Push each publication into the OPC UA address space (several coalesce into one)."""
        if opcua is None:
            return
        while True:
            await published.wait()
            published.clear()
            await opcua.sync_outputs()

    async def _start_servers(self) -> list:
        servers = []
        cfg = self.config
        if cfg.modbus is not None:
            from plc.softplc.modbus_server import ModbusServer

            host, port = cfg.modbus
            servers.append(ModbusServer(self.image, host, port, word_order=cfg.word_order))
        if cfg.opcua is not None:
            from plc.softplc.opcua_server import OpcUaServer

            servers.append(OpcUaServer(self.image, cfg.opcua, **cfg.opcua_options))
        for server in servers:
            await server.start()
        return servers
