"""Help, banner and messages (issue 12, case 11): every option shows its default, the
manual's command reference is the parsers', the soft-PLC's first line says what it serves,
messages off a terminal are one line each, and an unreachable PLC is status 3 from probe
as from run."""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from hil_bench.cli import build_parser
from hil_bench.local_plc import softplc
from plc.softplc import native
from plc.tags import TAGS_FILE

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
CLI_PAGE = ROOT / "docs" / "cli.md"
OPTION = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")


def _commands(parser: argparse.ArgumentParser, prefix: str = "") -> dict:
    """Every command and sub-command of ``parser``: {"plc check": its parser, ...}."""
    found = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found[prefix + name] = sub
                found.update(_commands(sub, f"{prefix}{name} "))
    return found


def _options(parser: argparse.ArgumentParser) -> set[str]:
    """The long options of one command, ``--help`` left out."""
    return {
        o for a in parser._actions for o in a.option_strings if o.startswith("--") and o != "--help"
    }


COMMANDS = _commands(build_parser())


@pytest.fixture(autouse=True)
def _wide_help(monkeypatch):
    """argparse wraps help at the terminal's width; wide, each option's text is one line."""
    monkeypatch.setenv("COLUMNS", "1000")


def _help_entries(parser: argparse.ArgumentParser) -> dict[str, str]:
    """The help text of each option, as ``--help`` prints it: {"--tags": "--tags TAGS  tag
    file (default: ...)"}, wrapped lines joined."""
    entries: dict[str, str] = {}
    current = None
    for line in parser.format_help().splitlines():
        head = re.match(r"^  (-\S+)", line)
        if head:
            current = head.group(1).rstrip(",")
            entries[current] = line.strip()
        elif current is not None and line.startswith("    "):
            entries[current] += " " + line.strip()
        else:
            current = None
    return entries


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_option_of_every_command_shows_its_default(name):
    parser = COMMANDS[name]
    entries = _help_entries(parser)
    for action in parser._actions:
        if not action.option_strings or "--help" in action.option_strings:
            continue
        first = action.option_strings[0]
        assert first in entries, f"{name}: {first} missing from --help"
        said = entries[first]
        assert "(default: " in said or "(required)" in said, f"{name} {first}: {said}"


def test_probe_word_order_says_what_it_is_and_its_default():
    text = _help_entries(COMMANDS["probe"])["--word-order"]
    assert "REAL" in text and "(default: big)" in text


def test_plc_help_shows_ports_and_pki_defaults():
    entries = _help_entries(COMMANDS["plc"])
    assert "(default: 127.0.0.1:5020)" in entries["--modbus"]
    assert "(default: opc.tcp://127.0.0.1:4840/dp)" in entries["--opcua"]
    assert "softplc-pki)" in entries["--pki"]


def _reference() -> dict[str, str]:
    """The manual's command reference (docs/cli.md): {command: text of its bullet}."""
    section = CLI_PAGE.read_text(encoding="utf-8").split("\n## Commands\n", 1)[1]
    section = section.split("\n## ", 1)[0]
    bullets = re.split(r"\n- ", "\n" + section)[1:]
    reference = {}
    for bullet in bullets:
        words = re.match(r"`([a-z]+(?: [a-z]+)?)", bullet)
        assert words, bullet
        name = words.group(1)
        if name not in COMMANDS:  # "plc check" against "plc [--config ...]"
            name = name.split()[0]
        reference[name] = bullet
    return reference


def test_the_command_reference_lists_every_command_with_exactly_its_options():
    reference = _reference()
    assert set(reference) == set(COMMANDS)
    for name, bullet in reference.items():
        assert set(OPTION.findall(bullet)) == _options(COMMANDS[name]), name


def test_readme_command_lines_use_only_options_that_exist():
    """Every ``hil-bench COMMAND ...`` the README and the manual show names options of that
    command."""
    pages = [README, *sorted((ROOT / "docs").glob("*.md"))]
    text = "\n".join(page.read_text(encoding="utf-8") for page in pages)
    seen = 0
    for m in re.finditer(r"hil-bench ([a-z]+)( [a-z]+)?([^`#\n]*)", text):
        name, sub, rest = m.group(1), m.group(2) or "", m.group(3)
        if name + sub in COMMANDS:  # a sub-command: "plc check"
            name += sub
        elif name in COMMANDS:
            rest = sub + rest
        else:
            continue
        seen += 1
        unknown = set(OPTION.findall(rest)) - _options(COMMANDS[name]) - {"--help"}
        assert not unknown, f"README or docs/: hil-bench {name}{rest}"
    assert seen >= 10


def _cli(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    """``hil-bench ARGS`` with its output to pipes, as in CI or under grep."""
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"} if env is None else env
    return subprocess.run([sys.executable, "-m", "hil_bench.cli", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=300, env=env)  # fmt: skip


def test_messages_are_one_line_when_the_output_is_not_a_terminal(tmp_path):
    """No COLUMNS, output to a pipe: a long error and a long ok line are one line each."""
    deep = tmp_path.joinpath(*["a-long-folder-name"] * 6)
    deep.mkdir(parents=True)
    bad = deep / "bad.yaml"
    bad.write_text("name: x\nduration_s: -10\n", encoding="utf-8")
    good = deep / "good.yaml"
    good.write_text(f"extends: {ROOT / 'scenarios' / 'calm_box.yaml'}\nname: good\n")
    out = _cli("validate", str(bad), str(good))
    assert out.returncode == 2
    errors = out.stderr.strip().splitlines()
    assert len(errors) == 1 and str(bad) in errors[0] and len(errors[0]) > 80, out.stderr
    ok = [line for line in out.stdout.splitlines() if line.startswith("ok ")]
    assert len(ok) == 1 and str(good) in ok[0], out.stdout


@pytest.mark.slow
def test_an_unreachable_plc_is_status_3_from_probe_as_from_run(tmp_path):
    """Nothing listens at the URL: probe and run both say so in one line and exit 3."""
    url = "modbus://127.0.0.1:9"
    probed = _cli("probe", url)
    ran = _cli("run", "scenarios/paper_beam_sea_modbus.yaml", "--target", url,
               "--duration-s", "5", "--out", str(tmp_path / "run"))  # fmt: skip
    assert (probed.returncode, ran.returncode) == (3, 3), probed.stderr + ran.stderr
    for out in (probed, ran):
        assert "Traceback" not in out.stderr and "127.0.0.1:9" in out.stderr


def test_the_soft_plc_banner_names_tag_file_word_order_speed_and_ports(tmp_path):
    log = tmp_path / "plc.log"
    pki = tmp_path / "pki"
    with softplc("--tags", str(TAGS_FILE), "--word-order", "little", "--speed", "2",
                 "--pki", str(pki), log=log) as plc:  # fmt: skip
        first = log.read_text(encoding="utf-8").splitlines()[0]
    engine = native.flavour()  # C where the machine has a C compiler
    assert first.startswith(f"soft-PLC: DP_MAIN every 50 ms (compiled ST backend in {engine}) "
                            "at speed 2x"), first  # fmt: skip
    assert f"tags {TAGS_FILE};" in first
    assert f"Modbus TCP 127.0.0.1:{plc['modbus']} (word order little)" in first
    assert f"OPC UA opc.tcp://127.0.0.1:{plc['opcua']}/dp (" in first
    assert f"PKI {pki})" in first
