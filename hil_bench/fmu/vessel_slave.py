"""The vessel FMU: :class:`vessel_model.Vessel` behind :class:`hil_bench.bench_io.BenchIO`,
stepped as :func:`hil_bench.runner.run` steps it.

Inputs are the thruster commands the PLC writes, in tag units; outputs the sensor frame
and the bench heartbeat as the PLC reads them, then the true state and power by their log
columns. A communication step of n × ``dt_s`` applies the commands it was given, steps the
vessel n times and samples the sensors at its end, as a bench that exchanges every n steps
would; the heartbeat counts communication steps, as the bench counts exchanges.
"""

from __future__ import annotations

import math
from typing import Any

from pythonfmu import DefaultExperiment, Fmi2Causality
from pythonfmu.enums import Fmi2Status

from dpkit.yamlfile import ParameterError
from hil_bench.bench_io import BenchIO
from hil_bench.fmu.names import FMI_TYPES, describe, variable_name, vessel_gives, vessel_takes
from hil_bench.fmu.slave import BenchSlave
from hil_bench.fmu.state import state_outputs
from plc.frames import FrameLayout
from plc.tags import load_tags
from vessel_model import Environment, Vessel, load_vessel

STEP_TOLERANCE = 1e-6
"""Relative slack on a communication step being a whole number of ``dt_s`` (the master's
time may be kept in integer nanoseconds)."""


def environment_of(parameters: dict[str, Any]) -> Environment:
    """The environment the ``environment.*`` parameters describe, checked as a scenario's
    is; a part whose speed (or Hs) and variation are zero is calm, as if absent.

    Raises
    ------
    ParameterError
        Naming the parameter.
    """
    part: dict[str, dict[str, Any]] = {"wind": {}, "current": {}, "waves": {}}
    for name, value in parameters.items():
        head, _, key = name.partition(".")
        if head != "environment" or key == "seed":
            continue
        section, _, field = key.partition(".")
        part[section][field] = value
    env: dict[str, Any] = {"seed": parameters["environment.seed"]}
    if part["wind"]["speed_kn"] > 0.0:
        env["wind"] = part["wind"]
    if part["current"]["speed_kn"] > 0.0 or part["current"]["speed_std_kn"] > 0.0:
        env["current"] = part["current"]
    if part["waves"]["hs_m"] > 0.0:
        waves = dict(part["waves"])
        if waves["gamma"] == 0.0:  # 0: DNV's rule
            del waves["gamma"]
        env["waves"] = waves
    return Environment.from_dict(env, "the vessel FMU's parameters", "environment")


class DpVessel(BenchSlave):
    """The vessel FMU (FMI 2.0 co-simulation). See the module's description."""

    description = "DP-HIL bench vessel: hull, environment, thrusters, power plant and sensors"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        res = self.resources_path
        self.vessel_file = res / self.settings["vessel"]
        self.tags = load_tags(res / self.settings["tags"])
        self.layout = FrameLayout(self.tags)
        self.commands = self.layout.output_frame()
        self.commands[:] = 0.0  # as the vessel's own command frame starts
        self.start_s = 0.0
        self.build_if_changed()
        duration_s = self.settings["duration_s"]
        self.default_experiment = DefaultExperiment(0.0, duration_s, self.parameters["dt_s"])
        self._register()

    def _register(self) -> None:
        covered = set()
        for t in self.tags:
            name, kind, text = variable_name(t), FMI_TYPES[t.iec_type], describe(t)
            if vessel_takes(t):
                self.slot_variable(name, kind, Fmi2Causality.input, "commands",
                                   self.layout.output_slot[t.tag], text)  # fmt: skip
            elif vessel_gives(t):
                self.slot_variable(name, kind, Fmi2Causality.output, "io.inputs",
                                   self.layout.input_slot[t.tag], text)  # fmt: skip
                covered.add(t.bench)
        sensors = self.vessel.sensors.frame
        for name in sensors.names:  # a signal no tag carries: by the vessel's name for it
            if name not in covered:
                self.slot_variable(name, "Real", Fmi2Causality.output,
                                   "vessel.sensors.frame.values", sensors.index[name],
                                   "sensor signal no tag carries")  # fmt: skip
        for column, read in state_outputs(self.vessel):
            self.variable(column, "Real", Fmi2Causality.output, lambda r=read: r(self.vessel),
                          description="as the log.csv column")  # fmt: skip

    def build(self) -> None:
        """The vessel from the parameters, placed and in its environment as a run sets it
        up, the sensors sampled once (the heartbeat at 1)."""
        p = self.parameters
        dt_s = p["dt_s"]
        if not 0.0 < dt_s <= 1.0:
            raise ParameterError(f"the vessel FMU's parameters: dt_s: {dt_s:g} s is not in "
                                 "(0, 1]")  # fmt: skip
        env = environment_of(p)
        heading = p["initial.heading_deg"]
        if not 0.0 <= heading <= 360.0:
            raise ParameterError(f"the vessel FMU's parameters: initial.heading_deg: {heading:g} "
                                 "is not in [0, 360]")  # fmt: skip
        vessel: Vessel = load_vessel(self.vessel_file, seed=env.seed)
        vessel.set_state([p["initial.north_m"], p["initial.east_m"], math.radians(heading)])
        vessel.set_environment(env)
        self.vessel = vessel
        self.io = BenchIO(self.tags, vessel, self.layout)
        self.io.read_inputs()
        self.dt_s = dt_s

    def setup_experiment(self, start_time: float, stop_time: float | None,
                         tolerance: float | None) -> None:  # fmt: skip
        self.start_s = start_time

    def step(self, current_time: float, step_size: float) -> bool:
        dt = self.dt_s
        steps = round(step_size / dt)
        if steps < 1 or abs(steps * dt - step_size) > STEP_TOLERANCE * step_size:
            return self._refuse(f"a communication step of {step_size:g} s is not a whole "
                                f"number of the vessel's dt_s ({dt:g} s)")  # fmt: skip
        vessel = self.vessel
        if abs(current_time - self.start_s - vessel.t) > 0.5 * dt:
            return self._refuse(f"a step from t = {current_time:g} s, but the vessel is at "
                                f"t = {self.start_s + vessel.t:g} s (steps are not repeated "
                                "or skipped)")  # fmt: skip
        self.io.apply_outputs(self.commands)
        for _ in range(steps):
            vessel.step(dt)
        if not all(map(math.isfinite, vessel.hull.state.tolist())):
            return self._refuse(f"the simulation diverged: the vessel's state is not finite "
                                f"at t = {self.start_s + vessel.t:g} s")  # fmt: skip
        self.io.read_inputs()
        return True

    def _refuse(self, why: str) -> bool:
        """Log ``why`` as an error; the step is refused (fmi2Discard)."""
        self.log(f"{self.instance_name}: {why}", Fmi2Status.error)
        return False
