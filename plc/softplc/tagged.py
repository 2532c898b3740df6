"""A program instance seen through the tag list: frames (:mod:`plc.frames`) or values by
tag, in and out."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from plc.frames import FrameLayout
from plc.softplc import iectypes as t
from plc.softplc.project import ProgramInstance, coerce
from plc.softplc.runtime import round_real
from plc.tags import FROM_PLC, TO_PLC, Tag

INTEGER_TYPES = ("INT", "UINT", "WORD", "DINT", "UDINT")
_REAL, _BOOL, _INT, _OTHER = range(4)  # how ``write`` converts a tag's value


def to_iec(tag: Tag, value: float) -> bool | int | float:
    """A bench value (a float from a frame) as the Python value of the tag's IEC type."""
    if tag.iec_type == "BOOL":
        return value != 0.0
    if tag.iec_type in INTEGER_TYPES:
        return round(value)
    return float(value)


class TaggedProgram:
    """Write inputs, scan, read outputs: as frames in the tag file's layout, or by name.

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
        self._plan = {name: _plan(tag, *instance.slot(name)) for name, tag in self.inputs.items()}
        kinds = {name: plan[0] for name, plan in self._plan.items()}
        self._reals = [name for name, kind in kinds.items() if kind == _REAL]
        self._bools = [name for name, kind in kinds.items() if kind == _BOOL]
        self._rest = [name for name, kind in kinds.items() if kind not in (_REAL, _BOOL)]
        self._ints = [name for name in self._rest if kinds[name] == _INT]
        self._others = [name for name in self._rest if kinds[name] != _INT]
        self._put_reals = instance.scatter_reals(self._reals)
        self._put_bools = instance.scatter_bools(self._bools)
        self._out_names, self._gather = instance.gather(self.outputs)
        self.layout = FrameLayout(tags)
        into = self.layout.input_slot
        self._in_reals = np.array([into[name] for name in self._reals], np.int64)
        self._in_bools = np.array([into[name] for name in self._bools], np.int64)
        self._in_rest = np.array([into[name] for name in self._rest], np.int64)
        self._in_ints = np.array([into[name] for name in self._ints], np.int64)
        self._in_others = np.array([into[name] for name in self._others], np.int64)
        out = self.layout.output_slot
        self._out_slots = np.array([out[name] for name in self._out_names], np.int64)
        frame_io = getattr(instance, "frame_io", None)  # the compiled backend's
        self._frame_io = (
            None
            if frame_io is None
            else frame_io(
                [(n, into[n]) for n in self._reals + self._bools + self._ints],
                [(n, out[n]) for n in self._out_names],
                (len(self.layout.inputs), len(self.layout.outputs)),
            )
        )
        self._cycle = None if self._frame_io is None or self._others else self._frame_io[2]
        by_name = {t.tag: t for t in tags}
        self._out_types = [_python_type(by_name[name]) for name in self.outputs]

    def write_frame(self, frame: np.ndarray) -> None:
        """Copy an input frame into the program's I/O image, each kind in one call.

        Values convert as :meth:`write` converts them.
        """
        if self._frame_io is not None:  # integers too, up to the first out of its bounds
            if (k := self._frame_io[0](frame)) >= 0:
                self._write_ints(frame, k)
            rest, at = self._others, self._in_others
        else:  # the Python backend, on Python floats and bools
            self._put_reals(frame[self._in_reals].tolist())
            self._put_bools((frame[self._in_bools] != 0.0).tolist())
            rest, at = self._rest, self._in_rest
        if rest:
            self._write_items(zip(rest, frame[at].tolist(), strict=True))

    def scan_frame(self, frame: np.ndarray | None, now_ms: int) -> np.ndarray:
        """:meth:`write_frame` (unless ``frame`` is None), one scan at PLC time ``now_ms``
        and :meth:`read_frame`; on C in one call."""
        if self._cycle is not None:
            out = self._cycle(frame, now_ms)
            if type(out) is not int:
                return out
            self._write_ints(frame, out)
        elif frame is not None:
            self.write_frame(frame)
        self.instance.scan(now_ms=now_ms)
        return self.read_frame()

    def _write_ints(self, frame: np.ndarray, k: int) -> None:
        """The integer inputs of ``frame`` from the ``k``-th on, the general way (the
        compiled frame I/O left them)."""
        values = frame[self._in_ints[k:]].tolist()
        self._write_items(zip(self._ints[k:], values, strict=True))

    def input_frame(self) -> np.ndarray:
        """A new input frame of the program's input values now (inputs it lacks 0)."""
        frame = self.layout.input_frame()
        slot = self.layout.input_slot
        for name in self.inputs:
            frame[slot[name]] = float(self.instance[name])
        return frame

    def read_frame(self) -> np.ndarray:
        """A new output frame of the program's outputs (the runtime's slots NaN)."""
        if self._frame_io is not None:
            return self._frame_io[1]()
        frame = self.layout.output_frame()
        frame[self._out_slots] = self._gather()
        return frame

    def named(self, frame: np.ndarray) -> dict[str, bool | int | float]:
        """The program's outputs in ``frame`` by tag, each of its tag's Python type."""
        slot = self.layout.output_slot
        values = frame.tolist()
        kinds = zip(self.outputs, self._out_types, strict=True)
        return {name: kind(values[slot[name]]) for name, kind in kinds}

    def write(self, inputs: dict[str, float]) -> None:
        """Copy input values into the program's I/O image (unknown names are an error).

        Values convert as :func:`to_iec` and then to the variable's type (REAL: rounded
        to float32), exactly as item assignment on the instance does. A whole frame (every
        input) goes by kind, each kind in one call.
        """
        if len(inputs) == len(self._plan):
            try:
                reals = [float(inputs[name]) for name in self._reals]
                bools = [inputs[name] != 0.0 for name in self._bools]
                rest = [(name, inputs[name]) for name in self._rest]
            except (KeyError, TypeError, ValueError):  # the item by item path names it
                pass
            else:
                self._put_reals(reals)
                self._put_bools(bools)
                self._write_items(rest)
                return
        self._write_items(inputs.items())

    def _write_items(self, items: Iterable[tuple[str, float]]) -> None:
        plan = self._plan
        for name, value in items:
            kind, holder, item, lo, hi, typ = plan[name]
            if kind == _REAL:
                holder[item] = round_real(float(value))
            elif kind == _BOOL:
                holder[item] = bool(value != 0.0)  # a bool even from NumPy values
            elif kind == _INT and type(n := round(value)) is int and lo <= n <= hi:
                holder[item] = n
            else:  # anything else, and every value that fails: the general conversion
                holder[item] = coerce(to_iec(self.inputs[name], value), typ, name)

    def read(self) -> dict[str, float]:
        """The output image by tag name."""
        return dict(zip(self._out_names, self._gather(), strict=True))

    def step(self, inputs: dict[str, float]) -> dict[str, float]:
        """One scan: the same call as :meth:`plc.reference.Regulator.step`."""
        self.write(inputs)
        self.instance.scan()
        return self.read()


def _python_type(tag: Tag) -> type:
    """The Python type of ``tag``'s value by name: bool, int or float."""
    if tag.iec_type == "BOOL":
        return bool
    return int if tag.iec_type in INTEGER_TYPES else float


def _plan(tag: Tag, holder: object, item: str | int, typ: t.IecType) -> tuple:
    """How :meth:`TaggedProgram.write` stores a value of ``tag``.

    Returns (kind, holder, key, lo, hi, type); ``lo``/``hi`` bound an integer variable.
    """
    base = t.base_of(typ)
    if tag.iec_type == "BOOL":
        kind = _BOOL if base == t.BOOL else _OTHER
    elif tag.iec_type in INTEGER_TYPES:
        plain = base.kind in ("int", "time") and not isinstance(typ, t.EnumType)
        if plain:
            return _INT, holder, item, base.lo, base.hi, typ
        kind = _OTHER
    else:
        kind = _REAL if base == t.REAL else _OTHER
    return kind, holder, item, 0, 0, typ
