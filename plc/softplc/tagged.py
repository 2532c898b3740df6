"""A program instance seen through the tag list: values by tag, in and out."""

from __future__ import annotations

from collections.abc import Iterable

from plc.softplc.project import ProgramInstance
from plc.tags import FROM_PLC, TO_PLC, Tag

INTEGER_TYPES = ("INT", "UINT", "WORD", "DINT", "UDINT")


def to_iec(tag: Tag, value: float) -> bool | int | float:
    """A bench value (a float from a frame) as the Python value of the tag's IEC type."""
    if tag.iec_type == "BOOL":
        return value != 0.0
    if tag.iec_type in INTEGER_TYPES:
        return round(value)
    return float(value)


class TaggedProgram:
    """Write inputs, scan, read outputs, all by tag name.

    Parameters
    ----------
    instance : ProgramInstance
        A compiled program (see :func:`plc.softplc.compile_st`).
    tags : iterable of Tag
        The interface; inputs are the ``to_plc`` tags, outputs the ``from_plc`` ones
        (runtime status tags are not the program's).
    """

    def __init__(self, instance: ProgramInstance, tags: Iterable[Tag]) -> None:
        self.instance = instance
        tags = list(tags)
        self.inputs = {t.tag: t for t in tags if t.direction == TO_PLC and not t.runtime}
        self.outputs = [t.tag for t in tags if t.direction == FROM_PLC and not t.runtime]
        self._put = {name: instance.accessor(name)[1] for name in self.inputs}
        self._get = [(name, instance.accessor(name)[0]) for name in self.outputs]

    def write(self, inputs: dict[str, float]) -> None:
        """Copy input values into the program's I/O image (unknown names are an error)."""
        put = self._put
        tags = self.inputs
        for name, value in inputs.items():
            put[name](to_iec(tags[name], value))

    def read(self) -> dict[str, float]:
        """The output image by tag name."""
        return {name: get() for name, get in self._get}

    def step(self, inputs: dict[str, float]) -> dict[str, float]:
        """One scan: the same call as :meth:`plc.reference.Regulator.step`."""
        self.write(inputs)
        self.instance.scan()
        return self.read()
