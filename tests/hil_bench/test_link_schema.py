"""A scenario's ``link:`` read against the options its kind of target declares (issue 21):
another kind's option is refused at its file:line naming the kinds that take it, a bad
type or bound at its file:line, and a key of the file's own target is dropped when the
command line runs the scenario against another kind.

Line numbers are found in the text each test writes, never typed in.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from textlines import line_of

from dpkit.yamlfile import ParameterError
from hil_bench.overrides import override
from hil_bench.scenario import load_scenario
from hil_bench.targets import TARGETS

OPCUA = "opc.tcp://127.0.0.1:4840/dp"
MODBUS = "modbus://127.0.0.1:5020"


def _scenario(tmp_path: Path, target: str, link: str) -> tuple[Path, str]:
    text = f"name: s\nvessel: psv\nduration_s: 100\ntarget: '{target}'\nlink:\n{link}"
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    return path, text


def _refused(path: Path) -> str:
    with pytest.raises(ParameterError) as err:
        load_scenario(path)
    return str(err.value)


@pytest.mark.parametrize(
    ("target", "line", "takers"),
    [
        (OPCUA, "  word_order: little\n", "only modbus://… targets take it"),
        ("embedded", "  word_order: little\n", "only modbus://… targets take it"),
        (MODBUS, "  security: Basic256Sha256,Sign\n", "only opc.tcp://… targets take it"),
        ("softplc", "  username: operator\n", "only opc.tcp://… targets take it"),
        ("sil", "  timeout_s: 0.1\n",
         "only embedded, opc.tcp://… and modbus://… targets take it"),
    ],
)  # fmt: skip
def test_another_kinds_option_is_refused_at_its_line_naming_who_takes_it(
    tmp_path, target, line, takers
):
    key = line.split(":")[0].strip()
    path, text = _scenario(tmp_path, target, "  speed: 2\n" + line)
    message = _refused(path)
    assert message == (f"{path}:{line_of(text, key + ':')}: link.{key}: not an option of the "
                       f"target {target}; {takers}")  # fmt: skip


@pytest.mark.parametrize(
    ("target", "line", "words"),
    [
        (MODBUS, "  miss_limit: 2.5\n", "expected an integer, got 2.5"),
        (MODBUS, "  miss_limit: 0\n", "must be >= 1, got 0"),
        (OPCUA, "  miss_limit: 1001\n", "must be <= 1000, got 1001"),
        (OPCUA, "  timeout_s: 61\n", "must be <= 60, got 61"),
        ("embedded", "  timeout_s: 0\n", "must be > 0, got 0"),
        (MODBUS, "  timeout_s: fast\n", "expected a number, got 'fast'"),
        (MODBUS, "  word_order: middle\n", "must be one of big, little; got 'middle'"),
        (OPCUA, "  username: 7\n", "expected a string, got 7"),
        ("sil", "  speed: 1001\n", "must be <= 1000, got 1001"),
        (OPCUA, "  certificate: none.der\n", "no such file"),
    ],
)
def test_a_bad_type_or_bound_is_refused_at_its_line(tmp_path, target, line, words):
    key = line.split(":")[0].strip()
    path, text = _scenario(tmp_path, target, line)
    message = _refused(path)
    assert message.startswith(f"{path}:{line_of(text, key + ':')}: link.{key}: "), message
    assert words in message, message


@pytest.mark.parametrize("target", ["sil", "softplc", "embedded", OPCUA, MODBUS])
def test_a_key_no_kind_takes_is_unknown(tmp_path, target):
    path, text = _scenario(tmp_path, target, "  speed: 2\n  wordorder: big\n")
    assert _refused(path) == f"{path}:{line_of(text, 'wordorder')}: link.wordorder: unknown key"


def test_each_kind_gets_its_own_defaults(tmp_path):
    """The defaults each kind declares: the embedded soft-PLC's exchange budget is 0.1 s and
    its protocol OPC UA, a network PLC's budget is the link's own (its exchange period: no
    key); Modbus is big-endian."""
    links = {}
    for target in ("sil", "embedded", OPCUA, MODBUS):
        path, _ = _scenario(tmp_path, target, "  speed: 2\n")
        links[target] = load_scenario(path).link
    assert links["sil"] == {"speed": 2.0}
    assert links["embedded"] == {
        "speed": 2.0, "timeout_s": 0.1, "miss_limit": 3, "protocol": "opcua"
    }  # fmt: skip
    assert links[OPCUA] == {"speed": 2.0, "miss_limit": 3}
    assert links[MODBUS] == {"speed": 2.0, "miss_limit": 3, "word_order": "big"}


def test_a_file_targets_own_options_are_dropped_when_the_command_line_changes_the_target(
    tmp_path,
):
    """``--target softplc`` on a Modbus scenario runs it: the file's Modbus options are its
    own target's, and the scenario as run holds them no more (run again, it loads)."""
    path, _ = _scenario(tmp_path, MODBUS, "  speed: 2\n  word_order: little\n  timeout_s: 0.1\n")
    moved = override(load_scenario(path), target="softplc")
    assert moved.link == {"speed": 2.0}
    assert moved.data["link"] == {"speed": 2}
    to_opcua = override(load_scenario(path), target=OPCUA)
    assert to_opcua.link == {"speed": 2.0, "timeout_s": 0.1, "miss_limit": 3}


def test_an_option_the_command_line_sets_for_a_kind_that_takes_none_is_refused(tmp_path):
    path, _ = _scenario(tmp_path, OPCUA, "  speed: 2\n")
    with pytest.raises(ParameterError) as err:
        override(load_scenario(path), word_order="little")
    assert str(err.value) == (f"{path}: link.word_order, set on the command line: not an "
                              f"option of the target {OPCUA}; only modbus://… targets take "
                              "it")  # fmt: skip


def test_the_network_kinds_declare_what_their_links_take():
    """The keys each link module takes from a scenario (its own list, in its own module)
    are the keys its kind declares beyond every kind's ``tags`` and ``speed`` (and the
    embedded kind's own ``protocol``, which picks the link)."""
    from hil_bench.links.base import COMMON_OPTIONS
    from hil_bench.links.opcua import SCENARIO_OPTIONS

    def own(kind: str) -> set[str]:
        return {o.key for o in TARGETS[kind].link_options} - {"tags", "speed"}

    common = set(COMMON_OPTIONS) - {"period_s", "heartbeat_tag"}  # set by the bench
    assert own("opc.tcp") == set(SCENARIO_OPTIONS) | common
    assert own("modbus") == {"word_order"} | common
    assert own("embedded") == common | {"protocol"}
    assert TARGETS["embedded"].bench_options == ("protocol",)
    assert own("sil") == own("softplc") == set()


def test_a_base_files_option_for_its_own_target_is_dropped_where_a_child_changes_it(tmp_path):
    """``extends``: the paper's case names ``link.protocol`` for its embedded soft-PLC; a
    DP-2 file that extends it with ``target: softplc`` does not take it over, and a child
    that states the key itself for a target without it is refused at its own line."""
    base = tmp_path / "base.yaml"
    base.write_text("name: b\nvessel: psv\nduration_s: 100\ntarget: embedded\n"
                    "link: {protocol: modbus}\n", encoding="utf-8")  # fmt: skip
    child = tmp_path / "child.yaml"
    child.write_text("extends: base.yaml\nname: c\ntarget: softplc\n", encoding="utf-8")
    assert "protocol" not in load_scenario(child).link
    assert load_scenario(base).link["protocol"] == "modbus"
    text = "extends: base.yaml\nname: c\ntarget: softplc\nlink: {protocol: opcua}\n"
    child.write_text(text, encoding="utf-8")
    message = _refused(child)
    assert message.startswith(f"{child}:{line_of(text, 'link:')}: link.protocol: not an option")
