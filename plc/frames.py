"""The frames between bench and PLC as float arrays, in a layout the tag file fixes once.

An *input frame* holds every ``to_plc`` tag in tag-file order, an *output frame* every
``from_plc`` tag, runtime status included. Values are float64 in tag units (a BOOL is 0
or 1). An input nothing drives is 0, as on a network PLC's image; an output the PLC
does not publish (a runtime status another runtime has) is NaN. Names are for the edges
(files, reports, tools): a frame is read by name through :class:`FrameView`.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping

import numpy as np

from plc.tags import FROM_PLC, TO_PLC, Tag


class FrameLayout:
    """Which slot of a frame each tag holds.

    Parameters
    ----------
    tags : iterable of Tag

    Attributes
    ----------
    inputs, outputs : tuple of str
        The tags of the input and output frame, slot by slot.
    input_slot, output_slot : dict
        Tag to its slot.
    """

    def __init__(self, tags: Iterable[Tag]) -> None:
        tags = list(tags)
        self.inputs = tuple(t.tag for t in tags if t.direction == TO_PLC)
        self.outputs = tuple(t.tag for t in tags if t.direction == FROM_PLC)
        self.input_slot = {name: k for k, name in enumerate(self.inputs)}
        self.output_slot = {name: k for k, name in enumerate(self.outputs)}
        self._no_outputs = np.full(len(self.outputs), np.nan)

    def input_frame(self) -> np.ndarray:
        """A new input frame, every slot 0."""
        return np.zeros(len(self.inputs))

    def output_frame(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """A new output frame: ``values`` by tag in their slots (names not in the layout
        are ignored), NaN elsewhere."""
        frame = self._no_outputs.copy()
        for name, value in (values or {}).items():
            k = self.output_slot.get(name)
            if k is not None:
                frame[k] = value
        return frame

    def named_inputs(self, frame: np.ndarray) -> dict[str, float]:
        """The input frame ``frame`` by tag, as Python floats."""
        return dict(zip(self.inputs, frame.tolist(), strict=True))


class FrameView(Mapping[str, float]):
    """An output frame read by tag name (a slot nobody wrote reads NaN).

    Parameters
    ----------
    layout : FrameLayout
    frame : ndarray
        An output frame in ``layout`` (not copied).
    """

    def __init__(self, layout: FrameLayout, frame: np.ndarray) -> None:
        self._slot = layout.output_slot
        self.frame = frame

    def __getitem__(self, name: str) -> float:
        return float(self.frame[self._slot[name]])

    def __iter__(self) -> Iterator[str]:
        return iter(self._slot)

    def __len__(self) -> int:
        return len(self._slot)
