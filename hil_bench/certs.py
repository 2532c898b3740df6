"""The bench's OPC UA client certificate: made on first use, kept in the user's config folder.

The folder is ``$DP_HIL_BENCH_PKI`` if set, else
``$XDG_CONFIG_HOME/dp-hil-bench/pki`` (``~/.config/dp-hil-bench/pki``), and holds
``own/cert.der`` and ``own/key.pem``. Give the certificate to the PLC's trust list
(for the soft-PLC: copy it into its ``trusted/`` folder) before connecting over a
secured endpoint. The generator is the soft-PLC's (:mod:`dpkit.certs`).
"""

from __future__ import annotations

import os
import socket
from pathlib import Path

from dpkit.certs import AppCertificate, config_dir, ensure_certificate

CLIENT_NAME = "DP HIL bench"
ENV_PKI = "DP_HIL_BENCH_PKI"

__all__ = ["CLIENT_NAME", "AppCertificate", "client_pki_dir", "ensure_client_certificate"]


def client_pki_dir() -> Path:
    """Where the bench keeps its own certificate and key."""
    env = os.environ.get(ENV_PKI)
    return Path(env) if env else config_dir("pki")


def default_uri() -> str:
    """The bench's application URI on this host."""
    return f"urn:{socket.gethostname()}:dp-hil-bench:bench"


def ensure_client_certificate(
    cert_path: str | Path | None = None,
    key_path: str | Path | None = None,
    pki_dir: str | Path | None = None,
    uri: str | None = None,
) -> AppCertificate:
    """The client's certificate and key, made if missing.

    Parameters
    ----------
    cert_path, key_path : path, optional
        Both or neither; default ``pki_dir/own/cert.der`` and ``pki_dir/own/key.pem``.
    pki_dir : path, optional
        Default :func:`client_pki_dir`.
    uri : str, optional
        Application URI of a new certificate (an existing one keeps its own).

    Raises
    ------
    ValueError
        If only one of ``cert_path`` and ``key_path`` is given, or only one of the
        two files exists.
    """
    if (cert_path is None) != (key_path is None):
        raise ValueError("give both cert_path and key_path, or neither")
    if cert_path is None:
        own = Path(pki_dir if pki_dir is not None else client_pki_dir()) / "own"
        cert_path, key_path = own / "cert.der", own / "key.pem"
    return ensure_certificate(cert_path, key_path, uri or default_uri(), CLIENT_NAME, client=True)
