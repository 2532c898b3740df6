"""``hil-bench probe URL``: connect to a PLC, read every tag once, show values and round trip.

It only reads: nothing is written to the PLC, so it is safe on a live bench. It is the
first thing to run at a new bench, to see that addresses, node ids and word order agree.
"""

from __future__ import annotations

import asyncio
import time
from urllib.parse import urlparse

from asyncua import Client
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


async def _probe_opcua(url: str, tags: list[Tag], timeout_s: float):
    client = Client(url, timeout=timeout_s)
    await client.connect()
    try:
        nodes = [client.get_node(t.opcua) for t in tags]
        start = time.perf_counter()
        raw = await client.read_values(nodes)
        rtt = time.perf_counter() - start
        return {t.tag: float(v) for t, v in zip(tags, raw, strict=True)}, rtt
    finally:
        await client.disconnect()


def probe_opcua(url: str, tags: list[Tag], timeout_s: float = 5.0):
    """Read every tag over OPC UA (no security): ({tag: value}, round trip in s)."""
    try:
        return asyncio.run(_probe_opcua(url, tags, timeout_s))
    except (TimeoutError, OSError) as exc:
        raise ConnectionError(f"no OPC UA server answering at {url}: {exc}") from None
