"""The cyclic task of a PLC: input latch, scan, output publish, on any clock.

Like an AC500 task, scan k is due at k·cycle. At its start the task latches
the newest input frame that has *arrived* (written at t, it arrives at
t + input delay), runs the program, and publishes the outputs at the scan's
end plus the output delay. Both delays are a fixed part plus seeded uniform
jitter, modelling the paper's OPC chain. A scan's execution time is measured,
or modelled as executed operations × the CPU's per-instruction times, scaled.
A scan longer than the watchdog time counts; ``sensitivity`` of them in a row,
or one scan longer than ``sensitivity`` × the watchdog time, stop the PLC (AC500
error E2) at the moment the watchdog fires, and its outputs go to their safe
values. A scan that would run past that limit (a loop that never ends) is stopped
by the instance's scan budget at that same limit, with E2 alike. Frames travel on
one ordered stream (as on TCP): a frame never overtakes an earlier one.

The task knows nothing of wall clocks: the caller says what time it is. In
SIL-ST that is simulation time; on the network it is the wall clock.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dpkit.yamlfile import Section
from plc.softplc.dialects import BACKENDS, DEFAULT_DIALECT, DIALECTS, check_dialect
from plc.softplc.errors import StWatchdogError
from plc.softplc.watchdog import CPU_US_PER_OP, cpu_costs, modelled_us

if TYPE_CHECKING:  # a task's configuration is read without the compiler
    from plc.softplc.tagged import TaggedProgram

STATUS_TAGS = ("SYS.udiScans", "SYS.rCycleMinMs", "SYS.rCycleAvgMs", "SYS.rCycleMaxMs",
               "SYS.udiOverruns", "SYS.xStopped")  # fmt: skip
"""The runtime's status tags the task publishes, in the order of :meth:`PlcTask.status`."""


@dataclass(frozen=True)
class TaskConfig:
    """Timing of a PLC task.

    Attributes
    ----------
    cycle_ms : int
        Task interval (1 ms resolution).
    execution : str
        ``"modelled"`` (operations × per-instruction times) or ``"measured"``.
    cpu : str
        Key of :data:`CPU_US_PER_OP` for the modelled time.
    execution_scale : float
        Factor on the execution time, either way.
    input_delay_ms, input_jitter_ms, output_delay_ms, output_jitter_ms : float
        Fixed delay and uniform jitter (0..jitter) of each direction.
    watchdog_ms : float or None
        A scan longer than this is an overrun; None means the cycle time.
    watchdog_sensitivity : int
        Overruns in a row that stop the PLC.
    seed : int
        Seed of the jitter.
    dialect : str
        How the compiler types untyped real literals: ``codesys`` (the AC500 V3's) or
        ``iec`` (see :mod:`plc.softplc.dialects`).
    backend : str
        What runs the scans: ``compiled`` (numba, the default) or ``python`` (the
        semantic reference; see :func:`plc.softplc.compile_st`).
    """

    cycle_ms: int = 50
    execution: str = "modelled"
    cpu: str = "PM591"
    execution_scale: float = 1.0
    input_delay_ms: float = 0.0
    input_jitter_ms: float = 0.0
    output_delay_ms: float = 0.0
    output_jitter_ms: float = 0.0
    watchdog_ms: float | None = None
    watchdog_sensitivity: int = 3
    seed: int = 0
    dialect: str = DEFAULT_DIALECT
    backend: str = "compiled"

    def __post_init__(self) -> None:
        if int(self.cycle_ms) != self.cycle_ms or self.cycle_ms < 1:
            raise ValueError(f"cycle_ms must be a whole number of ms >= 1, got {self.cycle_ms}")
        if self.execution not in ("modelled", "measured"):
            raise ValueError(f"execution must be 'modelled' or 'measured', got {self.execution!r}")
        if self.cpu not in CPU_US_PER_OP:
            raise ValueError(f"unknown cpu {self.cpu!r}; known: {', '.join(CPU_US_PER_OP)}")
        for name in ("input_delay_ms", "input_jitter_ms", "output_delay_ms", "output_jitter_ms"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0")
        check_dialect(self.dialect)
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {self.backend!r}")
        if self.watchdog_sensitivity < 1:
            raise ValueError("watchdog_sensitivity must be >= 1")
        if self.execution_scale < 0:
            raise ValueError("execution_scale must be >= 0")
        if self.watchdog_ms is not None and self.watchdog_ms <= 0:
            raise ValueError("watchdog_ms must be > 0 (or None for the cycle time)")


def read_task_config(s: Section) -> TaskConfig:
    """A :class:`TaskConfig` from the task keys of a YAML mapping (other keys are the caller's).

    Raises
    ------
    ParameterError
        Naming the file, line and key of a bad value.
    """
    limit = {"min_value": 0.0, "max_value": 10_000.0}
    fields = {
        "cycle_ms": s.integer("cycle_ms", 50, min_value=1),
        "execution": s.text("execution", "modelled", choices=("modelled", "measured")),
        "execution_scale": s.number("execution_scale", 1.0, positive=True),
        "input_delay_ms": s.number("input_delay_ms", 0.0, **limit),
        "input_jitter_ms": s.number("input_jitter_ms", 0.0, **limit),
        "output_delay_ms": s.number("output_delay_ms", 0.0, **limit),
        "output_jitter_ms": s.number("output_jitter_ms", 0.0, **limit),
        "watchdog_sensitivity": s.integer("watchdog_sensitivity", 3, min_value=1),
        "seed": s.integer("seed", 0),
        "dialect": s.text("dialect", DEFAULT_DIALECT, choices=DIALECTS),
        "backend": s.text("backend", "compiled", choices=BACKENDS),
    }
    if s.has("watchdog_ms"):
        fields["watchdog_ms"] = s.number("watchdog_ms", positive=True)
    return TaskConfig(**fields)


@dataclass
class TaskStats:
    """What the task reports about itself (times in ms)."""

    scans: int = 0
    exec_min_ms: float = math.inf
    exec_max_ms: float = 0.0
    exec_sum_ms: float = 0.0
    overruns: int = 0
    stopped: bool = False
    fault: str = ""  # why the task stopped (E2): the POU and file:line, or the overruns
    stopped_at_s: float = math.inf  # PLC time the watchdog fired: safe outputs from then

    @property
    def exec_avg_ms(self) -> float:
        """Mean execution time per scan."""
        return self.exec_sum_ms / self.scans if self.scans else 0.0


class PlcTask:
    """One cyclic task running a :class:`TaggedProgram`.

    Parameters
    ----------
    program : TaggedProgram
    config : TaskConfig
    safe_outputs : dict, optional
        Output values after a watchdog stop; every output not named goes to 0.
    """

    def __init__(
        self,
        program: TaggedProgram,
        config: TaskConfig,
        safe_outputs: dict[str, float] | None = None,
    ) -> None:
        self.program = program
        self.config = config
        self.cycle_s = config.cycle_ms / 1000.0
        self.stats = TaskStats()
        self._rng = np.random.default_rng([config.seed, 0x7A5C])
        self.layout = program.layout
        self._inputs: deque[tuple[float, np.ndarray]] = deque()
        self._latched: np.ndarray | None = None  # nothing arrived: the program's own values
        self._sent: np.ndarray | None = None  # the newest frame sent, for writes by name
        self._published: deque[tuple[float, np.ndarray]] = deque()
        self._outputs = program.read_frame()
        self._next_k = 1  # the first scan runs at one cycle, as on the instance clock
        self._busy_until_s = 0.0
        self._overruns_in_row = 0
        safe = {name: 0.0 for name in program.outputs}
        self._safe = self.layout.output_frame({**safe, **(safe_outputs or {})})
        slot = self.layout.output_slot
        self._status_slots = [(k, slot.get(name)) for k, name in enumerate(STATUS_TAGS)]
        self._status_slots = [(k, at) for k, at in self._status_slots if at is not None]
        self._cost_us = cpu_costs(config.cpu)
        self._measured = config.execution == "measured"
        wd_ms = config.cycle_ms if config.watchdog_ms is None else config.watchdog_ms
        self._watchdog_s = wd_ms / 1000.0
        # a scan past sensitivity x watchdog stops the PLC: the instance stops it there
        # (at scale 0 the time is 0 and never does; a loop that never ends still stops)
        scale = config.execution_scale or 1.0
        limit_ms = config.watchdog_sensitivity * wd_ms / scale
        program.instance.set_budget(limit_ms, None if self._measured else self._cost_us)
        self._last_arrival_s = -math.inf

    def _delay_s(self, fixed_ms: float, jitter_ms: float) -> float:
        jitter = self._rng.uniform(0.0, jitter_ms) if jitter_ms > 0.0 else 0.0
        return (fixed_ms + jitter) / 1000.0

    def write_frame(self, t_s: float, frame: np.ndarray) -> None:
        """The bench sends an input frame at ``t_s`` (copied); it arrives after the input
        delay."""
        config = self.config
        arrival = t_s + self._delay_s(config.input_delay_ms, config.input_jitter_ms)
        if arrival < self._last_arrival_s:  # one stream: frames keep their order
            arrival = self._last_arrival_s
        self._last_arrival_s = arrival
        self._sent = sent = frame.copy()
        self._inputs.append((arrival, sent))

    def write_inputs(self, t_s: float, inputs: dict[str, float]) -> None:
        """A client sends some inputs by tag at ``t_s``: the newest frame sent with those
        changed (at first, the program's input values), as :meth:`write_frame`."""
        frame = self.program.input_frame() if self._sent is None else self._sent.copy()
        slot = self.layout.input_slot
        for name, value in inputs.items():
            frame[slot[name]] = value
        self.write_frame(t_s, frame)

    def advance(self, t_s: float) -> None:
        """Run every scan due at or before ``t_s``."""
        stats = self.stats
        while not stats.stopped:
            start = max(self._next_k * self.cycle_s, self._busy_until_s)
            if start > t_s + 1e-9:
                return
            self._scan(start)

    def _scan(self, start_s: float) -> None:
        inputs = self._inputs
        while inputs and inputs[0][0] <= start_s + 1e-9:
            self._latched = inputs.popleft()[1]
        prog = self.program
        instance = prog.instance
        st = self.stats
        now_ms = round(start_s * 1000.0)
        outputs = None  # read at the publication where not by the scan's own call
        try:
            if self._measured:
                if self._latched is not None:
                    prog.write_frame(self._latched)
                wall = time.perf_counter()
                instance.scan(now_ms=now_ms)
                exec_s = time.perf_counter() - wall
            else:
                outputs = prog.scan_frame(self._latched, now_ms)
                exec_s = modelled_us(instance.last_scan_counts, self._cost_us) * 1e-6
        except StWatchdogError as exc:  # E2 while the scan runs, at the same limit
            st.overruns += 1
            self._stop(start_s + self.config.watchdog_sensitivity * self._watchdog_s, f"E2: {exc}")
            return
        config = self.config
        exec_s *= config.execution_scale
        st.scans += 1
        exec_ms = exec_s * 1000.0
        if exec_ms < st.exec_min_ms:
            st.exec_min_ms = exec_ms
        if exec_ms > st.exec_max_ms:
            st.exec_max_ms = exec_ms
        st.exec_sum_ms += exec_ms
        end_s = start_s + exec_s
        self._busy_until_s = end_s
        # the next scan is due at the next whole cycle after this one ends
        self._next_k = max(self._next_k + 1, math.floor(end_s / self.cycle_s + 1e-9) + 1)
        wd = self._watchdog_s
        if exec_s > wd:
            sensitivity = config.watchdog_sensitivity
            st.overruns += 1
            self._overruns_in_row += 1
            # E2: sensitivity overruns in a row, or one scan longer than sensitivity x watchdog;
            # the watchdog fires while the scan runs, and the outputs go to their safe values
            if exec_s > sensitivity * wd:
                self._stop(start_s + sensitivity * wd, f"E2: a scan of {exec_ms:.3g} ms, over "
                           f"{sensitivity} x the {1e3 * wd:g} ms watchdog")  # fmt: skip
                return
            if self._overruns_in_row >= sensitivity:
                self._stop(start_s + wd, f"E2: {sensitivity} scans in a row over the "
                           f"{1e3 * wd:g} ms watchdog, the last of {exec_ms:.3g} ms")  # fmt: skip
                return
        else:
            self._overruns_in_row = 0
        publish = end_s + self._delay_s(config.output_delay_ms, config.output_jitter_ms)
        self._published.append((publish, prog.read_frame() if outputs is None else outputs))

    def _stop(self, at_s: float, fault: str) -> None:
        """The CPU stops at ``at_s`` (AC500 error E2) for ``fault``: from then on, safe
        outputs only."""
        self.stats.stopped = True
        self.stats.fault = fault
        self.stats.stopped_at_s = at_s
        self._published = deque((when, values) for when, values in self._published if when < at_s)
        self._published.append((at_s, self._safe.copy()))

    def next_event_s(self) -> float:
        """When something is next due: a scan, or a publication still in flight (s)."""
        due = max(self._next_k * self.cycle_s, self._busy_until_s)
        if self._published:
            due = min(due, self._published[0][0])
        return due

    def status(self, t_s: float = math.inf) -> dict[str, float]:
        """The runtime's status tags (``SYS.*``) as of PLC time ``t_s`` (the latest by
        default): a task stopped by its watchdog shows stopped from the watchdog's firing on,
        not from the start of the scan it stopped."""
        return dict(zip(STATUS_TAGS, self._status_values(t_s), strict=True))

    def _status_values(self, t_s: float) -> tuple:
        """The values of :data:`STATUS_TAGS` as of ``t_s``."""
        st = self.stats
        return (
            st.scans % 4294967296,
            st.exec_min_ms if st.scans else 0.0,
            st.exec_avg_ms,
            st.exec_max_ms,
            st.overruns % 4294967296,
            st.stopped and t_s >= st.stopped_at_s - 1e-9,
        )

    def stamp(self, frame: np.ndarray, t_s: float) -> None:
        """Write :meth:`status` as of ``t_s`` into the runtime's slots of ``frame``."""
        values = self._status_values(t_s)
        for k, at in self._status_slots:
            frame[at] = values[k]

    def read_frame(self, t_s: float) -> np.ndarray:
        """The newest output frame the bench has received by ``t_s`` (the task's own: do
        not modify it; a new one is a new array)."""
        published = self._published
        while published and published[0][0] <= t_s + 1e-9:
            self._outputs = published.popleft()[1]
        return self._outputs

    def read_outputs(self, t_s: float) -> dict[str, float]:
        """The program's outputs of :meth:`read_frame` by tag."""
        return self.program.named(self.read_frame(t_s))
