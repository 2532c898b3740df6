"""``modbus://HOST:PORT``: a PLC serving its tags as holding registers over Modbus TCP (an
AC500's %MW area, or a soft-PLC process) (HIL)."""

from __future__ import annotations

from hil_bench.targets.network import NetworkTarget
from hil_bench.targets.options import LinkOption

WORD_ORDERS = ("big", "little")
"""The orders of a 32-bit value's two registers (big: the high word first)."""


class ModbusTarget(NetworkTarget):
    kind = "modbus"
    link_options = (
        *NetworkTarget.link_options,
        LinkOption("word_order", "text", "the order of a REAL's two registers, as the PLC "
                   "was configured (big: the high word first, an AC500 V2's)", "big",
                   choices=WORD_ORDERS),
    )  # fmt: skip
