"""Variables that are slots of the bench's frame arrays, got and set a list at a time.

pythonfmu calls one Python getter or setter per value reference. Where every reference of
an FMI call is a slot of one frame (the command frame, the PLC's input or output frame,
the sensor frame), the call is one NumPy gather or scatter instead. The plan of each
reference list (its frame and slots) is made once, at the list's first call.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from operator import attrgetter
from typing import Any

import numpy as np

PLAN_LIMIT = 64
"""Reference lists whose plans are kept; past it they are made again (a host calls with a
few lists, the same ones every step)."""


@dataclass(frozen=True)
class Plan:
    """The frame that holds every reference of a list, and their slots in it, in order.

    Attributes
    ----------
    frame : callable
        The FMU to its frame array as it is now (a build may replace the array).
    slots : ndarray of intp
    """

    frame: Callable[[Any], np.ndarray]
    slots: np.ndarray


class FrameSlots:
    """Which value references are slots of which frame, and the plans of the lists asked for."""

    def __init__(self) -> None:
        self._slot: dict[int, tuple[str, str, int, bool]] = {}
        self._plans: dict[tuple[str, bool, tuple[int, ...]], Plan | None] = {}

    def add(self, vr: int, fmi_type: str, frame: str, slot: int, settable: bool) -> None:
        """Variable ``vr`` of ``fmi_type`` is slot ``slot`` of the FMU's attribute ``frame``
        (a dotted path), written by a setter if ``settable``."""
        self._slot[vr] = (fmi_type, frame, slot, settable)
        self._plans.clear()

    def plan(self, vrs: Sequence[int], fmi_type: str, setting: bool) -> Plan | None:
        """The plan of ``vrs``, or None where they are not all slots of one frame and of
        ``fmi_type`` (and, for ``setting``, settable)."""
        key = (fmi_type, setting, tuple(vrs))
        if key in self._plans:
            return self._plans[key]
        if len(self._plans) >= PLAN_LIMIT:
            self._plans.clear()
        found = [self._slot.get(vr) for vr in key[2]]
        frames = {f[1] if f is not None and f[0] == fmi_type and (f[3] or not setting) else None
                  for f in found}  # fmt: skip
        plan = None
        if len(frames) == 1 and None not in frames:
            slots = np.array([f[2] for f in found if f is not None], np.intp)
            plan = Plan(attrgetter(frames.pop()), slots)
        self._plans[key] = plan
        return plan
