"""What both FMUs share: their build settings in the FMU's resources, variables that read
and write the bench's own frames (a list at a time where they are slots of one frame:
:mod:`hil_bench.fmu.slots`), and the step, which keeps a host worker thread's Python state
(:mod:`hil_bench.fmu.keep`)."""

from __future__ import annotations

import json
from collections.abc import Callable
from operator import attrgetter
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlparse

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String

from hil_bench.fmu.keep import keep
from hil_bench.fmu.slots import FrameSlots

SETTINGS = "dp_fmu.json"
"""The build settings in the FMU's resources: its files there and its parameters' values."""
_KINDS = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}
_CAST: dict[str, Callable[[Any], Any]] = {"Real": float, "Integer": int, "Boolean": bool,
                                         "String": str}  # fmt: skip


def resources_dir(location: str | None) -> Path:
    """The FMU's resources folder from what the host passes (a path or a ``file:`` URI)."""
    if location is None:
        raise RuntimeError("the host gave the FMU no resources location")
    if location.startswith("file:"):
        return Path(unquote(urlparse(location).path))
    return Path(location)


class BenchSlave(Fmi2Slave):
    """An FMU of the bench: reads its settings, registers its variables by FMI type.

    Attributes
    ----------
    resources_path : Path
        The FMU's resources folder.
    settings : dict
        :data:`SETTINGS`, read.
    parameters : dict
        Each parameter's value by name, as the master set it (else its build value).
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.resources_path = resources_dir(self.resources)
        self.settings = json.loads((self.resources_path / SETTINGS).read_text(encoding="utf-8"))
        self.parameters: dict[str, Any] = {}
        self._changed = True
        self._slots = FrameSlots()
        for name, (fmi_type, value, description) in self.settings["parameters"].items():
            self._parameter(name, fmi_type, value, description)

    def _parameter(self, name: str, fmi_type: str, value: Any, description: str) -> None:
        cast = _CAST[fmi_type]
        self.parameters[name] = cast(value)

        def assign(v: Any) -> None:
            self.parameters[name] = cast(v)
            self._changed = True

        self.register_variable(_KINDS[fmi_type](
            name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
            description=description, getter=lambda: self.parameters[name], setter=assign,
        ))  # fmt: skip

    def variable(
        self,
        name: str,
        fmi_type: str,
        causality: Fmi2Causality,
        getter: Callable[[], Any],
        setter: Callable[[Any], None] | None = None,
        description: str = "",
    ) -> None:
        """Register an input or output: Real is continuous, Integer and Boolean discrete."""
        variability = Fmi2Variability.continuous if fmi_type == "Real" else Fmi2Variability.discrete
        self.register_variable(_KINDS[fmi_type](
            name, causality=causality, variability=variability, description=description,
            getter=getter, setter=setter,
        ))  # fmt: skip

    def slot_variable(
        self,
        name: str,
        fmi_type: str,
        causality: Fmi2Causality,
        frame: str,
        slot: int,
        description: str = "",
    ) -> None:
        """Register an input or output that is slot ``slot`` of the frame array at the
        attribute path ``frame`` (``"io.inputs"``); an input is set there."""
        settable = causality == Fmi2Causality.input
        array = attrgetter(frame)

        def assign(v: Any) -> None:
            array(self)[slot] = v

        self.variable(name, fmi_type, causality, lambda: array(self)[slot],
                      assign if settable else None, description)  # fmt: skip
        self._slots.add(len(self.vars) - 1, fmi_type, frame, slot, settable)

    def get_real(self, vrs: list[int]) -> list[float]:
        plan = self._slots.plan(vrs, "Real", setting=False)
        if plan is None:
            return super().get_real(vrs)
        return plan.frame(self)[plan.slots].tolist()

    def get_integer(self, vrs: list[int]) -> list[int]:
        plan = self._slots.plan(vrs, "Integer", setting=False)
        if plan is None:
            return super().get_integer(vrs)
        return list(map(int, plan.frame(self)[plan.slots].tolist()))  # a NaN refused, as before

    def get_boolean(self, vrs: list[int]) -> list[bool]:
        plan = self._slots.plan(vrs, "Boolean", setting=False)
        if plan is None:
            return super().get_boolean(vrs)
        return list(map(bool, plan.frame(self)[plan.slots].tolist()))

    def set_real(self, vrs: list[int], values: list[float]) -> None:
        if not self._set(vrs, values, "Real"):
            super().set_real(vrs, values)

    def set_integer(self, vrs: list[int], values: list[int]) -> None:
        if not self._set(vrs, values, "Integer"):
            super().set_integer(vrs, values)

    def set_boolean(self, vrs: list[int], values: list[bool]) -> None:
        if not self._set(vrs, values, "Boolean"):
            super().set_boolean(vrs, values)

    def do_step(self, current_time: float, step_size: float) -> bool:
        keep()  # this worker thread's Python state, kept for its life (hil_bench.fmu.keep)
        return self.step(current_time, step_size)

    def step(self, current_time: float, step_size: float) -> bool:
        """Step the model from ``current_time`` by ``step_size`` (s); False refuses it."""
        raise NotImplementedError

    def _set(self, vrs: list[int], values: list[Any], fmi_type: str) -> bool:
        """Scatter ``values`` into the slots of ``vrs`` if they have a plan; whether they had."""
        plan = self._slots.plan(vrs, fmi_type, setting=True)
        if plan is not None:
            plan.frame(self)[plan.slots] = values
        return plan is not None

    def build_if_changed(self) -> None:
        """Build the model anew from :attr:`parameters` if one changed since the last build."""
        if self._changed:
            self.build()
            self._changed = False

    def build(self) -> None:
        """Make the model from :attr:`parameters` (each FMU its own)."""
        raise NotImplementedError

    def enter_initialization_mode(self) -> None:
        self.build_if_changed()

    def exit_initialization_mode(self) -> None:
        self.build_if_changed()
