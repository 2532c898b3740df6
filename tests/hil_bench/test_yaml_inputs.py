"""YAML input files (issue 20, issue 21): aliases refused at their line before anything is
expanded, ``1e300``-style exponents read as numbers, libyaml's parser used where it is
installed, and every error's line number right on it (and on the pure-Python parser).

Line numbers are found in the text each test writes, never typed in.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from clirun import hil_bench
from textlines import line_of

from dpkit import yamlfile
from dpkit.yamlfile import ParameterError, load_yaml
from hil_bench.scenario import load_scenario

HEAD = "name: y\nvessel: psv\ntarget: sil\nduration_s: 10\n"
PURE = yamlfile.line_loader(yaml.SafeLoader)
"""The same loader on PyYAML's pure-Python parser, as where libyaml is not installed."""


@pytest.fixture(params=["default", "pure-python"])
def loader(request, monkeypatch) -> str:
    """Each test runs with the default loader (libyaml's where installed) and the pure one."""
    if request.param == "pure-python":
        monkeypatch.setattr(yamlfile, "LOADER", PURE)
    return request.param


def refused(tmp_path: Path, text: str) -> str:
    """The message of the :class:`ParameterError` that ``load_yaml`` raises for ``text``."""
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ParameterError) as err:
        load_yaml(path)
    return str(err.value)


def test_libyaml_parses_where_installed() -> None:
    """Issue 21: the C parser composes the nodes when PyYAML has libyaml."""
    assert yaml.__with_libyaml__, "PyYAML's wheels ship libyaml; this machine should have it"
    assert issubclass(yamlfile.LOADER, yaml.CSafeLoader)


@pytest.mark.parametrize(
    ("text", "marker"),
    [
        (HEAD + "base: &b {speed_kn: 1}\nwind: *b\n", "wind"),
        (HEAD + "list:\n  - &one 1\n  - 2\n  - *one\n", "*one"),
        (HEAD + "flow: [&x 1,\n  2, *x]\n", "*x"),
        (HEAD + "base: &b {a: 1}\nother:\n  <<: *b\n", "<<"),
        (HEAD + "cycle: &c [1, *c]\n", "cycle"),
    ],
    ids=["mapping value", "sequence item", "flow sequence", "merge key", "cycle"],
)
def test_an_alias_is_refused_at_its_line(tmp_path: Path, loader: str, text, marker) -> None:
    path = tmp_path / "s.yaml"
    line = line_of(text, marker)
    assert refused(tmp_path, text).startswith(f"{path}:{line}: invalid YAML (alias *"), refused(
        tmp_path, text
    )


def test_an_alias_bomb_is_refused_before_it_is_expanded(tmp_path: Path) -> None:
    """9 levels of 10 aliases: 10**9 leaves if expanded (minutes and gigabytes); refused
    at the first alias's line, by the command a user runs."""
    levels = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    levels += [f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 10)}]" for k in range(1, 10)]
    text = HEAD + "description: bomb\nbomb:\n" + "".join(f"  {ln}\n" for ln in levels)
    assert len(text.encode()) < 1100
    path = tmp_path / "bomb.yaml"
    path.write_text(text, encoding="utf-8")
    done = hil_bench("validate", str(path), timeout=120)
    assert done.returncode == 2, done.stdout + done.stderr
    assert "Traceback" not in done.stderr
    assert done.stderr.strip() == (
        f"error: {path}:{line_of(text, 'a1:')}: invalid YAML (alias *a0: aliases are not "
        "allowed in bench files; write the value out)"
    )


def test_an_anchor_without_alias_is_harmless(tmp_path: Path, loader: str) -> None:
    path = tmp_path / "s.yaml"
    path.write_text("a: &x 1\nb: [&y 2, 3]\n", encoding="utf-8")
    assert load_yaml(path) == {"a": 1, "b": [2, 3]}


@pytest.mark.parametrize(
    ("literal", "value"),
    [
        ("1e300", 1e300),
        ("-2E-3", -2e-3),
        ("+5e+2", 500.0),
        ("1.5e3", 1500.0),
        (".5e1", 5.0),
        ("1_000e-3", 1.0),
        ("1.0e+3", 1000.0),  # YAML 1.1's own form, as before
        ("2.5", 2.5),
        ("7", 7),
    ],
)
def test_exponent_floats_are_numbers(tmp_path: Path, loader: str, literal, value) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(f"x: {literal}\ny: '{literal}'\n", encoding="utf-8")
    got = load_yaml(path)
    assert got["x"] == value and type(got["x"]) is type(value)
    assert got["y"] == literal  # quoted: still a string


def test_exponent_floats_in_a_scenario_are_numbers_or_refused_as_not_finite(
    tmp_path: Path, loader: str
) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(HEAD.replace("duration_s: 10", "duration_s: 1.2e1"), encoding="utf-8")
    assert load_scenario(path).duration_s == 12.0
    text = HEAD.replace("duration_s: 10", "duration_s: 1e999")
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ParameterError) as err:
        load_scenario(path)
    assert str(err.value) == f"{path}:{line_of(text, 'duration_s')}: duration_s: must be finite"


@pytest.mark.parametrize(
    ("text", "marker", "reason"),
    [
        (HEAD + "a:\n  b: 1\n  b: 2\n", "b: 2", "duplicate key 'b'"),
        (HEAD + "when: 2001-13-45\n", "when", "cannot read '2001-13-45' as timestamp"),
        (HEAD + "n: !!int ten\n", "n:", "cannot read 'ten' as int"),
        (HEAD + "a: [1, 2\nb: 3\n", None, ""),
        (HEAD + "x: {a: 1}: 2\n", "x:", "mapping values are not allowed"),
        (HEAD + "deep: " + "[" * 5000 + "]" * 5000 + "\n", "deep", "nested too deeply"),
        (HEAD + "deep: " + "[" * 70 + "]" * 70 + "\n", "deep", "nested too deeply"),
        (HEAD + "c: a\x07b\n", "c:", "character #x0007 is not allowed"),
        (HEAD + "e: é\nc: a\x07b\n", "c:", "character #x0007 is not allowed"),
    ],
    ids=[
        "duplicate",
        "timestamp",
        "tag",
        "unclosed",
        "colon",
        "deep",
        "deeper than 64",
        "control",
        "control after non-ASCII",
    ],
)
def test_error_lines_are_right(tmp_path: Path, loader: str, text, marker, reason) -> None:
    path = tmp_path / "s.yaml"
    message = refused(tmp_path, text)
    if marker is None:  # where the parser notices: the line after the open list, or the end
        assert message.startswith(f"{path}:") and "invalid YAML" in message, message
        return
    assert message.startswith(f"{path}:{line_of(text, marker)}: invalid YAML ({reason}"), message


def test_moderate_nesting_loads(tmp_path: Path, loader: str) -> None:
    path = tmp_path / "s.yaml"
    path.write_text("deep: " + "[" * 60 + "1" + "]" * 60 + "\n", encoding="utf-8")
    value = load_yaml(path)["deep"]
    for _ in range(60):
        value = value[0]
    assert value == 1
