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
* 22 (mask write) and 23 (read/write) follow from the same two rules; the
  coil, discrete-input and input-register functions answer ILLEGAL FUNCTION,
  since an AC500 maps its words to holding registers.

Exception codes: unmapped register, output or split value → 0x02 ILLEGAL DATA
ADDRESS; BOOL not 0/1 → 0x03 ILLEGAL DATA VALUE; a unit id other than the
server's → 0x0A GATEWAY PATH UNAVAILABLE; a function code pymodbus does not
know → 0x01 ILLEGAL FUNCTION (with the request's function code: see
:meth:`ModbusServer._trace_packet`).
"""

from __future__ import annotations

from pymodbus.constants import ExcCodes
from pymodbus.server import ModbusTcpServer
from pymodbus.simulator import DataType, SimData, SimDevice

from plc.modbus_codec import RegisterMap, check_word_order
from plc.softplc.image import IoImage
from plc.tags import FROM_PLC

HOLDING_FUNCTIONS = frozenset((3, 6, 16, 22, 23))
"""Function codes that reach the holding registers."""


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
    ) -> None:
        if device_id is not None and not 1 <= device_id <= 255:
            raise ValueError(f"device_id must be 1..255 or None, not {device_id}")
        self.image = image
        self.host = host
        self.port = int(port)
        self.word_order = check_word_order(word_order)
        self.device_id = device_id
        self.map = RegisterMap(image.tags.values(), word_order)
        self._inputs = image.input_names
        self._server: ModbusTcpServer | None = None
        self._received = b""
        self.requests = 0
        """Requests that reached the action hook (pymodbus itself refuses unmapped
        registers and writes to outputs before it)."""
        self.refused = 0
        """Of those, the ones the hook refused."""

    @property
    def running(self) -> bool:
        """Whether the server is listening."""
        return self._server is not None

    def _devices(self) -> list[SimDevice]:
        def layout() -> list[SimData]:
            return [
                SimData(
                    t.modbus,
                    count=t.registers,
                    values=0,
                    datatype=DataType.REGISTERS,
                    readonly=t.direction == FROM_PLC,
                )
                for t in self.map.tags
            ]

        if self.device_id is None:
            return [SimDevice(0, simdata=layout(), action=self._action)]
        return [
            SimDevice(self.device_id, simdata=layout(), action=self._action),
            SimDevice(0, simdata=layout(), action=self._other_unit),
        ]

    async def start(self) -> None:
        """Bind and start serving (in the running loop).

        Raises
        ------
        OSError
            If the address cannot be bound.
        """
        if self._server is not None:
            return
        server = ModbusTcpServer(
            self._devices(), address=(self.host, self.port), trace_packet=self._trace_packet
        )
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

    def _trace_packet(self, sending: bool, data: bytes) -> bytes:
        """Give an undecodable request's exception response its function code.

        pymodbus 3.16 answers a frame it cannot decode (unknown function code) with
        function code 0x80 instead of the request's code + 0x80. Receiving and
        answering happen in one synchronous call, so the frame just received is
        the one answered.
        """
        if not sending:
            self._received = data[:8]
            return data
        rx = self._received
        if len(data) == 9 and data[7] == 0x80 and len(rx) == 8 and data[:2] == rx[:2]:
            return data[:7] + bytes((rx[7] | 0x80,)) + data[8:]
        return data

    async def _other_unit(self, *_args) -> ExcCodes:
        self.requests += 1
        self.refused += 1
        return ExcCodes.GATEWAY_PATH_UNAVIABLE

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
        self.requests += 1
        code = self._serve(func_code, start_address, address, count, registers, values)
        if code is not None:
            self.refused += 1
        return code

    def _serve(self, func_code, start_address, address, count, registers, values):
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
