"""The PLC FMU: the ST program on the soft-PLC engine, with its task cycle, modelled (or
measured) execution time and delays, as the SIL-ST link runs it (:class:`SoftPlcLink`).

A communication step from t to t + h hands the task the inputs of t, runs every scan that
starts before t + h, and gives the outputs the bench would read at t + h. A scan that
starts at t + h itself waits for the next step, which brings the inputs of t + h first, as
the bench's exchange at t + h does. The outputs at t + h are the bench's wherever a scan's
outputs are published after its start (an execution time or output delay above zero);
where they are published at its very start, the bench reads those of a scan at t + h at
t + h, and this FMU one step later (docs/fmu.md). The runtime's status (``SYS.*``) is
stamped when a frame is first read, as the link does, and so counts the scans started
before t + h, where the bench's counts those up to t + h.
"""

from __future__ import annotations

from typing import Any

from pythonfmu import DefaultExperiment, Fmi2Causality

from dpkit.yamlfile import ParameterError, Section
from hil_bench.fmu.names import FMI_TYPES, describe, plc_publishes, variable_name
from hil_bench.fmu.slave import BenchSlave
from hil_bench.links.softplc import SoftPlcLink
from hil_bench.targets.softplc import ESTIMATOR_VAR
from plc.frames import FrameLayout
from plc.param_schema import ESTIMATORS
from plc.softplc.task import read_task_config
from plc.tags import TO_PLC, load_tags

SCAN_MARGIN_S = 1e-6
"""A scan starting later than this before the end of a step waits for the next one (s):
scans start on whole milliseconds of the cycle, or where an overrun ends."""
WHERE = "the PLC FMU's parameters"


class DpRegulator(BenchSlave):
    """The PLC FMU (FMI 2.0 co-simulation). See the module's description."""

    description = "DP-HIL bench soft-PLC running the DP regulator's IEC 61131-3 ST"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        res = self.resources_path
        self.tags = load_tags(res / self.settings["tags"])
        self.layout = FrameLayout(self.tags)
        self.inputs = self.layout.input_frame()
        self.outputs = self.layout.output_frame()
        self.start_s = 0.0
        self.default_experiment = DefaultExperiment(0.0, self.settings["duration_s"],
                                                    self.settings["dt_s"])  # fmt: skip
        for t in self.tags:
            name, kind, text = variable_name(t), FMI_TYPES[t.iec_type], describe(t)
            if t.direction == TO_PLC:
                self.slot_variable(name, kind, Fmi2Causality.input, "inputs",
                                   self.layout.input_slot[t.tag], text)  # fmt: skip
            elif plc_publishes(t):
                self.slot_variable(name, kind, Fmi2Causality.output, "outputs",
                                   self.layout.output_slot[t.tag], text)  # fmt: skip

    def build(self) -> None:
        """Compile the ST and start its task from the ``plc.*`` parameters, as SIL-ST does;
        the outputs are the program's initial ones, stamped at t = 0."""
        p = self.parameters
        keys = {name.partition(".")[2]: value for name, value in p.items()}
        estimator = keys.pop("estimator")
        if keys["watchdog_ms"] == 0.0:  # 0: the cycle time
            del keys["watchdog_ms"]
        config = read_task_config(Section(keys, WHERE, "plc"))
        if estimator and estimator not in ESTIMATORS:
            raise ParameterError(f"{WHERE}: plc.estimator: one of {', '.join(ESTIMATORS)} or "
                             f"empty (the program's own), not {estimator!r}")  # fmt: skip
        self.link = link = SoftPlcLink(self.tags, config, self.resources_path / "st",
                                       self.settings["program"])  # fmt: skip
        if estimator:
            link.task.program.instance[ESTIMATOR_VAR] = ESTIMATORS.index(estimator)
        self._read(0.0)

    def setup_experiment(self, start_time: float, stop_time: float | None,
                         tolerance: float | None) -> None:  # fmt: skip
        self.start_s = start_time

    def step(self, current_time: float, step_size: float) -> bool:
        t_s = current_time - self.start_s
        task = self.link.task
        task.write_frame(t_s, self.inputs)
        task.advance(t_s + step_size - SCAN_MARGIN_S)
        self._read(t_s + step_size)
        return True

    def _read(self, t_s: float) -> None:
        """The outputs the bench reads at PLC time ``t_s``: a newly published frame is
        stamped with the runtime's status once, as the link stamps it."""
        task = self.link.task
        frame = task.read_frame(t_s)
        if frame is not self.outputs:
            task.stamp(frame, t_s)
            self.outputs = frame
