"""The PLC's own state as the bench sees it in its tags: the regulator's mode (role
``status:mode``) and its alarms (``alarm:`` roles), as events of the run.

``plc_mode`` (the mode's name) is logged at the first step and whenever the mode changes;
``alarm_standing`` (the alarm's name) for each alarm already high at the first step: it
was raised before this run, by nothing the run did, and counts for no expected alarm
(:class:`hil_bench.criteria.ExpectedAlarms` counts rises only). The alarms a criterion
watches (the watchdog, the expected alarms) are also ``alarm_raised`` and ``alarm_cleared``
at each change after the first step: the bench sees every step, the log only some, and an
alarm may rise and fall between two log rows.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING

import numpy as np

from plc.frames import FrameLayout
from plc.tags import Tag, TagRoles

if TYPE_CHECKING:  # the vessel loads its kernels: the state's names are read without them
    from vessel_model import Vessel

STANDBY, AUTO, SAFE = 0, 1, 2
"""The regulator's modes as its ``GVL_IO.iModeCmd`` and ``iModeActive`` carry them
(``E_DpMode`` of the ST)."""
MODE_NAMES = {STANDBY: "standby", AUTO: "auto", SAFE: "safe"}


def mode_name(value: float) -> str:
    """The name of the mode ``value`` (``standby``, ``auto``, ``safe``), or ``mode N`` for
    a value the regulator does not define."""
    if math.isfinite(value) and value == round(value) and int(value) in MODE_NAMES:
        return MODE_NAMES[int(value)]
    return f"mode {value:g}"


class PlcStateEvents:
    """Observer: logs ``plc_mode``, ``alarm_standing``, and ``alarm_raised`` and
    ``alarm_cleared`` of the watched alarms, through ``log(t_s, kind, detail)``.

    Parameters
    ----------
    tags : list of Tag
        The tag file; without a ``status:mode`` role no mode is logged.
    log : callable
        Records an event (the run's event log and live view).
    watch : iterable of str, optional
        The alarms (names of their ``alarm:`` roles) whose every change is an event.
    """

    def __init__(
        self, tags: list[Tag], log: Callable[[float, str, str], None], watch: Iterable[str] = ()
    ) -> None:
        roles = TagRoles.of(tags)
        slot = FrameLayout(tags).output_slot
        mode_tag = roles.status.get("mode")
        self._mode_slot = None if mode_tag is None else slot[mode_tag]
        self._alarms = [(name, slot[tag]) for name, tag in sorted(roles.alarms.items())]
        watched = set(watch)
        self._watched = {name: k for name, k in self._alarms if name in watched}
        self._high: dict[str, bool] = {}  # each watched alarm's, from the first step
        self._log = log
        self._mode = math.nan
        self._first = True

    def __call__(self, t_s: float, vessel: Vessel, inputs: np.ndarray, outputs: np.ndarray) -> None:
        """See the output frame of the step that ended at ``t_s``."""
        if self._first:
            self._first = False
            for name, k in self._alarms:
                if outputs[k] > 0.5:
                    self._log(t_s, "alarm_standing", name)
            self._high = {name: bool(outputs[k] > 0.5) for name, k in self._watched.items()}
        for name, k in self._watched.items():
            high = outputs.item(k) > 0.5
            if high != self._high[name]:
                self._high[name] = high
                self._log(t_s, "alarm_raised" if high else "alarm_cleared", name)
        if self._mode_slot is not None:
            mode = outputs.item(self._mode_slot)
            if mode == mode and mode != self._mode:  # not NaN, and changed
                self._mode = mode
                self._log(t_s, "plc_mode", mode_name(mode))
