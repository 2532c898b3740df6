"""SIL: the Python reference regulator, called in-process at its cycle."""

from __future__ import annotations

import numpy as np

from hil_bench.links.base import NULL_HEALTH
from plc.frames import FrameLayout
from plc.reference import Regulator


class SilLink:
    """Runs one reference scan whenever a PLC cycle has come due.

    Parameters
    ----------
    regulator : Regulator, optional
        Defaults to one with ``plc/params.yaml``.
    """

    health = NULL_HEALTH
    """In process: always alive."""

    def __init__(self, regulator: Regulator | None = None) -> None:
        self.regulator = regulator or Regulator()
        self.cycle_s = self.regulator.p.cycle_s
        self._next_s: float | None = None  # the first scan at the first exchange
        self._outputs: np.ndarray | None = None

    def exchange_frame(self, t_s: float, inputs: np.ndarray, layout: FrameLayout) -> np.ndarray:
        """Scan if a cycle is due at ``t_s``; return the latest output frame. The reference
        regulator works by tag name: the frames are named and unnamed here."""
        if self._next_s is None:
            self._next_s = t_s
            self._outputs = layout.output_frame()
        while self._next_s <= t_s + 1e-9:
            self._outputs = layout.output_frame(self.regulator.step(layout.named_inputs(inputs)))
            self._next_s += self.cycle_s
        return self._outputs

    def close(self) -> None:
        """Nothing to release."""
