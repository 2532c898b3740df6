"""Holding-register encoding of the tag interface, shared by the Modbus server and link.

An AC500 maps only its %M area on Modbus TCP: ``%MW0.n`` is holding register
``n``. Each tag of ``plc/tags.yaml`` starts at its ``modbus`` register:

===========  =========  ==========================================
IEC type     registers  encoding
===========  =========  ==========================================
BOOL         1          0 or 1
INT          1          signed 16-bit, two's complement
UINT, WORD   1          unsigned 16-bit
DINT         2          signed 32-bit
UDINT        2          unsigned 32-bit
REAL         2          IEEE 754 single precision
===========  =========  ==========================================

Registers are big-endian (byte order is fixed by Modbus). The order of the two
words of a 32-bit value is not standardised: ``"big"`` puts the high word
first (the AC500 V2 default; 3.14159 is ``0x4049 0x0FD0``), ``"little"`` the
low word first (``0x0FD0 0x4049``).

A :class:`Block` is a run of tags over contiguous registers that one request
carries; :func:`plan_blocks` splits a tag list into the fewest such runs
within the Modbus request limits. Values are floats on both sides (the
IoImage and the bench hold floats); integer types are rounded to the nearest
integer on encoding and refused when out of range.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Mapping, Sequence

from plc.tags import IEC_TYPES, Tag

WORD_ORDERS = ("big", "little")
MAX_READ_REGISTERS = 125
"""Registers one read (function 3) may carry."""
MAX_WRITE_REGISTERS = 123
"""Registers one write (function 16) may carry."""

_FORMAT = {
    "BOOL": "H",
    "INT": "h",
    "UINT": "H",
    "WORD": "H",
    "DINT": "i",
    "UDINT": "I",
    "REAL": "f",
}
assert set(_FORMAT) == set(IEC_TYPES)


def check_word_order(word_order: str) -> str:
    """``word_order`` itself, or ValueError if it is neither ``"big"`` nor ``"little"``."""
    if word_order not in WORD_ORDERS:
        raise ValueError(f"word_order must be 'big' or 'little', not {word_order!r}")
    return word_order


def _to_bool(value: float) -> int:
    return 1 if value else 0


def _to_int(value: float) -> int:
    return round(value)


def _converter(iec_type: str):
    if iec_type == "BOOL":
        return _to_bool
    if iec_type == "REAL":
        return float
    return _to_int


def to_registers(iec_type: str, value: float, word_order: str = "big") -> list[int]:
    """One value as its holding registers.

    Raises
    ------
    ValueError
        If the type is unknown or the value does not fit it.
    """
    if iec_type not in _FORMAT:
        raise ValueError(f"unknown IEC type {iec_type!r}")
    check_word_order(word_order)
    try:
        raw = struct.pack(">" + _FORMAT[iec_type], _converter(iec_type)(value))
    except (struct.error, OverflowError, ValueError, TypeError) as exc:
        raise ValueError(f"{value!r} does not fit a {iec_type}") from exc
    regs = list(struct.unpack(f">{len(raw) // 2}H", raw))
    if word_order == "little":
        regs.reverse()
    return regs


def from_registers(iec_type: str, registers: Sequence[int], word_order: str = "big") -> float:
    """One value from its holding registers (BOOL: any non-zero register is true)."""
    if iec_type not in _FORMAT:
        raise ValueError(f"unknown IEC type {iec_type!r}")
    check_word_order(word_order)
    n = IEC_TYPES[iec_type]
    if len(registers) != n:
        raise ValueError(f"a {iec_type} takes {n} registers, not {len(registers)}")
    regs = list(registers)
    if word_order == "little":
        regs.reverse()
    (value,) = struct.unpack(">" + _FORMAT[iec_type], struct.pack(f">{n}H", *regs))
    if iec_type == "BOOL":
        return 1.0 if value else 0.0
    return float(value)


class Block:
    """Tags over one contiguous run of holding registers: one request's payload.

    Parameters
    ----------
    tags : sequence of Tag
        In register order, not overlapping. Registers between them (when a
        plan allows gaps) are sent as 0 and ignored when read.
    word_order : {"big", "little"}

    Attributes
    ----------
    start, count : int
        First register and number of registers.
    tags : tuple of Tag
    names : tuple of str
        The tags' names, in register order.
    """

    def __init__(self, tags: Sequence[Tag], word_order: str = "big") -> None:
        if not tags:
            raise ValueError("a block needs at least one tag")
        check_word_order(word_order)
        self.tags = tuple(tags)
        self.names = tuple(t.tag for t in self.tags)
        self.word_order = word_order
        self.start = self.tags[0].modbus
        fmt = [">"]
        swaps: list[int] = []
        bools: list[tuple[int, str]] = []
        pos = self.start
        for t in self.tags:
            if t.modbus < pos:
                raise ValueError(f"{t.tag} at register {t.modbus} overlaps or is out of order")
            if t.modbus > pos:
                fmt.append(f"{2 * (t.modbus - pos)}x")
            fmt.append(_FORMAT[t.iec_type])
            if t.registers == 2:
                swaps.append(t.modbus - self.start)
            elif t.iec_type == "BOOL":
                bools.append((t.modbus - self.start, t.tag))
            pos = t.modbus + t.registers
        self.count = pos - self.start
        self._struct = struct.Struct("".join(fmt))
        self._regs = struct.Struct(f">{self.count}H")
        self._swaps = tuple(swaps) if word_order == "little" else ()
        self._bools = tuple(bools)
        self._converters = tuple(_converter(t.iec_type) for t in self.tags)
        self._floats = tuple(t.iec_type != "BOOL" for t in self.tags)

    @property
    def end(self) -> int:
        """One past the last register."""
        return self.start + self.count

    def encode(self, values: Mapping[str, float]) -> list[int]:
        """The block's registers for these values (every tag of the block must be present).

        Raises
        ------
        KeyError
            A tag is missing from ``values``.
        ValueError
            A value does not fit its type; the message names the tag.
        """
        return self.encode_values([values[name] for name in self.names])

    def encode_values(self, values: Sequence[float]) -> list[int]:
        """The block's registers for ``values``, one per tag in :attr:`names` order (as a
        frame's slots give them, :mod:`plc.frames`).

        Raises
        ------
        ValueError
            A value does not fit its type; the message names the tag.
        """
        try:
            raw = self._struct.pack(
                *[conv(v) for conv, v in zip(self._converters, values, strict=True)]
            )
        except (struct.error, OverflowError, ValueError, TypeError):
            for t, v in zip(self.tags, values, strict=True):
                try:
                    to_registers(t.iec_type, v)
                except ValueError as exc:
                    raise ValueError(f"{t.tag}: {exc}") from None
            raise  # pragma: no cover - some tag above fails
        regs = list(self._regs.unpack(raw))
        for i in self._swaps:
            regs[i], regs[i + 1] = regs[i + 1], regs[i]
        return regs

    def decode(self, registers: Sequence[int]) -> dict[str, float]:
        """Values by tag from the block's registers (BOOL: any non-zero register is true)."""
        out: dict[str, float] = {}
        self.decode_into(registers, out)
        return out

    def decode_into(self, registers: Sequence[int], out: dict[str, float]) -> None:
        """Like :meth:`decode`, adding to ``out``."""
        out.update(zip(self.names, self.decode_values(registers), strict=True))

    def decode_values(self, registers: Sequence[int]) -> list[float]:
        """The values of the block's registers, one per tag in :attr:`names` order (BOOL:
        any non-zero register is true)."""
        if len(registers) != self.count:
            raise ValueError(f"block at {self.start}: {len(registers)} registers, not {self.count}")
        if self._swaps:
            registers = list(registers)
            for i in self._swaps:
                registers[i], registers[i + 1] = registers[i + 1], registers[i]
        values = self._struct.unpack(self._regs.pack(*registers))
        return [float(v) if is_float else (1.0 if v else 0.0)
                for v, is_float in zip(values, self._floats, strict=True)]  # fmt: skip

    def bad_bools(self, registers: Sequence[int]) -> list[str]:
        """BOOL tags whose register is neither 0 nor 1."""
        return [name for k, name in self._bools if registers[k] not in (0, 1)]

    def __repr__(self) -> str:
        return f"Block(start={self.start}, count={self.count}, tags={len(self.tags)})"


def plan_blocks(
    tags: Iterable[Tag], max_count: int, word_order: str = "big", max_gap: int = 0
) -> list[Block]:
    """The fewest blocks that carry these tags, each at most ``max_count`` registers.

    Tags are taken in register order; a block ends where the next tag would
    leave more than ``max_gap`` unmapped registers before it or would make the
    block longer than ``max_count``. A tag is never split. Greedy filling is
    optimal here: no plan can end a block later than the greedy one does.

    Parameters
    ----------
    max_count : int
        :data:`MAX_WRITE_REGISTERS` for writes, :data:`MAX_READ_REGISTERS` for reads.
    max_gap : int
        Unmapped registers a block may span (0: the blocks cover mapped
        registers only, which a server that refuses unmapped addresses needs).

    Raises
    ------
    ValueError
        If two tags overlap.
    """
    ordered = sorted(tags, key=lambda t: t.modbus)
    if not 2 <= max_count <= MAX_READ_REGISTERS:
        raise ValueError(f"max_count must be 2..{MAX_READ_REGISTERS}, not {max_count}")
    blocks: list[Block] = []
    run: list[Tag] = []
    for t in ordered:
        if run:
            last = run[-1]
            end = last.modbus + last.registers
            if t.modbus < end:
                raise ValueError(f"{t.tag} at register {t.modbus} overlaps {last.tag}")
            if t.modbus - end > max_gap or t.modbus + t.registers - run[0].modbus > max_count:
                blocks.append(Block(run, word_order))
                run = []
        run.append(t)
    if run:
        blocks.append(Block(run, word_order))
    return blocks


class RegisterMap:
    """Which tag each register holds, and the block a request's range touches.

    Parameters
    ----------
    tags : iterable of Tag
    word_order : {"big", "little"}
    """

    _CACHE_LIMIT = 512

    def __init__(self, tags: Iterable[Tag], word_order: str = "big") -> None:
        check_word_order(word_order)
        self.word_order = word_order
        self.tags = sorted(tags, key=lambda t: t.modbus)
        self.owner: dict[int, Tag] = {}
        for t in self.tags:
            for r in range(t.modbus, t.modbus + t.registers):
                if r in self.owner:
                    raise ValueError(f"{t.tag}: register {r} already holds {self.owner[r].tag}")
                self.owner[r] = t
        self._cache: dict[tuple[int, int], Block | None] = {}

    def span(self, address: int, count: int) -> Block | None:
        """The block of the whole tags that registers ``address .. address+count-1`` touch.

        The block may start before ``address`` or end after the range when the
        range cuts a 32-bit value. None if any register of the range maps no tag.
        """
        key = (address, count)
        try:
            return self._cache[key]
        except KeyError:
            pass
        owner = self.owner
        block = None
        if count > 0 and all(r in owner for r in range(address, address + count)):
            run: list[Tag] = []
            for r in range(address, address + count):
                t = owner[r]
                if not run or run[-1] is not t:
                    run.append(t)
            block = Block(run, self.word_order)
        if len(self._cache) >= self._CACHE_LIMIT:
            self._cache.clear()
        self._cache[key] = block
        return block
