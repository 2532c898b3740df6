"""The I/O image a PLC shows on the network, shared by its servers and its task.

Protocol servers (Modbus TCP, OPC UA) run in the soft-PLC's asyncio loop and
write what clients send into the *input* side, stamped with the time it came
in; the task's pacing thread takes those writes at each cycle, and publishes
the program's outputs (and the runtime's status values) into the *output*
side, which the servers read. A lock guards both sides; each call holds it
for one dictionary copy, never across I/O.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterable

from plc.tags import FROM_PLC, TO_PLC, Tag


class IoImage:
    """Latest values by tag, in tag units, with input writes queued for the task.

    Parameters
    ----------
    tags : iterable of Tag
        Inputs are the ``to_plc`` tags; outputs the ``from_plc`` ones.
    clock : callable
        Seconds, the soft-PLC's time base (``time.monotonic`` by default).
    """

    def __init__(self, tags: Iterable[Tag], clock=time.monotonic) -> None:
        self.tags = {t.tag: t for t in tags}
        self.input_names = frozenset(n for n, t in self.tags.items() if t.direction == TO_PLC)
        self.output_names = frozenset(n for n, t in self.tags.items() if t.direction == FROM_PLC)
        self._clock = clock
        self._lock = threading.Lock()
        self._values: dict[str, float] = dict.fromkeys(self.tags, 0.0)
        self._pending: list[tuple[float, dict[str, float]]] = []

    def write_inputs(self, values: dict[str, float]) -> None:
        """A client wrote these inputs now (names must be input tags).

        Raises
        ------
        KeyError
            For a name that is not an input tag; nothing is written then.
        """
        bad = [n for n in values if n not in self.input_names]
        if bad:
            raise KeyError(f"not writable: {', '.join(bad)}")
        now = self._clock()
        with self._lock:
            self._values.update(values)
            self._pending.append((now, dict(values)))

    def take_inputs(self) -> list[tuple[float, dict[str, float]]]:
        """The input writes since the last call, oldest first, with the time each came in."""
        with self._lock:
            pending, self._pending = self._pending, []
        return pending

    def publish(self, values: dict[str, float]) -> None:
        """The task publishes outputs (or the runtime its status values)."""
        with self._lock:
            self._values.update(values)

    def read(self, names: Iterable[str]) -> dict[str, float]:
        """Current values of any tags (inputs as last written, outputs as last published)."""
        with self._lock:
            values = self._values
            return {n: values[n] for n in names}
