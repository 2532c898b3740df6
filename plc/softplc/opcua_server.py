"""The soft-PLC's OPC UA server: the I/O image as the variables of a symbol configuration.

An AC500 V3 / CODESYS controller publishes the variables of its symbol
configuration under node ids such as ``ns=4;s=|var|AC500.Application.GVL_IO.x``;
this server publishes one variable per tag at exactly the node id of the tag
file, so a client written against the real controller works unchanged. Inputs
(``to_plc``) are writable, outputs (``from_plc``) read only, each with the
variant type of its IEC type (:data:`VARIANT_TYPES`).

Data path, both ways without polling:

* A client's Write request lands in the address space first (asyncua checks
  access level and variant type there, and answers a refused item with
  BadUserAccessDenied or BadTypeMismatch; it does not check that the value is
  a scalar, so a PreWrite hook makes an array for a tag a type mismatch too).
  A PostWrite hook then sees the whole request with its results and hands the
  accepted input values to the image in one :meth:`IoImage.write_inputs`
  call, so the items of one request reach the task together, with one
  arrival time.
* :meth:`OpcUaServer.sync_outputs`, called by the soft-PLC after each
  publication, reads the image once and writes the values that changed since
  the last call straight into the address space (no request, no session).

Security: endpoints for None and for Basic256Sha256 Sign and SignAndEncrypt by
default (the Aes128Sha256RsaOaep and Aes256Sha256RsaPss ones on request);
``secure=True`` keeps only the SignAndEncrypt ones. The server's certificate and
key are made on first use under ``pki_dir/own``. On a secure channel, the
channel's client certificate must be in the trust list (a folder,
``pki_dir/trusted`` by default, rescanned at each new session, or a list of
files), else the session is refused with BadCertificateUntrusted and the
certificate is saved under ``pki_dir/rejected``; the warning logged names its path and
the ``mv`` into the trusted folder that trusts it from the next session on.
The trust list governs secure channels only: on a channel without security, the
certificate a client names in CreateSession (most stacks but asyncua's send
their application certificate even then) is ignored, as OPC UA Part 4 asks.
With ``users`` set, a user name and password are required and anonymous
sessions are refused. No client is ever given the Admin role, so the access
levels hold for everyone.

Limits: a request message may be at most :data:`MAX_MESSAGE_BYTES` (asyncua's
own default is 100 MB); a bigger one is answered with an Error message
(BadRequestTooLarge) and the connection is closed.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import hmac
import logging
import math
import os
import shlex
import socket
from collections.abc import Callable, Iterable, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

from asyncua import Server, ua
from asyncua.common.callback import CallbackType, ServerItemCallback
from asyncua.common.connection import TransportLimits
from asyncua.common.utils import ServiceError
from asyncua.crypto import uacrypto
from asyncua.crypto.permission_rules import User, UserRole
from cryptography import x509
from cryptography.hazmat.primitives.serialization import Encoding

from dpkit.certs import (
    AppCertificate,
    application_uri,
    config_dir,
    ensure_certificate,
    load_certificate,
    thumbprint,
)
from dpkit.ua_codec import VARIANT_TYPES, node_id, ua_value
from plc.softplc.image import IoImage
from plc.tags import TO_PLC

_log = logging.getLogger(__name__)

DEFAULT_ENDPOINT = "opc.tcp://127.0.0.1:4840/dp"

_P = ua.SecurityPolicyType
SECURITY_POLICIES = {
    "None": _P.NoSecurity,
    "Basic256Sha256,Sign": _P.Basic256Sha256_Sign,
    "Basic256Sha256,SignAndEncrypt": _P.Basic256Sha256_SignAndEncrypt,
    "Aes128Sha256RsaOaep,Sign": _P.Aes128Sha256RsaOaep_Sign,
    "Aes128Sha256RsaOaep,SignAndEncrypt": _P.Aes128Sha256RsaOaep_SignAndEncrypt,
    "Aes256Sha256RsaPss,Sign": _P.Aes256Sha256RsaPss_Sign,
    "Aes256Sha256RsaPss,SignAndEncrypt": _P.Aes256Sha256RsaPss_SignAndEncrypt,
}
"""Endpoint names (``Policy,Mode``) this server can offer."""
DEFAULT_SECURITY = ("None", "Basic256Sha256,Sign", "Basic256Sha256,SignAndEncrypt")
CERT_SUFFIXES = (".der", ".pem", ".crt", ".cer")
MAX_MESSAGE_BYTES = 4 * 1024 * 1024
"""Largest request message taken (a Write of every tag is a few kB)."""
CHUNK_BYTES = 65535
"""Largest message chunk, either way (asyncua's default)."""

Users = Mapping[str, str] | Callable[[str, str], bool]


def security_policies(names: Iterable[str]) -> list[str]:
    """Canonical endpoint names (``Policy,Mode``) for names in any case, ``_`` or ``,``.

    Raises
    ------
    ValueError
        For a name this server does not offer.
    """
    by_key = {k.lower(): k for k in SECURITY_POLICIES}
    out = []
    for name in names:
        key = str(name).replace(" ", "").replace("_", ",").lower()
        if key == "nosecurity":
            key = "none"
        if key not in by_key:
            raise ValueError(
                f"unknown OPC UA security {name!r}; one of {', '.join(SECURITY_POLICIES)}"
            )
        if by_key[key] not in out:
            out.append(by_key[key])
    return out


# -- access ------------------------------------------------------------------------------


class _UserManager:
    """Decides each ActivateSession: every session gets the plain User role, or none.

    asyncua hands it the certificate of the secure channel the session is
    activated on (none on a channel without security), which closes three gaps
    asyncua leaves open:

    * it accepts a secure channel with policy None even when no None endpoint
      is offered (for discovery), and then a session on it: with ``secure``
      set, a session on a channel without a certificate is refused here;
    * its certificate validator sees the certificate named in CreateSession,
      which a client can set to any trusted certificate while its channel runs
      on another: the channel's own certificate is checked against ``trust``;
    * that validator refuses a session on an unsecured channel over the
      certificate the client names there: only a secure channel's certificate
      is checked.

    With ``users`` set, the session also needs a right user name and password.
    """

    def __init__(self, users: Users | None) -> None:
        self.trust: TrustList | None = None
        self.require_secure = False
        if users is None or callable(users):
            self._check = users
        else:
            table = {str(k): str(v).encode() for k, v in dict(users).items()}

            def check(name: str, password: str) -> bool:
                expected = table.get(name)
                # compare in constant time, even for an unknown name
                ok = hmac.compare_digest(expected or b"\0", password.encode())
                return ok and expected is not None

            self._check = check

    def get_user(self, iserver, username=None, password=None, certificate=None) -> User | None:
        if certificate is None or certificate == b"":
            if self.require_secure:
                _log.warning("OPC UA session refused: its secure channel has no security")
                return None
        elif self.trust is not None:
            self.trust.check(uacrypto.x509_from_der(certificate))
        if self._check is None:
            return User(role=UserRole.User, name=username)
        if username is None or not self._check(username, password or ""):
            _log.warning(
                "OPC UA session refused for user %r: wrong user name or password", username
            )
            return None
        return User(role=UserRole.User, name=username)


_NAMED_KEPT = 256
"""Certificates named at CreateSession whose application URI is kept until ActivateSession."""


class TrustList:
    """Client certificates this server accepts, pinned by thumbprint.

    Parameters
    ----------
    sources : iterable of path
        Folders (every ``*.der``/``*.pem``/``*.crt``/``*.cer`` in them, read
        again at each validation so a certificate dropped in takes effect at the
        next session) and single certificate files.
    rejected : path, optional
        Folder where refused certificates are saved (as ``<thumbprint>.der``).
    """

    def __init__(self, sources: Iterable[str | Path], rejected: str | Path | None = None) -> None:
        self.sources = [Path(s) for s in sources]
        self.rejected = Path(rejected) if rejected is not None else None
        self._named: dict[str, str] = {}
        for s in self.sources:
            if not s.exists():
                raise FileNotFoundError(f"OPC UA trust list: {s} does not exist")

    def thumbprints(self) -> set[str]:
        """Thumbprints of the certificates in the list now (unreadable files are skipped)."""
        found = set()
        for source in self.sources:
            files = sorted(source.iterdir()) if source.is_dir() else [source]
            for f in files:
                if f.is_dir() or (source.is_dir() and f.suffix.lower() not in CERT_SUFFIXES):
                    continue
                try:
                    found.add(thumbprint(load_certificate(f)))
                except (OSError, ValueError) as exc:
                    _log.warning("OPC UA trust list: skipping %s (%s)", f, exc)
        return found

    async def __call__(self, cert: x509.Certificate, app: ua.ApplicationDescription) -> None:
        """asyncua's certificate validator hook, at CreateSession: it does not know the
        channel, so it only notes the application URI the client gave with ``cert``;
        :meth:`check` judges the channel's certificate at ActivateSession."""
        named = self._named
        named[thumbprint(cert)] = app.ApplicationUri
        while len(named) > _NAMED_KEPT:
            del named[next(iter(named))]

    def check(self, cert: x509.Certificate) -> None:
        """Judge a secure channel's client certificate: in the list now, valid now, and
        carrying the application URI its CreateSession gave.

        Raises
        ------
        ServiceError
            BadCertificateTimeInvalid, BadCertificateUntrusted (the certificate is then
            kept under ``rejected``) or BadCertificateUriInvalid.
        """
        now = datetime.now(UTC)
        if not cert.not_valid_before_utc <= now <= cert.not_valid_after_utc:
            raise ServiceError(ua.StatusCodes.BadCertificateTimeInvalid)
        tp = thumbprint(cert)
        if tp not in self.thumbprints():
            _log.warning("%s", self.refusal(cert, tp, self._keep_rejected(cert, tp)))
            raise ServiceError(ua.StatusCodes.BadCertificateUntrusted)
        try:
            san = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
            uris = san.get_values_for_type(x509.UniformResourceIdentifier)
        except x509.ExtensionNotFound:
            uris = []
        if self._named.get(tp) not in uris:  # none given with this certificate: refused too
            raise ServiceError(ua.StatusCodes.BadCertificateUriInvalid)

    def refusal(self, cert: x509.Certificate, tp: str, saved: Path | None) -> str:
        """The one line that says a client certificate was refused, where it was saved, and
        the command that trusts it (a move into the first trusted folder)."""
        uri = application_uri(cert) or "no application URI"
        line = f"OPC UA client certificate {tp} ({uri}) is not trusted"
        if saved is None:
            return f"{line}; not saved; add it to the trust list to trust it"
        line += f"; saved as {saved}"
        folder = next((s for s in self.sources if s.is_dir()), None)
        if folder is None:
            return f"{line}; to trust it, add it to the trust list"
        move = shlex.join(["mv", str(saved), f"{folder}{os.sep}"])
        return f"{line}; to trust it, check the thumbprint with its owner, then: {move}"

    def _keep_rejected(self, cert: x509.Certificate, tp: str) -> Path | None:
        """Save a refused certificate under ``rejected``; its path, or None if not saved."""
        if self.rejected is None:
            return None
        path = self.rejected / f"{tp}.der"
        try:
            self.rejected.mkdir(parents=True, exist_ok=True)
            path.write_bytes(cert.public_bytes(Encoding.DER))
        except OSError as exc:
            _log.warning("OPC UA: cannot keep the rejected certificate (%s)", exc)
            return None
        return path


# -- the server ---------------------------------------------------------------------------


class OpcUaServer:
    """An asyncua server publishing an :class:`IoImage`, for an asyncio loop the caller owns.

    >>> server = OpcUaServer(image, "opc.tcp://127.0.0.1:4840/dp")   # doctest: +SKIP
    >>> await server.start()                                         # doctest: +SKIP
    >>> await server.sync_outputs()     # after each task publication  # doctest: +SKIP
    >>> await server.stop()                                          # doctest: +SKIP

    Parameters
    ----------
    image : IoImage
        Its tags become the variables, at their node ids.
    endpoint : str
        ``opc.tcp://host:port/path``; the server binds ``host`` (127.0.0.1 by
        default; ``0.0.0.0`` for every interface).
    security : iterable of str
        Endpoints offered, from :data:`SECURITY_POLICIES`.
    secure : bool
        Offer only the SignAndEncrypt endpoints of ``security``.
    pki_dir : path, optional
        Holds ``own/cert.der`` and ``own/key.pem`` (made on first use),
        ``trusted/`` and ``rejected/``. Default
        ``$XDG_CONFIG_HOME/dp-hil-bench/softplc-pki``.
    trusted : path or iterable of paths, optional
        Trusted client certificates: folders and files. Default ``pki_dir/trusted``.
    trust_dir : path, optional
        One folder of trusted certificates (the same as ``trusted=folder``).
    users : dict or callable, optional
        User name to password, or ``check(user, password) -> bool``. When given,
        anonymous sessions are refused.
    application_uri : str, optional
        For a new server certificate (an existing one keeps its URI).
    namespaces : dict, optional
        Namespace index to URI for the indices the tags use; other indices up
        to the highest are filled with placeholder URIs.
    name : str
        Application name.
    timestamps : bool
        Stamp published values with a source timestamp (the time of the sync).
        asyncua returns stored timestamps whatever a Read asks for, and they
        cost encoding and decoding on every read; False leaves them out.

    Raises
    ------
    ValueError
        For a node id that does not parse, a node id used twice, namespace 0,
        or an unknown or empty security selection.
    """

    def __init__(
        self,
        image: IoImage,
        endpoint: str = DEFAULT_ENDPOINT,
        *,
        security: Iterable[str] = DEFAULT_SECURITY,
        secure: bool = False,
        pki_dir: str | Path | None = None,
        trusted: str | Path | Iterable[str | Path] | None = None,
        trust_dir: str | Path | None = None,
        users: Users | None = None,
        application_uri: str | None = None,
        namespaces: Mapping[int, str] | None = None,
        name: str = "DP soft-PLC",
        timestamps: bool = True,
    ) -> None:
        url = urlparse(endpoint)
        if url.scheme != "opc.tcp" or not url.hostname:
            raise ValueError(f"OPC UA endpoint {endpoint!r}: expected opc.tcp://host:port/path")
        self.image = image
        self.endpoint = endpoint
        self.host = url.hostname
        self.port = url.port or 4840
        self.name = name
        self.timestamps = timestamps
        policies = security_policies(security)
        if secure:
            policies = [p for p in policies if p.endswith(",SignAndEncrypt")]
        if not policies:
            raise ValueError(
                "OPC UA server: no endpoint left to offer (secure=True keeps SignAndEncrypt only)"
            )
        self.policies = policies
        self.secure = secure
        self.pki_dir = Path(pki_dir) if pki_dir is not None else config_dir("softplc-pki")
        if trust_dir is not None:
            if trusted is not None:
                raise ValueError("give trusted or trust_dir, not both")
            trusted = trust_dir
        if trusted is None:
            self._trusted_sources: list[Path] | None = None
        elif isinstance(trusted, str | Path):
            self._trusted_sources = [Path(trusted)]
        else:
            self._trusted_sources = [Path(t) for t in trusted]
        self._users = users
        host = socket.gethostname()
        self.application_uri = application_uri or f"urn:{host}:dp-hil-bench:softplc"
        self.certificate: AppCertificate | None = None

        self._vars: list[tuple[str, ua.NodeId, ua.VariantType, Callable[[Any], Any]]] = []
        self._inputs: dict[ua.NodeId, str] = {}
        seen: dict[ua.NodeId, str] = {}
        for tag in image.tags.values():
            nid = node_id(tag)
            if nid.NamespaceIndex == 0:
                raise ValueError(
                    f"tag {tag.tag}: node id {tag.opcua} is in namespace 0 (OPC UA's own)"
                )
            if nid in seen:
                raise ValueError(f"tag {tag.tag}: node id {tag.opcua} is also tag {seen[nid]}'s")
            seen[nid] = tag.tag
            vt = VARIANT_TYPES[tag.iec_type]
            self._vars.append((tag.tag, nid, vt, ua_value(tag.iec_type)))
            if tag.direction == TO_PLC:
                self._inputs[nid] = tag.tag
        self._names = [v[0] for v in self._vars]
        self._nodes = frozenset(seen)
        self._namespaces = dict(namespaces or {})
        self._server: Server | None = None
        self._clock: asyncio.Task | None = None
        self._shown: dict[str, Any] = {}
        self.writes = 0
        """Client Write requests that changed inputs."""

    # -- life cycle

    @property
    def url(self) -> str:
        """The endpoint URL, with the port actually bound."""
        path = urlparse(self.endpoint).path
        return f"opc.tcp://{self.host}:{self.port}{path}"

    @property
    def running(self) -> bool:
        return self._server is not None

    async def start(self) -> None:
        """Build the address space and listen (a stopped server can be started again)."""
        if self._server is not None:
            raise RuntimeError("OPC UA server already started")
        users = _UserManager(self._users)
        users.require_secure = "None" not in self.policies
        server = Server(user_manager=users)
        server.limits = TransportLimits(
            max_recv_buffer=CHUNK_BYTES,
            max_send_buffer=CHUNK_BYTES,
            max_chunk_count=math.ceil(MAX_MESSAGE_BYTES / CHUNK_BYTES),
            max_message_size=MAX_MESSAGE_BYTES,
        )
        await server.init()
        # asyncua's own clock task makes stop() wait up to a second; ours is cancelled
        server.disable_clock()
        server.set_endpoint(self.endpoint)
        server.set_server_name(self.name)
        server.set_security_policy([SECURITY_POLICIES[p] for p in self.policies])
        tokens = (
            [ua.UserNameIdentityToken] if self._users is not None else [ua.AnonymousIdentityToken]
        )
        server.set_identity_tokens(tokens)
        uri = self.application_uri
        if any(p != "None" for p in self.policies):
            own = self.pki_dir / "own"
            loop = asyncio.get_running_loop()
            # key generation takes a moment: not in the loop's thread
            self.certificate = cert = await loop.run_in_executor(
                None,
                lambda: ensure_certificate(
                    own / "cert.der", own / "key.pem", uri, self.name, server=True, client=True
                ),
            )
            uri = cert.application_uri
            # as bytes: asyncua tells PEM from DER by the file name only
            await server.load_certificate(cert.certificate.public_bytes(Encoding.DER))
            await server.load_private_key(cert.key_path.read_bytes(), format="pem")
            sources = self._trusted_sources
            if sources is None:
                (self.pki_dir / "trusted").mkdir(parents=True, exist_ok=True)
                sources = [self.pki_dir / "trusted"]
            users.trust = trust = TrustList(sources, self.pki_dir / "rejected")
            server.set_certificate_validator(trust)
        await server.set_application_uri(uri)
        await self._build(server)
        server.subscribe_server_callback(CallbackType.PreWrite, self._refuse_arrays)
        server.subscribe_server_callback(CallbackType.PostWrite, self._on_write)
        await server.start()
        if server.bserver is not None:
            self.port = server.bserver.port
        self._server = server
        self._clock = asyncio.create_task(_run_clock(server))
        _log.info("OPC UA server on %s (%s)", self.url, "; ".join(self.policies))

    async def stop(self) -> None:
        """Close every session and stop listening."""
        server, self._server = self._server, None
        if server is not None:
            clock, self._clock = self._clock, None
            if clock is not None:
                clock.cancel()
                with contextlib.suppress(asyncio.CancelledError):
                    await clock
            await server.stop()

    async def __aenter__(self) -> OpcUaServer:
        await self.start()
        return self

    async def __aexit__(self, *exc) -> None:
        await self.stop()

    async def _build(self, server: Server) -> None:
        uris = await server.get_namespace_array()
        wanted = {nid.NamespaceIndex for _, nid, _, _ in self._vars}
        for idx in range(len(uris), max(wanted, default=0) + 1):
            uri = self._namespaces.get(idx, f"urn:dp-hil-bench:softplc:ns{idx}")
            got = await server.register_namespace(uri)
            if got != idx:
                raise ValueError(f"OPC UA namespace {uri!r} is already index {got}, wanted {idx}")
        tags = self.image.tags
        values = self.image.read(self._names)
        root_ns = min(wanted, default=1)
        root = await server.nodes.objects.add_folder(root_ns, self.name)
        folders: dict[tuple[int, str], Any] = {}
        for name, nid, vt, conv in self._vars:
            group, _, leaf = name.rpartition(".")
            key = (nid.NamespaceIndex, group or "Globals")
            if key not in folders:
                folders[key] = await root.add_folder(key[0], key[1])
            value = conv(values[name])
            var = await folders[key].add_variable(
                nid, ua.QualifiedName(leaf, nid.NamespaceIndex), value, varianttype=vt
            )
            if tags[name].unit:
                await var.write_attribute(
                    ua.AttributeIds.Description,
                    ua.DataValue(ua.Variant(ua.LocalizedText(f"{name} [{tags[name].unit}]"))),
                )
            if nid in self._inputs:
                await var.set_writable()
            self._shown[name] = value

    # -- data path

    def _refuse_arrays(self, event: ServerItemCallback, _dispatcher: Any) -> None:
        """PreWrite: an array (or matrix) for a tag's scalar is a type mismatch.

        asyncua compares variant types only, so ``[1.0, 2.0]`` as Float would land in
        a REAL's node. Its value becomes a Null variant here, which asyncua then
        refuses with BadTypeMismatch, as for any other type.
        """
        if not event.is_external:
            return
        for item in event.request_params.NodesToWrite:
            if item.AttributeId != ua.AttributeIds.Value or item.NodeId not in self._nodes:
                continue
            dv = item.Value
            v = dv.Value if dv is not None else None
            if v is None or (dv.StatusCode is not None and dv.StatusCode.is_bad()):
                continue  # no value, or a null write (its value is ignored)
            if v.is_array or v.Dimensions or isinstance(v.Value, list | tuple):
                item.Value = dataclasses.replace(dv, Value=ua.Variant(None, ua.VariantType.Null))

    def _on_write(self, event: ServerItemCallback, _dispatcher: Any) -> None:
        """PostWrite: the accepted input items of one client request go to the image at once."""
        if not event.is_external:
            return
        values: dict[str, float] = {}
        for item, status in zip(
            event.request_params.NodesToWrite, event.response_params, strict=False
        ):
            if item.AttributeId != ua.AttributeIds.Value or not status.is_good():
                continue
            name = self._inputs.get(item.NodeId)
            if name is None:
                continue
            variant = item.Value.Value if item.Value is not None else None
            if variant is None or variant.Value is None:
                # a null write (bad status in the DataValue): the image keeps its
                # value, and the next sync puts it back into the node
                self._shown[name] = None
                continue
            self._shown[name] = variant.Value
            values[name] = float(variant.Value)
        if values:
            self.image.write_inputs(values)
            self.writes += 1

    async def sync_outputs(self) -> int:
        """Write the image's changed values into the address space; returns how many.

        Outputs as the task published them; inputs too when they came in by another
        path (Modbus), so an OPC UA client sees what the program sees. Values are
        stamped with the time of this call (source timestamp) unless ``timestamps``
        is off.
        """
        server = self._server
        if server is None:
            return 0
        values = self.image.read(self._names)
        shown = self._shown
        changed = []
        for name, nid, vt, conv in self._vars:
            x = conv(values[name])
            old = shown[name]
            if x != old or type(x) is not type(old):
                shown[name] = x
                changed.append((name, nid, vt, x))
        if not changed:
            return 0
        now = datetime.now(UTC) if self.timestamps else None
        aspace = server.iserver.aspace
        value_attr = ua.AttributeIds.Value
        for name, nid, vt, x in changed:
            if shown[name] is not x:
                continue  # a client wrote this input meanwhile: its value stands
            dv = ua.DataValue(ua.Variant(x, vt), SourceTimestamp=now)
            await aspace.write_attribute_value(nid, value_attr, dv)
        return len(changed)


async def _run_clock(server: Server) -> None:
    """ServerStatus.CurrentTime, once a second, as asyncua's clock would."""
    status_node = server.get_node(ua.NodeId(ua.ObjectIds.Server_ServerStatus))
    time_node = server.get_node(ua.NodeId(ua.ObjectIds.Server_ServerStatus_CurrentTime))
    while True:
        now = datetime.now(UTC)
        status = await status_node.read_value()
        if status is not None:
            status.CurrentTime = now
            await status_node.write_value(status)
        await time_node.write_value(now)
        await asyncio.sleep(1.0)
