"""Modbus TCP: the register codec, the soft-PLC's server and the bench's link, on real sockets."""

from __future__ import annotations

import contextlib
import math
import re
import socket
import struct
import threading
import time

import pytest
from pymodbus.client import ModbusTcpClient

from hil_bench.links.base import MISS_LIMIT
from hil_bench.links.modbus import ModbusLink, ModbusLinkError
from plc.modbus_codec import (
    MAX_READ_REGISTERS,
    MAX_WRITE_REGISTERS,
    Block,
    from_registers,
    plan_blocks,
    to_registers,
)
from plc.softplc.image import IoImage
from plc.softplc.modbus_server import ModbusServer
from plc.tags import FROM_PLC, TO_PLC, Tag, load_tags

pytestmark = [pytest.mark.network, pytest.mark.wallclock]

PI_BIG = [0x4049, 0x0FD0]  # 3.14159 as float32, high word first
ILLEGAL_FUNCTION, ILLEGAL_ADDRESS, ILLEGAL_VALUE = 1, 2, 3


HEARTBEAT_TAG = "out.heartbeat"


def tag(name: str, iec: str, direction: str, register: int, role: str | None = None) -> Tag:
    return Tag(name, iec, direction, "", register, "", None, None, role=role)


def f32(x: float) -> float:
    return struct.unpack(">f", struct.pack(">f", x))[0]


def as_carried(values: dict[str, float], tags=None) -> dict[str, float]:
    """The values as the registers carry them: REALs rounded to float32."""
    types = {t.tag: t.iec_type for t in (tags or SMALL)}
    return {n: f32(v) if types[n] == "REAL" else v for n, v in values.items()}


# A small interface with every type, both directions, and a gap at 5.
SMALL = [
    tag("in.r", "REAL", TO_PLC, 0),
    tag("in.x", "BOOL", TO_PLC, 2),
    tag("in.i", "INT", TO_PLC, 3),
    tag("in.u", "UINT", TO_PLC, 4),
    tag("in.d", "DINT", TO_PLC, 6),
    tag("in.ud", "UDINT", TO_PLC, 8),
    tag("in.w", "WORD", TO_PLC, 10),
    tag("out.r", "REAL", FROM_PLC, 100),
    tag("out.x", "BOOL", FROM_PLC, 102),
    tag("out.i", "INT", FROM_PLC, 103),
    tag("out.d", "DINT", FROM_PLC, 104),
    tag("out.ud", "UDINT", FROM_PLC, 106),
    tag("out.w", "WORD", FROM_PLC, 108),
    tag(HEARTBEAT_TAG, "UDINT", FROM_PLC, 110, role="plc_heartbeat"),
]


@pytest.fixture(scope="module")
def aloop(loop_thread):
    return loop_thread


@pytest.fixture
def serve(aloop):
    """start(image, port=0, **options) -> a running ModbusServer, stopped at teardown."""
    servers: list[ModbusServer] = []

    def start(image: IoImage, port: int = 0, **options) -> ModbusServer:
        server = ModbusServer(image, "127.0.0.1", port, **options)
        aloop.run(server.start())
        servers.append(server)
        return server

    yield start
    for server in servers:
        aloop.run(server.stop())


@pytest.fixture
def raw():
    """raw(port) -> a connected plain pymodbus client, closed at teardown."""
    clients: list[ModbusTcpClient] = []

    def connect(port: int) -> ModbusTcpClient:
        c = ModbusTcpClient("127.0.0.1", port=port, timeout=2.0, retries=0)
        assert c.connect()
        clients.append(c)
        return c

    yield connect
    for c in clients:
        c.close()


def link_to(server: ModbusServer, tags, **options) -> ModbusLink:
    options.setdefault("timeout_s", 1.0)
    return ModbusLink(tags, "127.0.0.1", server.port, word_order=server.word_order, **options)


# -- codec -----------------------------------------------------------------------------------


def test_known_real_in_both_word_orders():
    assert to_registers("REAL", 3.14159) == PI_BIG
    assert to_registers("REAL", 3.14159, "little") == PI_BIG[::-1]
    assert from_registers("REAL", PI_BIG) == pytest.approx(3.14159, abs=1e-6)
    assert from_registers("REAL", PI_BIG[::-1], "little") == f32(3.14159)


@pytest.mark.parametrize("word_order", ["big", "little"])
def test_codec_agrees_with_pymodbus_conversions(word_order):
    dt = ModbusTcpClient.DATATYPE
    cases = [
        ("INT", dt.INT16, [-32768, -1, 0, 12345, 32767]),
        ("UINT", dt.UINT16, [0, 1, 65535]),
        ("WORD", dt.UINT16, [0, 0xBEEF]),
        ("DINT", dt.INT32, [-(2**31), -1, 0, 2**31 - 1]),
        ("UDINT", dt.UINT32, [0, 1, 2**32 - 1]),
        ("REAL", dt.FLOAT32, [3.14159, -1.5e-7, 0.0, 3.0e38, -273.15]),
    ]
    for iec, pm_type, values in cases:
        for v in values:
            regs = to_registers(iec, v, word_order)
            assert regs == ModbusTcpClient.convert_to_registers(v, pm_type, word_order=word_order)
            back = ModbusTcpClient.convert_from_registers(regs, pm_type, word_order=word_order)
            assert from_registers(iec, regs, word_order) == pytest.approx(back, rel=0, abs=0)


def test_codec_refuses_values_that_do_not_fit():
    for iec, v in [("INT", 32768), ("INT", -32769), ("UINT", -1), ("WORD", 65536),
                   ("DINT", 2**31), ("UDINT", -1), ("UDINT", 2**32), ("REAL", 1e39),
                   ("INT", math.nan)]:  # fmt: skip
        with pytest.raises(ValueError):
            to_registers(iec, v)
    block = Block([tag("a", "INT", TO_PLC, 0), tag("b", "UINT", TO_PLC, 1)])
    with pytest.raises(ValueError, match=r"b: 70000\.0 does not fit a UINT"):
        block.encode({"a": 1.0, "b": 70000.0})
    with pytest.raises(ValueError):
        to_registers("REAL", 1.0, "middle")


@pytest.mark.parametrize("word_order", ["big", "little"])
def test_block_matches_per_value_encoding(word_order):
    tags = [t for t in SMALL if t.direction == TO_PLC]
    values = {"in.r": 3.14159, "in.x": 1.0, "in.i": -32768.0, "in.u": 65535.0,
              "in.d": -(2.0**31), "in.ud": 2.0**32 - 1, "in.w": 0xA55A}  # fmt: skip
    blocks = plan_blocks(tags, MAX_WRITE_REGISTERS, word_order)
    assert [(b.start, b.count) for b in blocks] == [(0, 5), (6, 5)]
    for b in blocks:
        regs = b.encode(values)
        expected = [r for t in b.tags for r in to_registers(t.iec_type, values[t.tag], word_order)]
        assert regs == expected
        decoded = b.decode(regs)
        assert decoded == as_carried({n: values[n] for n in b.names})
    with_gap = plan_blocks(tags, MAX_WRITE_REGISTERS, word_order, max_gap=1)
    assert [(b.start, b.count) for b in with_gap] == [(0, 11)]
    regs = with_gap[0].encode(values)
    assert regs[5] == 0 and with_gap[0].decode(regs) == as_carried(values)


def test_block_plan_of_the_real_tag_file():
    tags = load_tags()
    inputs = [t for t in tags if t.direction == TO_PLC]
    outputs = [t for t in tags if t.direction == FROM_PLC]
    writes = plan_blocks(inputs, MAX_WRITE_REGISTERS)
    reads = plan_blocks(outputs, MAX_READ_REGISTERS)
    # By hand from tags.yaml: the 32-bit inputs come first from register 0 (all on even
    # registers), the 16-bit ones after, with no gap: 0..65 is one run. The outputs, the
    # runtime's status included, fill 200..283 the same way, the bias estimate's three
    # REALs 284..289 after, and the runtime's count of failed requests 290..291: one run,
    # under the 125 a read carries.
    assert [(b.start, b.end - 1) for b in writes] == [(0, 65)]
    assert [(b.start, b.end - 1) for b in reads] == [(200, 291)]
    assert sum(len(b.tags) for b in writes) == len(inputs)
    assert sum(len(b.tags) for b in reads) == len(outputs)
    # Servers that map every register (an AC500's %MW) could take each side in one request.
    assert len(plan_blocks(inputs, MAX_WRITE_REGISTERS, max_gap=8)) == 1
    assert len(plan_blocks(outputs, MAX_READ_REGISTERS, max_gap=8)) == 1


def test_block_plan_respects_request_limits():
    ints = [tag(f"i{k}", "INT", TO_PLC, k) for k in range(130)]
    assert [b.count for b in plan_blocks(ints, MAX_WRITE_REGISTERS)] == [123, 7]
    assert [b.count for b in plan_blocks(ints, MAX_READ_REGISTERS)] == [125, 5]
    reals = [tag(f"r{k}", "REAL", TO_PLC, 2 * k) for k in range(62)]  # 124 registers
    assert [b.count for b in plan_blocks(reals, MAX_WRITE_REGISTERS)] == [122, 2]  # none split
    with pytest.raises(ValueError, match="overlaps"):
        plan_blocks([tag("a", "REAL", TO_PLC, 0), tag("b", "INT", TO_PLC, 1)], 123)


# -- server, seen by a plain pymodbus client ----------------------------------------------


@pytest.mark.parametrize("word_order", ["big", "little"])
def test_server_registers_in_both_word_orders(serve, raw, word_order):
    image = IoImage(SMALL)
    server = serve(image, word_order=word_order)
    c = raw(server.port)
    pi = PI_BIG if word_order == "big" else PI_BIG[::-1]
    image.publish({"out.r": 3.14159, "out.i": -2.0, "out.d": -(2.0**31), "out.ud": 2.0**32 - 1})
    rr = c.read_holding_registers(100, count=8, device_id=1)
    assert not rr.isError()
    ud = [0xFFFF, 0xFFFF]
    d = [0x8000, 0x0000] if word_order == "big" else [0x0000, 0x8000]
    assert rr.registers == [*pi, 0, 0xFFFE, *d, *ud]
    assert not c.write_registers(0, pi, device_id=1).isError()
    assert image.read(["in.r"])["in.r"] == f32(3.14159)
    # A read may start inside a REAL; pymodbus returns just the asked registers.
    assert c.read_holding_registers(101, count=2, device_id=1).registers == [pi[1], 0]


def test_server_refuses_bad_writes_and_changes_nothing(serve, raw):
    image = IoImage(SMALL)
    server = serve(image)
    c = raw(server.port)
    assert not c.write_registers(0, [*PI_BIG, 1, 0xFFFF, 7], device_id=1).isError()
    assert not c.write_registers(8, [0, 9, 7], device_id=1).isError()  # UDINT + WORD: whole
    assert image.read(["in.ud", "in.w"]) == {"in.ud": 9.0, "in.w": 7.0}
    image.take_inputs()
    before = image.read(image.tags)
    refusals = [
        (c.write_registers(100, PI_BIG, device_id=1), ILLEGAL_ADDRESS),  # an output
        (c.write_register(103, 5, device_id=1), ILLEGAL_ADDRESS),  # an output, single
        (c.write_register(5, 1, device_id=1), ILLEGAL_ADDRESS),  # unmapped (the gap)
        (c.write_registers(50, [1, 2], device_id=1), ILLEGAL_ADDRESS),  # unmapped
        (c.write_registers(3, [1, 2, 3], device_id=1), ILLEGAL_ADDRESS),  # inputs, then gap
        (c.write_register(0, 0x4049, device_id=1), ILLEGAL_ADDRESS),  # high half of a REAL
        (c.write_register(1, 0x0FD0, device_id=1), ILLEGAL_ADDRESS),  # low half of a REAL
        (c.write_registers(1, [0, 1], device_id=1), ILLEGAL_ADDRESS),  # REAL half + BOOL
        (c.write_registers(7, [0, 0, 0], device_id=1), ILLEGAL_ADDRESS),  # DINT half + UDINT
        (c.write_register(2, 2, device_id=1), ILLEGAL_VALUE),  # a BOOL is 0 or 1
    ]
    for rr, code in refusals:
        assert rr.isError() and rr.exception_code == code, rr
    assert image.read(image.tags) == before
    assert image.take_inputs() == []


def test_server_refuses_unmapped_reads_other_functions_and_units(serve, raw):
    server = serve(IoImage(SMALL))
    c = raw(server.port)
    for address, count in [(5, 1), (4, 2), (11, 1), (0, 20), (112, 1), (2000, 3)]:
        rr = c.read_holding_registers(address, count=count, device_id=1)
        assert rr.isError() and rr.exception_code == ILLEGAL_ADDRESS, (address, count)
    for rr in (
        c.read_coils(0, count=1, device_id=1),
        c.read_input_registers(0, count=1, device_id=1),
    ):
        assert rr.isError() and rr.exception_code == ILLEGAL_FUNCTION
    rr = c.read_holding_registers(0, count=5, device_id=7)
    assert rr.isError() and rr.exception_code == 0x0A  # gateway path unavailable
    any_unit = serve(IoImage(SMALL), device_id=None)
    assert not raw(any_unit.port).read_holding_registers(0, count=5, device_id=7).isError()


def test_server_mask_write_read_write_and_busy_port(serve, raw):
    image = IoImage(SMALL)
    server = serve(image)
    c = raw(server.port)
    image.publish({"out.i": -3.0})
    rr = c.readwrite_registers(
        read_address=103, read_count=1, write_address=3, values=[0xFFFE], device_id=1
    )  # function 23: writes INT in.i, reads INT out.i
    assert not rr.isError() and rr.registers == [0xFFFD]
    assert image.read(["in.i"])["in.i"] == -2.0
    rr = c.mask_write_register(address=10, and_mask=0x00FF, or_mask=0x1200, device_id=1)
    assert not rr.isError() and image.read(["in.w"])["in.w"] == 0x1200  # function 22
    rr = c.mask_write_register(address=0, and_mask=0, or_mask=1, device_id=1)
    assert rr.isError() and rr.exception_code == ILLEGAL_ADDRESS  # half of a REAL
    with pytest.raises(OSError):
        serve(IoImage(SMALL), port=server.port)


def mbap(tid: int, pdu: bytes, unit: int = 1, length: int | None = None) -> bytes:
    n = len(pdu) + 1 if length is None else length
    return struct.pack(">HHHB", tid, 0, n, unit) + pdu


def recv_frame(sock: socket.socket) -> bytes:
    sock.settimeout(2.0)
    data = b""
    while len(data) < 6 or len(data) < 6 + struct.unpack(">H", data[4:6])[0]:
        chunk = sock.recv(512)
        if not chunk:
            break
        data += chunk
    return data


def test_server_survives_malformed_traffic(serve, raw):
    image = IoImage(SMALL)
    image.publish({"out.i": 42.0})
    server = serve(image)
    port = server.port
    read_out_i = struct.pack(">BHH", 3, 103, 1)

    def still_serving():
        c = ModbusTcpClient("127.0.0.1", port=port, timeout=2.0, retries=0)
        try:
            assert c.connect()
            rr = c.read_holding_registers(103, count=1, device_id=1)
            assert not rr.isError() and rr.registers == [42]
        finally:
            c.close()

    def session(*chunks: bytes, pause: float = 0.0) -> socket.socket:
        s = socket.create_connection(("127.0.0.1", port), timeout=2.0)
        for chunk in chunks:
            s.sendall(chunk)
            time.sleep(pause)
        return s

    session(bytes(range(256)) * 3).close()  # garbage, longer than any frame
    still_serving()
    session(b"\x00\x01\x00").close()  # truncated MBAP header
    still_serving()
    session(mbap(7, read_out_i, length=0xFFFF)).close()  # length promises far more
    still_serving()
    session(mbap(8, read_out_i[:1] + b"\x00", length=3)).close()  # length cuts the PDU
    still_serving()
    session(mbap(9, read_out_i)[:9], pause=0.05).close()  # closes mid-frame
    still_serving()

    # An unknown function code gets ILLEGAL FUNCTION (with its own function code), and the
    # same connection then serves a normal read.
    s = session(mbap(0x1234, b"\x55\x00\x01"))
    answer = recv_frame(s)
    assert answer == mbap(0x1234, bytes((0x55 | 0x80, ILLEGAL_FUNCTION)))
    s.sendall(mbap(0x1235, read_out_i))
    assert recv_frame(s) == mbap(0x1235, b"\x03\x02\x00\x2a")
    s.close()
    still_serving()


# -- the link --------------------------------------------------------------------------------


@pytest.mark.parametrize("word_order", ["big", "little"])
def test_link_round_trips_every_type(serve, raw, word_order):
    image = IoImage(SMALL)
    server = serve(image, word_order=word_order)
    inputs = {"in.r": 3.14159, "in.x": 1.0, "in.i": -32768.0, "in.u": 65535.0,
              "in.d": -(2.0**31), "in.ud": 2.0**32 - 1, "in.w": 0xBEEF}  # fmt: skip
    outputs = {"out.r": -2.5e-3, "out.x": 1.0, "out.i": -7.0, "out.d": 2.0**31 - 1,
               "out.ud": 4e9, "out.w": 0xFFFF, HEARTBEAT_TAG: 1.0}  # fmt: skip
    image.publish(outputs)
    with link_to(server, SMALL) as link:
        got = link.exchange(0.0, inputs)
        assert link.health.alive
        assert image.read(inputs) == as_carried(inputs)
        assert got == as_carried(outputs)
        # At the register level: the REAL in the asked word order, the INT two's complement.
        regs = raw(server.port).read_holding_registers(0, count=5, device_id=1).registers
        assert regs == [*(PI_BIG if word_order == "big" else PI_BIG[::-1]), 1, 0x8000, 0xFFFF]
        # Inputs not given keep the value last sent; a non-input name is refused.
        image.publish({HEARTBEAT_TAG: 2.0})
        link.exchange(0.05, {"in.i": 12.0})
        assert image.read(["in.i", "in.u"]) == {"in.i": 12.0, "in.u": 65535.0}
        with pytest.raises(KeyError):
            link.exchange(0.1, {"out.r": 1.0})
        with pytest.raises(ValueError):
            link.exchange(0.1, {"in.i": 1e6})
        rtts = link.health.round_trips()
        assert link.health.rtt_count == len(rtts) == 2 and all(rtts > 0)
    with pytest.raises(RuntimeError, match="closed"):
        link.exchange(0.2, {})


def test_link_over_the_real_tag_file(serve):
    tags = load_tags()
    image = IoImage(tags)
    server = serve(image)
    inputs = {t.tag: float(k % 2 if t.iec_type == "BOOL" else k + 0.25 * (t.iec_type == "REAL"))
              for k, t in enumerate(tags) if t.direction == TO_PLC}  # fmt: skip
    outputs = {t.tag: float(k % 2 if t.iec_type == "BOOL" else 1000 - k)
               for k, t in enumerate(tags) if t.direction == FROM_PLC}  # fmt: skip
    image.publish(outputs)
    with link_to(server, tags) as link:
        before = server.requests
        got = link.exchange(0.0, inputs)
        assert server.requests - before == 1 + 1  # the plan: one write, one read
        assert got == outputs
        assert image.read(inputs) == inputs
        # One IoImage write per request: each block's tags arrive together.
        writes = image.take_inputs()
        assert [len(v) for _, v in writes] == [len(b.tags) for b in link.write_blocks]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_link_carries_a_real_nan_or_infinity_to_the_plc(serve, bad):
    """A sensor that reads NaN or an infinity (scenario event sensor_nan) reaches the PLC's
    image as that REAL: the bench never refuses to send it (issue 16)."""
    tags = load_tags()
    image = IoImage(tags)
    server = serve(image)
    reals = [t.tag for t in tags if t.direction == TO_PLC and t.iec_type == "REAL"]
    inputs = {t.tag: 1.0 for t in tags if t.direction == TO_PLC}
    inputs.update(dict.fromkeys(reals, bad))
    image.publish({t.tag: 0.0 for t in tags if t.direction == FROM_PLC})
    with link_to(server, tags) as link:
        link.exchange(0.0, inputs)
        got = image.read(reals)
    assert all(math.isnan(v) if math.isnan(bad) else v == bad for v in got.values()), got


def test_link_from_url(serve):
    image = IoImage(SMALL)
    image.publish({"out.r": 3.14159})
    server = serve(image, word_order="little")
    url = f"modbus://127.0.0.1:{server.port}?word_order=little"
    with ModbusLink.from_url(url, SMALL, timeout_s=1.0) as link:
        assert link.word_order == "little" and link.port == server.port
        assert link.exchange(0.0, {})["out.r"] == f32(3.14159)
    with pytest.raises(ValueError):
        ModbusLink.from_url("opc.tcp://127.0.0.1:4840", SMALL)
    with pytest.raises(ValueError, match="security"):
        ModbusLink.from_url(url, SMALL, security="Basic256Sha256")
    with pytest.raises(ValueError, match="colour"):
        ModbusLink.from_url(url + "&colour=red", SMALL)


def test_link_with_no_server_raises_connection_error():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    with pytest.raises(ConnectionError, match=str(port)):
        ModbusLink(SMALL, "127.0.0.1", port, connect_wait_s=0.0)


def test_a_map_the_plc_refuses_is_a_miss_naming_the_refusal(serve):
    """The server maps nothing at register 5: the link opens (its read plan is mapped), and
    each exchange's write is refused. That is a miss, not an exception (a run goes on with
    the PLC lost, and says why); three in a row lose the PLC."""
    server = serve(IoImage(SMALL))
    wrong = [*SMALL, tag("in.extra", "INT", TO_PLC, 5)]
    with link_to(server, wrong) as link:
        opened = dict(link.exchange(0.0, {}))
        for k in range(1, MISS_LIMIT):
            assert link.exchange(0.05 * k, {}) == opened
        health = link.health
        assert (health.missed, health.alive, health.losses) == (MISS_LIMIT, False, 1)
        assert re.search(
            r"refused the write of registers 0\.\.10: exception 2 ILLEGAL DATA "
            r"ADDRESS; does its map match the tag file\?",
            health.last_error,
        )


def test_a_read_plan_the_plc_refuses_raises_when_the_link_opens(serve):
    server = serve(IoImage(SMALL))
    wrong = [*SMALL, tag("out.extra", "INT", FROM_PLC, 300)]
    with pytest.raises(ModbusLinkError, match=r"refused the read of registers .*exception 2"):
        link_to(server, wrong)


def test_dead_peer_stale_outputs_and_reconnection(serve, aloop):
    image = IoImage(SMALL)
    server = serve(image)
    port = server.port
    beat = [0]

    def tick(**values):
        beat[0] += 1
        image.publish({HEARTBEAT_TAG: float(beat[0]), **values})

    link = link_to(server, SMALL, timeout_s=0.5, period_s=0.05, backoff_s=(0.05, 0.4))
    try:
        health = link.health
        for k in range(3):
            tick(**{"out.r": 10.0 + k})
            good = link.exchange(0.05 * k, {"in.r": float(k)})
            assert health.alive
        assert good["out.r"] == 12.0

        # The server goes away: lost on the third miss in a row, last outputs kept.
        aloop.run(server.stop())
        seen = []
        for _ in range(3):
            assert link.exchange(1.0, {"in.r": 99.0}) == good
            seen.append(health.alive)
        assert seen == [True, True, False] and health.losses == 1 and health.in_a_row == 3
        assert health.last_error
        for _ in range(20):  # while down: refused connects, backoff waits
            assert link.exchange(1.0, {}) == good
            time.sleep(0.01)
        assert not health.alive and health.missed == 23

        # Back on the same port: reconnected once the (capped) backoff allows.
        serve(image, port=port)
        t0 = time.perf_counter()
        while not health.alive and time.perf_counter() - t0 < 5.0:
            tick(**{"out.r": 20.0})
            link.exchange(2.0, {"in.r": 5.0})
            time.sleep(0.01)
        assert health.alive and health.reconnects == 1 and health.losses == 1
        assert image.read(["in.r"])["in.r"] == 5.0

        # The server answers but the PLC's heartbeat stops counting: back to back (a late
        # bench catching up) that is no miss; then nothing is a miss within the grace (here
        # the 0.5 s timeout, longer than 1.5 periods), and three misses after it make the
        # PLC dead. What the frozen PLC shows is not taken until it counts again.
        tick(**{"out.r": 30.0})
        last = dict(link.exchange(3.0, {}))
        fresh_at, missed = time.perf_counter(), health.missed
        assert link.exchange(3.0, {}) == last and health.alive and health.missed == missed
        while health.alive and time.perf_counter() - fresh_at < 3.0:
            time.sleep(0.05)
            assert link.exchange(3.0, {}) == last
            if time.perf_counter() - fresh_at < 0.45:
                assert health.missed == missed  # within the grace
        assert not health.alive and health.losses == 2 and health.missed - missed == 3
        assert "stuck" in health.last_error
        image.publish({"out.r": 40.0})
        assert link.exchange(3.0, {})["out.r"] == 30.0
        tick()
        assert link.exchange(3.1, {})["out.r"] == 40.0 and health.alive
    finally:
        link.close()


def test_silent_peer_times_out_within_the_budget():
    """A peer that accepts but never answers: the link says so, and does not start."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(4)
    port = listener.getsockname()[1]
    held: list[socket.socket] = []
    stop = threading.Event()

    def accept():
        listener.settimeout(0.05)
        while not stop.is_set():
            with contextlib.suppress(TimeoutError):
                held.append(listener.accept()[0])

    th = threading.Thread(target=accept, daemon=True)
    th.start()
    try:  # the link's opening read never gets its answer
        said = f"{port} \\(it takes connections but gives no Modbus answer.*(Timeout|No response)"
        with pytest.raises(ConnectionError, match=said):
            ModbusLink(SMALL, "127.0.0.1", port, timeout_s=0.2, connect_wait_s=0.5)
    finally:
        stop.set()
        th.join(2.0)
        listener.close()
        for s in held:
            s.close()


def test_hung_server_times_out_then_recovers(serve, aloop):
    """The PLC process stalls (its loop blocked): the exchange gives up after timeout_s."""
    image = IoImage(SMALL)
    server = serve(image)
    beat = [0.0]

    def tick():
        beat[0] += 1
        image.publish({HEARTBEAT_TAG: beat[0]})

    with link_to(server, SMALL, timeout_s=0.2, backoff_s=(0.05, 0.1)) as link:
        health = link.health
        tick()
        link.exchange(0.0, {})
        assert health.alive and health.rtt_count == 1
        aloop.loop.call_soon_threadsafe(time.sleep, 0.8)  # the server's loop stalls
        time.sleep(0.05)
        link.exchange(0.05, {})  # one late answer: a miss, not a loss
        assert health.alive and health.missed == 1 and health.rtt_count == 1
        assert "No response" in health.last_error or "exceeded" in health.last_error
        fresh = health.rtt_count
        t0 = time.perf_counter()
        while health.rtt_count == fresh and time.perf_counter() - t0 < 5.0:
            tick()
            link.exchange(0.1, {})
            time.sleep(0.01)
        assert health.alive and health.reconnects >= 1 and health.in_a_row == 0
