"""HIL over Modbus TCP: the bench as the client of a PLC's holding registers.

Each exchange writes every input tag and reads every output tag, in the fewest
requests the register layout allows (:func:`plc.modbus_codec.plan_blocks`),
over pymodbus' synchronous client: the bench's loop is synchronous, and a
blocking call costs no more than the library's own round trip.

The link watches its peer. A transport failure (refused, reset, no answer
within ``timeout_s``) marks it dead; an exchange whose PLC heartbeat has not
moved for longer than 1.5 periods (or the timeout, if longer:
:func:`~hil_bench.links.base.heartbeat_grace_s`) is a miss, and ``dead_after``
misses in a row mark it dead (:attr:`ModbusLink.alive` False, :attr:`losses` + 1);
exchanges then return the last good outputs. Reconnection is tried only when the
backoff has run out (0.1 s doubling to 2 s), so an exchange never blocks
for more than about ``timeout_s``, down or up.
"""

from __future__ import annotations

import math
import socket
import time
from array import array
from collections.abc import Iterable
from urllib.parse import parse_qsl, urlsplit

from pymodbus.client import ModbusTcpClient
from pymodbus.exceptions import ModbusException

from hil_bench.links.base import heartbeat_grace_s
from plc.modbus_codec import (
    MAX_READ_REGISTERS,
    MAX_WRITE_REGISTERS,
    Block,
    check_word_order,
    plan_blocks,
)
from plc.tags import FROM_PLC, TO_PLC, Tag

HEARTBEAT_TAG = "GVL_IO.udiPlcHeartbeat"
DEFAULT_PORT = 502
CONFIG_ERRORS = {1: "ILLEGAL FUNCTION", 2: "ILLEGAL DATA ADDRESS", 3: "ILLEGAL DATA VALUE"}
"""Exception codes that mean the PLC's map and the tag file disagree: raised, not retried."""


_OPTIONS = frozenset(
    ("word_order", "device_id", "timeout_s", "period_s", "heartbeat_tag", "dead_after",
     "backoff_s", "max_gap", "connect_wait_s")
)  # fmt: skip


class ModbusLinkError(RuntimeError):
    """The PLC refused a request of the plan: its register map is not the tag file's."""


class _DeadlineError(Exception):
    """The exchange ran out of its time budget."""


class ModbusLink:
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
        Output that the PLC increments every cycle. None, or the default name
        when the tags have no such output, turns the heartbeat check off.
    dead_after : int
        Exchanges without a heartbeat change that mark the PLC dead; the PLC
        cycle must be shorter than ``dead_after * period_s``.
    backoff_s : (float, float)
        First and largest delay between reconnection attempts; it doubles.
    max_gap : int
        Unmapped registers a request may span (sent as 0). 0 for servers
        that refuse unmapped addresses, like the soft-PLC's; an AC500 maps
        its whole %MW area and takes any.
    connect_wait_s : float
        How long the constructor keeps trying to connect.

    Attributes
    ----------
    alive : bool
        The last exchange got fresh outputs from a PLC whose heartbeat counts.
    losses : int
        Times the link went from alive to dead.
    connections : int
        Connections made (the first, then every reconnection).
    exchanges : int
        Calls of :meth:`exchange`.
    stale : int
        Exchanges that returned the last good outputs instead of fresh ones.
    rtt_s : float
        Round-trip time of the last exchange that completed its requests (s); NaN before one.
    rtts : array of float
        Round-trip time of every exchange that completed its requests (s).
    last_error : str or None
        What the last failure was.
    write_blocks, read_blocks : list of Block
        The request plan.

    Raises
    ------
    ConnectionError
        If no connection could be made within ``connect_wait_s``.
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
        heartbeat_tag: str | None = HEARTBEAT_TAG,
        dead_after: int = 3,
        backoff_s: tuple[float, float] = (0.1, 2.0),
        max_gap: int = 0,
        connect_wait_s: float = 1.0,
    ) -> None:
        tags = list(tags)
        if not period_s > 0:
            raise ValueError(f"period_s must be positive, not {period_s}")
        self.timeout_s = float(period_s if timeout_s is None else timeout_s)
        if not self.timeout_s > 0:
            raise ValueError(f"timeout_s must be positive, not {timeout_s}")
        if dead_after < 1:
            raise ValueError(f"dead_after must be at least 1, not {dead_after}")
        if not 0 < backoff_s[0] <= backoff_s[1]:
            raise ValueError(
                f"backoff_s must be (first, largest) with 0 < first <= largest: {backoff_s}"
            )
        if not 0 <= device_id <= 255:
            raise ValueError(f"device_id must be 0..255, not {device_id}")
        self.host, self.port = host, int(port)
        self.word_order = check_word_order(word_order)
        self.device_id = int(device_id)
        self.period_s = float(period_s)
        self.dead_after = int(dead_after)
        self.backoff_s = (float(backoff_s[0]), float(backoff_s[1]))
        inputs = [t for t in tags if t.direction == TO_PLC]
        outputs = [t for t in tags if t.direction == FROM_PLC]
        self.write_blocks: list[Block] = plan_blocks(
            inputs, MAX_WRITE_REGISTERS, word_order, max_gap
        )
        self.read_blocks: list[Block] = plan_blocks(
            outputs, MAX_READ_REGISTERS, word_order, max_gap
        )
        self._input_names = frozenset(t.tag for t in inputs)
        output_names = {t.tag for t in outputs}
        if heartbeat_tag is not None and heartbeat_tag not in output_names:
            if heartbeat_tag != HEARTBEAT_TAG:
                raise ValueError(f"heartbeat_tag {heartbeat_tag!r} is not an output tag")
            heartbeat_tag = None
        self.heartbeat_tag = heartbeat_tag

        self._sent: dict[str, float] = dict.fromkeys(self._input_names, 0.0)
        self._outputs: dict[str, float] = dict.fromkeys(sorted(output_names), 0.0)
        self._last_heartbeat: float | None = None
        self._unchanged = 0
        self._grace_s = heartbeat_grace_s(self.period_s, self.timeout_s)
        self._fresh_at = time.perf_counter()
        self.alive = False
        self.losses = 0
        self.stale = 0
        self.exchanges = 0
        self.rtt_s = math.nan
        self.rtts = array("d")
        self.last_error: str | None = None
        self.connections = 0
        self._closed = False
        self._delay_s = self.backoff_s[0]
        self._next_attempt = 0.0
        self._client = ModbusTcpClient(host, port=self.port, timeout=self.timeout_s, retries=0)
        self._params = self._client.comm_params

        give_up = time.monotonic() + max(0.0, connect_wait_s)
        while not self._connect(time.perf_counter() + self.timeout_s):
            if time.monotonic() >= give_up:
                self._client.close()
                raise ConnectionError(
                    f"no Modbus TCP server at {host}:{self.port}: {self.last_error}"
                )
            time.sleep(min(0.05, max(0.0, give_up - time.monotonic())))
        self._next_attempt = 0.0
        self._delay_s = self.backoff_s[0]

    @property
    def missed(self) -> int:
        """Exchanges that brought no fresh outputs (the same as :attr:`stale`)."""
        return self.stale

    @property
    def reconnects(self) -> int:
        """Connections made after the first."""
        return max(0, self.connections - 1)

    @classmethod
    def from_url(cls, url: str, tags: Iterable[Tag], **options) -> ModbusLink:
        """The link ``modbus://HOST[:PORT][?word_order=little&device_id=2&timeout_s=0.1]`` names.

        Keyword options override the query's and go to the constructor.
        """
        parts = urlsplit(url)
        if parts.scheme != "modbus" or not parts.hostname:
            raise ValueError(f"expected modbus://HOST[:PORT], got {url!r}")
        kwargs: dict = {}
        casts = {"word_order": str, "device_id": int, "timeout_s": float, "period_s": float,
                 "dead_after": int, "max_gap": int, "connect_wait_s": float}  # fmt: skip
        for key, value in parse_qsl(parts.query, strict_parsing=bool(parts.query)):
            if key not in casts:
                raise ValueError(f"{url}: unknown option {key!r} (known: {', '.join(casts)})")
            kwargs[key] = casts[key](value)
        unknown = sorted(set(options) - _OPTIONS)
        if unknown:
            raise ValueError(f"{url}: options not for a Modbus link: {', '.join(unknown)}")
        kwargs.update(options)
        return cls(tags, parts.hostname, parts.port or DEFAULT_PORT, **kwargs)

    # -- the PlcLink interface ---------------------------------------------------------------

    def exchange(self, t_s: float, inputs: dict[str, float]) -> dict[str, float]:
        """Write the inputs, read the outputs; the last good outputs while the PLC is dead.

        Inputs not given keep the value last sent (0 at first).

        Raises
        ------
        KeyError
            A name that is not an input tag.
        ValueError
            A value that does not fit its tag's type.
        ModbusLinkError
            The PLC refused a request of the plan (ILLEGAL FUNCTION/ADDRESS/VALUE).
        RuntimeError
            After :meth:`close`.

        The returned dict is the link's own: do not modify it.
        """
        if self._closed:
            raise RuntimeError("exchange on a closed ModbusLink")
        self.exchanges += 1
        if not self._input_names.issuperset(inputs):
            bad = sorted(set(inputs) - self._input_names)
            raise KeyError(f"not input tags: {', '.join(bad)}")
        sent = self._sent
        sent.update(inputs)
        payload = [(b.start, b.encode(sent)) for b in self.write_blocks]

        t0 = time.perf_counter()
        deadline = t0 + self.timeout_s
        if self._client.socket is None:
            if t0 < self._next_attempt or not self._connect(deadline):
                return self._stale()
            t0 = time.perf_counter()
        try:
            outputs = self._transfer(payload, deadline)
        except (ModbusException, OSError, _DeadlineError, ValueError) as exc:
            self._fail(exc)
            return self._stale()
        self.rtt_s = time.perf_counter() - t0
        self.rtts.append(self.rtt_s)

        hb = self.heartbeat_tag
        if hb is not None:
            value = outputs[hb]
            if value == self._last_heartbeat:
                if t0 - self._fresh_at < self._grace_s:  # between two scans: not a miss
                    return self._outputs
                self._unchanged += 1
                if self._unchanged >= self.dead_after:
                    self.last_error = f"{hb} stuck at {value:.0f} for {self._unchanged} exchanges"
                    self._set_dead()
                return self._stale()
            self._last_heartbeat = value
            self._unchanged = 0
            self._fresh_at = t0
        self.alive = True
        self._delay_s = self.backoff_s[0]
        self._outputs = outputs
        return outputs

    def close(self) -> None:
        """Close the connection (idempotent); the link takes no more exchanges."""
        self._closed = True
        self._client.close()
        self.alive = False

    def __enter__(self) -> ModbusLink:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- internals ---------------------------------------------------------------------------

    def _transfer(self, payload: list[tuple[int, list[int]]], deadline: float) -> dict[str, float]:
        """All the plan's requests, each with what is left of the budget as its timeout."""
        client, params, dev = self._client, self._params, self.device_id
        for start, regs in payload:
            params.timeout_connect = self._remaining(deadline)
            if len(regs) == 1:
                rr = client.write_register(start, regs[0], device_id=dev)
            else:
                rr = client.write_registers(start, regs, device_id=dev)
            if rr.isError():
                self._refused(rr, "write", start, len(regs))
        outputs: dict[str, float] = {}
        for block in self.read_blocks:
            params.timeout_connect = self._remaining(deadline)
            rr = client.read_holding_registers(block.start, count=block.count, device_id=dev)
            if rr.isError():
                self._refused(rr, "read", block.start, block.count)
            block.decode_into(rr.registers, outputs)
        return outputs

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
            self.last_error = f"connect to {self.host}:{self.port}: {exc}"
            self._backoff()
            return False
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._client.socket = sock
        self.connections += 1
        return True

    def _backoff(self) -> None:
        self._next_attempt = time.perf_counter() + self._delay_s
        self._delay_s = min(2.0 * self._delay_s, self.backoff_s[1])

    def _fail(self, exc: BaseException) -> None:
        self.last_error = f"{type(exc).__name__}: {exc}"
        self._client.close()  # a late answer must not be taken for the next request's
        self._set_dead()
        self._backoff()

    def _set_dead(self) -> None:
        if self.alive:
            self.losses += 1
        self.alive = False

    def _stale(self) -> dict[str, float]:
        self.stale += 1
        return self._outputs

    def rtt_percentiles(self, *q: float) -> list[float]:
        """Percentiles (0..100) of :attr:`rtts`; NaN when empty."""
        data = sorted(self.rtts)
        if not data:
            return [math.nan for _ in q]
        out = []
        for p in q:
            k = (len(data) - 1) * p / 100.0
            lo, hi = math.floor(k), math.ceil(k)
            out.append(data[lo] + (data[hi] - data[lo]) * (k - lo))
        return out
