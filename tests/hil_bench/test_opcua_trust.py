"""OPC UA trust made findable (issue 12, case 10): a soft-PLC that refuses a client's
certificate says where it saved it and how to trust it, and doing what it says lets the
client in; the documents name the real default folders.

The soft-PLC is the real ``python -m plc.softplc`` process, the client the bench's own
secure OPC UA link, over a socket on 127.0.0.1.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dpkit.certs import config_dir, load_certificate, thumbprint
from hil_bench.certs import ensure_client_certificate
from hil_bench.links.opcua import OpcUaLink, OpcUaLinkError
from hil_bench.local_plc import softplc
from plc.tags import load_tags

pytestmark = [pytest.mark.network]

ROOT = Path(__file__).resolve().parents[2]
ENCRYPT = "Basic256Sha256,SignAndEncrypt"
HB = "GVL_IO.udiPlcHeartbeat"
REFUSED = re.compile(
    r"^warning: OPC UA client certificate (?P<tp>[0-9a-f]{40}) \((?P<uri>[^)]*)\) is not "
    r"trusted; saved as (?P<saved>\S+); to trust it, check the thumbprint with its owner, "
    r"then: (?P<command>.+)$",
    re.MULTILINE,
)


def _link(url: str, pki_dir: Path) -> OpcUaLink:
    hb = [t for t in load_tags() if t.tag == HB]
    return OpcUaLink(hb, url, security=ENCRYPT, pki_dir=pki_dir, heartbeat_tag=None,
                     timeout_s=2.0)  # fmt: skip


def _wait_for(log: Path, pattern: re.Pattern, timeout_s: float = 20.0) -> re.Match:
    """The first match of ``pattern`` in the growing ``log`` (a soft-PLC's output)."""
    end = time.monotonic() + timeout_s
    while True:
        found = pattern.search(log.read_text(encoding="utf-8", errors="replace"))
        if found is not None or time.monotonic() > end:
            assert found is not None, log.read_text()
            return found
        time.sleep(0.1)


def test_a_refused_certificate_is_logged_with_its_path_and_the_move_that_trusts_it(tmp_path):
    """A client the soft-PLC does not know is refused; the PLC's one warning line names the
    thumbprint, where the certificate was saved and a command; running that command, as an
    operator would, lets the same client in at its next try."""
    pki = tmp_path / "plc-pki"
    stranger = ensure_client_certificate(pki_dir=tmp_path / "stranger")
    log = tmp_path / "plc.log"
    with softplc("--secure", "--pki", str(pki), modbus=False, log=log) as plc:
        url = f"opc.tcp://127.0.0.1:{plc['opcua']}/dp"
        with pytest.raises(OpcUaLinkError, match="BadCertificateUntrusted"):
            _link(url, tmp_path / "stranger")
        said = _wait_for(log, REFUSED)
        assert said["tp"] == stranger.thumbprint
        assert said["uri"] == stranger.application_uri
        saved = Path(said["saved"])
        assert saved == pki / "rejected" / f"{stranger.thumbprint}.der"
        assert thumbprint(load_certificate(saved)) == stranger.thumbprint
        command = shlex.split(said["command"])
        assert command == ["mv", str(saved), f"{pki / 'trusted'}/"]
        done = subprocess.run(command, capture_output=True, text=True, timeout=30)
        assert done.returncode == 0, done.stderr
        link = _link(url, tmp_path / "stranger")  # trusted now: no restart needed
        try:
            assert link.certificate.thumbprint == stranger.thumbprint
        finally:
            link.close()
    assert not saved.exists() and (pki / "trusted" / saved.name).exists()


def _documented_default(monkeypatch) -> str:
    """The soft-PLC's default PKI folder as the documents must spell it."""
    monkeypatch.delenv("XDG_CONFIG_HOME", raising=False)
    monkeypatch.setenv("HOME", "/HOME")
    return "~" + str(config_dir("softplc-pki")).removeprefix("/HOME")


def test_security_and_the_manual_name_the_real_default_pki_folders(monkeypatch):
    default = _documented_default(monkeypatch)
    security = (ROOT / "SECURITY.md").read_text(encoding="utf-8")
    manual = (ROOT / "docs" / "hil.md").read_text(encoding="utf-8")
    for doc in (security, manual):
        assert f"{default}/trusted" in doc and f"{default}/rejected" in doc
    assert "`pki/rejected`" not in security and "`pki/trusted`" not in security
    # "other clients may read" says that a secure client is trusted first, and how
    several = manual.split("## Several benches, several PLCs", 1)[1].split("\n## ", 1)[0]
    assert "trust" in several and f"{default}/trusted" in several


def test_plc_help_shows_the_pki_folder(tmp_path):
    """``hil-bench plc --help`` names the PKI folder the soft-PLC will use, as configured by
    XDG_CONFIG_HOME, and what its trusted and rejected folders default to."""
    env_home = tmp_path / "cfg"
    out = subprocess.run(
        [sys.executable, "-m", "hil_bench.cli", "plc", "--help"], capture_output=True,
        text=True, cwd=ROOT, timeout=60,
        env={**os.environ, "XDG_CONFIG_HOME": str(env_home), "COLUMNS": "1000"},
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert f"(default: {env_home / 'dp-hil-bench' / 'softplc-pki'})" in out.stdout
    assert "rejected/" in out.stdout and "(default: PKI/trusted)" in out.stdout
