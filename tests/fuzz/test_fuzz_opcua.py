"""Bounded fuzzers of the soft-PLC's OPC UA server, through real sockets on 127.0.0.1.

The PLC under test is the real one: a :class:`~plc.softplc.process.SoftPlc` running the
DP_MAIN program of ``plc/st`` on the tags of ``plc/tags.yaml``, its task thread scanning
every 10 ms and its asyncio loop (a thread of this process) serving OPC UA (security
None, anonymous) on a free loopback port. A well-behaved client (the bench's
:class:`OpcUaLink`) writes a fixed set of input values (:data:`SENTINEL`) at the start;
the abuse comes from a plain asyncua client in a loop of its own.

Hypothesis builds: node ids that do not exist (strings, numbers, GUIDs and byte strings in
any namespace, near misses of the tag file's ids); attribute ids that are invalid or not
a variable's; every input written with every other variant type (Double for a REAL,
Int32 beyond an INT, String, Boolean to an integer, Null...) and with arrays and matrices
of its own type, several items to a request, some of them good; writes to every output
and to the runtime's SYS status tags; raw bytes to the port. Each is refused with the
status code the spec gives (BadNodeIdUnknown, BadAttributeIdInvalid, BadTypeMismatch;
for writes asyncua checks the access level first, so unknown nodes and outputs get
BadUserAccessDenied). Oversized requests (10^5 to 10^6 element arrays, strings of 10^6
and 10^7 characters) are refused with BadTypeMismatch under the server's 4 MiB message
limit, and with BadRequestTooLarge and a closed connection above it.

After every example: no refused item reached the image (its write calls are counted, and
its inputs still hold the sentinel), the address space shows the image's inputs, the PLC
keeps scanning (its scan count advances), and the well-behaved client still writes the
inputs and reads fresh outputs.

Reproducible and bounded: ``derandomize=True`` and ``database=None`` (every run draws the
same examples and nothing is stored), a fixed ``max_examples`` per test; the file runs in
about 20 s on two cores, and every wait has a time limit, so a hang fails. The plain
tests at the end pin each bug the fuzzers found.
"""

from __future__ import annotations

import contextlib
import logging
import math
import socket
import struct
import time
from collections.abc import Iterator
from datetime import UTC, datetime

import pytest
from asyncua import Client, ua
from hypothesis import given, settings
from hypothesis import strategies as st
from loopthread import LoopThread

from dpkit.ua_codec import VARIANT_TYPES, node_id
from hil_bench.links.opcua import OpcUaLink
from hil_bench.local_plc import free_port
from plc.softplc.opcua_server import CHUNK_BYTES, MAX_MESSAGE_BYTES
from plc.softplc.process import SoftPlc, SoftPlcConfig
from plc.softplc.task import TaskConfig

from .served import FUZZ, INPUTS, OUTPUTS, SENTINEL, TAGS, Checks, serving

pytestmark = [pytest.mark.network]

ANSWER_S = 5.0
"""Longest wait for an answer: beyond it the server hangs."""
S = ua.StatusCodes
REFUSED_WRITE = {S.BadNodeIdUnknown, S.BadUserAccessDenied}
"""A write to a node that does not exist: asyncua checks access first, then existence."""
REFUSED_BROWSE = {S.BadNodeIdUnknown, S.BadNodeIdInvalid}
"""A browse of a node that does not exist: asyncua says BadNodeIdInvalid."""

NODE = {t.tag: node_id(t) for t in TAGS}
TAG_IDS = frozenset(t.opcua for t in TAGS)


SCRATCH = "GVL_IO.rWindSpeed"
"""The input that good items of a mixed request write."""


# -- values of every variant type ---------------------------------------------------------

BEYOND_INT = [40000, -40000, 2**31 - 1]
"""Int32 values beyond an INT's range."""
words = st.integers(0, 65535)
VALUES: dict[ua.VariantType, st.SearchStrategy] = {
    ua.VariantType.Boolean: st.booleans(),
    ua.VariantType.SByte: st.integers(-128, 127),
    ua.VariantType.Byte: st.integers(0, 255),
    ua.VariantType.Int16: st.integers(-(2**15), 2**15 - 1),
    ua.VariantType.UInt16: st.integers(0, 2**16 - 1),
    ua.VariantType.Int32: st.one_of(st.integers(-(2**31), 2**31 - 1), st.sampled_from(BEYOND_INT)),
    ua.VariantType.UInt32: st.integers(0, 2**32 - 1),
    ua.VariantType.Int64: st.integers(-(2**63), 2**63 - 1),
    ua.VariantType.UInt64: st.integers(0, 2**64 - 1),
    ua.VariantType.Float: st.floats(width=32),
    ua.VariantType.Double: st.floats(),
    ua.VariantType.String: st.text(max_size=200),
    ua.VariantType.DateTime: st.datetimes(
        min_value=datetime(1601, 1, 2), max_value=datetime(9999, 1, 1), timezones=st.just(UTC)
    ),
    ua.VariantType.Guid: st.uuids(),
    ua.VariantType.ByteString: st.binary(max_size=200),
    ua.VariantType.XmlElement: st.builds(ua.XmlElement, st.text(max_size=50)),
    ua.VariantType.NodeId: st.builds(ua.NodeId, st.integers(0, 2**32 - 1), words),
    # asyncua encodes a QualifiedName's namespace as a signed 16-bit number: a client
    # cannot send one above 32767
    ua.VariantType.QualifiedName: st.builds(
        ua.QualifiedName, st.text(max_size=20), st.integers(0, 2**15 - 1)
    ),
    ua.VariantType.LocalizedText: st.builds(ua.LocalizedText, st.text(max_size=20)),
    ua.VariantType.StatusCode: st.builds(ua.StatusCode, st.sampled_from([0, S.BadInternalError])),
}  # fmt: skip
"""A value of each variant type a client can send."""


def own_value(tag: str) -> st.SearchStrategy:
    """Values of the tag's own variant type that fit it."""
    t = {x.tag: x for x in TAGS}[tag]
    return {
        "BOOL": st.booleans(),
        "INT": st.integers(-(2**15), 2**15 - 1),
        "UDINT": st.integers(0, 2**32 - 1),
        "REAL": st.floats(width=32, allow_nan=False),
    }[t.iec_type]


@st.composite
def wrong_item(draw, tags=INPUTS) -> tuple[str, ua.Variant]:
    """A tag and a value it must refuse with BadTypeMismatch: another variant type, Null,
    or an array or matrix of its own type."""
    t = draw(st.sampled_from(tags))
    own = VARIANT_TYPES[t.iec_type]
    kind = draw(st.sampled_from(["type", "null", "array", "matrix"]))
    if kind == "type":
        vt = draw(st.sampled_from([v for v in VALUES if v != own]))
        return t.tag, ua.Variant(draw(VALUES[vt]), vt)
    if kind == "null":
        return t.tag, ua.Variant(None, ua.VariantType.Null)
    if kind == "array":
        values = draw(st.lists(own_value(t.tag), max_size=40))
        return t.tag, ua.Variant(values, own, is_array=True)
    rows, cols = draw(st.integers(1, 4)), draw(st.integers(1, 4))
    flat = draw(st.lists(own_value(t.tag), min_size=rows * cols, max_size=rows * cols))
    matrix = [flat[r * cols : (r + 1) * cols] for r in range(rows)]
    return t.tag, ua.Variant(matrix, own, Dimensions=[rows, cols])


def _near_misses(text: str) -> list[str]:
    return [text.upper(), text.lower(), text + " ", text[:-1], text + "x", text.replace(".", "_")]


MISSES = sorted({m for t in TAGS for m in _near_misses(t.opcua.split(";s=", 1)[1])} - TAG_IDS)
node_ids = st.one_of(
    st.builds(ua.NodeId, st.text(max_size=60), st.integers(0, 65535)),
    st.builds(ua.NodeId, st.sampled_from(MISSES), st.sampled_from([0, 1, 2, 3, 4, 5, 255])),
    st.builds(lambda s: ua.NodeId(s, 4), st.sampled_from(sorted(TAG_IDS))),  # ns=4;s=... as text
    st.builds(ua.NodeId, st.integers(0, 2**32 - 1), st.integers(1, 65535)),
    st.builds(ua.NodeId, st.integers(10**6, 2**32 - 1), st.just(0)),
    st.builds(ua.NodeId, st.uuids(), st.integers(0, 65535)),
    st.builds(ua.NodeId, st.binary(min_size=1, max_size=40), st.integers(0, 65535)),
)  # fmt: skip
"""Node ids; those the server has are filtered out in the test (it knows its nodes)."""
NOT_A_VARIABLES = [0, 8, 9, 10, 11, 12, 21, 22, 23]
"""Attribute ids no Variable has: 0 (invalid) and the other node classes' attributes."""
attribute_ids = st.one_of(st.sampled_from(NOT_A_VARIABLES), st.integers(28, 2**32 - 1))


# -- the PLC under test and its clients ---------------------------------------------------


def carried(tag: str, value: float) -> object:
    """The value as the tag's variant carries it."""
    iec = {t.tag: t.iec_type for t in TAGS}[tag]
    if iec == "REAL":
        return struct.unpack("<f", struct.pack("<f", value))[0]
    return bool(value) if iec == "BOOL" else int(value)


class Bench(Checks):
    """The running PLC, its OPC UA server, the well-behaved and the raw client, the checks."""

    def __init__(self, plc: SoftPlc, url: str) -> None:
        self.server = plc.servers[0]
        self.aspace = self.server._server.iserver.aspace
        self.url = url
        self.client_loop = LoopThread()
        self.client: Client | None = None
        super().__init__(plc, OpcUaLink(TAGS, url, timeout_s=2.0, backoff_s=(0.05, 0.2)))

    def url_host_port(self) -> tuple[str, int]:
        return "127.0.0.1", self.server.port

    # the raw client

    def raw(self, coro_fn, timeout: float = ANSWER_S * 4):
        """``coro_fn(client)`` on the raw client, connected again if it was dropped."""

        async def go():
            if self.client is None:
                client = Client(self.url, timeout=ANSWER_S)
                await client.connect()
                self.client = client
            return await coro_fn(self.client)

        return self.client_loop.run(go(), timeout)

    def drop_raw(self) -> None:
        client, self.client = self.client, None
        if client is not None:
            with contextlib.suppress(Exception):
                self.client_loop.run(client.disconnect(), ANSWER_S)

    def write(self, items: list[tuple[ua.NodeId, ua.Variant]], attribute=ua.AttributeIds.Value):
        """One Write request of these items: their status codes."""
        params = ua.WriteParameters()
        params.NodesToWrite = [
            ua.WriteValue(NodeId=nid, AttributeId=attribute, Value=ua.DataValue(v))
            for nid, v in items
        ]

        async def go(client):
            return await client.uaclient.write(params)

        return self.raw(go)

    def read(self, items: list[tuple[ua.NodeId, int]]) -> list[ua.DataValue]:
        params = ua.ReadParameters()
        params.NodesToRead = [ua.ReadValueId(NodeId=nid, AttributeId=a) for nid, a in items]

        async def go(client):
            return await client.uaclient.read(params)

        return self.raw(go)

    # the checks

    def check(self, before: tuple[int, int], writes: int = 0, inputs: dict | None = None):
        """After an example: ``writes`` image writes, the inputs as expected and shown so in
        the address space, the PLC scanning, the good client served correctly."""
        assert self.writes - before[0] == writes, "a refused item reached the image"
        expected = {**SENTINEL, **(inputs or {})}
        assert self.inputs() == expected, "a refused item changed an input"
        shown = self.read([(NODE[n], ua.AttributeIds.Value) for n in expected])
        for (name, value), dv in zip(expected.items(), shown, strict=True):
            assert dv.StatusCode.is_good() and dv.Value.Value == carried(name, value), (name, dv)
        self.scanning_since(before, ANSWER_S)


@pytest.fixture(scope="module")
def bench(loop_thread, tmp_path_factory) -> Iterator[Bench]:
    log = logging.getLogger("asyncua")
    level = log.level
    log.setLevel(logging.ERROR)  # a warning for each refused write
    url = f"opc.tcp://127.0.0.1:{free_port()}/dp"
    config = SoftPlcConfig(
        task=TaskConfig(cycle_ms=50), modbus=None, opcua=url,
        opcua_options={"security": ["None"], "pki_dir": tmp_path_factory.mktemp("pki")},
    )  # fmt: skip
    with serving(loop_thread, config) as plc:
        b = Bench(plc, url)
        yield b
        b.link.close()
        b.drop_raw()
        b.client_loop.close()
    log.setLevel(level)


# -- fuzzers ------------------------------------------------------------------------------


@pytest.mark.slow
@settings(FUZZ, max_examples=60)
@given(nids=st.lists(node_ids, min_size=1, max_size=8), attrs=st.data())
def test_unknown_node_ids_are_refused(bench, nids, attrs):
    """Read, write and browse of nodes that do not exist: BadNodeIdUnknown (asyncua
    answers writes BadUserAccessDenied, its access check comes first, and browses
    BadNodeIdInvalid); the image untouched."""
    nids = [n for n in nids if n not in bench.aspace]
    if not nids:
        return
    before = bench.mark()
    attr = attrs.draw(st.sampled_from([13, 1, 4, 14]), "attribute")
    for dv in bench.read([(n, attr) for n in nids]):
        assert dv.StatusCode.value == S.BadNodeIdUnknown, dv
    value = ua.Variant(1.0, ua.VariantType.Float)
    for status in bench.write([(n, value) for n in nids]):
        assert status.value in REFUSED_WRITE, status

    async def browse(client):
        params = ua.BrowseParameters()
        params.NodesToBrowse = [ua.BrowseDescription(NodeId=n) for n in nids]
        return await client.uaclient.browse(params)

    for result in bench.raw(browse):
        assert result.StatusCode.value in REFUSED_BROWSE, result
    bench.check(before)


@settings(FUZZ, max_examples=40)
@given(
    tags=st.lists(st.sampled_from(TAGS), min_size=1, max_size=6),
    attrs=st.lists(attribute_ids, min_size=6, max_size=6),
)
def test_attributes_a_variable_has_not_are_refused(bench, tags, attrs):
    """Reads of invalid attribute ids, or of another node class's, on the tags' variables:
    BadAttributeIdInvalid. Writes of any attribute but Value: BadUserAccessDenied."""
    before = bench.mark()
    items = [(NODE[t.tag], a) for t, a in zip(tags, attrs, strict=False)]
    for dv in bench.read(items):
        assert dv.StatusCode.value == S.BadAttributeIdInvalid, dv
    for attr in (ua.AttributeIds.DisplayName, ua.AttributeIds.AccessLevel, attrs[0]):
        statuses = bench.write(
            [(NODE[t.tag], ua.Variant(ua.LocalizedText("x"))) for t in tags], attribute=attr
        )
        assert all(s.value == S.BadUserAccessDenied for s in statuses), statuses
    assert bench.read([(NODE[tags[0].tag], ua.AttributeIds.AccessLevel)])[0].StatusCode.is_good()
    bench.check(before)


@settings(FUZZ, max_examples=150)
@given(
    bad=st.lists(wrong_item(), min_size=1, max_size=6),
    good=st.lists(own_value(SCRATCH), max_size=1),
    at=st.integers(0, 6),
)
def test_inputs_of_the_wrong_type_or_shape_are_refused(bench, bad, good, at):
    """Every other variant type, Null, arrays and matrices, to every input: BadTypeMismatch
    for each such item; a good item in the same request lands, alone, in the image."""
    before = bench.mark()
    items = [(NODE[name], v) for name, v in bad]
    if good:
        items.insert(
            min(at, len(items)), (NODE[SCRATCH], ua.Variant(good[0], ua.VariantType.Float))
        )
    statuses = bench.write(items)
    for (nid, v), status in zip(items, statuses, strict=True):
        if (
            good
            and nid == NODE[SCRATCH]
            and v.VariantType == ua.VariantType.Float
            and not v.is_array
        ):
            assert status.is_good(), status
        else:
            assert status.value == S.BadTypeMismatch, (v, status)
    if good:
        bench.check(before, writes=1, inputs={SCRATCH: good[0]})
    else:
        bench.check(before)


IMPROBABLE = {"REAL": -98765.5, "INT": -31111, "UDINT": 3999999999}
"""Values the PLC never publishes, for writes to outputs."""


@st.composite
def output_item(draw) -> tuple:
    t = draw(st.sampled_from(OUTPUTS))
    value = draw(st.booleans()) if t.iec_type == "BOOL" else IMPROBABLE[t.iec_type]
    return t, value


@settings(FUZZ, max_examples=40)
@given(items=st.lists(output_item(), min_size=1, max_size=8))
def test_outputs_and_status_tags_are_not_writable(bench, items):
    """Every output, the SYS status tags among them, with a value of its own type:
    BadUserAccessDenied, and the address space never shows the value written."""
    before = bench.mark()
    statuses = bench.write(
        [(NODE[t.tag], ua.Variant(v, VARIANT_TYPES[t.iec_type])) for t, v in items]
    )
    assert all(s.value == S.BadUserAccessDenied for s in statuses), statuses
    shown = bench.read([(NODE[t.tag], ua.AttributeIds.Value) for t, _ in items])
    for (t, v), dv in zip(items, shown, strict=True):
        assert dv.StatusCode.is_good()
        if t.iec_type != "BOOL":
            assert dv.Value.Value != carried(t.tag, v), t.tag
    bench.check(before)


MESSAGE_TYPES = [b"HELF", b"MSGF", b"OPNF", b"CLOF", b"ACKF", b"ERRF", b"MSGC", b"XYZF"]


@settings(FUZZ, max_examples=40)
@given(
    data=st.one_of(
        st.binary(min_size=1, max_size=300),
        st.builds(
            lambda kind, size, body: kind + struct.pack("<I", size) + body,
            st.sampled_from(MESSAGE_TYPES),
            st.one_of(st.integers(0, 64), st.integers(0, 2**32 - 1)),
            st.binary(max_size=120),
        ),
    ),
)  # fmt: skip
def test_bytes_that_are_not_opc_ua_stop_nothing(bench, data):
    """Random bytes and bogus message headers on a fresh connection: the server closes it,
    answers an Error message, or waits for more; it never stops, and serves the others."""
    before = bench.mark()
    with socket.create_connection(bench.url_host_port(), timeout=ANSWER_S) as s:
        s.sendall(data)
        s.settimeout(0.1)
        with contextlib.suppress(TimeoutError, ConnectionResetError):
            answer = s.recv(4096)
            assert answer == b"" or answer[:3] in (b"ERR", b"ACK"), answer
    bench.check(before)


# -- oversized requests -------------------------------------------------------------------


@pytest.mark.parametrize(
    "value",
    [
        ua.Variant([1.5] * 10**5, ua.VariantType.Float),
        ua.Variant([1.5] * 10**5, ua.VariantType.Double),
        ua.Variant([1.5] * 10**5, ua.VariantType.Float, Dimensions=[1000, 100]),
        ua.Variant("9" * 10**6, ua.VariantType.String),
        ua.Variant(b"\0" * 2 * 10**6, ua.VariantType.ByteString),
    ],
    ids=["float-1e5", "double-1e5", "matrix-1e5", "string-1e6", "bytes-2e6"],
)
def test_big_values_under_the_message_limit_are_type_mismatches(bench, value):
    before = bench.mark()
    (status,) = bench.write([(NODE["GVL_IO.rSpNorth"], value)])
    assert status.value == S.BadTypeMismatch, status
    bench.check(before)


@pytest.mark.parametrize(
    "value",
    [
        ua.Variant([1.5] * 10**6, ua.VariantType.Double),
        ua.Variant("9" * 10**7, ua.VariantType.String),
    ],
    ids=["double-1e6", "string-1e7"],
)
def test_messages_over_the_limit_close_the_connection(bench, value):
    """8 and 10 MB in one Write: the server answers BadRequestTooLarge (an Error message)
    at the first chunk past the limit and closes the connection; nothing is written, and a
    new connection is served.

    The client is still sending the rest of its message when the server closes, so the
    server's kernel answers that unread data with a reset, which may reach the client
    before it has read the Error message (TCP drops what was not yet read): the client
    then sees the connection closed instead. Either way it is refused; what must hold is
    that nothing was written and the server serves on."""
    before = bench.mark()
    with pytest.raises((ua.UaStatusCodeError, ConnectionError)) as err:
        bench.write([(NODE["GVL_IO.rSpNorth"], value)])
    if isinstance(err.value, ua.UaStatusCodeError):
        assert err.value.code == S.BadRequestTooLarge
    bench.drop_raw()
    bench.check(before)


def test_many_items_in_one_request_are_each_refused(bench):
    """5000 items to nodes that do not exist, in one Read and one Write request."""
    before = bench.mark()
    nids = [ua.NodeId(f"|var|nothing.{k}", 4) for k in range(5000)]
    assert all(
        dv.StatusCode.value == S.BadNodeIdUnknown for dv in bench.read([(n, 13) for n in nids])
    )
    statuses = bench.write([(n, ua.Variant(1.0, ua.VariantType.Float)) for n in nids])
    assert len(statuses) == 5000 and all(s.value in REFUSED_WRITE for s in statuses)
    bench.check(before)


# -- regressions: one per bug the fuzzers found -------------------------------------------


def test_an_array_for_a_scalar_is_a_type_mismatch_and_spoils_no_other_item(bench):
    """asyncua took [1.0, 2.0] into a REAL's node; the PostWrite hook then failed on it, the
    whole request answered BadInternalError, and the good item of the same request stayed
    in the address space while the image never got it."""
    before = bench.mark()
    statuses = bench.write(
        [
            (NODE[SCRATCH], ua.Variant(7.5, ua.VariantType.Float)),
            (NODE["GVL_IO.rSpNorth"], ua.Variant([1.0, 2.0], ua.VariantType.Float)),
            (NODE["GVL_IO.iModeCmd"], ua.Variant([], ua.VariantType.Int16)),
            (NODE["GVL_IO.xWindValid"], ua.Variant(None, ua.VariantType.Boolean, is_array=True)),
        ]
    )
    assert [s.name for s in statuses] == [
        "Good",
        "BadTypeMismatch",
        "BadTypeMismatch",
        "BadTypeMismatch",
    ]
    bench.check(before, writes=1, inputs={SCRATCH: 7.5})


def test_the_message_limit_is_set_and_negotiated(bench):
    """asyncua's default let one request be 100 MB (decoded into Python objects)."""
    limits = bench.server._server.limits
    assert limits.max_message_size == MAX_MESSAGE_BYTES == 4 * 2**20
    assert limits.max_chunk_count == math.ceil(MAX_MESSAGE_BYTES / CHUNK_BYTES)

    async def negotiated(client):
        return client.uaclient.protocol._connection._limits.max_message_size

    assert bench.raw(negotiated) == MAX_MESSAGE_BYTES


@pytest.mark.xfail(
    strict=True,
    reason="asyncua 2.1 buffers a chunk of any announced size before it checks the chunk "
    "limit (OPCUAProtocol.data_received); not fixable from the soft-PLC's side",
)
def test_a_chunk_bigger_than_the_limit_is_not_buffered(bench):
    """A header announcing a 4 GB chunk, then 8 MB of it: the server should close the
    connection once the header says more than a chunk may carry."""
    with socket.create_connection(bench.url_host_port(), timeout=ANSWER_S) as s:
        s.sendall(b"HELF" + struct.pack("<I", 0xFFFFFFF0))
        junk = bytes(65536)
        with contextlib.suppress(OSError):
            for _ in range(128):
                s.sendall(junk)
        time.sleep(0.2)
        buffered = max((len(p._buffer) for p in bench.server._server.bserver.clients), default=0)
    assert buffered <= CHUNK_BYTES
