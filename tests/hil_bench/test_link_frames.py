"""The network links move frames (issue 21): Modbus encodes its registers from the input
frame and decodes them into an output frame, OPC UA writes the input frame in one Write
and reads the output frame in one Read, slot by slot in the tag file's layout, naming no
tag on the way; on real sockets to the soft-PLC's servers.

The independent answers: the tag-by-tag register codec (``to_registers``), and the
values the server's I/O image holds or was given, by name.
"""

from __future__ import annotations

import socket
import struct

import numpy as np
import pytest

from hil_bench.links.modbus import ModbusLink
from hil_bench.links.opcua import OpcUaLink
from plc.frames import FrameLayout
from plc.modbus_codec import Block, from_registers, to_registers
from plc.softplc.image import IoImage
from plc.softplc.modbus_server import ModbusServer
from plc.softplc.opcua_server import OpcUaServer
from plc.tags import FROM_PLC, TO_PLC, Tag

pytestmark = [pytest.mark.network, pytest.mark.wallclock]

HEARTBEAT = "out.hb"
PREFIX = "ns=4;s=|var|AC500.Application."


def _tag(name: str, iec: str, direction: str, register: int, role: str | None = None) -> Tag:
    return Tag(name, iec, direction, "", register, PREFIX + name, None, None, role=role)


# every type each way; the inputs out of register order, so that a frame's slot is not
# its register's rank
TAGS = [
    _tag("in.u", "UINT", TO_PLC, 9),
    _tag("in.r", "REAL", TO_PLC, 0),
    _tag("in.x", "BOOL", TO_PLC, 2),
    _tag("in.i", "INT", TO_PLC, 3),
    _tag("in.d", "DINT", TO_PLC, 4),
    _tag("in.ud", "UDINT", TO_PLC, 6),
    _tag("in.w", "WORD", TO_PLC, 8),
    _tag("out.w", "WORD", FROM_PLC, 108),
    _tag("out.r", "REAL", FROM_PLC, 100),
    _tag("out.x", "BOOL", FROM_PLC, 102),
    _tag("out.i", "INT", FROM_PLC, 103),
    _tag("out.d", "DINT", FROM_PLC, 104),
    _tag("out.ud", "UDINT", FROM_PLC, 106),
    _tag(HEARTBEAT, "UDINT", FROM_PLC, 110, role="plc_heartbeat"),
]
INPUTS = {"in.u": 65535.0, "in.r": 3.14159, "in.x": 1.0, "in.i": -32768.0,
          "in.d": -(2.0**31), "in.ud": 2.0**32 - 1, "in.w": 0xBEEF}  # fmt: skip
OUTPUTS = {"out.w": 0xFFFF, "out.r": -2.5e-3, "out.x": 1.0, "out.i": -7.0,
           "out.d": 2.0**31 - 1, "out.ud": 4e9, HEARTBEAT: 1.0}  # fmt: skip
TYPES = {t.tag: t.iec_type for t in TAGS}


def _carried(values: dict[str, float]) -> dict[str, float]:
    """The values as the PLC holds them: REALs in float32."""
    f32 = struct.Struct("<f")
    return {n: f32.unpack(f32.pack(v))[0] if TYPES[n] == "REAL" else v for n, v in values.items()}


def _frame(layout: FrameLayout, values: dict[str, float]) -> np.ndarray:
    frame = layout.input_frame()
    for name, value in values.items():
        frame[layout.input_slot[name]] = value
    return frame


def _no_names(link, monkeypatch) -> None:
    """The link's named paths fail: an exchange of frames must not go through them (the
    server in this process keeps its own)."""

    def refuse(*args, **kwargs):
        raise AssertionError("a frame exchange went by tag name")

    monkeypatch.setattr(link, "exchange", refuse)
    for block in getattr(link, "write_blocks", []) + getattr(link, "read_blocks", []):
        monkeypatch.setattr(block, "encode", refuse)
        monkeypatch.setattr(block, "decode_into", refuse)


@pytest.fixture(scope="module")
def aloop(loop_thread):
    return loop_thread


@pytest.fixture
def modbus(aloop):
    image = IoImage(TAGS)
    server = ModbusServer(image, "127.0.0.1", 0, word_order="little")
    aloop.run(server.start())
    yield image, server
    aloop.run(server.stop())


class _Published:
    """An OPC UA server's image: outputs published as a task would, then synced."""

    def __init__(self, image: IoImage, server: OpcUaServer, aloop) -> None:
        self.image, self.server, self.aloop = image, server, aloop

    def publish(self, values: dict[str, float]) -> None:
        self.image.publish(values)
        self.aloop.run(self.server.sync_outputs())

    def read(self, names: list[str]) -> dict[str, float]:
        return self.image.read(names)


@pytest.fixture
def opcua(aloop, tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        url = f"opc.tcp://127.0.0.1:{s.getsockname()[1]}/dp"
    image = IoImage(TAGS)
    server = OpcUaServer(image, url, pki_dir=tmp_path / "pki")
    aloop.run(server.start())
    yield _Published(image, server, aloop), url
    aloop.run(server.stop())


def test_block_values_in_tag_order_are_the_tag_by_tag_codec():
    """A block's registers from values in its tags' order are each tag's own registers,
    0 in the gap, the 32-bit ones little-endian by word; and back."""
    tags = [_tag("a", "REAL", TO_PLC, 0), _tag("b", "INT", TO_PLC, 3),
            _tag("c", "UDINT", TO_PLC, 4)]  # fmt: skip
    block = Block(tags, "little")
    values = [3.14159, -2.0, 4e9]
    want = [*to_registers("REAL", values[0], "little"), 0, *to_registers("INT", values[1]),
            *to_registers("UDINT", values[2], "little")]  # fmt: skip
    assert block.encode_values(values) == want
    back = block.decode_values(want)
    assert back == [from_registers("REAL", want[0:2], "little"), -2.0, 4e9]
    with pytest.raises(ValueError, match=r"^b: "):
        block.encode_values([0.0, 1e6, 0.0])


def test_modbus_moves_frames_slot_by_slot(modbus, monkeypatch):
    image, server = modbus
    image.publish(OUTPUTS)
    with ModbusLink(TAGS, "127.0.0.1", server.port, word_order="little", timeout_s=1.0) as link:
        _no_names(link, monkeypatch)
        layout = link.layout
        out = link.exchange_frame(0.0, _frame(layout, INPUTS), layout)
        assert image.read(list(INPUTS)) == _carried(INPUTS)
        assert dict(zip(layout.outputs, out.tolist(), strict=True)) == _carried(OUTPUTS)
        # fresh outputs are a new frame; the heartbeat standing within its grace keeps it
        image.publish({**OUTPUTS, HEARTBEAT: 2.0, "out.i": 5.0})
        fresh = link.exchange_frame(0.05, _frame(layout, INPUTS), layout)
        assert fresh is not out and fresh[layout.output_slot["out.i"]] == 5.0
        assert out[layout.output_slot["out.i"]] == -7.0  # the frame given before is kept


@pytest.mark.parametrize("link_kind", ["modbus", "opcua"])
def test_a_frame_of_another_layout_is_refused(request, link_kind):
    image, server = request.getfixturevalue(link_kind)
    image.publish(OUTPUTS)
    if link_kind == "modbus":
        link = ModbusLink(TAGS, "127.0.0.1", server.port, word_order="little", timeout_s=1.0)
    else:
        link = OpcUaLink(TAGS, server, timeout_s=1.0)
    with link:
        other = FrameLayout(sorted(TAGS, key=lambda t: t.tag))
        with pytest.raises(ValueError, match="layout"):
            link.exchange_frame(0.0, other.input_frame(), other)


def test_opcua_writes_the_frame_in_one_request_and_reads_it_in_one(opcua, monkeypatch):
    image, url = opcua
    image.publish(OUTPUTS)
    with OpcUaLink(TAGS, url, timeout_s=1.0) as link:
        _no_names(link, monkeypatch)
        calls = {"write": 0, "read": 0}
        uaclient = link._client.uaclient
        for name in calls:
            real = getattr(uaclient, name)

            async def counted(params, _real=real, _name=name):
                calls[_name] += 1
                return await _real(params)

            setattr(uaclient, name, counted)
        layout = link.layout
        out = link.exchange_frame(0.0, _frame(layout, INPUTS), layout)
        assert calls == {"write": 1, "read": 1}
        assert image.read(list(INPUTS)) == _carried(INPUTS)
        assert dict(zip(layout.outputs, out.tolist(), strict=True)) == _carried(OUTPUTS)
