"""Modbus TCP server of the soft-PLC: the IoImage as an AC500 shows its %MW area.

Holding register ``n`` is ``%MW0.n``; each tag sits at its ``modbus`` register
(:mod:`plc.modbus_codec`). The server runs in the soft-PLC's asyncio loop on
pymodbus 3.16: a :class:`~pymodbus.simulator.SimDevice` lays out the mapped
registers (unmapped ones are invalid, outputs read-only) and its ``action``
hook, called for every request that passed those checks, serves the image:

* reads (function 3) encode the current values of the tags the range touches
  (one :meth:`IoImage.read`, so a consistent snapshot; a range may start or
  end inside a 32-bit value);
* writes (6, 16) must cover whole input tags: one :meth:`IoImage.write_inputs`
  call per request, so a multi-register write lands atomically. A write that
  touches an output, an unmapped register or half of a 32-bit value, or sets a
  BOOL to anything but 0 or 1, is refused with an exception response and
  changes nothing;
* 22 (mask write) and 23 (read/write) follow from the same two rules; a 23
  whose read range is refused writes nothing either. Every other function
  code answers ILLEGAL FUNCTION, since an AC500 maps its words to holding
  registers (pymodbus itself would answer diagnostics, file records, FIFO
  and identification requests with made-up data).

Exception codes: unmapped register, output or split value → 0x02 ILLEGAL DATA
ADDRESS; BOOL not 0/1, or a quantity or byte count out of range or not
matching the frame → 0x03 ILLEGAL DATA VALUE; a unit id other than the
server's → 0x0A GATEWAY PATH UNAVAILABLE; any other function code → 0x01
ILLEGAL FUNCTION.

Connections (:class:`_Connection`, in place of pymodbus' own handler, which
answers one frame per read and drops the rest): each frame is delimited by
its MBAP header and answered in order, so pipelined requests each get their
answer. A header whose protocol id is not 0 or whose length is outside 2..254
closes the connection, since the stream cannot be resynchronised. Buffers are
bounded: reading from a client pauses while more than :data:`INBOX_BYTES`
bytes of its requests wait, or while more than :data:`WRITE_BUFFER_BYTES` of
answers wait for it to read them. At most ``max_connections`` clients are
served at once; one more closes the connection idle the longest.
"""

from __future__ import annotations

import asyncio
import struct
import time

from pymodbus.constants import ExcCodes
from pymodbus.exceptions import ModbusIOException
from pymodbus.pdu import ExceptionResponse, ModbusPDU
from pymodbus.pdu.register_message import ReadWriteMultipleRegistersRequest
from pymodbus.server import ModbusTcpServer
from pymodbus.server.requesthandler import ServerRequestHandler
from pymodbus.simulator import DataType, SimData, SimDevice

from plc.modbus_codec import RegisterMap, check_word_order
from plc.softplc.image import IoImage
from plc.tags import FROM_PLC

HOLDING_FUNCTIONS = frozenset((3, 6, 16, 22, 23))
"""Function codes that reach the holding registers."""
MAX_CONNECTIONS = 16
"""Clients served at once by default."""
INBOX_BYTES = 4096
"""Received bytes per connection not yet answered, beyond which reading pauses."""
WRITE_BUFFER_BYTES = 16384
"""Answers per connection not yet taken by the client, beyond which reading pauses."""
CLOSE_GRACE_S = 1.0
"""How long a closed connection may take to hand over the answers already queued."""
_MBAP = struct.Struct(">HHHBB")  # transaction, protocol, length, unit, function code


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
    dropped : int
        Connections the server closed: unframeable input, or idle when a new
        client came beyond ``max_connections``.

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
        self._server: _TcpServer | None = None
        self.requests = 0
        self.refused = 0
        self.dropped = 0

    @property
    def running(self) -> bool:
        """Whether the server is listening."""
        return self._server is not None

    @property
    def connections(self) -> list[_Connection]:
        """The client connections open now."""
        server = self._server
        return [] if server is None else list(server.active_connections.values())

    def _device(self) -> SimDevice:
        layout = [
            SimData(
                t.modbus,
                count=t.registers,
                values=0,
                datatype=DataType.REGISTERS,
                readonly=t.direction == FROM_PLC,
            )
            for t in self.map.tags
        ]
        # other unit ids are refused before pymodbus sees them (_Connection)
        return SimDevice(self.device_id or 0, simdata=layout, action=self._action)

    async def start(self) -> None:
        """Bind and start serving (in the running loop).

        Raises
        ------
        OSError
            If the address cannot be bound.
        """
        if self._server is not None:
            return
        server = _TcpServer(self, [self._device()], address=(self.host, self.port))
        if not await server.listen():
            server.close()
            raise OSError(f"Modbus TCP: cannot listen on {self.host}:{self.port}")
        sockets = getattr(server.transport, "sockets", None) or ()
        if sockets:
            self.port = sockets[0].getsockname()[1]
        self._server = server

    async def stop(self) -> None:
        """Stop listening and close every client connection."""
        server, self._server = self._server, None
        if server is None:
            return
        listener = server.transport
        await server.shutdown()
        if listener is not None and hasattr(listener, "wait_closed"):
            await listener.wait_closed()

    async def __aenter__(self) -> ModbusServer:
        await self.start()
        return self

    async def __aexit__(self, *exc) -> None:
        await self.stop()

    async def _action(
        self,
        func_code: int,
        start_address: int,
        address: int,
        count: int,
        registers: list[int],
        values: list[int] | list[bool] | None,
    ) -> ExcCodes | None:
        """pymodbus' hook: fill ``registers`` for a read, apply a write, or refuse."""
        if func_code not in HOLDING_FUNCTIONS:
            return ExcCodes.ILLEGAL_FUNCTION
        block = self.map.span(address, count)
        if block is None:
            return ExcCodes.ILLEGAL_ADDRESS
        if values is None:  # read: the image's values, whole tags, then pymodbus slices
            regs = block.encode(self.image.read(block.names))
            offset = block.start - start_address
            registers[offset : offset + block.count] = regs
            return None
        if block.start != address or block.count != count:
            return ExcCodes.ILLEGAL_ADDRESS  # half of a 32-bit value
        if not self._inputs.issuperset(block.names):
            return ExcCodes.ILLEGAL_ADDRESS  # an output (pymodbus' read-only flag says so too)
        words = [int(v) for v in values]
        if block.bad_bools(words):
            return ExcCodes.ILLEGAL_VALUE
        try:
            self.image.write_inputs(block.decode(words))
        except KeyError:  # pragma: no cover - names were checked above
            return ExcCodes.ILLEGAL_ADDRESS
        return None


class _ReadWriteRegisters(ReadWriteMultipleRegistersRequest):
    """Function 23 that checks its read range before it writes.

    pymodbus writes first and then reads, so a refused read would answer an
    exception for a write that has landed.
    """

    async def datastore_update(self, context, device_id: int) -> ModbusPDU:
        if 1 <= self.read_count <= 125:
            probe = await context.async_getValues(
                device_id, self.function_code, self.read_address, self.read_count
            )
            if isinstance(probe, ExcCodes):
                return ExceptionResponse(self.function_code, probe)
        return await super().datastore_update(context, device_id)


class _TcpServer(ModbusTcpServer):
    """pymodbus' TCP server with :class:`_Connection` for each client."""

    def __init__(self, front: ModbusServer, devices: list[SimDevice], **options) -> None:
        super().__init__(devices, custom_pdu=[_ReadWriteRegisters], **options)
        self.front = front

    def callback_new_connection(self) -> _Connection:
        return _Connection(self)

    def admit(self, new: _Connection) -> None:
        """Make room for ``new``: close the connections idle the longest beyond the limit."""
        others = [c for c in self.active_connections.values() if c is not new]
        while others and len(others) >= self.front.max_connections:
            idlest = min(others, key=lambda c: c.last_active)
            others.remove(idlest)
            self.front.dropped += 1
            idlest.close()


class _Connection(ServerRequestHandler):
    """One client connection: whole MBAP frames, answered one at a time, in order.

    Replaces pymodbus' buffering (one frame per read, the rest dropped at each
    answer, unbounded answers for a client that does not read) and its
    answers to undecodable frames; the decoded requests go to pymodbus'
    :meth:`handle_request` as before.
    """

    def __init__(self, owner: _TcpServer) -> None:
        super().__init__(owner, None, None, None)
        self.owner = owner
        self.last_active = time.monotonic()
        """When the last request was answered, or the connection made (monotonic s)."""
        self._inbox = bytearray()
        self._worker: asyncio.Task | None = None
        self._writable = True
        self._reading = True

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        super().connection_made(transport)
        transport.set_write_buffer_limits(high=WRITE_BUFFER_BYTES)  # type: ignore[attr-defined]
        self.owner.admit(self)

    def data_received(self, data: bytes) -> None:
        self._inbox += data
        self._flow()
        self._kick()

    def pause_writing(self) -> None:
        self._writable = False
        self._flow()

    def resume_writing(self) -> None:
        self._writable = True
        self._flow()
        self._kick()

    def close(self, reconnect: bool = False) -> None:
        transport = self.transport
        super().close(reconnect)
        if transport is not None:  # the answers queued go out, unless the client never reads
            self.loop.call_later(CLOSE_GRACE_S, transport.abort)  # type: ignore[attr-defined]
        worker = self._worker
        if worker is not None and worker is not asyncio.current_task():
            worker.cancel()

    def _flow(self) -> None:
        """Read from the client only while its requests and answers stay within bounds."""
        want = self._writable and len(self._inbox) <= INBOX_BYTES
        transport = self.transport
        if want != self._reading and transport is not None and not transport.is_closing():
            if want:
                transport.resume_reading()  # type: ignore[attr-defined]
            else:
                transport.pause_reading()  # type: ignore[attr-defined]
            self._reading = want

    def _kick(self) -> None:
        if self._worker is None or self._worker.done():
            self._worker = asyncio.create_task(self._answer_all())

    def _next_frame(self) -> bytes | None:
        """The first whole frame of the inbox, taken out; None if incomplete or closed."""
        inbox = self._inbox
        if len(inbox) < 6:
            return None
        protocol, length = struct.unpack_from(">HH", inbox, 2)
        if protocol != 0 or not 2 <= length <= 254:  # unit id + a PDU of 1..253 bytes
            self.owner.front.dropped += 1
            self.close()
            return None
        if len(inbox) < 6 + length:
            return None
        frame = bytes(inbox[: 6 + length])
        del inbox[: 6 + length]
        return frame

    async def _answer_all(self) -> None:
        """Answer the whole frames received, in order, while the client takes the answers."""
        while self._writable and self.transport is not None and not self.is_closing:
            frame = self._next_frame()
            if frame is None:
                return
            await self._answer(frame)
            self.last_active = time.monotonic()
            self._flow()
            await asyncio.sleep(0)  # other clients between two frames

    async def _answer(self, frame: bytes) -> None:
        """Refuse another unit or function, or a frame pymodbus cannot decode; else serve it."""
        tid, _, _, unit, function = _MBAP.unpack_from(frame)
        front = self.owner.front
        if front.device_id is not None and unit != front.device_id:
            code = ExcCodes.GATEWAY_PATH_UNAVIABLE
        elif function not in HOLDING_FUNCTIONS:
            code = ExcCodes.ILLEGAL_FUNCTION
        else:
            try:
                _, pdu = self.framer.handleFrame(frame, 0, 0)
            except ModbusIOException:  # a quantity out of range, a body cut short
                pdu = None
            if pdu is not None:
                self.last_pdu, self.last_addr = pdu, None
                await self.handle_request()
                return
            code = ExcCodes.ILLEGAL_VALUE
        self.server_send(ExceptionResponse(function, code, device_id=unit, transaction=tid), None)

    def server_send(self, pdu: ModbusPDU | None, addr) -> None:
        if pdu:
            front = self.owner.front
            front.requests += 1
            front.refused += isinstance(pdu, ExceptionResponse)
        super().server_send(pdu, addr)
