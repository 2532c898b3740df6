"""Named signal frames: a fixed list of names over one preallocated array."""

from __future__ import annotations

import numpy as np


class SignalFrame:
    """Signals by name, stored in one float64 array that is updated in place.

    Parameters
    ----------
    names : list of str
        Signal names, each carrying its unit (``pos1_north_m``, ``az_ps_rpm``).
    """

    def __init__(self, names: list[str]) -> None:
        if len(set(names)) != len(names):
            raise ValueError("signal names must be unique")
        self.names = list(names)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.values = np.zeros(len(self.names))

    def __getitem__(self, name: str) -> float:
        return float(self.values[self.index[name]])

    def __setitem__(self, name: str, value: float) -> None:
        self.values[self.index[name]] = value

    def __len__(self) -> int:
        return len(self.names)

    def as_dict(self) -> dict[str, float]:
        """A copy as ``{name: value}``."""
        return dict(zip(self.names, self.values.tolist(), strict=True))
