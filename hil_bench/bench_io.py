"""Between the vessel's frames and the PLC's, by the ``bench`` field of each tag (and the
``bench_heartbeat`` role): index arrays fixed once from the tag file, so that a step
moves arrays (:mod:`plc.frames`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from dpkit.yamlfile import ParameterError
from plc.frames import FrameLayout
from plc.tags import BENCH_HEARTBEAT, FROM_PLC, TO_PLC, Tag
from vessel_model import Vessel

OPERATOR = "operator."


class BenchIO:
    """Builds the PLC's input frame and applies its output frame to the vessel.

    Parameters
    ----------
    tags : list of Tag
    vessel : Vessel
        Its sensor frame feeds the inputs; its command frame takes the outputs.
    layout : FrameLayout, optional
        Of ``tags``; made here if not given.
    """

    def __init__(self, tags: list[Tag], vessel: Vessel, layout: FrameLayout | None = None) -> None:
        self.vessel = vessel
        self.layout = layout = layout or FrameLayout(tags)
        sensors = vessel.sensors.frame
        self._sensed = sensors.values  # the vessel keeps it current, in place
        commands = vessel.commands
        sensor_slots, sensor_index, heartbeat = [], [], []
        self._from_operator: list[tuple[int, str]] = []
        command_slots, command_index = [], []
        for t in tags:
            if t.role == BENCH_HEARTBEAT:
                heartbeat.append(layout.input_slot[t.tag])
            elif t.bench is None:
                continue
            elif t.direction == TO_PLC:
                if t.bench.startswith(OPERATOR):
                    self._from_operator.append((layout.input_slot[t.tag], t.bench[len(OPERATOR) :]))
                elif t.bench in sensors.index:
                    sensor_slots.append(layout.input_slot[t.tag])
                    sensor_index.append(sensors.index[t.bench])
                else:
                    raise ParameterError(f"tag {t.tag}: the vessel has no signal {t.bench!r}")
            elif t.direction == FROM_PLC:
                if t.bench not in commands.index:
                    raise ParameterError(f"tag {t.tag}: the vessel takes no command {t.bench!r}")
                command_slots.append(layout.output_slot[t.tag])
                command_index.append(commands.index[t.bench])
        self._sensor_slots = np.array(sensor_slots, np.int64)
        self._sensor_index = np.array(sensor_index, np.int64)
        self._heartbeat = np.array(heartbeat, np.int64)
        self._command_slots = np.array(command_slots, np.int64)
        self._command_index = np.array(command_index, np.int64)
        self.operator = {"mode": 0.0, "north_m": 0.0, "east_m": 0.0, "heading_deg": 0.0}
        self.heartbeat = 0
        self.inputs = layout.input_frame()
        """The input frame, rewritten in place by :meth:`read_inputs`."""
        self.invalid_outputs = 0
        """Set-points that came as NaN or infinity and were not applied, each counted."""
        self.invalid_tag = ""
        """The tag of the last of them."""

    def read_inputs(self) -> np.ndarray:
        """The PLC inputs now: sensors, operator set-points and the bench heartbeat (the
        frame :attr:`inputs`, rewritten)."""
        self.heartbeat = heartbeat = (self.heartbeat + 1) % 4294967296
        inputs = self.inputs
        gather_inputs(inputs, self._sensed, self._sensor_slots, self._sensor_index,
                      self._heartbeat, heartbeat)  # fmt: skip
        operator = self.operator
        for slot, key in self._from_operator:
            inputs[slot] = operator[key]
        return inputs

    def apply_outputs(self, outputs: np.ndarray) -> None:
        """Write the PLC's set-points from the output frame into the vessel's command frame.

        A set-point that is NaN or infinite never reaches the vessel: the last good one
        stands, and it is counted in :attr:`invalid_outputs`.
        """
        invalid, last = apply_commands(
            outputs, self._command_slots, self.vessel.commands.values, self._command_index
        )
        if invalid:
            self.invalid_outputs += invalid
            self.invalid_tag = self.layout.outputs[self._command_slots[last]]


@njit(cache=True, nogil=True)
def gather_inputs(inputs, sensed, sensor_slots, sensor_index, heartbeat_slots, heartbeat):
    """``inputs[sensor_slots] = sensed[sensor_index]`` and the heartbeat into its slots."""
    for k in range(sensor_slots.shape[0]):
        inputs[sensor_slots[k]] = sensed[sensor_index[k]]
    for k in range(heartbeat_slots.shape[0]):
        inputs[heartbeat_slots[k]] = heartbeat


@njit(cache=True, nogil=True)
def apply_commands(outputs, command_slots, commands, command_index):
    """``commands[command_index] = outputs[command_slots]`` where finite. Returns how many
    were not, and the position in ``command_slots`` of the last of them."""
    invalid = 0
    last = -1
    for k in range(command_slots.shape[0]):
        value = outputs[command_slots[k]]
        if math.isfinite(value):
            commands[command_index[k]] = value
        else:
            invalid += 1
            last = k
    return invalid, last
