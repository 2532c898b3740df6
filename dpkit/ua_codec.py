"""The OPC UA value codec: IEC types to variant types, tag values to variant values,
node ids parsed with the tag named in the error. Shared by the soft-PLC's server and
the bench's client.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, Protocol

from asyncua import ua

VARIANT_TYPES = {
    "BOOL": ua.VariantType.Boolean,
    "INT": ua.VariantType.Int16,
    "UINT": ua.VariantType.UInt16,
    "WORD": ua.VariantType.UInt16,
    "DINT": ua.VariantType.Int32,
    "UDINT": ua.VariantType.UInt32,
    "REAL": ua.VariantType.Float,
}
"""IEC type to OPC UA variant type, as CODESYS maps them."""
F32_MAX = 3.4028234663852886e38


class NamedNode(Protocol):
    """Anything with a tag name and an OPC UA node id string (a ``plc.tags.Tag``)."""

    tag: str
    opcua: str


def ua_value(iec_type: str) -> Callable[[Any], bool | int | float]:
    """A converter from a tag value (a number) to the Python value of its OPC UA variant.

    Integers round to nearest and wrap like an IEC integer register (a NaN or
    infinity becomes 0); a REAL beyond the float32 range becomes ±inf, so the
    value can always be encoded.
    """
    if iec_type == "BOOL":
        return bool
    if iec_type == "REAL":
        return _real
    bits, signed = {"INT": (16, True), "UINT": (16, False), "WORD": (16, False),
                    "DINT": (32, True), "UDINT": (32, False)}[iec_type]  # fmt: skip
    mask, top = (1 << bits) - 1, 1 << (bits - 1)

    def integer(v: Any) -> int:
        try:
            i = round(v) & mask
        except (ValueError, OverflowError):
            return 0
        return i - (mask + 1) if signed and i >= top else i

    return integer


def _real(v: Any) -> float:
    v = float(v)
    if -F32_MAX <= v <= F32_MAX or v != v:
        return v
    return math.copysign(math.inf, v)


def node_id(tag: NamedNode) -> ua.NodeId:
    """The tag's node id, parsed.

    Raises
    ------
    ValueError
        Naming the tag, if the string is not a node id.
    """
    try:
        return ua.NodeId.from_string(tag.opcua)
    except Exception as exc:
        raise ValueError(f"tag {tag.tag}: {tag.opcua!r} is not an OPC UA node id ({exc})") from None
