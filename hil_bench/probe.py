"""``hil-bench probe URL``: connect to a PLC, read every tag once, show values and round trip.

It only reads: nothing is written to the PLC, so it is safe on a live bench. It is the
first thing to run at a new bench, to see that addresses, node ids and word order agree.
"""

from __future__ import annotations

import time
from urllib.parse import urlparse

from pymodbus.client import ModbusTcpClient

from plc.modbus_codec import MAX_READ_REGISTERS, plan_blocks
from plc.tags import Tag


def probe_modbus(url: str, tags: list[Tag], word_order: str = "big", timeout_s: float = 2.0):
    """Read every tag over Modbus TCP: ({tag: value}, round trip of the whole read in s)."""
    parts = urlparse(url)
    client = ModbusTcpClient(parts.hostname or "127.0.0.1", port=parts.port or 502,
                             timeout=timeout_s, retries=0)  # fmt: skip
    if not client.connect():
        raise ConnectionError(f"no Modbus TCP server at {parts.hostname}:{parts.port or 502}")
    try:
        values: dict[str, float] = {}
        start = time.perf_counter()
        for block in plan_blocks(tags, MAX_READ_REGISTERS, word_order):
            reply = client.read_holding_registers(block.start, count=block.count, device_id=1)
            if reply.isError():
                raise ConnectionError(
                    f"the PLC refused registers {block.start}..{block.end - 1} "
                    f"({', '.join(block.names)}): {reply}"
                )
            values.update(block.decode(reply.registers))
        return values, time.perf_counter() - start
    finally:
        client.close()


def probe_opcua(url: str, tags: list[Tag], timeout_s: float = 5.0):
    """Read every tag over OPC UA: ({tag: value}, round trip in s).

    The URL takes the bench link's options, so a secure PLC is probed as it is run:
    ``opc.tcp://user:password@host:port/path?security=Basic256Sha256,SignAndEncrypt``
    (see :func:`hil_bench.links.opcua.from_url`). Every tag's node is checked against the
    tag file first, as at the start of a run.
    """
    from hil_bench.links.opcua import OpcUaLink, OpcUaLinkError  # asyncua, only for OPC UA

    try:
        link = OpcUaLink.from_url(url, tags, heartbeat_tag=None, connect_timeout_s=timeout_s)
    except OpcUaLinkError as exc:
        raise ConnectionError(str(exc)) from None
    with link:
        try:
            return link.read_all()
        except OpcUaLinkError as exc:
            raise ConnectionError(str(exc)) from None
