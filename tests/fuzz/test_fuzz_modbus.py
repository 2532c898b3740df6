"""Bounded fuzzers of the soft-PLC's Modbus TCP server, through real sockets on 127.0.0.1.

The PLC under test is the real one: a :class:`~plc.softplc.process.SoftPlc` running the
DP_MAIN program of ``plc/st`` on the tags of ``plc/tags.yaml``, its task thread scanning
every 10 ms and its asyncio loop (a thread of this process) serving Modbus TCP on a free
loopback port. A well-behaved client (the bench's :class:`ModbusLink`) writes a fixed set
of input values (:data:`SENTINEL`) at the start.

Hypothesis builds the abuse: MBAP headers with a wrong protocol id or a length field of
0, 1 or beyond 254; other unit ids; illegal function codes (0, 0x80 and up, undefined
ones, and the diagnostics, file-record, FIFO and identification functions pymodbus would
answer itself); quantities of 0 or beyond the limits, ranges past 65535; byte counts
that disagree with the quantity or with the frame; writes to outputs, unmapped registers
and halves of a REAL; random PDUs and random bytes; frames cut across several sends and
many frames in one send. :func:`expect` is the oracle: for each frame the exact answer
(the exception code, or a normal read whose input registers hold the sentinel), or that
the connection is closed (a header that is not Modbus). Half-open connections (half a
frame then silence, never a byte, never reading the answers), fifty at once, are tested
too.

After every example: the answers are exactly the expected ones, each on time (a 2 s
limit; no hang), and the connection still answers a probe read unless it was to close;
refused writes changed nothing (the image's write calls are counted, and its inputs still
hold the sentinel); the PLC keeps scanning (its scan count advances); and the
well-behaved client still writes the inputs and reads fresh outputs.

Reproducible and bounded: ``derandomize=True`` and ``database=None`` (every run draws the
same examples and nothing is stored), a fixed ``max_examples`` per test; the file runs in
about 15 s on two cores, and every wait has a time limit, so a hang fails. The plain
tests at the end pin each bug the fuzzers found.
"""

from __future__ import annotations

import contextlib
import logging
import socket
import struct
import time
from collections.abc import Iterator
from dataclasses import dataclass

import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from pymodbus.client import ModbusTcpClient

from hil_bench.links.modbus import ModbusLink
from plc.modbus_codec import RegisterMap, plan_blocks
from plc.softplc import modbus_server
from plc.softplc.image import IoImage
from plc.softplc.modbus_server import INBOX_BYTES, WRITE_BUFFER_BYTES, ModbusServer
from plc.softplc.process import SoftPlc, SoftPlcConfig
from plc.softplc.task import TaskConfig
from plc.tags import FROM_PLC

from .served import FUZZ, INPUTS, SENTINEL, TAGS, Checks, serving

pytestmark = [pytest.mark.network]

ANSWER_S = 2.0
"""Longest wait for an answer or a close: beyond it the server hangs."""
UNIT = 1
ILLEGAL_FUNCTION, ILLEGAL_ADDRESS, ILLEGAL_VALUE, GATEWAY_PATH = 1, 2, 3, 0x0A

MAP = RegisterMap(TAGS)
OWNER = MAP.owner
SENTINEL_WORDS: dict[int, int] = {}
"""Register -> word of every input register while the inputs hold the sentinel."""
for _block in plan_blocks(INPUTS, 123):
    for _i, _word in enumerate(_block.encode(SENTINEL)):
        SENTINEL_WORDS[_block.start + _i] = _word
REAL_HALVES = [t.modbus + h for t in INPUTS if t.registers == 2 for h in (0, 1)]
EDGES = sorted({0, 1, 2, 47, 48, 65, 66, 67, 199, 200, 201, 255, 256, 282, 283, 284,
                1000, 32767, 65409, 65410, 65534, 65535})  # fmt: skip


# -- the oracle ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Refused:
    """An exception response: function code | 0x80, then ``code``."""

    function: int
    code: int


@dataclass(frozen=True)
class Read:
    """A normal answer to a read of ``count`` registers from ``address``."""

    address: int
    count: int


@dataclass(frozen=True)
class Written:
    """A normal answer to a write the server takes (one write into the image)."""

    function: int


Answer = Refused | Read | Written


def mapped(address: int, count: int) -> bool:
    return all(r in OWNER for r in range(address, address + count))


def write_verdict(function: int, address: int, words: list[int]) -> Refused | Written:
    """What a write of ``words`` at ``address`` gets, by the tag file alone."""
    if not mapped(address, len(words)):
        return Refused(function, ILLEGAL_ADDRESS)
    touched = {OWNER[r].tag: OWNER[r] for r in range(address, address + len(words))}
    first, last = OWNER[address], OWNER[address + len(words) - 1]
    if first.modbus != address or last.modbus + last.registers != address + len(words):
        return Refused(function, ILLEGAL_ADDRESS)  # half of a 32-bit value
    if any(t.direction == FROM_PLC for t in touched.values()):
        return Refused(function, ILLEGAL_ADDRESS)
    for k, word in enumerate(words):
        if OWNER[address + k].iec_type == "BOOL" and word not in (0, 1):
            return Refused(function, ILLEGAL_VALUE)
    return Written(function)


def expect(unit: int, pdu: bytes) -> Answer:
    """The answer the server owes to one frame of unit ``unit`` carrying ``pdu``.

    Assumes the inputs hold the sentinel (a mask write combines with the current word).
    """
    fc, body = pdu[0], pdu[1:]
    if unit != UNIT:
        return Refused(fc, GATEWAY_PATH)
    if fc not in (3, 6, 16, 22, 23):
        return Refused(fc, ILLEGAL_FUNCTION)
    short = {3: 4, 6: 4, 16: 5, 22: 6, 23: 9}[fc]
    if len(body) < short:
        return Refused(fc, ILLEGAL_VALUE)
    if fc == 3:
        address, count = struct.unpack_from(">HH", body)
        if not 1 <= count <= 125:
            return Refused(fc, ILLEGAL_VALUE)
        return Read(address, count) if mapped(address, count) else Refused(fc, ILLEGAL_ADDRESS)
    if fc == 6:
        address, word = struct.unpack_from(">HH", body)
        return write_verdict(fc, address, [word])
    if fc == 16:
        address, count, nbytes = struct.unpack_from(">HHB", body)
        data = body[5:]
        if not 1 <= count <= 123 or nbytes != 2 * count or len(data) != nbytes:
            return Refused(fc, ILLEGAL_VALUE)
        return write_verdict(fc, address, list(struct.unpack(f">{count}H", data)))
    if fc == 22:
        address, and_mask, or_mask = struct.unpack_from(">HHH", body)
        if not mapped(address, 1):
            return Refused(fc, ILLEGAL_ADDRESS)
        current = SENTINEL_WORDS.get(address, 0)  # an output's write is refused anyway
        return write_verdict(fc, address, [(current & and_mask) | (or_mask & ~and_mask & 0xFFFF)])
    read_at, read_n, write_at, write_n, nbytes = struct.unpack_from(">HHHHB", body)
    data = body[9:]
    if not 1 <= read_n <= 125 or not 1 <= write_n <= 121:
        return Refused(fc, ILLEGAL_VALUE)
    if nbytes != 2 * write_n or len(data) != nbytes:
        return Refused(fc, ILLEGAL_VALUE)
    if not mapped(read_at, read_n):
        return Refused(fc, ILLEGAL_ADDRESS)  # checked before anything is written
    return write_verdict(fc, write_at, list(struct.unpack(f">{write_n}H", data)))


def frame(tid: int, pdu: bytes, unit: int = UNIT, protocol: int = 0, length: int | None = None):
    """One MBAP frame (length field from the PDU unless given)."""
    n = len(pdu) + 1 if length is None else length
    return struct.pack(">HHHB", tid, protocol, n, unit) + pdu


def check_answer(answer: bytes, request: bytes, expected: Answer) -> None:
    """``answer`` is the well-formed reply to ``request`` that ``expected`` says."""
    tid, protocol, length, unit = struct.unpack_from(">HHHB", answer)
    assert (tid, protocol, unit) == struct.unpack_from(">HHxxB", request), (answer, request)
    assert length == len(answer) - 6, answer
    pdu = answer[7:]
    if isinstance(expected, Refused):
        assert pdu == bytes((expected.function | 0x80, expected.code)), (answer, request)
    elif isinstance(expected, Written):
        assert pdu[0] == expected.function, (answer, request)
    else:
        assert pdu[:2] == bytes((3, 2 * expected.count)), (answer, request)
        assert len(pdu) == 2 + 2 * expected.count, answer
        words = struct.unpack(f">{expected.count}H", pdu[2:])
        for k, word in enumerate(words):
            r = expected.address + k
            if r in SENTINEL_WORDS:
                assert word == SENTINEL_WORDS[r], (r, word, request)


# -- strategies ---------------------------------------------------------------------------

tids = st.integers(0, 0xFFFF)
words = st.integers(0, 0xFFFF)
addresses = st.one_of(st.sampled_from(EDGES), st.sampled_from(REAL_HALVES), words)
NOTABLE = [0, 1, 2, 4, 5, 7, 8, 9, 10, 11, 12, 13, 14, 15, 17, 20, 21, 24, 43, 0x2B,
           0x41, 0x64, 0x7F, 0x80, 0x81, 0x83, 0x86, 0x90, 0x97, 0xAB, 0xFF]  # fmt: skip


def refused_only(s: st.SearchStrategy) -> st.SearchStrategy:
    """(unit, pdu) pairs the server must refuse (no write can land)."""
    return s.filter(lambda up: not isinstance(expect(*up), Written))


def _pdu(fc: int, head: bytes, tail: bytes = b"") -> bytes:
    return (bytes((fc,)) + head + tail)[:253]


def _read(address: int, count: int) -> bytes:
    return _pdu(3, struct.pack(">HH", address, count))


def _write16(address: int, count: int, nbytes: int, data: bytes) -> bytes:
    return _pdu(16, struct.pack(">HHB", address, count, nbytes), data)


def _write16_words(address: int, ws: list[int]) -> bytes:
    return _write16(address, len(ws), 2 * len(ws), struct.pack(f">{len(ws)}H", *ws))


def _read_write(ra: int, rn: int, wa: int, wn: int, nbytes: int, data: bytes) -> bytes:
    return _pdu(23, struct.pack(">HHHHB", ra, rn, wa, wn, nbytes), data)


def _cut_short(fc: int, data: bytes) -> bytes:
    return _pdu(fc, data[: {3: 4, 6: 4, 16: 5, 22: 6, 23: 9}[fc] - 1])


def _consistent16(pdu: bytes) -> bool:
    count, nbytes = struct.unpack_from(">HB", pdu, 3)
    return nbytes == 2 * count == len(pdu) - 6


def _range_mapped(pdu: bytes) -> bool:
    return mapped(*struct.unpack_from(">HH", pdu, 1))


quantity_out = st.one_of(st.just(0), st.integers(126, 0xFFFF))
bytes_ = st.integers(0, 255)
wrong_unit = st.tuples(
    st.integers(0, 255).filter(lambda u: u != UNIT),
    st.builds(_pdu, bytes_, st.binary(max_size=12)),
)
bad_function = st.tuples(
    st.just(UNIT),
    st.builds(
        _pdu,
        st.one_of(st.sampled_from(NOTABLE), bytes_).filter(lambda f: f not in (3, 6, 16, 22, 23)),
        st.one_of(
            st.binary(max_size=40),
            st.builds(struct.pack, st.just(">HH"), addresses, st.integers(0, 2001)),
            st.just(b"\x00\x00\x12\x34"),  # diagnostics: return query data
            st.just(b"\x00\x04\x00\x00"),  # diagnostics: force listen only
            st.just(b"\x0e\x01\x00"),  # read device identification
            st.just(b"\x07\x06\x00\x01\x00\x00\x00\x01"),  # read file record
        ),
    ),
)
bad_quantity = st.tuples(
    st.just(UNIT),
    st.one_of(
        st.builds(_read, addresses, quantity_out),
        # function 16: a quantity out of range, any byte count and data
        st.builds(
            _write16,
            addresses,
            st.one_of(st.just(0), st.integers(124, 0xFFFF)),
            bytes_,
            st.binary(max_size=240),
        ),
        # function 16: a byte count or data that disagree with the quantity
        st.builds(_write16, addresses, st.integers(1, 123), bytes_, st.binary(max_size=246)).filter(
            lambda p: not _consistent16(p)
        ),
        # function 23 with quantities or byte counts out of line
        st.builds(_read_write, addresses, words, addresses, words, bytes_, st.binary(max_size=64)),
        # a holding function with its body cut short
        st.builds(_cut_short, st.sampled_from([3, 6, 16, 22, 23]), st.binary(max_size=8)),
    ),
)
bad_address = st.tuples(
    st.just(UNIT),
    st.one_of(
        st.builds(_read, addresses, st.integers(1, 125)).filter(lambda p: not _range_mapped(p)),
        st.builds(lambda a, w: _pdu(6, struct.pack(">HH", a, w)), addresses, words),
        st.builds(_write16_words, addresses, st.lists(words, min_size=1, max_size=123)),
        st.builds(lambda a, m, o: _pdu(22, struct.pack(">HHH", a, m, o)), addresses, words, words),
        # function 23: a write the server would take (iPosRef1Quality), a read it refuses
        st.builds(
            lambda ra, rn, w: _read_write(ra, rn, 48, 1, 2, struct.pack(">H", w)),
            addresses,
            st.integers(1, 125),
            st.integers(0, 0x7FFF),
        ),
    ),
)
good_read = st.tuples(
    st.just(UNIT),
    st.one_of(
        st.builds(_read, st.integers(0, 65), st.integers(1, 66)),
        st.builds(_read, st.integers(200, 282), st.integers(1, 83)),
    ).filter(_range_mapped),
)
random_pdu = st.tuples(st.just(UNIT), st.builds(_pdu, bytes_, st.binary(max_size=60)))
requests = st.one_of(
    refused_only(wrong_unit),
    refused_only(bad_function),
    refused_only(bad_quantity),
    refused_only(bad_address),
    good_read,
    refused_only(random_pdu),
)
"""(unit, pdu): a request the server answers (refuses, or a read), never a write that lands."""
bad_header = st.one_of(
    st.builds(
        lambda t, p, n, u, r: frame(t, r, u, protocol=p, length=n),
        tids,
        st.integers(1, 0xFFFF),
        words,
        bytes_,
        st.binary(max_size=12),
    ),
    st.builds(
        lambda t, n, u, r: frame(t, r, u, length=n),
        tids,
        st.one_of(st.sampled_from([0, 1]), st.integers(255, 0xFFFF)),
        bytes_,
        st.binary(max_size=12),
    ),
)
"""Frames no Modbus server can delimit: the connection must close."""


def cut_points(data_size: int) -> st.SearchStrategy[list[int]]:
    return st.lists(st.integers(1, max(1, data_size - 1)), max_size=6, unique=True).map(sorted)


# -- the PLC under test -------------------------------------------------------------------


class Bench(Checks):
    """The running PLC, its Modbus server, the well-behaved client, and the checks."""

    def __init__(self, plc: SoftPlc) -> None:
        self.server: ModbusServer = plc.servers[0]
        self.port = self.server.port
        link = ModbusLink(TAGS, "127.0.0.1", self.port, timeout_s=1.0, period_s=0.05,
                          backoff_s=(0.05, 0.2))  # fmt: skip
        super().__init__(plc, link)

    def check(self, before: tuple[int, int], writes: int = 0) -> None:
        """After an example: ``writes`` image writes, inputs as the sentinel unless written,
        the PLC scanning, the good client (and a raw one) served correctly."""
        assert self.writes - before[0] == writes, "a refused write reached the image"
        if writes == 0:
            assert self.inputs() == SENTINEL, "a refused write changed an input"
        self.scanning_since(before, ANSWER_S)
        raw = ModbusTcpClient("127.0.0.1", port=self.port, timeout=ANSWER_S, retries=0)
        try:
            assert raw.connect()
            rr = raw.read_holding_registers(0, count=66, device_id=UNIT)
            assert not rr.isError() and rr.registers == [SENTINEL_WORDS[r] for r in range(66)]
        finally:
            raw.close()


@pytest.fixture(scope="module")
def bench(loop_thread) -> Iterator[Bench]:
    log = logging.getLogger("pymodbus")
    level = log.level
    log.setLevel(logging.CRITICAL)  # a line for every frame it cannot decode
    config = SoftPlcConfig(task=TaskConfig(cycle_ms=50), modbus=("127.0.0.1", 0), opcua=None)
    with serving(loop_thread, config) as plc:
        b = Bench(plc)
        yield b
        b.link.close()
    log.setLevel(level)


@contextlib.contextmanager
def connection(port: int) -> Iterator[socket.socket]:
    s = socket.create_connection(("127.0.0.1", port), timeout=ANSWER_S)
    s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    try:
        yield s
    finally:
        s.close()


def send_in_pieces(s: socket.socket, data: bytes, cuts: list[int]) -> None:
    """``data`` in separate sends, cut at ``cuts``, a moment apart (until the server closes:
    what it answered is checked by the caller)."""
    start = 0
    for cut in [*cuts, len(data)]:
        if cut > start:
            try:
                s.sendall(data[start:cut])
            except (BrokenPipeError, ConnectionResetError):
                return
            start = cut
            if cut < len(data):
                time.sleep(0.002)


def read_answers(s: socket.socket, n: int, limit: float = ANSWER_S) -> tuple[list[bytes], bool]:
    """Up to ``n`` whole answers, and whether the server closed the connection."""
    buf, answers = b"", []
    deadline = time.monotonic() + limit
    while len(answers) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            break
        s.settimeout(left)
        try:
            chunk = s.recv(65536)
        except TimeoutError:
            break
        except ConnectionResetError:
            return answers, True
        if not chunk:
            return answers, True
        buf += chunk
        while len(buf) >= 6 and len(buf) >= 6 + struct.unpack_from(">H", buf, 4)[0]:
            end = 6 + struct.unpack_from(">H", buf, 4)[0]
            answers.append(buf[:end])
            buf = buf[end:]
    return answers, False


def closed_soon(s: socket.socket) -> bool:
    """Whether the server closes the connection within the answer limit (reading nothing)."""
    answers, closed = read_answers(s, 1)
    return closed and not answers


PROBE = frame(0xBEEF, struct.pack(">BHH", 3, 0, 2))  # the first REAL input


def probe_answers(s: socket.socket) -> None:
    """The connection still serves, and nothing else was queued before the probe's answer."""
    s.sendall(PROBE)
    answers, closed = read_answers(s, 1)
    assert answers and not closed, "no answer to the probe read"
    check_answer(answers[0], PROBE, Read(0, 2))


# -- fuzzers ------------------------------------------------------------------------------


@pytest.mark.slow
@settings(FUZZ, max_examples=300)
@given(data=st.data())
def test_a_bad_frame_gets_its_exception_or_a_close(bench, data):
    """One frame, sent in pieces: the exact exception (or read) answer, or the connection
    closed for a header that is not Modbus; then the connection serves on."""
    before = bench.mark()
    if data.draw(st.booleans(), "unframeable header"):
        raw = data.draw(bad_header, "frame")
        with connection(bench.port) as s:
            send_in_pieces(s, raw, data.draw(cut_points(len(raw)), "cuts"))
            assert closed_soon(s), f"no close after {raw.hex()}"
    else:
        tid = data.draw(tids, "tid")
        unit, pdu = data.draw(requests, "request")
        raw = frame(tid, pdu, unit)
        expected = expect(unit, pdu)
        event(f"function {pdu[0]:#04x}: {expected}")
        with connection(bench.port) as s:
            send_in_pieces(s, raw, data.draw(cut_points(len(raw)), "cuts"))
            answers, closed = read_answers(s, 1)
            assert answers, f"no answer to {raw.hex()} (closed: {closed})"
            check_answer(answers[0], raw, expected)
            probe_answers(s)
    bench.check(before)


@settings(FUZZ, max_examples=80)
@given(
    batch=st.lists(st.tuples(tids, requests), min_size=2, max_size=24),
    tail=st.one_of(st.none(), bad_header),
    data=st.data(),
)
def test_pipelined_and_split_frames_are_answered_in_order(bench, batch, tail, data):
    """Many frames in one stream cut anywhere: one answer per frame, in order; a garbage
    header at the end closes the connection after the frames before it were answered."""
    before = bench.mark()
    frames = [frame(tid, pdu, unit) for tid, (unit, pdu) in batch]
    stream = b"".join(frames) + (tail or b"")
    with connection(bench.port) as s:
        send_in_pieces(s, stream, data.draw(cut_points(len(stream)), "cuts"))
        answers, closed = read_answers(s, len(frames))
        assert len(answers) == len(frames), f"{len(answers)} answers to {len(frames)} frames"
        for answer, raw, (_, (unit, pdu)) in zip(answers, frames, batch, strict=True):
            check_answer(answer, raw, expect(unit, pdu))
        if tail is None:
            assert not closed
            probe_answers(s)
        else:
            assert closed or closed_soon(s), "no close after the unframeable header"
    bench.check(before)


def split_frames(data: bytes) -> tuple[list[bytes], bool]:
    """An independent MBAP reading of ``data``: its whole frames, and whether the server
    must close (a header with protocol id not 0 or length outside 2..254)."""
    frames = []
    while len(data) >= 6:
        protocol, length = struct.unpack_from(">HH", data, 2)
        if protocol != 0 or not 2 <= length <= 254:
            return frames, True
        if len(data) < 6 + length:
            break
        frames.append(data[: 6 + length])
        data = data[6 + length :]
    return frames, False


@settings(FUZZ, max_examples=200)
@given(
    data=st.one_of(
        st.binary(min_size=1, max_size=600),
        st.lists(st.tuples(tids, random_pdu), min_size=1, max_size=8).map(
            lambda fs: b"".join(frame(t, p, u) for t, (u, p) in fs)
        ),
    ),
    more=st.data(),
)
def test_random_bytes_never_get_a_wrong_answer(bench, data, more):
    """Bytes anywhere: every whole frame in them gets the answer the oracle owes (writes
    that happen to be valid land, each once), nothing else; never a hang."""
    before = bench.mark()
    frames, must_close = split_frames(data)
    expected = [expect(f[6], f[7:]) for f in frames]
    writes = sum(isinstance(e, Written) for e in expected)
    with connection(bench.port) as s:
        send_in_pieces(s, data, more.draw(cut_points(len(data)), "cuts"))
        answers, closed = read_answers(s, len(frames))
        assert len(answers) == len(frames), f"{len(answers)} answers to {len(frames)} frames"
        for answer, raw, e in zip(answers, frames, expected, strict=True):
            check_answer(answer, raw, e)
        if must_close:
            assert closed or closed_soon(s)
    bench.check(before, writes=writes)


@settings(FUZZ, max_examples=12)
@given(request=good_read, data=st.data())
def test_a_stalled_half_frame_blocks_no_one(bench, request, data):
    """A client sends part of a frame and stalls: no answer while it stalls, the PLC and
    the other clients are served, and the frame is answered once it is complete."""
    unit, pdu = request
    raw = frame(0x0101, pdu, unit)
    cut = data.draw(st.integers(1, len(raw) - 1), "cut")
    before = bench.mark()
    with connection(bench.port) as s:
        s.sendall(raw[:cut])
        answers, closed = read_answers(s, 1, limit=0.1)
        assert not answers and not closed
        bench.check(before)
        s.sendall(raw[cut:])
        answers, closed = read_answers(s, 1)
        assert answers, "no answer once the frame was complete"
        check_answer(answers[0], raw, expect(unit, pdu))


# -- many connections, and clients that do not read ---------------------------------------


def server_side(server: ModbusServer, client: socket.socket):
    """The server's connection object for a client socket (matched by port)."""
    port = client.getsockname()[1]
    for c in server.connections:
        peer = c.transport.get_extra_info("peername") if c.transport else None
        if peer and peer[1] == port:
            return c
    return None


def flood(s: socket.socket, request: bytes, seconds: float) -> tuple[int, bool]:
    """Send ``request`` over and over, never reading, until the socket stays full for
    0.3 s or ``seconds`` pass: the bytes the kernel took, and whether it filled up."""
    s.setblocking(False)
    batch = request * 64
    sent, full_since = 0, None
    end = time.monotonic() + seconds
    try:
        while time.monotonic() < end:
            try:
                sent += s.send(batch)
                full_since = None
            except BlockingIOError:
                full_since = full_since or time.monotonic()
                if time.monotonic() - full_since > 0.3:
                    return sent, True
                time.sleep(0.01)
        return sent, False
    finally:
        s.setblocking(True)


def non_reader(port: int) -> socket.socket:
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # before connect: a small window
    s.connect(("127.0.0.1", port))
    s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return s


BIG_READ = frame(7, struct.pack(">BHH", 3, 200, 83))  # 83 output registers: 175-byte answers


def test_fifty_abusive_connections_are_bounded(bench):
    """Fifty at once: silent ones, half headers, and pipelining clients that never read.
    The server holds at most its limit, closes the idlest, keeps each connection's buffers
    bounded, and the PLC and the well-behaved client carry on."""
    server = bench.server
    before = bench.mark()
    held: list[socket.socket] = []
    floods: list[socket.socket] = []
    try:
        for k in range(50):
            if k % 3 == 2:
                s = non_reader(bench.port)
                floods.append(s)
            else:
                s = socket.create_connection(("127.0.0.1", bench.port), timeout=ANSWER_S)
                if k % 3 == 1:
                    s.sendall(BIG_READ[: 1 + k % 5])  # part of a header, then silence
            held.append(s)
        deadline = time.monotonic() + ANSWER_S
        while (
            len(server.connections) > server.max_connections
            or server_side(server, held[-1]) is None
        ):
            assert time.monotonic() < deadline, len(server.connections)
            time.sleep(0.01)
        held[0].settimeout(ANSWER_S)
        assert held[0].recv(10) == b""  # the oldest were closed to make room
        floods = [s for s in floods if server_side(server, s) is not None]
        assert floods, "no non-reading client kept its connection"
        for s in floods:
            c = server_side(server, s)
            # small kernel buffers on the server's side: its own buffering shows at once
            c.transport.get_extra_info("socket").setsockopt(
                socket.SOL_SOCKET, socket.SO_SNDBUF, 4096
            )
            _, full = flood(s, BIG_READ, 5.0)
            assert full, "the server kept reading a client that does not read"
        for s in floods:
            c = server_side(server, s)
            if c is not None:
                assert c.transport.get_write_buffer_size() <= WRITE_BUFFER_BYTES + 260
                assert len(c._inbox) <= INBOX_BYTES + 256 * 1024
        bench.well_behaved()  # during the abuse
        assert len(server.connections) <= server.max_connections
    finally:
        for s in held:
            s.close()
    bench.check(before, writes=1)  # the good client's, during the abuse


# -- regressions: one per bug the fuzzers found -------------------------------------------


def test_pipelined_requests_each_get_their_answer(bench):
    """pymodbus 3.16 answered the first frame of a read and dropped the rest."""
    a, b = frame(1, struct.pack(">BHH", 3, 0, 2)), frame(2, struct.pack(">BHH", 3, 48, 2))
    bad = frame(3, b"\x55\x00")
    with connection(bench.port) as s:
        s.sendall(a + bad + b)
        answers, closed = read_answers(s, 3)
    assert len(answers) == 3 and not closed
    check_answer(answers[0], a, Read(0, 2))
    check_answer(answers[1], bad, Refused(0x55, ILLEGAL_FUNCTION))
    check_answer(answers[2], b, Read(48, 2))


@pytest.mark.parametrize(
    "head",
    [frame(1, b"\x03\x00\x00\x00\x01", protocol=1), frame(1, b"", length=0),
     frame(1, b"", length=1), frame(1, b"\x03", length=255)],
    ids=["protocol-1", "length-0", "length-1", "length-255"],
)  # fmt: skip
def test_unframeable_header_closes_the_connection(bench, head):
    """It wedged the connection: the next requests were never answered, nothing closed."""
    with connection(bench.port) as s:
        s.sendall(head)
        time.sleep(0.02)
        s.sendall(PROBE)
        assert closed_soon(s)
    assert bench.server.dropped >= 1


@pytest.mark.parametrize(
    "pdu",
    [b"\x07", b"\x08\x00\x00\x12\x34", b"\x08\x00\x04\x00\x00", b"\x0b", b"\x0c", b"\x11",
     b"\x14\x07\x06\x00\x01\x00\x00\x00\x01", b"\x15\x09\x06\x00\x01\x00\x00\x00\x01\x12\x34",
     b"\x18\x00\x00", b"\x2b\x0e\x01\x00", b"\x83\x01"],
    ids=["exception-status", "diag-echo", "diag-listen-only", "event-counter", "event-log",
         "server-id", "read-file", "write-file", "fifo", "device-id", "exception-as-request"],
)  # fmt: skip
def test_functions_pymodbus_would_answer_are_illegal(bench, pdu):
    """pymodbus answered these with made-up data (and "wrote" file records), for any unit;
    0x83 as a request got SERVER DEVICE FAILURE and a logged traceback."""
    for unit, code in [(UNIT, ILLEGAL_FUNCTION), (7, GATEWAY_PATH)]:
        raw = frame(9, pdu, unit)
        with connection(bench.port) as s:
            s.sendall(raw)
            answers, _ = read_answers(s, 1)
        assert answers
        check_answer(answers[0], raw, Refused(pdu[0], code))


def test_read_write_with_a_refused_read_writes_nothing(bench):
    """Function 23 wrote its registers, then answered ILLEGAL DATA ADDRESS for the read."""
    before = bench.mark()
    raw = frame(5, struct.pack(">BHHHHBH", 23, 5000, 1, 65, 1, 2, 1))  # writes iModeCmd = 1
    with connection(bench.port) as s:
        s.sendall(raw)
        answers, _ = read_answers(s, 1)
    check_answer(answers[0], raw, Refused(23, ILLEGAL_ADDRESS))
    assert bench.inputs()["GVL_IO.iModeCmd"] == 0.0
    bench.check(before)


@pytest.mark.parametrize("count", [0, 126, 0xFFFF])
def test_read_quantity_out_of_range_is_illegal_data_value(bench, count):
    """It answered ILLEGAL FUNCTION, which says function 3 is not supported at all."""
    raw = frame(6, struct.pack(">BHH", 3, 0, count))
    with connection(bench.port) as s:
        s.sendall(raw)
        answers, _ = read_answers(s, 1)
    check_answer(answers[0], raw, Refused(3, ILLEGAL_VALUE))


def test_a_client_that_does_not_read_cannot_grow_server_memory(bench):
    """Answers to a client that pipelines reads and never reads them queued without bound
    (4 MB after 10 s of one client); now reading from it pauses."""
    s = non_reader(bench.port)
    try:
        s.sendall(PROBE)
        deadline = time.monotonic() + ANSWER_S
        while (c := server_side(bench.server, s)) is None:
            assert time.monotonic() < deadline
            time.sleep(0.01)
        c.transport.get_extra_info("socket").setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4096)
        pushed, full = flood(s, BIG_READ, 5.0)
        assert full, f"the server kept reading a client that does not read ({pushed} bytes)"
        assert c.transport.get_write_buffer_size() <= WRITE_BUFFER_BYTES + 260
        assert len(c._inbox) <= INBOX_BYTES + 256 * 1024
        assert not c._reading
        bench.well_behaved()
    finally:
        s.close()


def test_connections_beyond_the_limit_close_the_idlest(loop_thread):
    """No limit at all before; now the connection idle the longest makes room."""
    image = IoImage(TAGS)
    server = ModbusServer(image, "127.0.0.1", 0, max_connections=3)
    loop_thread.run(server.start())
    try:
        idle = [socket.create_connection(("127.0.0.1", server.port)) for _ in range(2)]
        with connection(server.port) as busy:
            busy.sendall(PROBE)
            assert read_answers(busy, 1)[0]
            newest = socket.create_connection(("127.0.0.1", server.port))
            idle[0].settimeout(ANSWER_S)
            assert idle[0].recv(1) == b""  # the idlest made room
            busy.sendall(PROBE)
            assert read_answers(busy, 1)[0]  # the busy one kept its connection
            newest.close()
        for s in idle:
            s.close()
        assert server.dropped == 1
    finally:
        loop_thread.run(server.stop())


def test_a_closed_connection_that_never_reads_is_let_go(loop_thread):
    """A connection closed while its client reads nothing would wait forever to hand over
    its answers, holding the socket and its buffer; now it is cut after a grace period."""
    server = ModbusServer(IoImage(TAGS), "127.0.0.1", 0, max_connections=1)
    loop_thread.run(server.start())
    try:
        s = non_reader(server.port)
        s.sendall(PROBE)
        deadline = time.monotonic() + ANSWER_S
        while (c := server_side(server, s)) is None:
            assert time.monotonic() < deadline
            time.sleep(0.01)
        server_sock = c.transport.get_extra_info("socket")
        server_sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4096)
        assert flood(s, BIG_READ, 5.0)[1]
        with connection(server.port):  # the one connection allowed: s is closed
            deadline = time.monotonic() + modbus_server.CLOSE_GRACE_S + ANSWER_S
            while server_sock.fileno() != -1:
                assert time.monotonic() < deadline, "the closed connection still holds its socket"
                time.sleep(0.05)
        s.close()
    finally:
        loop_thread.run(server.stop())


def still_open(s: socket.socket) -> bool:
    """Whether the server still holds ``s``'s connection (no EOF or reset waiting)."""
    s.setblocking(False)
    try:
        return s.recv(1, socket.MSG_PEEK) != b""
    except BlockingIOError:
        return True
    except OSError:
        return False
    finally:
        s.setblocking(True)


def test_a_burst_of_connections_leaves_no_more_than_the_limit_open(loop_thread):
    """200 connections opened at once left 161 open against a limit of 16: the limit held
    only for connections made one after another."""
    server = ModbusServer(IoImage(TAGS), "127.0.0.1", 0)
    loop_thread.run(server.start())
    burst = []
    try:
        for _ in range(200):
            s = socket.socket()
            s.setblocking(False)
            with contextlib.suppress(BlockingIOError):
                s.connect(("127.0.0.1", server.port))
            burst.append(s)
        deadline = time.monotonic() + ANSWER_S
        while sum(map(still_open, burst)) > server.max_connections:
            assert time.monotonic() < deadline, f"{sum(map(still_open, burst))} open"
            time.sleep(0.05)
        time.sleep(0.2)  # settled
        assert sum(map(still_open, burst)) <= server.max_connections
        assert len(server.connections) <= server.max_connections
        assert server.dropped >= 200 - server.max_connections
    finally:
        for s in burst:
            s.close()
        loop_thread.run(server.stop())


class FailingImage(IoImage):
    """An image whose reads fail, as a bug inside the server would make them."""

    def read(self, names):
        raise RuntimeError("the image is broken")


def test_a_failure_inside_the_server_is_answered_counted_and_logged_once(loop_thread, caplog):
    """pymodbus 3.16.3 made every request fail inside the server: the client timed out, the
    failure went to an unawaited task's "exception was never retrieved", and nothing else
    showed it. Now the request gets SERVER DEVICE FAILURE, its connection closes, the
    failure is counted with its cause and logged once, and writes still land."""
    image = FailingImage(TAGS)
    server = ModbusServer(image, "127.0.0.1", 0)
    loop_thread.run(server.start())
    caplog.set_level(logging.WARNING)
    try:
        for tid in (1, 2):
            raw = frame(tid, struct.pack(">BHH", 3, 0, 2))
            with connection(server.port) as s:
                s.sendall(raw)
                answers, closed = read_answers(s, 1)
                assert answers, "no answer to a request that failed inside the server"
                assert answers[0][7:] == bytes((0x83, 0x04))
                assert struct.unpack_from(">H", answers[0])[0] == tid
                assert closed or closed_soon(s)
        assert server.failures == 2
        assert server.last_failure == "RuntimeError: the image is broken"
        warnings = [r for r in caplog.records if "failed inside the server" in r.getMessage()]
        assert len(warnings) == 1 and "RuntimeError: the image is broken" in warnings[0].message
        assert not [r for r in caplog.records if "never retrieved" in r.getMessage()]
        word = struct.pack(">H", 3)
        raw = frame(3, struct.pack(">BHHB", 16, 48, 1, 2) + word)  # iPosRef1Quality := 3
        with connection(server.port) as s:
            s.sendall(raw)
            answers, _ = read_answers(s, 1)
        check_answer(answers[0], raw, Written(16))
        assert image.take_inputs()[-1][1] == {"GVL_IO.iPosRef1Quality": 3.0}
    finally:
        loop_thread.run(server.stop())
