"""OPC UA application instance certificates: made on first use, kept on disk.

An OPC UA application proves who it is with an X.509 certificate whose subject
alternative name carries its application URI (OPC 10000-6 §6.2.2). Both ends of
the bench need one for the signed and encrypted endpoints: the soft-PLC's
server and the bench's client. :func:`ensure_certificate` loads a pair if it is
there and makes a self-signed one (RSA 2048, SHA-256, as Basic256Sha256 and the
Aes policies require) if it is not. The private key is written PEM (PKCS#8),
unencrypted, readable by the owner only; the certificate DER.

Nothing here imports the bench: the soft-PLC uses it, and ``hil_bench.certs``
builds the client's defaults on it.
"""

from __future__ import annotations

import datetime
import hashlib
import ipaddress
import os
import socket
from dataclasses import dataclass
from pathlib import Path

from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import rsa
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

APP_DIR = "dp-hil-bench"
KEY_BITS = 2048
"""RSA key length: the minimum of Basic256Sha256, and quick to make."""
VALID_DAYS = 3650


@dataclass(frozen=True)
class AppCertificate:
    """A certificate and key pair on disk, with the application URI the certificate names."""

    cert_path: Path
    key_path: Path
    application_uri: str
    certificate: x509.Certificate

    @property
    def thumbprint(self) -> str:
        """SHA-1 of the DER certificate, hex (the OPC UA certificate thumbprint)."""
        return thumbprint(self.certificate)


def config_dir(*parts: str) -> Path:
    """``$XDG_CONFIG_HOME/dp-hil-bench/...`` (``~/.config`` when that is not set)."""
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base, APP_DIR, *parts)


def thumbprint(cert: x509.Certificate) -> str:
    """SHA-1 of the DER certificate, hex."""
    return hashlib.sha1(cert.public_bytes(serialization.Encoding.DER)).hexdigest()


def load_certificate(path: str | Path) -> x509.Certificate:
    """A certificate file, PEM or DER (told apart by content, not by name)."""
    data = Path(path).read_bytes()
    if data.lstrip().startswith(b"-----BEGIN"):
        return x509.load_pem_x509_certificate(data)
    return x509.load_der_x509_certificate(data)


def application_uri(cert: x509.Certificate) -> str | None:
    """The first URI of the certificate's subject alternative names."""
    try:
        san = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    except x509.ExtensionNotFound:
        return None
    uris = san.get_values_for_type(x509.UniformResourceIdentifier)
    return uris[0] if uris else None


def ensure_certificate(
    cert_path: str | Path,
    key_path: str | Path,
    uri: str,
    name: str,
    *,
    client: bool = False,
    server: bool = False,
    hostname: str | None = None,
    key_bits: int = KEY_BITS,
    days: int = VALID_DAYS,
) -> AppCertificate:
    """Load the pair at these paths, or make a self-signed one there if neither file exists.

    Parameters
    ----------
    cert_path, key_path : path
        Certificate (DER, or PEM if it already is) and private key (PEM).
    uri : str
        Application URI of a new certificate (an existing one keeps its own).
    name : str
        Common name of a new certificate.
    client, server : bool
        Extended key uses of a new certificate (TLS client / server authentication).
    hostname : str, optional
        DNS name of a new certificate (this host by default); ``localhost`` and
        127.0.0.1 are always added.

    Raises
    ------
    ValueError
        If only one of the two files exists, or the key does not belong to the
        certificate: nothing is overwritten then.
    """
    cert_path, key_path = Path(cert_path), Path(key_path)
    have_cert, have_key = cert_path.exists(), key_path.exists()
    if have_cert != have_key:
        there, missing = (cert_path, key_path) if have_cert else (key_path, cert_path)
        raise ValueError(f"{there} exists but {missing} does not; remove it or supply both")
    if have_cert:
        cert = load_certificate(cert_path)
        key = serialization.load_pem_private_key(key_path.read_bytes(), password=None)
        if key.public_key().public_numbers() != cert.public_key().public_numbers():
            raise ValueError(f"{key_path} is not the key of {cert_path}")
        return AppCertificate(cert_path, key_path, application_uri(cert) or uri, cert)

    key = rsa.generate_private_key(public_exponent=65537, key_size=key_bits)
    cert = _self_signed(key, uri, name, hostname or socket.gethostname(), client, server, days)
    _write_private(
        key_path,
        key.private_bytes(
            serialization.Encoding.PEM,
            serialization.PrivateFormat.PKCS8,
            serialization.NoEncryption(),
        ),
    )
    _write_atomic(cert_path, cert.public_bytes(serialization.Encoding.DER), 0o644)
    return AppCertificate(cert_path, key_path, uri, cert)


def _self_signed(
    key: rsa.RSAPrivateKey,
    uri: str,
    name: str,
    hostname: str,
    client: bool,
    server: bool,
    days: int,
) -> x509.Certificate:
    subject = x509.Name(
        [
            x509.NameAttribute(NameOID.COMMON_NAME, name),
            x509.NameAttribute(NameOID.ORGANIZATION_NAME, APP_DIR),
            x509.NameAttribute(NameOID.DOMAIN_COMPONENT, hostname),
        ]
    )
    dns = list(dict.fromkeys([hostname, "localhost"]))
    alt_names: list[x509.GeneralName] = [x509.UniformResourceIdentifier(uri)]
    alt_names += [x509.DNSName(d) for d in dns]
    alt_names.append(x509.IPAddress(ipaddress.ip_address("127.0.0.1")))
    uses = [ExtendedKeyUsageOID.SERVER_AUTH] if server else []
    if client or not server:
        uses.append(ExtendedKeyUsageOID.CLIENT_AUTH)
    now = datetime.datetime.now(datetime.UTC)
    public = key.public_key()
    builder = (
        x509.CertificateBuilder()
        .subject_name(subject)
        .issuer_name(subject)
        .public_key(public)
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(minutes=5))  # tolerate small clock offsets
        .not_valid_after(now + datetime.timedelta(days=days))
        .add_extension(x509.SubjectAlternativeName(alt_names), critical=False)
        # self-signed: it is its own issuer, so it may sign (RFC 5280 wants cA set for that)
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(
            x509.KeyUsage(
                digital_signature=True,
                content_commitment=True,
                key_encipherment=True,
                data_encipherment=True,
                key_agreement=False,
                key_cert_sign=True,
                crl_sign=False,
                encipher_only=False,
                decipher_only=False,
            ),
            critical=True,
        )
        .add_extension(x509.ExtendedKeyUsage(uses), critical=False)
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(public), critical=False)
        .add_extension(x509.AuthorityKeyIdentifier.from_issuer_public_key(public), critical=False)
    )
    return builder.sign(key, hashes.SHA256())


def _write_private(path: Path, data: bytes) -> None:
    _write_atomic(path, data, 0o600)


def _write_atomic(path: Path, data: bytes, mode: int) -> None:
    """Write to a temporary sibling, then rename: a reader never sees half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, mode)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
