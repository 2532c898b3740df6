"""The answer of an allocation to one demand, shared by ``optimal`` and ``regulator``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hil_bench.capability.capacity import Capacity


@dataclass(frozen=True)
class Allocation:
    """Whether the demand holds, and each working thruster's utilisation (0..1, NaN: none)."""

    holds: bool
    utilisation: dict[str, float]


Allocator = Callable[[Capacity, np.ndarray], Allocation]
"""(capacity of a case, demand [X (N), Y (N), N (N·m)]) -> :class:`Allocation`."""
