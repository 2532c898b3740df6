"""The signal interface plc/tags.yaml and its loader plc/tags.py.

Independent answers: the tag file read with plain yaml.safe_load, register widths
from the IEC types (REAL, DINT, UDINT: 32 bits = two 16-bit holding registers;
BOOL, INT, UINT, WORD: one), the reference regulator's own tag lists, and small
bad files written here with the offending line known.
"""

from __future__ import annotations

import re

import pytest
import yaml

from dpkit.yamlfile import ParameterError
from plc.reference import Regulator
from plc.tags import (
    FROM_PLC,
    TAGS_FILE,
    TO_PLC,
    RoleError,
    TagRoles,
    check_against_program,
    load_roles,
    load_tags,
)

WIDTH = {"BOOL": 1, "INT": 1, "UINT": 1, "WORD": 1, "DINT": 2, "UDINT": 2, "REAL": 2}


@pytest.fixture(scope="module")
def raw() -> dict:
    with open(TAGS_FILE, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


@pytest.fixture(scope="module")
def tags():
    return load_tags()


def test_loader_reads_every_entry_of_the_file(tags, raw) -> None:
    assert [t.tag for t in tags] == [e["tag"] for e in raw["tags"]]
    for t, e in zip(tags, raw["tags"], strict=True):
        assert (t.iec_type, t.direction, t.modbus) == (e["type"], e["dir"], e["modbus"])
        assert t.bench == e.get("bench")
        assert t.tolerance == e.get("tolerance")
        assert t.registers == WIDTH[e["type"]]


def test_every_regulator_tag_appears_once_with_its_direction(tags) -> None:
    inputs, outputs = Regulator.tags()
    names = [t.tag for t in tags if not t.runtime]
    for name in inputs:
        assert names.count(name) == 1, name
    for name in outputs:
        assert names.count(name) == 1, name
    by_name = {t.tag: t for t in tags}
    assert all(by_name[n].direction == TO_PLC for n in inputs)
    assert all(by_name[n].direction == FROM_PLC for n in outputs)
    # and the file carries nothing else but the runtime's status tags
    assert set(names) == set(inputs) | set(outputs)
    assert all(t.tag.startswith("SYS.") and t.direction == FROM_PLC for t in tags if t.runtime)


def test_registers_do_not_overlap(raw) -> None:
    owner: dict[int, str] = {}
    for e in raw["tags"]:
        for r in range(e["modbus"], e["modbus"] + WIDTH[e["type"]]):
            assert r not in owner, (e["tag"], r, owner.get(r))
            owner[r] = e["tag"]


def test_32_bit_values_start_on_even_registers(raw) -> None:
    wide = [e for e in raw["tags"] if WIDTH[e["type"]] == 2]
    assert wide
    for e in wide:
        assert e["modbus"] % 2 == 0, e["tag"]


def test_inputs_and_outputs_in_separate_register_blocks(raw) -> None:
    ins = [e["modbus"] + WIDTH[e["type"]] - 1 for e in raw["tags"] if e["dir"] == TO_PLC]
    outs = [e["modbus"] for e in raw["tags"] if e["dir"] == FROM_PLC]
    assert max(ins) < min(outs)


def test_opcua_node_ids_are_prefix_plus_tag(tags, raw) -> None:
    prefix = raw["opcua_prefix"]
    assert prefix == "ns=4;s=|var|AC500.Application."
    for t in tags:
        assert t.opcua == prefix + t.tag


def test_tag_names_follow_the_iec_prefix_convention(tags) -> None:
    prefix = {"REAL": "r", "BOOL": "x", "INT": "i", "UDINT": "udi"}
    for t in tags:
        gvl = "SYS" if t.runtime else "GVL_IO"
        assert re.fullmatch(gvl + r"\.[A-Za-z][A-Za-z0-9]*", t.tag), t.tag
        assert t.tag[len(gvl) + 1 :].startswith(prefix[t.iec_type]), t.tag


# -------------------------------------------------------------- bad files
GOOD = """\
opcua_prefix: "ns=4;s=|var|AC500.Application."
tags:
  - {tag: GVL_IO.rA, type: REAL, dir: to_plc, unit: "m", modbus: 0}
  - {tag: GVL_IO.iB, type: INT, dir: to_plc, unit: "", modbus: 2}
  - {tag: GVL_IO.rC, type: REAL, dir: from_plc, unit: "m", modbus: 4, tolerance: 0.1}
"""


def _write(tmp_path, text: str):
    path = tmp_path / "tags.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_good_small_file_loads(tmp_path) -> None:
    tags = load_tags(_write(tmp_path, GOOD))
    assert [t.tag for t in tags] == ["GVL_IO.rA", "GVL_IO.iB", "GVL_IO.rC"]
    assert tags[2].tolerance == 0.1
    assert tags[1].opcua == "ns=4;s=|var|AC500.Application.GVL_IO.iB"


@pytest.mark.parametrize(
    ("old", "new", "line", "tag"),
    [
        ("GVL_IO.iB", "GVL_IO.rA", 4, "GVL_IO.rA"),  # duplicate
        ("GVL_IO.iB", "gvl_io.RA", 4, "gvl_io.RA"),  # duplicate: ST names ignore case
        ("modbus: 2}", "modbus: 1}", 4, "GVL_IO.iB"),  # INT on the REAL's second register
        ("modbus: 4,", "modbus: 3,", 5, "GVL_IO.rC"),  # a REAL on an odd register
        ("modbus: 4,", "modbus: 2,", 5, "GVL_IO.rC"),  # REAL over the INT
    ],
)
def test_bad_file_names_tag_and_line(tmp_path, old, new, line, tag) -> None:
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(ParameterError) as exc:
        load_tags(path)
    msg = str(exc.value)
    assert f"{path}:{line}:" in msg
    assert tag in msg


@pytest.mark.parametrize(
    ("old", "new", "line", "tag"),
    [
        ("type: INT", "type: FLOAT", 4, "GVL_IO.iB"),  # unknown type
        ("modbus: 2}", "modbus: 2, colour: red}", 4, "GVL_IO.iB"),  # unknown key
    ],
)
def test_bad_type_or_key_gives_the_line(tmp_path, old, new, line, tag) -> None:
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(ParameterError) as exc:
        load_tags(path)
    msg = str(exc.value)
    assert f"{path}:{line}:" in msg
    assert ("FLOAT" in msg) or ("colour" in msg)


@pytest.mark.parametrize(
    ("old", "new"),
    [("type: INT", "type: FLOAT"), ("modbus: 2}", "modbus: 2, colour: red}")],
)
def test_bad_type_or_key_names_the_tag(tmp_path, old, new) -> None:
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(ParameterError) as exc:
        load_tags(path)
    assert "GVL_IO.iB" in str(exc.value)


@pytest.mark.parametrize(
    ("old", "new"),
    [('dir: to_plc, unit: "m"', 'dir: sideways, unit: "m"'), ("modbus: 0}", "modbus: -2}")],
)
def test_bad_direction_or_negative_register_is_rejected(tmp_path, old, new) -> None:
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(ParameterError, match=r":3:"):
        load_tags(path)


# -------------------------------------------------- check_against_program
PROGRAM = {"gvl_io.ra": "real", "GVL_IO.IB": "INT", "GVL_IO.rC": "REAL", "GVL_IO.xOther": "BOOL"}


def test_check_against_program_accepts_matching_names_any_case(tmp_path) -> None:
    check_against_program(load_tags(_write(tmp_path, GOOD)), PROGRAM)


def test_check_against_program_unknown_variable_names_the_tag(tmp_path) -> None:
    tags = load_tags(_write(tmp_path, GOOD))
    program = {k: v for k, v in PROGRAM.items() if k != "GVL_IO.rC"}
    with pytest.raises(ParameterError, match=r"GVL_IO\.rC"):
        check_against_program(tags, program)


def test_check_against_program_type_mismatch_names_the_tag(tmp_path) -> None:
    tags = load_tags(_write(tmp_path, GOOD))
    with pytest.raises(ParameterError, match=r"GVL_IO\.iB") as exc:
        check_against_program(tags, {**PROGRAM, "GVL_IO.IB": "DINT"})
    assert "INT" in str(exc.value) and "DINT" in str(exc.value)


def test_real_file_against_a_program_built_from_the_regulator(tags) -> None:
    inputs, outputs = Regulator.tags()
    iec = {t.tag: t.iec_type for t in tags}
    program = {n: iec[n] for n in (*inputs, *outputs)}
    check_against_program(tags, program)
    program[outputs[0]] = "LREAL"
    with pytest.raises(ParameterError, match=re.escape(outputs[0])):
        check_against_program(tags, program)


# ------------------------------------------------------------------ roles
def test_roles_of_the_real_file_as_declared(tags, raw) -> None:
    declared = {e["role"]: e["tag"] for e in raw["tags"] if "role" in e}
    roles = TagRoles.of(tags)
    assert roles.plc_heartbeat == declared["plc_heartbeat"] == "GVL_IO.udiPlcHeartbeat"
    assert roles.bench_heartbeat == declared["bench_heartbeat"] == "GVL_IO.udiBenchHeartbeat"
    for kind, table in (("alarm", roles.alarms), ("demand", roles.demands),
                        ("status", roles.status), ("estimate", roles.estimates)):  # fmt: skip
        assert table == {r.split(":")[1]: t for r, t in declared.items() if r.startswith(kind)}
    # every alarm output of the regulator feeds an alarm name, every thrust demand a thruster
    alarm_outputs = [n for n in Regulator.tags()[1] if n.startswith("GVL_IO.xAlm")]
    assert len(alarm_outputs) == 15  # 14 of sensors, position and plant; numeric (issue 16)
    assert sorted(roles.alarms.values()) == sorted(alarm_outputs)
    assert roles.alarms["posref1"] == "GVL_IO.xAlmPosRef1"
    assert roles.demands == {
        "az_ps": "GVL_IO.rAzPsThrustSp",
        "az_sb": "GVL_IO.rAzSbThrustSp",
        "bt1": "GVL_IO.rBt1ThrustSp",
        "bt2": "GVL_IO.rBt2ThrustSp",
    }
    # the estimate the controller acts on, and the bias as its feed-forward (issue 14)
    assert roles.estimates == {
        "north_m": "GVL_IO.rEstNorth",
        "east_m": "GVL_IO.rEstEast",
        "heading_deg": "GVL_IO.rEstHeading",
        "bias_x_kn": "GVL_IO.rBiasX",
        "bias_y_kn": "GVL_IO.rBiasY",
        "bias_n_knm": "GVL_IO.rBiasN",
    }
    # the runtime's status tags, and the program's own mode
    assert roles.status["mode"] == "GVL_IO.iModeActive"
    assert set(roles.status.values()) - {"GVL_IO.iModeActive"} == {t.tag for t in tags if t.runtime}


def test_roles_of_the_real_file_name_the_vessels_thrusters(tags) -> None:
    from vessel_model.params import read_vessel_file

    names = {t.name for t in read_vessel_file("psv").thrusters}
    assert set(TagRoles.of(tags).demands) == names


ROLED = """\
tags:
  - {tag: GVL_IO.udiBeat, type: UDINT, dir: from_plc, unit: "", modbus: 10, role: plc_heartbeat}
  - {tag: GVL_IO.udiMine, type: UDINT, dir: to_plc, unit: "", modbus: 0, role: bench_heartbeat}
  - {tag: GVL_IO.xRefOneBad, type: BOOL, dir: from_plc, unit: "", modbus: 12, role: alarm:posref1}
  - {tag: GVL_IO.rPortDemand, type: REAL, dir: from_plc, unit: "kN", modbus: 14, role: demand:az_ps}
  - {tag: GVL_IO.rOther, type: REAL, dir: from_plc, unit: "kN", modbus: 16}
"""


def test_roles_of_a_file_with_other_names(tmp_path) -> None:
    roles = load_roles(_write(tmp_path, ROLED))
    assert (roles.plc_heartbeat, roles.bench_heartbeat) == ("GVL_IO.udiBeat", "GVL_IO.udiMine")
    assert roles.alarms == {"posref1": "GVL_IO.xRefOneBad"}
    assert roles.demands == {"az_ps": "GVL_IO.rPortDemand"}
    assert roles.status == {} and roles.estimates == {}
    assert roles.require("demand:az_ps") == "GVL_IO.rPortDemand"
    assert roles.get("alarm:watchdog") is None
    assert roles.get("plc_heartbeat:x") is None and roles.get("alarm") is None


def test_a_missing_role_names_the_role_and_file(tmp_path) -> None:
    path = _write(tmp_path, ROLED)
    roles = load_roles(path)
    for role in ("alarm:watchdog", "demand:bt1", "status:stopped"):
        with pytest.raises(RoleError) as exc:
            roles.require(role)
        assert str(exc.value).startswith(f"{path}:1: tags: no tag has role {role};")
    assert isinstance(exc.value, ParameterError)  # the command line's one error line
    with pytest.raises(RoleError, match="plc_heartbeat"):
        TagRoles.of([]).require("plc_heartbeat")


@pytest.mark.parametrize(
    ("old", "new", "line", "words"),
    [
        ("role: plc_heartbeat", "role: heartbeat", 2, "must be one of"),
        ("role: alarm:posref1", "role: alarm", 4, "must be one of"),
        ("role: plc_heartbeat", "role: plc_heartbeat:x", 2, "must be one of"),
        ("role: alarm:posref1", "role: alarm:PosRef1", 4, "lower case"),
        ("modbus: 16}", "modbus: 16, role: estimate:north}", 6, "is one of north_m, east_m"),
        ("modbus: 16}", "modbus: 16, role: demand:az_ps}", 6, "already GVL_IO.rPortDemand's"),
        ("type: BOOL, dir: from_plc", "type: BOOL, dir: to_plc", 4, "must be from_plc"),
        ("type: BOOL, dir: from_plc", "type: INT, dir: from_plc", 4, "must be BOOL, not INT"),
        ("UDINT, dir: to_plc", "INT, dir: to_plc", 3, "must be UDINT or DINT, not INT"),
        (
            'dir: to_plc, unit: "", modbus: 0',
            'dir: from_plc, unit: "", modbus: 0',
            3,
            "must be to_plc",
        ),
    ],
)
def test_a_bad_role_names_file_line_and_tag(tmp_path, old, new, line, words) -> None:
    assert old in ROLED
    path = _write(tmp_path, ROLED.replace(old, new, 1))
    with pytest.raises(ParameterError) as exc:
        load_tags(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}:{line}: tags[{line - 2}] (")
    assert ".role: " in msg and words in msg
