"""Full-image exchange time of the bench's network links against the raw library round trip.

A soft-PLC process serves the real tag file on loopback. For each protocol the
bench's link exchanges the whole I/O image (all inputs written, all outputs
read); in the same run, a plain library client does the same requests with no
link around them. The last line printed is JSON.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import time

import numpy as np
from asyncua import Client, ua
from pymodbus.client import ModbusTcpClient

from hil_bench.links.modbus import ModbusLink
from hil_bench.links.opcua import OpcUaLink
from hil_bench.local_plc import softplc
from plc.tags import FROM_PLC, TO_PLC, load_tags

VARIANT = {"BOOL": ua.VariantType.Boolean, "INT": ua.VariantType.Int16,
           "UINT": ua.VariantType.UInt16, "WORD": ua.VariantType.UInt16,
           "DINT": ua.VariantType.Int32, "UDINT": ua.VariantType.UInt32,
           "REAL": ua.VariantType.Float}  # fmt: skip


def _frame(tags, k: int) -> dict[str, float]:
    inputs = {t.tag: 0.0 for t in tags if t.direction == TO_PLC}
    inputs["GVL_IO.udiBenchHeartbeat"] = float(k)
    return inputs


def _timed(fn, n: int) -> np.ndarray:
    out = np.empty(n)
    for k in range(n):
        t = time.perf_counter()
        fn(k)
        out[k] = time.perf_counter() - t
    return out * 1e3


def modbus(tags, port: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(link ms, raw ms) per full exchange."""
    link = ModbusLink(tags, "127.0.0.1", port, period_s=0.05, connect_wait_s=10.0)
    raw = ModbusTcpClient("127.0.0.1", port=port, timeout=1.0, retries=0)
    raw.connect()
    writes = [(b.start, b.encode(_frame(tags, 0))) for b in link.write_blocks]
    reads = [(b.start, b.count) for b in link.read_blocks]

    def raw_exchange(_k: int) -> None:
        for start, values in writes:
            raw.write_registers(start, values, device_id=1)
        for start, count in reads:
            raw.read_holding_registers(start, count=count, device_id=1)

    try:
        t_link = _timed(lambda k: link.exchange(0.0, _frame(tags, k)), n)
        t_raw = _timed(raw_exchange, n)
    finally:
        link.close()
        raw.close()
    return t_link, t_raw


def opcua(tags, port: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(link ms, raw ms) per full exchange: one write_values and one read_values each."""
    url = f"opc.tcp://127.0.0.1:{port}/dp"
    link = OpcUaLink.from_url(url, tags, period_s=0.05)
    ins = [t for t in tags if t.direction == TO_PLC]
    outs = [t for t in tags if t.direction == FROM_PLC]

    async def raw_run() -> np.ndarray:
        client = Client(url)
        await client.connect()
        try:
            in_nodes = [client.get_node(t.opcua) for t in ins]
            out_nodes = [client.get_node(t.opcua) for t in outs]
            values = [ua.DataValue(ua.Variant(False if t.iec_type == "BOOL" else 0,
                                              VARIANT[t.iec_type])) for t in ins]  # fmt: skip
            out = np.empty(n)
            for k in range(n):
                t = time.perf_counter()
                await client.write_values(in_nodes, values)
                await client.read_values(out_nodes)
                out[k] = time.perf_counter() - t
            return out * 1e3
        finally:
            await client.disconnect()

    try:
        t_link = _timed(lambda k: link.exchange(0.0, _frame(tags, k)), n)
    finally:
        link.close()
    return t_link, asyncio.run(raw_run())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--exchanges", type=int, default=2000)
    args = parser.parse_args()
    tags = load_tags()
    with softplc() as plc:
        mb_link, mb_raw = modbus(tags, plc["modbus"], args.exchanges)
        ua_link, ua_raw = opcua(tags, plc["opcua"], args.exchanges)
    p50 = {k: float(np.percentile(v, 50)) for k, v in
           {"mb": mb_link, "mbr": mb_raw, "ua": ua_link, "uar": ua_raw}.items()}  # fmt: skip
    print(f"{args.exchanges} exchanges each; link/raw p50: Modbus {p50['mb'] / p50['mbr']:.3f},"
          f" OPC UA {p50['ua'] / p50['uar']:.3f}")  # fmt: skip
    print(json.dumps({
        "modbus_ms_p50": round(p50["mb"], 4), "modbus_raw_ms_p50": round(p50["mbr"], 4),
        "opcua_ms_p50": round(p50["ua"], 4), "opcua_raw_ms_p50": round(p50["uar"], 4),
    }))  # fmt: skip


if __name__ == "__main__":
    main()
