"""Full-image exchange time of the bench's network links against the raw library round trip.

A soft-PLC process serves the real tag file on loopback. For each protocol the bench's
link exchanges the whole I/O image (every input written, every output read) as the bench
does, an input frame in and an output frame out (``exchange_frame``), and a plain library
client does the same requests with the same values and no link around them. The
two take turns, one exchange each per pacing period, so that both are measured the same
way: same pacing, same payload, same machine load. Only live exchanges count: the link
must miss none (no failure, no time-out, no standing heartbeat) and answer every one.

Exit status: 0; 1 if the link missed an exchange or an exchange got no answer (the timing
would not be of a live link); 2 if a link's median is above ``--max-ratio`` times the raw
one. The last line printed is JSON.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import sys
import time

import numpy as np
from asyncua import Client, ua
from pymodbus.client import ModbusTcpClient
from pymodbus.exceptions import ModbusException

from dpkit.ua_codec import VARIANT_TYPES, node_id, ua_value
from hil_bench.links import open_link
from hil_bench.local_plc import softplc
from plc.frames import FrameLayout
from plc.tags import FROM_PLC, TO_PLC, TagRoles, load_tags

PLC_CYCLE_S = 0.05
"""The soft-PLC's task cycle (s): the links' exchange period, for the heartbeat grace."""
TIMEOUT_S = 1.0
"""Budget of one exchange (s): a loaded machine's slow answer is still a live one."""
WARM_UP = 20
"""Exchanges of each client before timing (connections, caches, the server's first answers)."""


class Frames:
    """The input frame of each exchange: zeros, the bench heartbeat counting (one frame,
    rewritten in place)."""

    def __init__(self, tags) -> None:
        self.layout = FrameLayout(tags)
        self.frame = self.layout.input_frame()
        self._beat = self.layout.input_slot[TagRoles.of(tags).bench_heartbeat]

    def of(self, k: int):
        """The input frame of exchange ``k``."""
        self.frame[self._beat] = float(k)
        return self.frame


async def _paced(link_exchange, raw_exchange, n: int, period_s: float) -> np.ndarray:
    """Time ``n`` exchanges of each, taking turns every ``period_s``: (2, n) ms."""
    out = np.empty((2, n))
    next_s = time.perf_counter()
    for k in range(-WARM_UP, n):
        for which, fn in enumerate((link_exchange, raw_exchange)):
            next_s += period_s
            await asyncio.sleep(max(0.0, next_s - time.perf_counter()))
            t0 = time.perf_counter()
            await fn(k + WARM_UP)
            if k >= 0:
                out[which, k] = time.perf_counter() - t0
    return out * 1e3


def _link(tags, url: str):
    return open_link(url, tags, {"period_s": PLC_CYCLE_S, "timeout_s": TIMEOUT_S})


async def modbus(tags, port: int, n: int, period_s: float):
    """(times, link health, raw exchanges answered): the link, and pymodbus' client
    sending the link's plan."""
    link = _link(tags, f"modbus://127.0.0.1:{port}")
    raw = ModbusTcpClient("127.0.0.1", port=port, timeout=TIMEOUT_S, retries=0)
    if not raw.connect():
        raise ConnectionError(f"raw Modbus client: no server at port {port}")
    answered = [0]
    frames = Frames(tags)
    slots = [[frames.layout.input_slot[name] for name in b.names] for b in link.write_blocks]

    async def link_exchange(k: int) -> None:
        link.exchange_frame(0.0, frames.of(k), frames.layout)

    async def raw_exchange(k: int) -> None:
        values = frames.of(k).tolist()
        ok = True
        try:
            for block, at in zip(link.write_blocks, slots, strict=True):
                regs = block.encode_values([values[i] for i in at])
                rr = raw.write_registers(block.start, regs, device_id=1)
                ok &= not rr.isError()
            for block in link.read_blocks:
                rr = raw.read_holding_registers(block.start, count=block.count, device_id=1)
                ok &= not rr.isError()
        except ModbusException:  # no answer in time: counted as unanswered
            ok = False
        answered[0] += ok

    try:
        times = await _paced(link_exchange, raw_exchange, n, period_s)
    finally:
        link.close()
        raw.close()
    return times, link.health, answered[0]


async def opcua(tags, port: int, n: int, period_s: float):
    """(times, link health, raw exchanges answered): the link, and asyncua's client
    sending one Write request of every input and one Read request of every output, as the
    link does."""
    url = f"opc.tcp://127.0.0.1:{port}/dp"
    link = _link(tags, url)
    ins = [t for t in tags if t.direction == TO_PLC]
    write = ua.WriteParameters()
    write.NodesToWrite = [
        ua.WriteValue(NodeId=node_id(t), AttributeId=ua.AttributeIds.Value) for t in ins
    ]
    read = ua.ReadParameters()
    read.TimestampsToReturn = ua.TimestampsToReturn.Neither
    read.NodesToRead = [
        ua.ReadValueId(NodeId=node_id(t), AttributeId=ua.AttributeIds.Value)
        for t in tags
        if t.direction == FROM_PLC
    ]
    client = Client(url, timeout=TIMEOUT_S)
    await client.connect()
    answered = [0]
    frames = Frames(tags)

    async def link_exchange(k: int) -> None:
        link.exchange_frame(0.0, frames.of(k), frames.layout)

    async def raw_exchange(k: int) -> None:
        values = frames.of(k).tolist()
        for t, item, v in zip(ins, write.NodesToWrite, values, strict=True):
            value = ua_value(t.iec_type)(v)
            item.Value = ua.DataValue(ua.Variant(value, VARIANT_TYPES[t.iec_type]))
        try:
            written = await client.uaclient.write(write)
            values = await client.uaclient.read(read)
        except (TimeoutError, ua.UaError):  # no answer in time: counted as unanswered
            return
        answered[0] += all(s.is_good() for s in written) and len(values) == len(read.NodesToRead)

    try:
        times = await _paced(link_exchange, raw_exchange, n, period_s)
    finally:
        link.close()
        await client.disconnect()
    return times, link.health, answered[0]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--exchanges", type=int, default=1000, help="timed, of each client")
    parser.add_argument("--period-ms", type=float, default=5.0, help="pacing of the turns")
    parser.add_argument("--max-ratio", type=float, default=1.3, help="link p50 / raw p50")
    args = parser.parse_args()
    tags = load_tags()
    n, period_s = args.exchanges, args.period_ms / 1e3
    result: dict[str, float | int | bool] = {"exchanges": n, "period_ms": args.period_ms}
    live = True
    with softplc() as plc:
        for name, run, port in (("modbus", modbus, plc["modbus"]), ("opcua", opcua, plc["opcua"])):
            times, health, answered = asyncio.run(run(tags, port, n, period_s))
            link_p50, raw_p50 = (float(np.percentile(t, 50)) for t in times)
            ratio = link_p50 / raw_p50
            live &= health.missed == 0 and health.rtt_count == n + WARM_UP
            live &= answered == n + WARM_UP
            print(f"{name}: link p50 {link_p50:.3f} ms, raw p50 {raw_p50:.3f} ms, ratio "
                  f"{ratio:.3f}; link missed {health.missed}, answered {health.rtt_count}, "
                  f"raw answered {answered} of {n + WARM_UP}")  # fmt: skip
            result |= {
                f"{name}_ms_p50": round(link_p50, 4),
                f"{name}_raw_ms_p50": round(raw_p50, 4),
                f"{name}_ratio": round(ratio, 3),
                f"{name}_missed": health.missed,
            }
    fast = all(result[f"{p}_ratio"] <= args.max_ratio for p in ("modbus", "opcua"))
    result |= {"live": live, "within_max_ratio": fast}
    print(json.dumps(result))
    if not live:
        print("a link missed an exchange, or one went unanswered: not a live timing",
              file=sys.stderr)  # fmt: skip
        return 1
    return 0 if fast else 2


if __name__ == "__main__":
    sys.exit(main())
