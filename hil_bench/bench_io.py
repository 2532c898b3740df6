"""Between the vessel's frames and the PLC's tags, by the ``bench`` field of each tag
(and the ``bench_heartbeat`` role)."""

from __future__ import annotations

import math

from dpkit.yamlfile import ParameterError
from plc.tags import BENCH_HEARTBEAT, FROM_PLC, TO_PLC, Tag
from vessel_model import Vessel

OPERATOR = "operator."


class BenchIO:
    """Builds the PLC's input frame and applies its outputs to the vessel.

    Parameters
    ----------
    tags : list of Tag
    vessel : Vessel
        Its sensor frame feeds the inputs; its command frame takes the outputs.
    """

    def __init__(self, tags: list[Tag], vessel: Vessel) -> None:
        self.vessel = vessel
        sensors = vessel.sensors.frame
        commands = vessel.commands
        self._from_sensor: list[tuple[str, int]] = []
        self._from_operator: list[tuple[str, str]] = []
        self._heartbeat: list[str] = []
        self._to_command: list[tuple[str, int]] = []
        for t in tags:
            if t.role == BENCH_HEARTBEAT:
                self._heartbeat.append(t.tag)
            elif t.bench is None:
                continue
            elif t.direction == TO_PLC:
                if t.bench.startswith(OPERATOR):
                    self._from_operator.append((t.tag, t.bench[len(OPERATOR) :]))
                elif t.bench in sensors.index:
                    self._from_sensor.append((t.tag, sensors.index[t.bench]))
                else:
                    raise ParameterError(f"tag {t.tag}: the vessel has no signal {t.bench!r}")
            elif t.direction == FROM_PLC:
                if t.bench not in commands.index:
                    raise ParameterError(f"tag {t.tag}: the vessel takes no command {t.bench!r}")
                self._to_command.append((t.tag, commands.index[t.bench]))
        self.operator = {"mode": 0.0, "north_m": 0.0, "east_m": 0.0, "heading_deg": 0.0}
        self.heartbeat = 0
        self.inputs: dict[str, float] = {}
        self.invalid_outputs = 0
        """Set-points that came as NaN or infinity and were not applied, each counted."""
        self.invalid_tag = ""
        """The tag of the last of them."""

    def read_inputs(self) -> dict[str, float]:
        """The PLC inputs now: sensors, operator set-points and the bench heartbeat."""
        self.heartbeat = (self.heartbeat + 1) % 4294967296
        values = self.vessel.sensors.frame.values.tolist()  # Python floats, in one call
        inputs = self.inputs
        for tag, k in self._from_sensor:
            inputs[tag] = values[k]
        for tag, key in self._from_operator:
            inputs[tag] = self.operator[key]
        for tag in self._heartbeat:
            inputs[tag] = float(self.heartbeat)
        return inputs

    def apply_outputs(self, outputs: dict[str, float]) -> None:
        """Write the PLC's set-points into the vessel's command frame.

        A set-point that is NaN or infinite never reaches the vessel: the last good one
        stands, and it is counted in :attr:`invalid_outputs`.
        """
        values = self.vessel.commands.values
        for tag, k in self._to_command:
            if tag in outputs:
                value = outputs[tag]
                if math.isfinite(value):
                    values[k] = value
                else:
                    self.invalid_outputs += 1
                    self.invalid_tag = tag
