"""The scenario schema: every kind of bad file is refused with its file, line and key, and
the command line says so in one message (exit 2, no traceback); good files load.

Line numbers are computed from the text each test writes, never typed in.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest
from clirun import hil_bench

from dpkit.yamlfile import ParameterError
from hil_bench.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / "scenarios").glob("*.yaml")) + sorted(
    (ROOT / "scenarios" / "dp2").glob("*.yaml")
)
HEAD = "name: bad\nvessel: psv\ntarget: softplc\nduration_s: 100\ndt_s: 0.05\n"


@dataclass(frozen=True)
class Bad:
    """A bad scenario: its text, the line holding the fault (found in the text by ``marker``),
    the dotted key the message must name and a word of the reason."""

    id: str
    text: str
    marker: str
    key: str
    reason: str


def _line_of(text: str, marker: str) -> int:
    """1-based line of the only line of ``text`` that contains ``marker``."""
    lines = [k for k, line in enumerate(text.splitlines(), 1) if marker in line]
    assert len(lines) == 1, f"marker {marker!r} is not on exactly one line"
    return lines[0]


def _event(body: str) -> str:
    return HEAD + "timeline:\n  - {at_s: 10, event: setpoint, north_m: 1.0}\n" + body


BAD = [
    Bad("unknown top-level key", HEAD + "speeed: 3\n", "speeed", "speeed", "unknown key"),
    Bad(
        "unknown key in criteria",
        HEAD + "criteria:\n  settle_s: 10\n  position_maxx_m: 3\n",
        "position_maxx_m",
        "criteria.position_maxx_m",
        "unknown key",
    ),
    Bad(
        "unknown key in an event",
        _event("  - {at_s: 20, event: thruster_trip, thruster: bt1, colour: red}\n"),
        "colour",
        "timeline[1].colour",
        "unknown key",
    ),
    Bad(
        "string for duration_s",
        "name: bad\ntarget: softplc\nduration_s: long\n",
        "duration_s",
        "duration_s",
        "expected a number",
    ),
    Bad(
        "list for criteria",
        HEAD + "criteria: [settle_s, 10]\n",
        "criteria:",
        "criteria",
        "expected a mapping",
    ),
    Bad(
        "negative at_s",
        _event("  - {at_s: -5, event: mode, mode: standby}\n"),
        "at_s: -5",
        "timeline[1].at_s",
        ">= 0",
    ),
    Bad(
        "settle_s as long as the run",
        HEAD + "criteria:\n  settle_s: 100\n",
        "settle_s",
        "criteria.settle_s",
        "leaves nothing",
    ),
    Bad(
        "log interval not a whole number of steps",
        HEAD + "log_interval_s: 0.07\n",
        "log_interval_s",
        "log_interval_s",
        "whole number of steps",
    ),
    Bad(
        "heading_deg 400 in a set-point event",
        _event("  - {at_s: 20, event: setpoint, heading_deg: 400}\n"),
        "heading_deg: 400",
        "timeline[1].heading_deg",
        "<= 360",
    ),
    Bad(
        "event at the end of the run",
        _event("  - {at_s: 100, event: mode, mode: standby}\n"),
        "at_s: 100",
        "timeline[1].at_s",
        "outside the run",
    ),
    Bad(
        "event after the end of the run",
        _event("  - {at_s: 250, event: mode, mode: standby}\n"),
        "at_s: 250",
        "timeline[1].at_s",
        "outside the run",
    ),
    Bad(
        "unknown thruster",
        _event("  - {at_s: 20, event: thruster_trip, thruster: bt9}\n"),
        "bt9",
        "timeline[1].thruster",
        "bt9",
    ),
    Bad(
        "unknown sensor",
        _event("  - {at_s: 20, event: sensor_freeze, sensor: pos9}\n"),
        "pos9",
        "timeline[1].sensor",
        "pos9",
    ),
    Bad(
        "a sensor_nan value that is a number",
        _event("  - {at_s: 20, event: sensor_nan, sensor: gyro1, value: 7}\n"),
        "sensor_nan",
        "timeline[1].value",
        "expected a string",
    ),
    Bad(
        "a sensor_nan value that is not nan or an infinity",
        _event("  - {at_s: 20, event: sensor_nan, sensor: gyro1, value: huge}\n"),
        "huge",
        "timeline[1].value",
        "nan, inf, -inf",
    ),
    Bad(
        "unknown generator",
        _event("  - {at_s: 20, event: generator_trip, generator: DG9}\n"),
        "DG9",
        "timeline[1].generator",
        "DG9",
    ),
    Bad(
        "stuck_angle on a tunnel",
        _event("  - {at_s: 20, event: stuck_angle, thruster: bt1}\n"),
        "stuck_angle",
        "timeline[1].thruster",
        "tunnel",
    ),
    Bad(
        "stuck_pitch on an azimuth",
        _event("  - {at_s: 20, event: stuck_pitch, thruster: az_ps}\n"),
        "stuck_pitch",
        "timeline[1].thruster",
        "azimuth",
    ),
    Bad(
        "unknown channel in a jump size",
        _event(
            "  - at_s: 20\n    event: sensor_jump\n    sensor: pos1\n    size:\n"
            "      north_m: 10\n      up_m: 3\n"
        ),
        "up_m",
        "timeline[1].size.up_m",
        "no channel",
    ),
    Bad(
        "unknown expected alarm",
        HEAD + "criteria:\n  settle_s: 10\n  expected_alarms: [posref1, kraken]\n",
        "expected_alarms",
        "criteria.expected_alarms",
        "kraken",
    ),
    Bad(
        "extends a missing file",
        "# a child of nothing\nname: orphan\nextends: no_such_base.yaml\nduration_s: 10\n",
        "extends",
        "extends",
        "no_such_base.yaml",
    ),
]


def _write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("bad", BAD, ids=[b.id for b in BAD])
def test_bad_file_names_file_line_and_key(tmp_path, bad):
    """load_scenario raises ParameterError starting with FILE:LINE: key.path: reason."""
    path = _write(tmp_path, "case.yaml", bad.text)
    with pytest.raises(ParameterError) as err:
        load_scenario(path)
    msg = str(err.value)
    line = _line_of(bad.text, bad.marker)
    assert msg.startswith(f"{path}:{line}: {bad.key}: "), msg
    assert bad.reason in msg


ENVIRONMENT_EVENTS = [
    (
        "flow",
        _event("  - {at_s: 20, event: environment, wind: {speed_kn: -3, from_deg: 90}}\n"),
        "speed_kn: -3",
    ),
    (
        "block",
        _event(
            "  - at_s: 20\n    event: environment\n    wind:\n      from_deg: 90\n"
            "      speed_kn: -3\n"
        ),
        "speed_kn: -3",
    ),
]


@pytest.mark.parametrize(("text", "marker"), [e[1:] for e in ENVIRONMENT_EVENTS],
                         ids=[e[0] for e in ENVIRONMENT_EVENTS])  # fmt: skip
def test_bad_value_in_an_environment_event_names_file_line_and_key(tmp_path, text, marker):
    """An environment event's weather is checked like the scenario's own, and its message has
    the same shape: FILE:LINE: key.path: (one line number, that of the bad key)."""
    path = _write(tmp_path, "case.yaml", text)
    with pytest.raises(ParameterError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}:{_line_of(text, marker)}: timeline[1].wind.speed_kn: "), msg
    assert ">= 0" in msg


def _cycle(folder: Path) -> tuple[Path, Path, str]:
    """a.yaml extends b.yaml extends a.yaml; the error is at b's extends line."""
    a = _write(folder, "a.yaml", "# first of two\nextends: b.yaml\nname: a\n")
    b_text = "name: b\ntarget: softplc\nduration_s: 10\n\nextends: a.yaml\n"
    b = _write(folder, "b.yaml", b_text)
    return a, b, f"{b}:{_line_of(b_text, 'extends')}: extends: "


def test_extends_cycle_is_refused(tmp_path):
    """A cycle of extends is named at the extends line of the file that closes it."""
    a, _, where = _cycle(tmp_path)
    with pytest.raises(ParameterError) as err:
        load_scenario(a)
    assert str(err.value).startswith(where), err.value
    assert "cycle" in str(err.value)


def test_self_extends_is_a_cycle(tmp_path):
    text = "name: me\n# comment\nextends: me.yaml\nduration_s: 10\n"
    path = _write(tmp_path, "me.yaml", text)
    with pytest.raises(ParameterError) as err:
        load_scenario(path)
    assert str(err.value).startswith(f"{path}:{_line_of(text, 'extends')}: extends: ")
    assert "cycle" in str(err.value)


BASE_ERRORS = [
    ("unknown key", "# base\n\nname: base\nduration_s: 100\nwindy: 3\n", "windy", "windy"),
    (
        "bad event",
        "name: base\nduration_s: 100\ntimeline:\n\n  - {at_s: 5, event: thruster_trip, "
        "thruster: bt9}\n",
        "bt9",
        "timeline[0].thruster",
    ),
    (
        "bad criteria",
        "name: base\n\n\nduration_s: 100\ncriteria:\n  settle_s: 3\n  foo: 1\n",
        "foo",
        "criteria.foo",
    ),
    (
        "bad environment",
        "name: base\nduration_s: 100\n\nenvironment:\n  wind: {speed_kn: -4, from_deg: 90}\n",
        "speed_kn",
        "environment.wind.speed_kn",
    ),
]


def _child_of(folder: Path) -> tuple[Path, str]:
    text = "# a child with keys on other lines than the base's\n\n\n\n\n\n\n\n" + (
        "extends: base.yaml\nname: child\ntarget: softplc\n"
    )
    return _write(folder, "child.yaml", text), text


@pytest.mark.parametrize(("what", "base_text", "marker", "key"), BASE_ERRORS)
def test_error_in_a_base_file_names_the_base(tmp_path, what, base_text, marker, key):
    """An error in a base file is reported at the base file's path and line, not the child's."""
    base = _write(tmp_path, "base.yaml", base_text)
    child, _ = _child_of(tmp_path)
    with pytest.raises(ParameterError) as err:
        load_scenario(child)
    msg = str(err.value)
    assert msg.startswith(f"{base}:{_line_of(base_text, marker)}: {key}: "), msg


def test_error_in_the_child_names_the_child(tmp_path):
    """A child's own key keeps the child's file and line after the merge."""
    _write(tmp_path, "base.yaml", "name: base\nduration_s: 100\ntarget: softplc\n")
    text = "extends: base.yaml\nname: child\n\ncriteria: {settle_s: 10, bogus: 1}\n"
    child = _write(tmp_path, "child.yaml", text)
    with pytest.raises(ParameterError) as err:
        load_scenario(child)
    assert str(err.value).startswith(f"{child}:{_line_of(text, 'bogus')}: criteria.bogus: ")


# ------------------------------------------------------------------ command line


def _all_bad(folder: Path) -> list[tuple[Path, str]]:
    """Every bad file of this module written to ``folder``, with the message start expected."""
    out = []
    for k, bad in enumerate(BAD):
        sub = folder / f"case{k:02d}"
        sub.mkdir()
        path = _write(sub, "case.yaml", bad.text)
        out.append((path, f"{path}:{_line_of(bad.text, bad.marker)}: {bad.key}: "))
    cyc = folder / "cycle"
    cyc.mkdir()
    a, _, where = _cycle(cyc)
    out.append((a, where))
    for k, (_, base_text, marker, key) in enumerate(BASE_ERRORS):
        sub = folder / f"base{k}"
        sub.mkdir()
        base = _write(sub, "base.yaml", base_text)
        child, _ = _child_of(sub)
        out.append((child, f"{base}:{_line_of(base_text, marker)}: {key}: "))
    return out


def test_validate_reports_each_bad_file_and_exits_2(tmp_path):
    """`hil-bench validate` on all the bad files: one error line each, status 2, no traceback."""
    cases = _all_bad(tmp_path)
    out = hil_bench("validate", *(str(p) for p, _ in cases))
    assert out.returncode == 2, out.stdout + out.stderr
    assert "Traceback" not in out.stderr
    errors = [line for line in out.stderr.splitlines() if line.strip()]
    assert len(errors) == len(cases), out.stderr
    for (_, expected), line in zip(cases, errors, strict=True):
        assert line.startswith("error: "), line
        assert line.removeprefix("error: ").startswith(expected), (expected, line)
    assert "ok" not in out.stdout


@pytest.mark.parametrize("k", [0, 3, 9, 16])
def test_run_refuses_a_bad_file_with_exit_2(tmp_path, k):
    """`hil-bench run` stops before running: status 2, the one message, no traceback, no folder."""
    bad = BAD[k]
    path = _write(tmp_path, "case.yaml", bad.text)
    out = hil_bench("run", str(path), "--out", str(tmp_path / "run"))
    assert out.returncode == 2, out.stdout + out.stderr
    assert "Traceback" not in out.stderr
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, out.stderr
    assert f"{path}:{_line_of(bad.text, bad.marker)}: {bad.key}: " in lines[0]
    assert not (tmp_path / "run").exists()


def test_run_refuses_an_extends_cycle_with_exit_2(tmp_path):
    a, _, where = _cycle(tmp_path)
    out = hil_bench("run", str(a), "--out", str(tmp_path / "run"))
    assert out.returncode == 2, out.stdout + out.stderr
    assert "Traceback" not in out.stderr
    assert where in out.stderr


def test_every_shipped_scenario_validates():
    """`hil-bench validate` on every shipped file: exit 0, one ok line per file."""
    out = hil_bench("validate", *(str(p.relative_to(ROOT)) for p in SHIPPED))
    assert out.returncode == 0, out.stdout + out.stderr
    assert out.stderr.strip() == ""
    for p in SHIPPED:
        assert f"ok {p.relative_to(ROOT)}: " in out.stdout


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_shipped_scenario_loads(path):
    s = load_scenario(path)
    assert s.source == str(path)
    assert s.sources[0] == str(path)
    assert all(0.0 <= e.at_s < s.duration_s for e in s.timeline)
    assert s.criteria.settle_s < s.duration_s


# ------------------------------------------------------------------ extends merge
def test_extends_gives_the_childs_keys_and_the_bases_others(tmp_path):
    """The child's keys over the base's, mapping by mapping at every depth; a list (the
    timeline) or a scalar replaces the base's whole; the rest is the base's."""
    base_text = (
        "name: base\ndescription: the base\nvessel: psv\ntarget: sil\nduration_s: 400\n"
        "dt_s: 0.05\nlog_interval_s: 0.5\n"
        "environment:\n  wind: {speed_kn: 20, from_deg: 90}\n  current: {speed_kn: 1.5, "
        "from_deg: 45}\n  seed: 7\n"
        "setpoint: {north_m: 3.0, east_m: -2.0, heading_deg: 10.0}\n"
        "timeline:\n  - {at_s: 100, event: thruster_trip, thruster: bt1}\n"
        "  - {at_s: 150, event: thruster_trip, thruster: bt2}\n"
        "criteria:\n  settle_s: 50\n  position_max_m: 9.0\n"
    )
    base = _write(tmp_path, "base.yaml", base_text)
    sub = tmp_path / "children"
    sub.mkdir()
    child_text = (
        "extends: ../base.yaml\nname: child\nduration_s: 300\n"
        "environment:\n  wind: {speed_kn: 35}\n"
        "setpoint: {east_m: 4.0}\n"
        "timeline:\n  - {at_s: 200, event: generator_trip, generator: DG2}\n"
        "criteria: {position_max_m: 7.5}\n"
    )
    child = _write(sub, "child.yaml", child_text)
    s = load_scenario(child)
    # the child's keys
    assert s.name == "child"
    assert s.duration_s == 300.0
    # environment.wind merged: the child's speed, the base's direction; current and seed kept
    assert (s.environment.wind.speed_kn, s.environment.wind.from_deg) == (35, 90)
    assert (s.environment.current.speed_kn, s.environment.current.from_deg) == (1.5, 45)
    assert s.environment.seed == 7
    assert s.setpoint == (3.0, 4.0, 10.0)
    assert s.criteria.get("position_max_m").limit == 7.5
    assert s.criteria.settle_s == 50.0
    # a list replaces the base's: one event, not three
    assert [(e.at_s, e.kind, e.args) for e in s.timeline] == [
        (200.0, "generator_trip", {"generator": "DG2"})
    ]
    # the base's others
    assert s.description == "the base"
    assert s.target == "sil"
    assert s.log_interval_s == 0.5
    # where it came from
    assert s.source == str(child)
    assert [Path(p).resolve() for p in s.sources] == [child.resolve(), base.resolve()]
    assert s.data["name"] == "child"
    assert "extends" not in s.data
    assert s.data["setpoint"] == {"north_m": 3.0, "east_m": 4.0, "heading_deg": 10.0}


def test_extends_keeps_the_bases_link_and_its_paths(tmp_path):
    """A wrapper that states only ``link.timeout_s`` keeps the base's speed, word order and
    tag file, the tag file still found beside the base (issue 12, case 8); a bad key of the
    merged section is named at the file and line that state it."""
    tags = (ROOT / "plc" / "tags.yaml").read_text()
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "moved.yaml").write_text(tags)
    _write(tmp_path / "maps", "base.yaml",
           "name: base\ntarget: modbus://127.0.0.1:5020\nduration_s: 100\n"
           "link: {speed: 5, word_order: little, tags: moved.yaml}\n")  # fmt: skip
    child = _write(tmp_path, "child.yaml", "extends: maps/base.yaml\nname: c\n"
                   "link:\n  timeout_s: 0.02\n")  # fmt: skip
    s = load_scenario(child)
    assert s.link["speed"] == 5.0 and s.link["word_order"] == "little"
    assert s.link["timeout_s"] == 0.02
    assert Path(s.link["tags"]).resolve() == (tmp_path / "maps" / "moved.yaml").resolve()
    text = "extends: maps/base.yaml\nname: c\nlink:\n\n  timeout_s: -1\n"
    bad = _write(tmp_path, "bad.yaml", text)
    with pytest.raises(ParameterError) as err:
        load_scenario(bad)
    assert str(err.value).startswith(f"{bad}:{_line_of(text, 'timeout_s')}: link.timeout_s: ")


@pytest.mark.parametrize(
    ("target", "plc", "link", "speed"),
    [
        ("modbus://127.0.0.1:5020", "plc: {speed: 4}\n", "", 1.0),  # an AC500: 1
        ("opc.tcp://127.0.0.1:4840/dp", "", "link: {speed: 10}\n", 10.0),
        ("embedded", "plc: {speed: 4}\n", "", 4.0),  # the soft-PLC the bench starts
        ("embedded", "plc: {speed: 4}\n", "link: {speed: 2}\n", 2.0),
        ("embedded", "", "", 1.0),
    ],
)
def test_link_speed_defaults_by_target(tmp_path, target, plc, link, speed):
    """A network PLC runs at 1 unless its link says otherwise; the embedded soft-PLC at the
    plc section's speed (issue 12, item 2)."""
    path = _write(tmp_path, "s.yaml", f"name: s\nduration_s: 100\ntarget: {target}\n{plc}{link}")
    assert load_scenario(path).link["speed"] == speed


def test_dp2_scenario_against_a_network_plc_runs_at_1():
    """The README's FAT step 3: a DP-2 scenario with ``--target modbus://`` is on the wall
    clock at 1, as an AC500 runs; the paper's case still runs its embedded soft-PLC at its
    plc.speed."""
    from hil_bench.overrides import override

    dp2 = load_scenario(ROOT / "scenarios" / "dp2" / "posref1_jump.yaml")
    assert override(dp2, target="modbus://192.168.0.10:502").link["speed"] == 1.0
    paper = load_scenario(ROOT / "scenarios" / "paper_beam_sea.yaml")
    assert paper.link["speed"] == paper.data["plc"]["speed"] == 8.0


def test_extends_hash_covers_the_base(tmp_path):
    """Changing only the base changes the child's sha256."""
    _write(tmp_path, "base.yaml", "name: base\ntarget: sil\nduration_s: 100\n")
    child = _write(tmp_path, "child.yaml", "extends: base.yaml\nname: child\n")
    first = load_scenario(child).sha256
    _write(tmp_path, "base.yaml", "name: base\ntarget: sil\nduration_s: 200\n")
    second = load_scenario(child)
    assert second.duration_s == 200.0
    assert second.sha256 != first


def test_shipped_dp2_file_merges_over_the_paper_case():
    """dp2/posref1_jump.yaml: its own name, target and timeline; the paper's weather."""
    paper = load_scenario(ROOT / "scenarios" / "paper_beam_sea.yaml")
    s = load_scenario(ROOT / "scenarios" / "dp2" / "posref1_jump.yaml")
    assert s.name == "dp2_posref1_jump"
    assert s.target == "softplc" and paper.target == "embedded"
    assert s.environment == paper.environment
    assert (s.duration_s, s.dt_s, s.setpoint) == (paper.duration_s, paper.dt_s, paper.setpoint)
    assert [(e.at_s, e.kind) for e in s.timeline] == [(600.0, "sensor_jump")]
    assert s.timeline[0].args == {"sensor": "pos1", "size": {"north_m": 10.0}}
    assert s.criteria.expected_alarms == ("posref1",)
    assert s.criteria.get("position_max_m").limit == pytest.approx(82.8 / 4)
