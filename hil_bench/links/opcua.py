"""OPC UA link: the bench's synchronous loop against a PLC's OPC UA server.

asyncua is asynchronous and the bench loop is not, so the link owns an asyncio
loop in a daemon thread and hands it one coroutine per :meth:`OpcUaLink.exchange_frame`:
one Write request carrying the whole input frame and one Read request for every output,
sent back to back on the one secure channel (the Read goes out while the Write
is in flight; the server answers them in order). Requests are built once at
connect and only their values change, without timestamps (some PLCs refuse
writes that carry a source timestamp). The Write's items are the input frame's slots
in order, the Read's the output frame's (:mod:`plc.frames`).

The link keeps the transport; what an exchange says about the PLC (a miss, a lost PLC,
the backoff, round trips) is its :class:`~hil_bench.links.base.LinkHealth`'s. A late
answer is a miss on a connection that stays (asyncua drops the answer when it comes). A
broken transport is dropped at once, and so is a silent one once the PLC is lost; a
background task then reconnects, pausing as the health's backoff says, so an exchange
while the link is down costs no network time at all. A heartbeat that freezes on a live
connection leaves the connection alone: the PLC is alive again when the heartbeat moves.
The PLC's heartbeat must therefore advance at least once per exchange period (pass the
PLC's cycle as ``period_s`` if it is the longer).
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import logging
import math
import threading
import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any
from urllib.parse import parse_qsl, unquote, urlparse

import numpy as np
from asyncua import Client, ua
from asyncua.crypto import security_policies
from asyncua.crypto.uacrypto import CertProperties
from cryptography.hazmat.primitives.serialization import Encoding

from dpkit.certs import load_certificate
from dpkit.ua_codec import VARIANT_TYPES, node_id, ua_value
from hil_bench.certs import AppCertificate, ensure_client_certificate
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
from plc.tags import FROM_PLC, TO_PLC, Tag

_log = logging.getLogger(__name__)

MODES = {
    "sign": ua.MessageSecurityMode.Sign,
    "signandencrypt": ua.MessageSecurityMode.SignAndEncrypt,
}
POLICIES = {
    "basic256sha256": security_policies.SecurityPolicyBasic256Sha256,
    "aes128sha256rsaoaep": security_policies.SecurityPolicyAes128Sha256RsaOaep,
    "aes256sha256rsapss": security_policies.SecurityPolicyAes256Sha256RsaPss,
}
SCENARIO_OPTIONS = {
    "security": "security",
    "certificate": "cert_path",
    "private_key": "key_path",
    "server_certificate": "server_cert",
    "username": "username",
    "password": "password",
}
"""A scenario's ``link:`` keys and the link's parameters they set."""
LIBRARY_PROBE_S = 10.0
"""asyncua's own keep-alive: it reads the server state this often and, if that read takes
longer than this, drops the connection by itself. Far apart and patient, so that the link's
health, not the library, judges a late PLC; it still keeps an idle session open."""
_GRACE_S = 0.05
"""Beyond ``timeout_s``, how long the caller waits for the loop thread itself."""
_HINTS = {
    "BadCertificateUntrusted": "the server does not trust this client's certificate {cert}; "
    "add it to the server's trust list",
    "BadCertificateUriInvalid": "the certificate's URI differs from the client's application URI",
    "BadCertificateTimeInvalid": "a certificate is expired or not yet valid",
    "BadUserAccessDenied": "user name or password refused",
    "BadIdentityTokenRejected": "the server wants another kind of login (user name and password?)",
    "BadIdentityTokenInvalid": "the server could not read the login",
    "BadSecurityPolicyRejected": "the server does not offer this security ({security})",
    "BadSecurityChecksFailed": "the secure channel was refused ({security})",
}


class OpcUaLinkError(LinkError):
    """The link could not be set up: nothing listening, refused, or the server disagrees."""


class OpcUaNodeError(OpcUaLinkError):
    """Tags whose node ids the server lacks, or whose nodes do not fit the tag."""


def parse_security(security: str | None) -> tuple[type, ua.MessageSecurityMode] | None:
    """``"Basic256Sha256,SignAndEncrypt"`` (or ``...,Sign``) to asyncua's policy and mode.

    ``None``, ``""`` and ``"None"`` mean no security.

    Raises
    ------
    ValueError
        For anything else.
    """
    if security is None or security.strip().lower() in ("", "none"):
        return None
    parts = [p.strip().lower() for p in security.replace("_", ",").split(",")]
    if len(parts) != 2 or parts[0] not in POLICIES or parts[1] not in MODES:
        raise ValueError(
            f"OPC UA security {security!r}: expected Policy,Mode with Policy one of "
            "Basic256Sha256, Aes128Sha256RsaOaep, Aes256Sha256RsaPss "
            "and Mode Sign or SignAndEncrypt"
        )
    return POLICIES[parts[0]], MODES[parts[1]]


class OpcUaLink(NamedExchange):
    """A :class:`~hil_bench.links.base.PlcLink` over OPC UA, for a synchronous caller.

    Parameters
    ----------
    tags : iterable of Tag
        ``to_plc`` tags are written, ``from_plc`` ones read, at their ``opcua`` node ids.
    url : str
        ``opc.tcp://host:port/path``.
    security : str, optional
        ``"Basic256Sha256,SignAndEncrypt"``, ``"Basic256Sha256,Sign"`` (or an Aes
        policy); None for none.
    cert_path, key_path : path, optional
        Client certificate (DER or PEM) and key (PEM), made there if missing;
        default under ``pki_dir``.
    pki_dir : path, optional
        Default :func:`hil_bench.certs.client_pki_dir`.
    username, password : str, optional
        User login; anonymous without.
    server_cert : path, optional
        Pin the server's certificate; without it the one the server shows is taken.
    timeout_s : float, optional
        Budget of one exchange; default ``period_s``.
    period_s : float
        The caller's exchange period.
    heartbeat_tag : str or None
        Output that the PLC advances every scan; by default the tag whose role is
        ``plc_heartbeat`` (none if no tag has it). None to go without.
    miss_limit : int
        Misses in a row that lose the PLC (:class:`~hil_bench.links.base.LinkHealth`).
    connect_timeout_s : float
        Budget of each request while connecting.
    backoff_s : (float, float)
        First and longest pause between reconnect attempts; it doubles.
    application_uri : str, optional
        For a new client certificate (an existing one keeps its URI).

    Attributes
    ----------
    layout : FrameLayout
        The frames it takes and gives (:meth:`exchange_frame`).
    health : LinkHealth
        Whether the PLC is there, misses, losses, round trips, the last error.
    refused_writes : int
        Input items the server refused (each exchange counts each).
    bad_reads : int
        Output items read with a bad status (the last good value stands).

    Raises
    ------
    OpcUaLinkError
        If the first connection fails, saying why.
    OpcUaNodeError
        Naming each tag whose node is missing, of another data type, or (inputs) not writable.
    ValueError
        For a bad URL, security string or heartbeat tag.
    """

    def __init__(
        self,
        tags: Iterable[Tag],
        url: str,
        *,
        security: str | None = None,
        cert_path: str | Path | None = None,
        key_path: str | Path | None = None,
        pki_dir: str | Path | None = None,
        username: str | None = None,
        password: str | None = None,
        server_cert: str | Path | None = None,
        timeout_s: float | None = None,
        period_s: float = 0.05,
        heartbeat_tag: str | None = FROM_ROLES,
        miss_limit: int = MISS_LIMIT,
        connect_timeout_s: float = 5.0,
        backoff_s: tuple[float, float] = BACKOFF_S,
        application_uri: str | None = None,
    ) -> None:
        parts = urlparse(url)
        if parts.scheme != "opc.tcp" or not parts.hostname:
            raise ValueError(f"OPC UA link: {url!r} is not opc.tcp://host:port/path")
        self.url = f"opc.tcp://{parts.hostname}:{parts.port or 4840}{parts.path}"
        self.tags = list(tags)
        self.layout = FrameLayout(self.tags)
        ins = [t for t in self.tags if t.direction == TO_PLC]  # the frames' order
        outs = [t for t in self.tags if t.direction == FROM_PLC]
        self._ins = [(t, node_id(t), VARIANT_TYPES[t.iec_type], ua_value(t.iec_type)) for t in ins]
        self._outs = [(t, node_id(t)) for t in outs]
        self.heartbeat_tag = heartbeat_of(self.tags, heartbeat_tag)
        self._hb_slot = None if self.heartbeat_tag is None else (
            self.layout.output_slot[self.heartbeat_tag])  # fmt: skip
        self.timeout_s = timeout_s if timeout_s is not None else period_s
        self.health = LinkHealth(period_s, self.timeout_s, miss_limit, backoff_s)
        self.connect_timeout_s = connect_timeout_s
        self.security = security
        self._security = parse_security(security)
        self.username, self._password = username, password
        self.certificate: AppCertificate | None = None
        self._server_der: bytes | None = None
        self._app_uri = application_uri
        if self._security is not None:
            self.certificate = ensure_client_certificate(
                cert_path, key_path, pki_dir, application_uri
            )
            self._app_uri = self.certificate.application_uri
            if server_cert is not None:
                self._server_der = load_certificate(server_cert).public_bytes(Encoding.DER)

        self.refused_writes = 0
        self.bad_reads = 0
        self._sent = self.layout.input_frame()  # the inputs last sent
        self._outputs = np.zeros(len(self.layout.outputs))  # as read, the last good per item
        self._good = self._outputs.copy()  # the last fresh outputs
        self._write = ua.WriteParameters()
        self._write.NodesToWrite = [
            ua.WriteValue(NodeId=nid, AttributeId=ua.AttributeIds.Value)
            for _, nid, _, _ in self._ins
        ]
        self._read = ua.ReadParameters()
        self._read.TimestampsToReturn = ua.TimestampsToReturn.Neither
        self._read.NodesToRead = [
            ua.ReadValueId(NodeId=nid, AttributeId=ua.AttributeIds.Value) for _, nid in self._outs
        ]
        self._client: Client | None = None
        self._connected = False
        self._closed = False
        self._reconnect_task: asyncio.Task | None = None

        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(
            target=self._loop.run_forever, name="opcua-link", daemon=True
        )
        self._thread.start()
        try:
            client, values = self._call(self._open(), 4 * connect_timeout_s + 1.0)
        except BaseException as exc:
            self._closed = True
            self._stop_loop()
            if isinstance(exc, OpcUaLinkError | ValueError):
                raise
            raise OpcUaLinkError(self._explain(exc)) from exc
        for k, name in enumerate(self.layout.inputs):  # until sent, the PLC's own values
            self._sent[k] = values.get(name, 0.0)
        self.health.connected()
        self._take_outputs(values)
        self._good = self._outputs.copy()
        self._client = client
        self._connected = True

    def _take_outputs(self, values: dict[str, float]) -> None:
        """Outputs as read at connect; the heartbeat's value there is the baseline."""
        for k, name in enumerate(self.layout.outputs):
            if name in values:
                self._outputs[k] = values[name]
        self.health.baseline(time.perf_counter(), self._beat())

    def _beat(self) -> float | None:
        """The PLC heartbeat as last read (None without one)."""
        return None if self._hb_slot is None else float(self._outputs[self._hb_slot])

    # -- the exchange

    def exchange_frame(self, t_s: float, inputs: np.ndarray, layout: FrameLayout) -> np.ndarray:
        """Write the input frame, read every output: one request each; the output frame
        (the link's own: do not modify it; fresh outputs are a new array). While the peer
        is dead, the last good outputs at once.

        Raises
        ------
        ValueError
            For a ``layout`` that is not the link's tags'.
        """
        if self._closed:
            raise RuntimeError("OPC UA link is closed")
        self.check_layout(layout)
        self._sent[:] = inputs
        health = self.health
        health.exchanges += 1
        if not self._connected:
            health.miss()
            return self._good
        for (_, _, vt, conv), item, v in zip(self._ins, self._write.NodesToWrite,
                                             inputs.tolist(), strict=True):  # fmt: skip
            item.Value = ua.DataValue(ua.Variant(conv(v), vt))
        t0 = time.perf_counter()
        fut = asyncio.run_coroutine_threadsafe(self._roundtrip(), self._loop)
        try:
            written, results = fut.result(self.timeout_s + _GRACE_S)
        except concurrent.futures.TimeoutError:
            fut.cancel()
            return self._miss(f"no answer within {self.timeout_s:g} s", transport=False)
        except (ConnectionError, OSError) as exc:
            return self._miss(f"connection lost: {exc!r}", transport=True)
        except Exception as exc:
            return self._miss(self._explain(exc), transport=False)
        rtt = time.perf_counter() - t0
        for status in written:
            if status.value and status.is_bad():
                self.refused_writes += 1
                health.last_error = f"write refused: {status.name}"
        outputs = self._outputs
        for k, dv in zip(range(len(outputs)), results, strict=True):
            if dv.StatusCode.is_bad() or dv.Value is None or dv.Value.Value is None:
                self.bad_reads += 1
            else:
                outputs[k] = float(dv.Value.Value)
        if health.answered(t0, rtt, self._beat()):
            self._good = outputs.copy()
        return self._good

    def _miss(self, error: str, transport: bool) -> np.ndarray:
        """A failed exchange: a miss; the connection is replaced now if ``transport`` says
        it is gone, or once the miss has lost the PLC (a silent connection)."""
        if self.health.miss(error) or transport:
            self._drop_and_reconnect()
        return self._good

    def _drop_and_reconnect(self) -> None:
        if not self._connected:
            return
        self._connected = False
        self._loop.call_soon_threadsafe(self._start_reconnect)

    async def _roundtrip(self) -> tuple[list[ua.StatusCode], list[ua.DataValue]]:
        client = self._client
        if client is None:
            raise ConnectionError("not connected")
        uaclient = client.uaclient
        async with asyncio.timeout(self.timeout_s):
            read = asyncio.ensure_future(uaclient.read(self._read))
            try:
                written = await uaclient.write(self._write)
            except BaseException:
                read.cancel()
                read.add_done_callback(_swallow)
                raise
            return written, await read

    # -- connecting

    async def _open(self) -> tuple[Client, dict[str, float]]:
        """Connect, log in, check every tag's node: the client, and the values read."""
        client = Client(
            self.url, timeout=self.connect_timeout_s, watchdog_intervall=LIBRARY_PROBE_S
        )
        client.name = client.description = "DP HIL bench"
        client.product_uri = "urn:dp-hil-bench:bench"
        client.session_timeout = 60_000  # ms: a vanished bench's session goes within a minute
        if self._app_uri:
            client.application_uri = self._app_uri
        if self.username is not None:
            client.set_user(self.username)
            client.set_password(self._password or "")
        if self._security is not None:
            policy, mode = self._security
            cert = self.certificate
            await client.set_security(
                policy,
                cert.certificate.public_bytes(Encoding.DER),
                CertProperties(cert.key_path.read_bytes(), extension="pem"),
                server_certificate=self._server_der,
                mode=mode,
            )
        await client.connect()
        try:
            values = await self._check_nodes(client)
        except BaseException:
            await _close_client(client, polite=True)
            raise
        return client, values

    async def _check_nodes(self, client: Client) -> dict[str, float]:
        """One Read of every node's data type, value and (inputs) user access level.

        Raises
        ------
        OpcUaNodeError
            Naming every tag that does not fit.
        """
        entries: list[tuple[Tag, ua.NodeId, ua.VariantType | None]] = [
            (t, nid, vt) for t, nid, vt, _ in self._ins
        ] + [(t, nid, VARIANT_TYPES[t.iec_type]) for t, nid in self._outs]
        params = ua.ReadParameters()
        params.TimestampsToReturn = ua.TimestampsToReturn.Neither
        attrs = (ua.AttributeIds.DataType, ua.AttributeIds.Value, ua.AttributeIds.UserAccessLevel)
        for _, nid, _ in entries:
            for attr in attrs:
                params.NodesToRead.append(ua.ReadValueId(NodeId=nid, AttributeId=attr))
        res = await client.uaclient.read(params)
        problems = []
        n_in = len(self._ins)
        values: dict[str, float] = {}
        for k, (tag, _, vt) in enumerate(entries):
            dtype, value, access = res[3 * k : 3 * k + 3]
            where = f"tag {tag.tag} (node {tag.opcua})"
            if dtype.StatusCode.is_bad():
                unknown = dtype.StatusCode.value == ua.StatusCodes.BadNodeIdUnknown
                why = "the server has no such node" if unknown else dtype.StatusCode.name
                problems.append(f"{where}: {why}")
                continue
            dt = dtype.Value.Value if dtype.Value is not None else None
            if (
                isinstance(dt, ua.NodeId)
                and dt.NamespaceIndex == 0
                and isinstance(dt.Identifier, int)
                and dt.Identifier <= 25
                and dt.Identifier != vt.value
            ):
                problems.append(
                    f"{where}: data type {ua.VariantType(dt.Identifier).name} on the server, "
                    f"{tag.iec_type} ({vt.name}) in the tag file"
                )
                continue
            if k < n_in:
                level = access.Value.Value if access.Value is not None else None
                if not isinstance(level, int) or not level & ua.AccessLevel.CurrentWrite.mask:
                    problems.append(f"{where}: not writable for this user")
                    continue
            if (
                not value.StatusCode.is_bad()
                and value.Value is not None
                and value.Value.Value is not None
            ):
                with contextlib.suppress(TypeError, ValueError):
                    values[tag.tag] = float(value.Value.Value)
        if problems:
            raise OpcUaNodeError(f"OPC UA {self.url}: " + "; ".join(problems))
        return values

    def _start_reconnect(self) -> None:
        """In the loop: unless already at it, drop the client and reconnect in the background."""
        if self._closed or (self._reconnect_task is not None and not self._reconnect_task.done()):
            return
        self._reconnect_task = self._loop.create_task(self._reconnect())

    async def _reconnect(self) -> None:
        old, self._client = self._client, None
        if old is not None:
            await _close_client(old, polite=False)
        health = self.health
        while not self._closed:
            try:
                client, values = await asyncio.wait_for(self._open(), 4 * self.connect_timeout_s)
            except asyncio.CancelledError:
                raise
            except Exception as exc:
                error = f"reconnect: {self._explain(exc)}"
                delay = health.connect_failed(time.perf_counter(), error)
                _log.debug("OPC UA link %s: %s; next try in %.2f s", self.url, error, delay)
                await asyncio.sleep(delay)
                continue
            health.connected()
            self._take_outputs(values)
            self._client = client
            self._connected = True
            _log.info("OPC UA link %s reconnected", self.url)
            return

    def _explain(self, exc: BaseException) -> str:
        if isinstance(exc, ua.UaStatusCodeError):
            name = ua.StatusCode(exc.code).name
            hint = _HINTS.get(name, "")
            cert = self.certificate.cert_path if self.certificate else None
            hint = hint.format(cert=cert, security=self.security)
            return f"OPC UA {self.url}: refused with {name}" + (f": {hint}" if hint else "")
        if isinstance(exc, ConnectionRefusedError):
            return f"OPC UA {self.url}: nothing listening there"
        if isinstance(exc, ConnectionError):  # it took the connection, then dropped it
            return (f"OPC UA {self.url}: the connection closed with no OPC UA answer (another "
                    f"protocol's port, Modbus's?): {exc!r}")  # fmt: skip
        if isinstance(exc, TimeoutError | asyncio.TimeoutError):
            return f"OPC UA {self.url}: no answer in time"
        if isinstance(exc, ua.UaError) and "No matching endpoints" in str(exc):
            return f"OPC UA {self.url}: the server offers no endpoint with security {self.security}"
        return f"OPC UA {self.url}: {exc!r}"

    def read_all(self) -> tuple[dict[str, float], float]:
        """Read every tag once and write nothing: ({tag: value}, round trip in s).

        Raises
        ------
        OpcUaLinkError
            If the link is down or the read fails.
        """
        if not self._connected:
            raise OpcUaLinkError(f"OPC UA {self.url}: not connected")
        try:
            return self._call(self._read_all(), self.connect_timeout_s + 1.0)
        except Exception as exc:
            raise OpcUaLinkError(self._explain(exc)) from None

    async def _read_all(self) -> tuple[dict[str, float], float]:
        tags = [t for t, *_ in self._ins] + [t for t, _ in self._outs]
        params = ua.ReadParameters()
        params.TimestampsToReturn = ua.TimestampsToReturn.Neither
        params.NodesToRead = [
            ua.ReadValueId(NodeId=nid, AttributeId=ua.AttributeIds.Value)
            for nid in [nid for _, nid, *_ in self._ins] + [nid for _, nid in self._outs]
        ]
        start = time.perf_counter()
        results = await self._client.uaclient.read(params)
        rtt = time.perf_counter() - start
        values = {}
        for tag, dv in zip(tags, results, strict=True):
            ok = not dv.StatusCode.is_bad() and dv.Value is not None and dv.Value.Value is not None
            values[tag.tag] = float(dv.Value.Value) if ok else math.nan
        return values, rtt

    @classmethod
    def from_url(cls, url: str, tags: Iterable[Tag], **options: Any) -> OpcUaLink:
        """See the module's :func:`from_url`."""
        return from_url(url, tags, **options)

    # -- life cycle

    def _call(self, coro, timeout: float):
        return asyncio.run_coroutine_threadsafe(coro, self._loop).result(timeout)

    def close(self) -> None:
        """Close the session and stop the loop thread (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self._connected = False
        self.health.alive = False
        with contextlib.suppress(Exception):
            self._call(self._shutdown(), 2.0)
        self._stop_loop()

    async def _shutdown(self) -> None:
        task = self._reconnect_task
        if task is not None and not task.done():
            task.cancel()
            with contextlib.suppress(BaseException):
                await task
        client, self._client = self._client, None
        if client is not None:
            await _close_client(client, polite=True)

    def _stop_loop(self) -> None:
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(timeout=2.0)
        if not self._thread.is_alive():
            self._loop.close()

    def __enter__(self) -> OpcUaLink:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            if not self._closed:
                self.close()


def _swallow(fut: asyncio.Future) -> None:
    if not fut.cancelled():
        fut.exception()


async def _close_client(client: Client, polite: bool) -> None:
    """End a client: its background tasks, then (``polite``) its session and channel, its socket."""
    with contextlib.suppress(Exception):
        await asyncio.wait_for(client.close_session(), 1.0 if polite else 0.2)
    if polite:
        with contextlib.suppress(Exception):
            await asyncio.wait_for(client.close_secure_channel(), 1.0)
    with contextlib.suppress(Exception):
        client.disconnect_socket()


def from_url(url: str, tags: Iterable[Tag], **options: Any) -> OpcUaLink:
    """An :class:`OpcUaLink` for ``opc.tcp://[user[:password]@]host:port/path[?option=value&...]``.

    Query options: ``security``, ``cert_path``, ``key_path``, ``pki_dir``,
    ``server_cert``, ``heartbeat_tag`` (empty for none), ``timeout_s``,
    ``period_s``, ``connect_timeout_s``, ``miss_limit``. Keyword options win over
    the URL's.
    """
    parts = urlparse(url)
    if parts.scheme != "opc.tcp":
        raise ValueError(f"not an OPC UA URL: {url!r}")
    opts: dict[str, Any] = {}
    floats = {"timeout_s", "period_s", "connect_timeout_s"}
    known = floats | {"security", "cert_path", "key_path", "pki_dir", "server_cert",
                      "heartbeat_tag", "miss_limit"}  # fmt: skip
    for key, value in parse_qsl(parts.query, keep_blank_values=True):
        if key not in known:
            raise ValueError(f"OPC UA URL {url!r}: unknown option {key!r}")
        if key in floats:
            opts[key] = float(value)
        elif key == "miss_limit":
            opts[key] = int(value)
        elif key == "heartbeat_tag":
            opts[key] = value or None
        else:
            opts[key] = value
    if parts.username:
        opts["username"] = unquote(parts.username)
        if parts.password is not None:
            opts["password"] = unquote(parts.password)
    opts.update(options)
    host = parts.hostname or ""
    clean = f"opc.tcp://{host}:{parts.port or 4840}{parts.path}"
    return OpcUaLink(tags, clean, **opts)


def open_link(url: str, tags: list[Tag], options: Mapping[str, Any]) -> OpcUaLink:
    """The link of ``opc.tcp://`` URLs (see :data:`hil_bench.links.SCHEMES`): takes the
    security and login of a scenario's ``link:`` options, and the common options."""
    kwargs = {SCENARIO_OPTIONS[k]: v for k, v in options.items() if k in SCENARIO_OPTIONS}
    kwargs.update((k, options[k]) for k in COMMON_OPTIONS if k in options)
    return from_url(url, tags, **kwargs)
