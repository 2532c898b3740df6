"""Modbus TCP server of the soft-PLC: the IoImage as an AC500 shows its %MW area.

Holding register ``n`` is ``%MW0.n``; each tag sits at its ``modbus`` register
(:mod:`plc.modbus_codec`). The server is written on asyncio's transports and
protocols, not on pymodbus: Modbus TCP framing is small and fully specified
(the MBAP header and five function codes here), and a server that subclassed
pymodbus' request handler died with a patch release (3.16.3 changed a private
method's signature). asyncio's protocol layer, unlike its streams, gives the
flow control a PLC needs against a client that does not read (pause and resume
of reading and writing). pymodbus stays the bench's client (:mod:`hil_bench.links.modbus`),
through its public API.

What it answers (the Modbus Application Protocol Specification V1.1b3):

* reads (function 3) encode the current values of the tags the range touches
  (one :meth:`IoImage.read`, so a consistent snapshot; a range may start or
  end inside a 32-bit value);
* writes (6, 16) must cover whole input tags: one :meth:`IoImage.write_inputs`
  call per request, so a multi-register write lands atomically. A write that
  touches an output, an unmapped register or half of a 32-bit value, or sets a
  BOOL to anything but 0 or 1, is refused with an exception response and
  changes nothing;
* 22 (mask write) and 23 (read/write) follow from the same two rules; a 23
  whose read range is refused writes nothing either, and reads after it
  writes, as the specification orders. Every other function code answers
  ILLEGAL FUNCTION, since an AC500 maps its words to holding registers.

Exception codes: unmapped register, output or split value → 0x02 ILLEGAL DATA
ADDRESS; BOOL not 0/1, or a quantity or byte count out of range or not
matching the frame → 0x03 ILLEGAL DATA VALUE; a unit id other than the
server's → 0x0A GATEWAY PATH UNAVAILABLE; any other function code → 0x01
ILLEGAL FUNCTION. A request whose answer fails inside the server (a bug, or
an image that refuses) gets 0x04 SERVER DEVICE FAILURE, and its connection is
closed: the failure is counted (:attr:`ModbusServer.failures`, served as the
``status:comm_faults`` role where the tag file has one) and logged once per
cause, so a dead Modbus side shows in the status line and in ``hil-bench
probe`` instead of in a task nobody awaits. Answers are computed in the
protocol's callbacks, never in a task.

Connections (:class:`_Connection`): each frame is delimited by its MBAP header
and answered in order, so pipelined requests each get their answer. A header
whose protocol id is not 0 or whose length is outside 2..254 closes the
connection, since the stream cannot be resynchronised. Buffers are bounded:
reading from a client pauses while more than :data:`INBOX_BYTES` bytes of its
requests wait, or while more than :data:`WRITE_BUFFER_BYTES` of answers wait
for it to read them. At most ``max_connections`` clients are served at once;
one more closes the connection idle the longest, at once, so that a burst of
connections leaves no more than the limit open.
"""

from __future__ import annotations

import asyncio
import logging
import struct
import time

from plc.modbus_codec import Block, RegisterMap, check_word_order
from plc.softplc.image import IoImage

_log = logging.getLogger(__name__)

HOLDING_FUNCTIONS = frozenset((3, 6, 16, 22, 23))
"""Function codes that reach the holding registers."""
ILLEGAL_FUNCTION, ILLEGAL_ADDRESS, ILLEGAL_VALUE, DEVICE_FAILURE, GATEWAY_PATH = 1, 2, 3, 4, 0x0A
"""Exception codes of the specification (its section 7)."""
MAX_READ, MAX_WRITE, MAX_READ_WRITE = 125, 123, 121
"""Register quantities a read (3, and the read of 23), a write (16) and the write of 23
may carry."""
MAX_CONNECTIONS = 16
"""Clients served at once by default."""
INBOX_BYTES = 4096
"""Received bytes per connection not yet answered, beyond which reading pauses."""
WRITE_BUFFER_BYTES = 16384
"""Answers per connection not yet taken by the client, beyond which reading pauses."""
FRAMES_PER_TURN = 32
"""Frames answered in one go before other clients' callbacks run."""
CLOSE_GRACE_S = 1.0
"""How long a closed connection may take to hand over the answers already queued."""
_MBAP = struct.Struct(">HHHB")  # transaction, protocol, length, unit
_SHORTEST_BODY = {3: 4, 6: 4, 16: 5, 22: 6, 23: 9}
"""Bytes after the function code below which a request is cut short."""


class RefusedError(Exception):
    """A request answered with an exception response of ``code``."""

    def __init__(self, code: int) -> None:
        super().__init__(code)
        self.code = code


class ModbusServer:
    """Serves an :class:`IoImage` over Modbus TCP.

    Parameters
    ----------
    image : IoImage
    host : str
        Interface to bind (loopback by default: Modbus TCP has no authentication).
    port : int
        TCP port; 0 picks a free one, read :attr:`port` after :meth:`start`.
    word_order : {"big", "little"}
        Word order of 32-bit values (big: high word first, the AC500 V2 default).
    device_id : int or None
        Unit id answered (1..255); None answers every unit id, as many TCP
        devices do.
    max_connections : int
        Clients served at once; a new connection beyond closes the one idle
        the longest (a client that polls keeps its connection).

    Attributes
    ----------
    requests : int
        Request frames answered.
    refused : int
        Of those, the ones answered with an exception response.
    failures : int
        Of those, the ones whose answer failed inside the server (answered
        SERVER DEVICE FAILURE, their connection closed).
    last_failure : str
        The cause of the latest failure ("" while there is none).
    dropped : int
        Connections the server closed: unframeable input, a failure, or idle
        when a new client came beyond ``max_connections``.

    Examples
    --------
    In the loop that owns the image's servers::

        server = ModbusServer(image, "127.0.0.1", 5020)
        await server.start()
        ...
        await server.stop()
    """

    def __init__(
        self,
        image: IoImage,
        host: str = "127.0.0.1",
        port: int = 502,
        word_order: str = "big",
        device_id: int | None = 1,
        max_connections: int = MAX_CONNECTIONS,
    ) -> None:
        if device_id is not None and not 1 <= device_id <= 255:
            raise ValueError(f"device_id must be 1..255 or None, not {device_id}")
        if max_connections < 1:
            raise ValueError(f"max_connections must be at least 1, not {max_connections}")
        self.image = image
        self.host = host
        self.port = int(port)
        self.word_order = check_word_order(word_order)
        self.device_id = device_id
        self.max_connections = int(max_connections)
        self.map = RegisterMap(image.tags.values(), word_order)
        self._inputs = image.input_names
        self._listener: asyncio.Server | None = None
        self._open: dict[_Connection, None] = {}  # insertion order: the oldest first
        self._causes: set[str] = set()
        self.requests = 0
        self.refused = 0
        self.failures = 0
        self.last_failure = ""
        self.dropped = 0

    @property
    def running(self) -> bool:
        """Whether the server is listening."""
        return self._listener is not None

    @property
    def connections(self) -> list[_Connection]:
        """The client connections open now (not those closing)."""
        return list(self._open)

    async def start(self) -> None:
        """Bind and start serving (in the running loop).

        Raises
        ------
        OSError
            If the address cannot be bound.
        """
        if self._listener is not None:
            return
        loop = asyncio.get_running_loop()
        self._listener = await loop.create_server(
            lambda: _Connection(self), self.host, self.port, reuse_address=True
        )
        self.port = self._listener.sockets[0].getsockname()[1]

    async def stop(self) -> None:
        """Stop listening and close every client connection."""
        listener, self._listener = self._listener, None
        if listener is None:
            return
        listener.close()
        for c in list(self._open):
            c.abort()
        await listener.wait_closed()

    async def __aenter__(self) -> ModbusServer:
        await self.start()
        return self

    async def __aexit__(self, *exc) -> None:
        await self.stop()

    def answer(self, frame: bytes) -> bytes:
        """The answer to one whole MBAP frame (its header already checked).

        Raises
        ------
        Exception
            Whatever failed inside the server: the caller answers SERVER DEVICE
            FAILURE and closes the connection.
        """
        tid, _, _, unit = _MBAP.unpack_from(frame)
        function = frame[7]
        try:
            if self.device_id is not None and unit != self.device_id:
                raise RefusedError(GATEWAY_PATH)
            if function not in HOLDING_FUNCTIONS:
                raise RefusedError(ILLEGAL_FUNCTION)
            body = frame[8:]
            if len(body) < _SHORTEST_BODY[function]:
                raise RefusedError(ILLEGAL_VALUE)
            pdu = self._serve(function, body)
        except RefusedError as refused:
            self.refused += 1
            pdu = bytes((function | 0x80, refused.code))
        self.requests += 1
        return _MBAP.pack(tid, 0, len(pdu) + 1, unit) + pdu

    def failed(self, frame: bytes, cause: BaseException) -> bytes:
        """Count a failure inside the server, log its cause once, and give the
        SERVER DEVICE FAILURE answer to ``frame``."""
        text = f"{type(cause).__name__}: {cause}"
        self.failures += 1
        self.requests += 1
        self.refused += 1
        self.last_failure = text
        if text not in self._causes:
            self._causes.add(text)
            _log.warning(
                "Modbus TCP: a request failed inside the server (%s); its connection was "
                "closed (failures so far: %d)",
                text,
                self.failures,
                exc_info=cause,
            )
        tid, _, _, unit = _MBAP.unpack_from(frame)
        return _MBAP.pack(tid, 0, 3, unit) + bytes((frame[7] | 0x80, DEVICE_FAILURE))

    def _serve(self, function: int, body: bytes) -> bytes:
        """The normal answer's PDU to a holding-register function; raises :class:`RefusedError`."""
        if function == 3:
            address, count = struct.unpack_from(">HH", body)
            if not 1 <= count <= MAX_READ:
                raise RefusedError(ILLEGAL_VALUE)
            return self._read_pdu(3, address, count)
        if function == 6:
            address, word = struct.unpack_from(">HH", body)
            self._write(address, [word])
            return bytes((6,)) + body[:4]
        if function == 16:
            address, count, nbytes = struct.unpack_from(">HHB", body)
            data = body[5:]
            if not 1 <= count <= MAX_WRITE or nbytes != 2 * count or len(data) != nbytes:
                raise RefusedError(ILLEGAL_VALUE)
            self._write(address, list(struct.unpack(f">{count}H", data)))
            return struct.pack(">BHH", 16, address, count)
        if function == 22:
            address, and_mask, or_mask = struct.unpack_from(">HHH", body)
            block = self._block(address, 1)
            current = self._words(block, address, 1)[0]
            self._write(address, [(current & and_mask) | (or_mask & ~and_mask & 0xFFFF)])
            return bytes((22,)) + body[:6]
        read_at, read_n, write_at, write_n, nbytes = struct.unpack_from(">HHHHB", body)
        data = body[9:]
        if not 1 <= read_n <= MAX_READ or not 1 <= write_n <= MAX_READ_WRITE:
            raise RefusedError(ILLEGAL_VALUE)
        if nbytes != 2 * write_n or len(data) != nbytes:
            raise RefusedError(ILLEGAL_VALUE)
        self._block(read_at, read_n)  # a refused read writes nothing
        self._write(write_at, list(struct.unpack(f">{write_n}H", data)))
        return self._read_pdu(23, read_at, read_n)

    def _block(self, address: int, count: int) -> Block:
        """The whole tags that registers ``address`` .. ``address + count - 1`` touch."""
        block = self.map.span(address, count)
        if block is None:
            raise RefusedError(ILLEGAL_ADDRESS)
        return block

    def _words(self, block: Block, address: int, count: int) -> list[int]:
        """The current words of ``count`` registers from ``address`` within ``block``."""
        words = block.encode(self.image.read(block.names))
        offset = address - block.start
        return words[offset : offset + count]

    def _read_pdu(self, function: int, address: int, count: int) -> bytes:
        words = self._words(self._block(address, count), address, count)
        return struct.pack(f">BB{count}H", function, 2 * count, *words)

    def _write(self, address: int, words: list[int]) -> None:
        """Write whole input tags in one image write, or refuse without a change."""
        block = self._block(address, len(words))
        if block.start != address or block.count != len(words):
            raise RefusedError(ILLEGAL_ADDRESS)  # half of a 32-bit value
        if not self._inputs.issuperset(block.names):
            raise RefusedError(ILLEGAL_ADDRESS)  # an output
        if block.bad_bools(words):
            raise RefusedError(ILLEGAL_VALUE)
        self.image.write_inputs(block.decode(words))

    def admit(self, new: _Connection) -> None:
        """Serve ``new``, closing the connections idle the longest beyond the limit."""
        while len(self._open) >= self.max_connections:
            idlest = min(self._open, key=lambda c: c.last_active)
            self.dropped += 1
            idlest.close()
        self._open[new] = None

    def forget(self, connection: _Connection) -> None:
        """``connection`` is closing: it no longer counts against the limit."""
        self._open.pop(connection, None)


class _Connection(asyncio.Protocol):
    """One client connection: whole MBAP frames, answered in order, within bounded buffers."""

    def __init__(self, server: ModbusServer) -> None:
        self.server = server
        self.transport: asyncio.Transport | None = None
        self.last_active = time.monotonic()
        """When the last request was answered, or the connection made (monotonic s)."""
        self._inbox = bytearray()
        self._writable = True
        self._reading = True
        self._closing = False
        self._turn: asyncio.Handle | None = None
        self._grace: asyncio.TimerHandle | None = None

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        assert isinstance(transport, asyncio.Transport)
        self.transport = transport
        transport.set_write_buffer_limits(high=WRITE_BUFFER_BYTES)
        self.server.admit(self)

    def connection_lost(self, exc: Exception | None) -> None:
        self.server.forget(self)
        self._closing = True
        for handle in (self._turn, self._grace):
            if handle is not None:
                handle.cancel()
        self.transport = None

    def data_received(self, data: bytes) -> None:
        self._inbox += data
        self._answer_frames()

    def pause_writing(self) -> None:
        self._writable = False
        self._flow()

    def resume_writing(self) -> None:
        self._writable = True
        self._answer_frames()

    def close(self) -> None:
        """Close after the answers queued are handed over, or :data:`CLOSE_GRACE_S` at most."""
        if self._closing or self.transport is None:
            return
        self._closing = True
        self.server.forget(self)
        self.transport.close()
        loop = asyncio.get_running_loop()
        self._grace = loop.call_later(CLOSE_GRACE_S, self.abort)

    def abort(self) -> None:
        """Close at once, dropping whatever is queued."""
        self._closing = True
        self.server.forget(self)
        if self.transport is not None:
            self.transport.abort()

    def _flow(self) -> None:
        """Read from the client only while its requests and answers stay within bounds."""
        want = self._writable and len(self._inbox) <= INBOX_BYTES
        transport = self.transport
        if want != self._reading and transport is not None and not transport.is_closing():
            if want:
                transport.resume_reading()
            else:
                transport.pause_reading()
            self._reading = want

    def _answer_frames(self) -> None:
        """Answer up to :data:`FRAMES_PER_TURN` whole frames, then give the loop a turn."""
        self._turn = None
        for _ in range(FRAMES_PER_TURN):
            if self._closing or not self._writable:
                break
            frame = self._next_frame()
            if frame is None:
                break
            try:
                answer = self.server.answer(frame)
            except Exception as cause:  # a failure inside the server, not the client's
                self.transport.write(self.server.failed(frame, cause))  # type: ignore[union-attr]
                self.server.dropped += 1
                self.close()
                return
            self.transport.write(answer)  # type: ignore[union-attr]
            self.last_active = time.monotonic()
        else:
            if len(self._inbox) >= 8 and not self._closing:
                self._turn = asyncio.get_running_loop().call_soon(self._answer_frames)
        self._flow()

    def _next_frame(self) -> bytes | None:
        """The first whole frame of the inbox, taken out; None if incomplete or unframeable
        (then the connection is closed)."""
        inbox = self._inbox
        if len(inbox) < 6:
            return None
        protocol, length = struct.unpack_from(">HH", inbox, 2)
        if protocol != 0 or not 2 <= length <= 254:  # unit id + a PDU of 1..253 bytes
            self.server.dropped += 1
            self.close()
            return None
        if len(inbox) < 6 + length:
            return None
        frame = bytes(inbox[: 6 + length])
        del inbox[: 6 + length]
        return frame
