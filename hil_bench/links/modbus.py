"""HIL over Modbus TCP: the bench as the client of a PLC's holding registers.

Each exchange writes every input tag and reads every output tag, in the fewest
requests the register layout allows (:func:`plc.modbus_codec.plan_blocks`),
over pymodbus' synchronous client: the bench's loop is synchronous, and a
blocking call costs no more than the library's own round trip. The registers are
encoded from the input frame and decoded into an output frame (:mod:`plc.frames`),
slot by slot, by index arrays fixed once per block.

The link keeps the transport; what an exchange says about the PLC (a miss, a lost PLC,
the backoff, round trips) is its :class:`~hil_bench.links.base.LinkHealth`'s. A transport
failure (refused, reset, no answer within ``timeout_s``) closes the connection, so that a
late answer is never taken for the next request's, and is a miss; the next exchange
connects again at once, and once the PLC is lost only when the backoff allows, so an
exchange never blocks for more than about ``timeout_s``, down or up. The constructor
reads the outputs once with the connection's budget (``connect_wait_s``), so a cold first
answer costs nothing.
"""

from __future__ import annotations

import socket
import time
from collections.abc import Iterable, Iterator, Mapping
from typing import Any
from urllib.parse import parse_qsl, urlsplit

import numpy as np
from pymodbus.client import ModbusTcpClient
from pymodbus.exceptions import ModbusException

from hil_bench.links.base import (
    BACKOFF_S,
    COMMON_OPTIONS,
    FROM_ROLES,
    MISS_LIMIT,
    LinkError,
    LinkHealth,
    NamedExchange,
    heartbeat_of,
)
from plc.frames import FrameLayout
from plc.modbus_codec import (
    MAX_READ_REGISTERS,
    MAX_WRITE_REGISTERS,
    Block,
    check_word_order,
    plan_blocks,
)
from plc.tags import FROM_PLC, TO_PLC, Tag

DEFAULT_PORT = 502
CONNECT_WAIT_S = 5.0
"""How long a new link keeps trying to connect and read the outputs once (s): the
soft-PLC's first answer alone takes some 0.3 s on an idle machine, and a PLC may be
booting; the OPC UA link's budget for each connecting request is the same."""
CONFIG_ERRORS = {1: "ILLEGAL FUNCTION", 2: "ILLEGAL DATA ADDRESS", 3: "ILLEGAL DATA VALUE"}
"""Exception codes that mean the PLC's map and the tag file disagree: raised, not retried."""
_CASTS = {"word_order": str, "device_id": int, "timeout_s": float, "period_s": float,
          "miss_limit": int, "max_gap": int, "connect_wait_s": float}  # fmt: skip
"""URL query options and their types."""
_OPTIONS = frozenset((*_CASTS, "heartbeat_tag", "backoff_s"))
SCENARIO_OPTIONS = ("word_order",)
"""A scenario's ``link:`` keys the Modbus link takes, beside the common options."""


class ModbusLinkError(LinkError):
    """The PLC refused a request of the plan: its register map is not the tag file's."""


class _DeadlineError(Exception):
    """The exchange ran out of its time budget."""


class ModbusLink(NamedExchange):
    """A :class:`~hil_bench.links.base.PlcLink` to a Modbus TCP server (AC500 or soft-PLC).

    Parameters
    ----------
    tags : iterable of Tag
        The interface; ``to_plc`` tags are written, ``from_plc`` tags read.
    host : str
    port : int
    word_order : {"big", "little"}
        Word order of 32-bit values (big: high word first, AC500 V2 default).
    device_id : int
        Modbus unit id of the requests.
    timeout_s : float, optional
        Time budget of one exchange, connecting included; the default is
        ``period_s``. No answer within it is a transport failure.
    period_s : float
        The bench's exchange period (s).
    heartbeat_tag : str or None
        Output that the PLC increments every cycle; by default the tag whose role is
        ``plc_heartbeat`` (none if no tag has it). None turns the heartbeat check off.
    miss_limit : int
        Misses in a row that lose the PLC (:class:`~hil_bench.links.base.LinkHealth`).
    backoff_s : (float, float)
        First and longest pause between connection attempts; it doubles.
    max_gap : int
        Unmapped registers a request may span (sent as 0). 0 for servers
        that refuse unmapped addresses, like the soft-PLC's; an AC500 maps
        its whole %MW area and takes any.
    connect_wait_s : float
        How long the constructor keeps trying to connect and read the outputs once.

    Attributes
    ----------
    layout : FrameLayout
        The frames it takes and gives (:meth:`exchange_frame`).
    health : LinkHealth
        Whether the PLC is there, misses, losses, round trips, the last error.
    write_blocks, read_blocks : list of Block
        The request plan.

    Raises
    ------
    ConnectionError
        If no connection could be made and read within ``connect_wait_s``.
    ModbusLinkError
        If the PLC refuses the plan's reads.
    """

    def __init__(
        self,
        tags: Iterable[Tag],
        host: str = "127.0.0.1",
        port: int = DEFAULT_PORT,
        word_order: str = "big",
        device_id: int = 1,
        timeout_s: float | None = None,
        period_s: float = 0.05,
        heartbeat_tag: str | None = FROM_ROLES,
        miss_limit: int = MISS_LIMIT,
        backoff_s: tuple[float, float] = BACKOFF_S,
        max_gap: int = 0,
        connect_wait_s: float = CONNECT_WAIT_S,
    ) -> None:
        tags = list(tags)
        timeout_s = period_s if timeout_s is None else timeout_s
        self.health = LinkHealth(period_s, timeout_s, miss_limit, backoff_s)
        if not 0 <= device_id <= 255:
            raise ValueError(f"device_id must be 0..255, not {device_id}")
        self.timeout_s = float(timeout_s)
        self.host, self.port = host, int(port)
        self.word_order = check_word_order(word_order)
        self.device_id = int(device_id)
        inputs = [t for t in tags if t.direction == TO_PLC]
        outputs = [t for t in tags if t.direction == FROM_PLC]
        self.write_blocks: list[Block] = plan_blocks(
            inputs, MAX_WRITE_REGISTERS, word_order, max_gap
        )
        self.read_blocks: list[Block] = plan_blocks(
            outputs, MAX_READ_REGISTERS, word_order, max_gap
        )
        self._all_blocks = plan_blocks(tags, MAX_READ_REGISTERS, word_order, max_gap)
        self.layout = FrameLayout(tags)
        self._write_slots = [_slots(b, self.layout.input_slot) for b in self.write_blocks]
        self._read_slots = [_slots(b, self.layout.output_slot) for b in self.read_blocks]
        self.heartbeat_tag = heartbeat_of(tags, heartbeat_tag)
        self._hb_slot = None if self.heartbeat_tag is None else (
            self.layout.output_slot[self.heartbeat_tag])  # fmt: skip

        self._sent = self.layout.input_frame()  # the inputs last sent: 0 at first
        self._outputs = np.zeros(len(self.layout.outputs))  # the last good outputs
        self._closed = False
        self._client = ModbusTcpClient(host, port=self.port, timeout=self.timeout_s, retries=0)
        self._params = self._client.comm_params
        self._open(max(0.0, connect_wait_s))

    def _open(self, wait_s: float) -> None:
        """Connect and read the outputs once, retrying for ``wait_s``: the PLC's first
        answer may be slower than an exchange's budget (a cold server)."""
        give_up = time.perf_counter() + wait_s
        accepted = False  # a connection was accepted: something listens there
        while True:
            budget = max(self.timeout_s, give_up - time.perf_counter())
            if self._connect(time.perf_counter() + budget):
                accepted = True
                try:
                    outputs = self._read(time.perf_counter() + budget)
                except (ModbusException, OSError, _DeadlineError, ValueError) as exc:
                    self._client.close()
                    self.health.last_error = f"{type(exc).__name__}: {exc}"
                except ModbusLinkError:  # the map disagrees: no retry will help
                    self._client.close()
                    raise
                else:
                    self._outputs = outputs
                    self.health.baseline(time.perf_counter(), self._beat(outputs))
                    return
            if time.perf_counter() >= give_up:
                self._client.close()
                hint = (" (it takes connections but gives no Modbus answer: another "
                        "protocol's port, OPC UA's?)" if accepted else "")  # fmt: skip
                raise ConnectionError(
                    f"no Modbus TCP server answering at {self.host}:{self.port}{hint}: "
                    f"{self.health.last_error}"
                )
            time.sleep(0.05)

    @classmethod
    def from_url(cls, url: str, tags: Iterable[Tag], **options) -> ModbusLink:
        """The link ``modbus://HOST[:PORT][?word_order=little&device_id=2&timeout_s=0.1]`` names.

        Keyword options override the query's and go to the constructor.
        """
        parts = urlsplit(url)
        if parts.scheme != "modbus" or not parts.hostname:
            raise ValueError(f"expected modbus://HOST[:PORT], got {url!r}")
        kwargs: dict = {}
        for key, value in parse_qsl(parts.query, strict_parsing=bool(parts.query)):
            if key not in _CASTS:
                raise ValueError(f"{url}: unknown option {key!r} (known: {', '.join(_CASTS)})")
            kwargs[key] = _CASTS[key](value)
        unknown = sorted(set(options) - _OPTIONS)
        if unknown:
            raise ValueError(f"{url}: options not for a Modbus link: {', '.join(unknown)}")
        kwargs.update(options)
        return cls(tags, parts.hostname, parts.port or DEFAULT_PORT, **kwargs)

    # -- the PlcLink interface ---------------------------------------------------------------

    def exchange_frame(self, t_s: float, inputs: np.ndarray, layout: FrameLayout) -> np.ndarray:
        """Write the input frame, read the outputs: the output frame, or the last good one
        on a miss (the link's own: do not modify it; fresh outputs are a new array).

        Raises
        ------
        ValueError
            A value that does not fit its tag's type, or a ``layout`` that is not the
            link's tags'.
        RuntimeError
            After :meth:`close`.

        A request of the plan the PLC refuses (ILLEGAL FUNCTION/ADDRESS/VALUE: its map is
        not the tag file's) is a miss like any other, its message the health's
        ``last_error``: a run that meets it goes on with the PLC lost and says why, and
        :mod:`hil_bench.start_check` ends a run whose first exchanges meet it. (Opening the
        link raises :class:`ModbusLinkError` for it.)
        """
        if self._closed:
            raise RuntimeError("exchange on a closed ModbusLink")
        self.check_layout(layout)
        health = self.health
        health.exchanges += 1
        payload = [(b.start, b.encode_values(inputs[k].tolist()))
                   for b, k in zip(self.write_blocks, self._write_slots, strict=True)]  # fmt: skip
        self._sent[:] = inputs

        t0 = time.perf_counter()
        deadline = t0 + self.timeout_s
        if self._client.socket is None and not (health.may_connect(t0) and self._connect(deadline)):
            health.miss()
            return self._outputs
        try:
            self._write(payload, deadline)
            outputs = self._read(deadline)
        except (ModbusException, OSError, _DeadlineError, ValueError, ModbusLinkError) as exc:
            self._client.close()  # a late answer must not be taken for the next request's
            health.miss(str(exc) if isinstance(exc, ModbusLinkError) else
                        f"{type(exc).__name__}: {exc}")  # fmt: skip
            if not health.alive:  # lost: connect again only as the backoff allows
                health.connect_failed(time.perf_counter(), health.last_error or "")
            return self._outputs
        if health.answered(t0, time.perf_counter() - t0, self._beat(outputs)):
            self._outputs = outputs
        return self._outputs

    def read_all(self) -> tuple[dict[str, float], float]:
        """Read every tag once and write nothing: ({tag: value}, round trip in s).

        Raises
        ------
        ModbusLinkError
            If the PLC refuses a read; ConnectionError if it does not answer.
        """
        t0 = time.perf_counter()
        try:
            if self._client.socket is None and not self._connect(t0 + self.timeout_s):
                raise ConnectionError(self.health.last_error)
            values: dict[str, float] = {}
            for block, regs in self._registers(t0 + self.timeout_s, self._all_blocks):
                block.decode_into(regs, values)
        except (ModbusException, OSError, _DeadlineError) as exc:
            self._client.close()
            raise ConnectionError(f"Modbus {self.host}:{self.port}: {exc}") from None
        return values, time.perf_counter() - t0

    def close(self) -> None:
        """Close the connection (idempotent); the link takes no more exchanges."""
        self._closed = True
        self._client.close()
        self.health.alive = False

    def __enter__(self) -> ModbusLink:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- internals ---------------------------------------------------------------------------

    def _write(self, payload: list[tuple[int, list[int]]], deadline: float) -> None:
        """The plan's writes, each with what is left of the budget as its timeout."""
        client, params, dev = self._client, self._params, self.device_id
        for start, regs in payload:
            params.timeout_connect = self._remaining(deadline)
            if len(regs) == 1:
                rr = client.write_register(start, regs[0], device_id=dev)
            else:
                rr = client.write_registers(start, regs, device_id=dev)
            if rr.isError():
                self._refused(rr, "write", start, len(regs))

    def _read(self, deadline: float) -> np.ndarray:
        """The plan's reads, decoded into a new output frame."""
        outputs = np.empty(len(self.layout.outputs))
        for (block, regs), slots in zip(self._registers(deadline, self.read_blocks),
                                        self._read_slots, strict=True):  # fmt: skip
            outputs[slots] = block.decode_values(regs)
        return outputs

    def _registers(self, deadline: float, blocks: list[Block]) -> Iterator[tuple[Block, list[int]]]:
        """Each block read, with its registers; each request has what is left of the
        budget as its timeout."""
        client, params, dev = self._client, self._params, self.device_id
        for block in blocks:
            params.timeout_connect = self._remaining(deadline)
            rr = client.read_holding_registers(block.start, count=block.count, device_id=dev)
            if rr.isError():
                self._refused(rr, "read", block.start, block.count)
            yield block, rr.registers

    def _beat(self, outputs: np.ndarray) -> float | None:
        """The PLC heartbeat in an output frame (None without one)."""
        return None if self._hb_slot is None else float(outputs[self._hb_slot])

    @staticmethod
    def _remaining(deadline: float) -> float:
        left = deadline - time.perf_counter()
        if left <= 0.0:
            raise _DeadlineError("exchange exceeded timeout_s")
        return left

    def _refused(self, rr, what: str, start: int, count: int) -> None:
        code = getattr(rr, "exception_code", 0)
        where = f"{what} of registers {start}..{start + count - 1}"
        if code in CONFIG_ERRORS:
            raise ModbusLinkError(
                f"Modbus {self.host}:{self.port} refused the {where}: "
                f"exception {code} {CONFIG_ERRORS[code]}; does its map match the tag file?"
            )
        raise ModbusException(f"{where}: exception response {code}")

    def _connect(self, deadline: float) -> bool:
        """One connection attempt within the budget; on failure the next waits out the backoff.

        The socket is made here rather than by ``ModbusTcpClient.connect`` so that the
        error is kept and TCP_NODELAY set; the client then uses it as its own.
        """
        try:
            sock = socket.create_connection(
                (self.host, self.port), timeout=max(1e-3, deadline - time.perf_counter())
            )
        except OSError as exc:
            self.health.connect_failed(
                time.perf_counter(), f"connect to {self.host}:{self.port}: {exc}"
            )
            return False
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._client.socket = sock
        self.health.connected()
        return True


def _slots(block: Block, slot: Mapping[str, int]) -> np.ndarray:
    """The frame slots of ``block``'s tags, in its order."""
    return np.array([slot[name] for name in block.names], dtype=np.intp)


def open_link(url: str, tags: list[Tag], options: Mapping[str, Any]) -> ModbusLink:
    """The link of ``modbus://`` URLs (see :data:`hil_bench.links.SCHEMES`): takes
    :data:`SCENARIO_OPTIONS` from a scenario's ``link:`` options, and the common options."""
    keys = (*COMMON_OPTIONS, *SCENARIO_OPTIONS)
    return ModbusLink.from_url(url, tags, **{k: options[k] for k in keys if k in options})
