"""OPC UA: the soft-PLC's server and the bench's link, over real sockets on 127.0.0.1.

The servers run in an asyncio loop of their own thread (as in the soft-PLC
process, where the loop belongs to the process); the link is called from the
test's thread, as from the bench loop. RSA keys are made once per module.
"""

from __future__ import annotations

import math
import shutil
import socket
import struct
import time

import pytest
from asyncua import Client, ua
from asyncua.crypto import security_policies

from dpkit.certs import application_uri, ensure_certificate
from hil_bench.certs import client_pki_dir, ensure_client_certificate
from hil_bench.links.opcua import OpcUaLink, OpcUaLinkError, OpcUaNodeError, from_url
from plc.softplc.image import IoImage
from plc.softplc.opcua_server import OpcUaServer
from plc.tags import FROM_PLC, TO_PLC, Tag, load_tags

pytestmark = [pytest.mark.network, pytest.mark.wallclock]

HB = "GVL_IO.udiPlcHeartbeat"
ENCRYPT = "Basic256Sha256,SignAndEncrypt"
PREFIX = "ns=4;s=|var|AC500.Application."


def f32(x: float) -> float:
    return struct.unpack("<f", struct.pack("<f", x))[0]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def make_tag(name: str, iec: str, direction: str) -> Tag:
    return Tag(name, iec, direction, "", 0, PREFIX + name, None, None)


# every IEC type the interface carries, both ways
TYPES = ("BOOL", "INT", "UINT", "WORD", "DINT", "UDINT", "REAL")
TYPE_TAGS = [make_tag(f"T.{d}{t}", t, d) for d in (TO_PLC, FROM_PLC) for t in TYPES]
YAML_TAGS = load_tags()
HB_TAG = next(t for t in YAML_TAGS if t.tag == HB)


@pytest.fixture(scope="module")
def loop(loop_thread):
    return loop_thread


@pytest.fixture(scope="module")
def pki(tmp_path_factory):
    """Server PKI folder trusting client ``good``; client ``bad`` is known to nobody."""
    root = tmp_path_factory.mktemp("pki")
    good = ensure_client_certificate(pki_dir=root / "client")
    bad = ensure_client_certificate(pki_dir=root / "stranger")
    server_dir = root / "server"
    (server_dir / "trusted").mkdir(parents=True)
    shutil.copy(good.cert_path, server_dir / "trusted" / "bench.der")
    return {"root": root, "server": server_dir, "good": good, "bad": bad}


class Plc:
    """A server over an image, with helpers to publish outputs as a task would."""

    def __init__(self, loop, tags, pki_dir, port=None, **options) -> None:
        self.loop = loop
        self.image = IoImage(tags)
        self.port = port or free_port()
        self.url = f"opc.tcp://127.0.0.1:{self.port}/dp"
        self.options = dict(pki_dir=pki_dir, **options)
        self.server = None
        self.start()

    def start(self) -> None:
        self.server = OpcUaServer(self.image, self.url, **self.options)
        self.loop.run(self.server.start())

    def stop(self) -> None:
        self.loop.run(self.server.stop())

    def publish(self, **values) -> None:
        """Advance the heartbeat, publish ``values`` (by tag, dots as ``__``), sync."""
        beat = self.image.read([HB])[HB] + 1
        self.image.publish({HB: beat, **{k.replace("__", "."): v for k, v in values.items()}})
        self.loop.run(self.server.sync_outputs())

    def raw(self, coro_fn, **security):
        """Run ``coro_fn(client)`` with a raw asyncua client connected to this server."""

        async def go():
            client = Client(self.url, timeout=5)
            if security:
                cert = security["cert"]
                client.application_uri = cert.application_uri
                await client.set_security(
                    security_policies.SecurityPolicyBasic256Sha256,
                    str(cert.cert_path),
                    str(cert.key_path),
                    mode=security.get("mode", ua.MessageSecurityMode.SignAndEncrypt),
                )
            await client.connect()
            try:
                return await coro_fn(client)
            finally:
                await client.disconnect()

        return self.loop.run(go())


@pytest.fixture(scope="module")
def plc(loop, pki):
    """The tag file's interface plus one tag of every type each way; default security."""
    p = Plc(loop, YAML_TAGS + TYPE_TAGS, pki["server"])
    yield p
    p.stop()


def link_to(p: Plc, tags, **options) -> OpcUaLink:
    options.setdefault("timeout_s", 1.0)
    return OpcUaLink(tags, p.url, **options)


# -- data --------------------------------------------------------------------------------


def test_every_type_round_trips_through_link_image_and_back(plc):
    """Inputs reach the image as the PLC holds them; published outputs come back by tag."""
    link = link_to(plc, [*TYPE_TAGS, HB_TAG])
    try:
        plc.image.take_inputs()
        sent = {
            "T.to_plcBOOL": 1.0,
            "T.to_plcINT": -32768.0,
            "T.to_plcUINT": 65535.0,
            "T.to_plcWORD": 0xBEEF,
            "T.to_plcDINT": -2147483648.0,
            "T.to_plcUDINT": 4294967295.0,
            "T.to_plcREAL": -1234.5678,
        }
        plc.publish()
        link.exchange(0.0, sent)
        got = plc.image.read(sent)
        assert got == {**sent, "T.to_plcREAL": f32(-1234.5678)}
        (_, frame), *more = plc.image.take_inputs()
        assert not more and set(frame) == set(sent)  # one request, one write into the image

        published = {
            "T.from_plcBOOL": True,
            "T.from_plcINT": -1,
            "T.from_plcUINT": 65535,
            "T.from_plcWORD": 0x8001,
            "T.from_plcDINT": 2147483647,
            "T.from_plcUDINT": 4294967295,
            "T.from_plcREAL": -0.1,
        }
        plc.publish(**{k.replace(".", "__"): v for k, v in published.items()})
        out = link.exchange(0.05, {})
        expected = {k: float(v) for k, v in published.items()}
        expected["T.from_plcREAL"] = f32(-0.1)
        assert {k: out[k] for k in published} == expected
        assert all(type(v) is float for v in out.values())
        health = link.health
        assert health.alive and health.rtt_s > 0 and health.rtt_count == 2
    finally:
        link.close()


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_link_carries_a_real_nan_or_infinity_to_the_plc(plc, bad):
    """A sensor that reads NaN or an infinity (scenario event sensor_nan) reaches the PLC's
    image as that REAL (an OPC UA Float): the bench never refuses to send it (issue 16)."""
    link = link_to(plc, [*TYPE_TAGS, HB_TAG])
    try:
        plc.publish()
        link.exchange(0.0, {"T.to_plcREAL": bad})
        got = plc.image.read(["T.to_plcREAL"])["T.to_plcREAL"]
        assert math.isnan(got) if math.isnan(bad) else got == bad
    finally:
        link.close()


def test_raw_client_reads_tag_file_node_ids_verbatim(plc):
    """A plain asyncua client addresses the nodes by the tag file's strings, typed as in CODESYS."""
    plc.publish(GVL_IO__rAzPsRpmSp=-87.25, GVL_IO__iFalConfig=-2, GVL_IO__xAlmWind=True)
    picks = {
        "GVL_IO.rAzPsRpmSp": (-87.25, ua.VariantType.Float),
        "GVL_IO.iFalConfig": (-2, ua.VariantType.Int16),
        "GVL_IO.xAlmWind": (True, ua.VariantType.Boolean),
        HB: (plc.image.read([HB])[HB], ua.VariantType.UInt32),
    }
    by_tag = {t.tag: t for t in YAML_TAGS}

    async def read(client):
        out = {}
        for name in picks:
            node = client.get_node(by_tag[name].opcua)
            dv = await node.read_data_value()
            out[name] = (dv.Value.Value, dv.Value.VariantType)
            assert await node.read_data_type_as_variant_type() == dv.Value.VariantType
        return out

    assert plc.raw(read) == picks


def test_writes_to_outputs_and_of_wrong_type_are_refused(plc):
    """Bad status codes, and the image unchanged."""
    by_tag = {t.tag: t for t in YAML_TAGS}
    plc.image.take_inputs()
    before = plc.image.read(plc.image.tags)

    async def write(client):
        out_node = client.get_node(by_tag["GVL_IO.rAzPsRpmSp"].opcua)
        in_node = client.get_node(by_tag["GVL_IO.rPosRef1North"].opcua)
        return await client.write_values(
            [out_node, in_node, in_node],
            [
                ua.DataValue(ua.Variant(5.0, ua.VariantType.Float)),
                ua.DataValue(ua.Variant(5.0, ua.VariantType.Double)),  # REAL is Float
                ua.DataValue(ua.Variant(5, ua.VariantType.Int32)),
            ],
            raise_on_partial_error=False,
        )

    to_output, double, int32 = plc.raw(write)
    assert to_output.is_bad() and to_output.name in ("BadUserAccessDenied", "BadNotWritable")
    assert double.name == int32.name == "BadTypeMismatch"
    assert plc.image.read(plc.image.tags) == before
    assert plc.image.take_inputs() == []


# -- security ----------------------------------------------------------------------------


def test_trusted_client_works_over_sign_and_encrypt(plc, pki):
    link = link_to(plc, [*TYPE_TAGS, HB_TAG], security=ENCRYPT, pki_dir=pki["root"] / "client")
    try:
        plc.publish(T__from_plcREAL=2.5)
        out = link.exchange(0.0, {"T.to_plcDINT": -7})
        assert out["T.from_plcREAL"] == 2.5
        assert plc.image.read(["T.to_plcDINT"]) == {"T.to_plcDINT": -7}
        assert link.certificate.thumbprint == pki["good"].thumbprint
    finally:
        link.close()
    # Sign only works too
    link = link_to(plc, [HB_TAG], security="Basic256Sha256,Sign", pki_dir=pki["root"] / "client")
    link.close()


def test_untrusted_client_certificate_is_refused(plc, pki):
    with pytest.raises(OpcUaLinkError, match="BadCertificateUntrusted"):
        link_to(plc, [HB_TAG], security=ENCRYPT, pki_dir=pki["root"] / "stranger")
    # kept for an operator to trust
    assert (pki["server"] / "rejected" / f"{pki['bad'].thumbprint}.der").exists()


def test_wrong_password_is_refused_and_the_right_one_works(loop, pki):
    p = Plc(loop, [HB_TAG], pki["server"], users={"operator": "s3cret"})
    try:
        with pytest.raises(OpcUaLinkError, match="BadUserAccessDenied"):
            link_to(p, [HB_TAG], username="operator", password="guess")
        with pytest.raises(OpcUaLinkError, match="BadIdentityTokenRejected"):
            link_to(p, [HB_TAG])  # anonymous
        link = link_to(p, [HB_TAG], username="operator", password="s3cret")
        link.close()
        link = link_to(
            p, [HB_TAG], username="operator", password="s3cret", security=ENCRYPT,
            pki_dir=pki["root"] / "client",
        )  # fmt: skip
        link.close()
    finally:
        p.stop()


def test_secure_server_offers_no_unencrypted_endpoint(loop, pki):
    p = Plc(loop, [HB_TAG], pki["server"], secure=True)
    try:
        with pytest.raises(OpcUaLinkError):
            link_to(p, [HB_TAG], connect_timeout_s=2.0)

        async def endpoints(client):
            return await client.get_endpoints()

        eps = p.raw(endpoints, cert=pki["good"])
        assert {e.SecurityMode for e in eps} == {ua.MessageSecurityMode.SignAndEncrypt}
        link = link_to(p, [HB_TAG], security=ENCRYPT, pki_dir=pki["root"] / "client")
        link.close()
    finally:
        p.stop()


def test_secure_server_refuses_sessions_on_a_none_channel(loop, pki, monkeypatch):
    """asyncua accepts a None channel for discovery; a client skipping the endpoint check
    must still get no session on it."""
    p = Plc(loop, [*TYPE_TAGS, HB_TAG], pki["server"], secure=True)
    monkeypatch.setattr(Client, "find_endpoint", staticmethod(lambda eps, mode, uri: eps[0]))

    async def write(client):
        node = client.get_node(PREFIX + "T.to_plcREAL")
        await node.write_value(ua.DataValue(ua.Variant(42.0, ua.VariantType.Float)))

    try:
        with pytest.raises(ua.UaStatusCodeError, match="BadUserAccessDenied"):
            p.raw(write)
        assert p.image.read(["T.to_plcREAL"]) == {"T.to_plcREAL": 0.0}
    finally:
        p.stop()


def test_channel_certificate_must_be_trusted_whatever_create_session_names(plc, pki):
    """A client on an untrusted channel certificate naming a trusted one in CreateSession."""
    good, bad = pki["good"], pki["bad"]

    async def go():
        client = Client(plc.url, timeout=5)
        client.application_uri = good.application_uri
        await client.set_security(
            security_policies.SecurityPolicyBasic256Sha256, str(bad.cert_path), str(bad.key_path)
        )
        create = client.uaclient.create_session

        async def claim_good(params):
            params.ClientCertificate = good.cert_path.read_bytes()
            return await create(params)

        client.uaclient.create_session = claim_good
        await client.connect()
        await client.disconnect()

    with pytest.raises(ua.UaStatusCodeError, match="BadCertificateUntrusted"):
        plc.loop.run(go())


def test_an_unsecured_session_is_not_refused_over_the_certificate_it_names(plc, pki, tmp_path):
    """Most stacks (node-opcua, C, .NET) name their application certificate in
    CreateSession even with no security; the trust list governs secure channels only, so
    an untrusted certificate named on a None channel neither refuses the session nor is
    kept as rejected."""
    bad = pki["bad"]
    rejected = pki["server"] / "rejected" / f"{bad.thumbprint}.der"
    rejected.unlink(missing_ok=True)

    async def go():
        client = Client(plc.url, timeout=5)
        client.application_uri = "urn:elsewhere:another-stack"  # not the certificate's either
        create = client.uaclient.create_session

        async def name_a_stranger(params):
            params.ClientCertificate = bad.cert_path.read_bytes()
            return await create(params)

        client.uaclient.create_session = name_a_stranger
        await client.connect()
        try:
            node = client.get_node(PREFIX + "T.to_plcREAL")
            await node.write_value(ua.DataValue(ua.Variant(6.5, ua.VariantType.Float)))
            return await client.get_node(HB_TAG.opcua).read_value()
        finally:
            await client.disconnect()

    plc.publish()
    beat = plc.loop.run(go())
    assert beat == plc.image.read([HB])[HB]
    assert plc.image.read(["T.to_plcREAL"]) == {"T.to_plcREAL": 6.5}
    assert not rejected.exists()


def test_certificates_are_made_once_and_kept(pki, tmp_path, monkeypatch):
    again = ensure_client_certificate(pki_dir=pki["root"] / "client")
    assert again.thumbprint == pki["good"].thumbprint
    assert application_uri(again.certificate) == again.application_uri
    assert (again.key_path.stat().st_mode & 0o077) == 0
    with pytest.raises(ValueError, match="does not"):
        shutil.copy(again.cert_path, tmp_path / "lonely.der")
        ensure_certificate(tmp_path / "lonely.der", tmp_path / "none.pem", "urn:x", "x")
    monkeypatch.delenv("DP_HIL_BENCH_PKI", raising=False)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))
    assert client_pki_dir() == tmp_path / "dp-hil-bench" / "pki"


# -- dead peer ---------------------------------------------------------------------------


def test_stopped_server_is_dead_within_three_exchanges_and_comes_back(loop, pki):
    p = Plc(loop, [*TYPE_TAGS, HB_TAG], pki["server"])
    link = link_to(p, [*TYPE_TAGS, HB_TAG], timeout_s=0.5, backoff_s=(0.05, 0.2))
    try:
        p.publish(T__from_plcREAL=9.5)
        good = link.exchange(0.0, {"T.to_plcINT": 3})
        assert good["T.from_plcREAL"] == 9.5
        p.stop()
        health = link.health
        seen = []
        for k in range(3):
            out = link.exchange(0.05 * k, {"T.to_plcINT": 4})
            assert out == good  # the last good outputs meanwhile
            seen.append(health.alive)
        assert seen == [True, True, False] and health.losses == 1

        p.start()  # same port
        deadline = time.monotonic() + 15.0
        while not health.alive and time.monotonic() < deadline:
            p.publish(T__from_plcREAL=-3.0)
            out = link.exchange(0.3, {"T.to_plcINT": 5})
            time.sleep(0.02)
        assert health.alive and health.reconnects == 1
        assert out["T.from_plcREAL"] == -3.0
        assert p.image.read(["T.to_plcINT"]) == {"T.to_plcINT": 5}
    finally:
        link.close()
        p.stop()


def test_frozen_heartbeat_is_dead_three_exchanges_after_its_grace(plc):
    """Exchanges a period apart: the first after the last fresh outputs is within the
    1.5-period grace (the PLC may be between scans), the next three are misses. A grace
    as long as a longer timeout is in the Modbus link's test."""
    link = link_to(plc, [*TYPE_TAGS, HB_TAG], period_s=0.05, timeout_s=0.05)
    try:
        plc.publish(T__from_plcUDINT=11)
        assert link.exchange(0.0, {})["T.from_plcUDINT"] == 11
        plc.image.publish({"T.from_plcUDINT": 12})  # outputs move, the heartbeat does not
        plc.loop.run(plc.server.sync_outputs())
        alive = []
        for _ in range(4):
            time.sleep(0.05)
            assert link.exchange(0.0, {})["T.from_plcUDINT"] == 11  # the last good outputs
            alive.append(link.health.alive)
        assert alive == [True, True, True, False] and link.health.losses == 1
        assert link.health.missed == 3
        plc.publish()
        assert link.exchange(0.0, {})["T.from_plcUDINT"] == 12
        assert link.health.alive and link.health.reconnects == 0  # a live connection is kept
    finally:
        link.close()


def test_back_to_back_exchanges_between_scans_are_not_misses(plc):
    """A late bench catches up with exchanges closer together than the PLC's scan: the
    heartbeat stands between them, and that is lateness, not a silent PLC."""
    link = link_to(plc, [*TYPE_TAGS, HB_TAG], period_s=0.5)
    try:
        plc.publish(T__from_plcUDINT=5)
        link.exchange(0.0, {})
        for _ in range(10):
            assert link.exchange(0.0, {})["T.from_plcUDINT"] == 5
        assert link.health.alive and link.health.missed == 0 and link.health.losses == 0
    finally:
        link.close()


# -- configuration -----------------------------------------------------------------------


def test_node_ids_the_server_lacks_are_named_at_connect(plc):
    ghost = make_tag("GVL_IO.rNoSuchSignal", "REAL", TO_PLC)
    wrong_type = Tag("T.x", "REAL", TO_PLC, "", 0, PREFIX + "T.to_plcINT", None, None)
    read_only = Tag("T.y", "REAL", TO_PLC, "", 0, PREFIX + "T.from_plcREAL", None, None)
    with pytest.raises(OpcUaNodeError) as err:
        link_to(plc, [ghost, wrong_type, read_only, HB_TAG])
    msg = str(err.value)
    assert "tag GVL_IO.rNoSuchSignal" in msg and "no such node" in msg
    assert "tag T.x" in msg and "Int16" in msg
    assert "tag T.y" in msg and "not writable" in msg


def test_from_url_takes_options_from_the_query(plc):
    link = from_url(plc.url + "?heartbeat_tag=&period_s=0.02", [*TYPE_TAGS, HB_TAG])
    try:
        assert link.heartbeat_tag is None and link.timeout_s == 0.02
        assert link.exchange(0.0, {"T.to_plcBOOL": 0})["T.from_plcBOOL"] in (0.0, 1.0)
    finally:
        link.close()
    link = link_to(plc, [*TYPE_TAGS, HB_TAG])
    with link, pytest.raises(KeyError, match=r"GVL_IO\.rAzPsRpmSp"):
        link.exchange(0.0, {"GVL_IO.rAzPsRpmSp": 1.0})  # an output, not an input
