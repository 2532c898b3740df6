"""Bounded fuzzers of the YAML input files: scenarios, the tag file and vessel files.

Each test takes the shipped, valid files, mutates them (:mod:`.mutations`: keys deleted,
renamed or duplicated, values of the wrong type or at the edges, text truncated, random
characters and bytes, broken indentation, hostile YAML) and feeds them to the product
the way a user does. The product's rule: a bad file gets ONE clear error naming the file,
the line and the key (``hil-bench`` exits 2, no traceback); never an exception from deep
inside, a hang or a corrupt result.

Reproducible for CI: every test runs with ``derandomize=True`` (the examples follow from
the test's source, so every run and every machine draws the same ones, and no example
database is read or written). A failure shows the mutated file's bytes; the regression
tests at the end pin each bug found by the fuzzers, or by probing around them, with the
exact message it gets now. Bounded: a fixed
number of examples each, the whole file in well under a minute on two cores; a run that
does not finish in its time limit fails as a hang.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shutil
from collections.abc import Iterator
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from textlines import line_of

from hil_bench.cli import main
from hil_bench.scenario import load_scenario, needed_roles
from plc.tags import TAGS_FILE, load_roles, load_tags
from vessel_model import ParameterError, load_vessel
from vessel_model.params import DATA_DIR, read_vessel_file

from .guards import time_limit
from .mutations import data_nudges, dump, mutated_file

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
SHIPPED = sorted(p.relative_to(SCENARIOS) for p in SCENARIOS.rglob("*.yaml"))
VESSEL = DATA_DIR / "psv.yaml"
HYDRO = DATA_DIR / "psv_shipx_hydro.json"

FUZZ = settings(
    derandomize=True,
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
MESSAGE = re.compile(r"(?P<file>[^:\n]+?\.ya?ml)(?::(?P<line>\d+))?: (?P<rest>.*)")
"""``FILE[:LINE]: REST``, the form of every input error."""
YAML_ERRORS = (yaml.YAMLError, RecursionError, ValueError, TypeError)
"""What ``yaml.safe_load`` raises for a broken document (a bad date: a ValueError)."""
YAML_BREAKS = re.compile("\r\n|\r|\n|\x85|\u2028|\u2029".encode())
"""What YAML 1.1 counts as a line break (so also its line numbers)."""


def cli(*args: str, limit: float = 20.0) -> tuple[int, str, str]:
    """``hil-bench ARGS`` in process: exit status, stdout, stderr.

    The terminal is wide, so that a line stays one line however long the paths in it.
    """
    out, err = io.StringIO(), io.StringIO()
    wide = mock.patch.dict(os.environ, {"COLUMNS": "1000"})
    with wide, time_limit(limit), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(list(args))
        except SystemExit as exc:  # argparse
            status = exc.code
    return status, out.getvalue(), err.getvalue()


def parses(data: bytes) -> bool:
    """Whether ``data`` is a YAML document at all (duplicate keys allowed)."""
    try:
        yaml.safe_load(data)
    except YAML_ERRORS:
        return False
    return True


def top_is_mapping(data: bytes) -> bool:
    try:
        return isinstance(yaml.safe_load(data), dict)
    except YAML_ERRORS:
        return True  # not parsable: the YAML error has its line


def check_message(message: str, files: dict[Path, bytes], mutated: Path) -> re.Match:
    """One input error: names a file of ``files``, with its line, then a key or the reason.

    ``files`` are the files the product may have read, with their bytes; if the mutated
    file is no longer YAML, the message must name that file.
    """
    m = MESSAGE.fullmatch(message)
    assert m, f"message does not start with FILE[:LINE]: {message!r}"
    files = {p.resolve(): data for p, data in files.items()}
    mutated = mutated.resolve()
    named = Path(m["file"]).resolve()
    assert named in files, f"names {named}, not one of the input files: {message!r}"
    if not parses(files[mutated]):
        assert named == mutated, f"{mutated} is not YAML, but the message names {named}"
    data = files[named]
    if m["line"] is None:
        assert not top_is_mapping(data), f"no line number: {message!r}"
        assert "expected a mapping" in m["rest"], message
    else:
        lines = len(YAML_BREAKS.split(data))
        assert 1 <= int(m["line"]) <= lines + 1, f"line {m['line']} of a {lines}-line file"
    assert m["rest"].strip(), message
    reason = m["rest"].rsplit(": ", 1)[-1]
    event("error: " + " ".join(re.sub(r"\(.*|'.*|\d.*", "", reason).split()[:3]))
    return m


def check_cli_error(
    status: int, out: str, err: str, files: dict[Path, bytes], mutated: Path
) -> None:
    """``hil-bench`` refused an input with exit 2 and one clear error line."""
    assert "Traceback" not in out + err
    assert status == 2, f"exit {status}: {out}{err}"
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, f"not one error line: {err!r}"
    assert lines[0].startswith("error: "), lines[0]
    check_message(lines[0].removeprefix("error: "), files, mutated)


# ------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def scenario_copy(tmp_path_factory) -> Path:
    """A copy of ``scenarios/``; each example mutates one file of it and puts it back."""
    folder = tmp_path_factory.mktemp("fuzz") / "scenarios"
    shutil.copytree(SCENARIOS, folder)
    return folder


@pytest.fixture(scope="module")
def vessel_dir(tmp_path_factory) -> Path:
    """A folder holding the psv's hydrodynamic tables, for mutated vessel files."""
    folder = tmp_path_factory.mktemp("vessel")
    shutil.copy(HYDRO, folder / HYDRO.name)
    return folder


@contextlib.contextmanager
def written(path: Path, data: bytes) -> Iterator[Path]:
    """``path`` holds ``data`` in the body, and its old content (or nothing) after."""
    old = path.read_bytes() if path.exists() else None
    path.write_bytes(data)
    try:
        yield path
    finally:
        if old is None:
            path.unlink()
        else:
            path.write_bytes(old)


def chain_of(rel: Path) -> list[Path]:
    """``rel`` and the shipped files it extends, relative to ``scenarios/``."""
    out = [rel]
    while True:
        data = yaml.safe_load((SCENARIOS / out[-1]).read_text(encoding="utf-8"))
        if "extends" not in data:
            return out
        base = (SCENARIOS / out[-1]).parent / data["extends"]
        out.append(base.resolve().relative_to(SCENARIOS.resolve()))


@st.composite
def scenario_cases(draw: st.DrawFn) -> tuple[Path, Path, bytes]:
    """A shipped scenario to validate, a file of its extends chain to mutate, and its bytes."""
    rel = draw(st.sampled_from(SHIPPED))
    target = draw(st.sampled_from(chain_of(rel)))
    return rel, target, draw(mutated_file((SCENARIOS / target).read_text(encoding="utf-8")))


# ------------------------------------------------------------------ scenarios
@pytest.mark.slow
@settings(FUZZ, max_examples=150)
@given(case=scenario_cases())
def test_mutated_scenario_validates_or_gets_one_clear_error(scenario_copy: Path, case) -> None:
    """``hil-bench validate``: exit 0 and ``ok``, or exit 2 and one message naming the file
    (and line); never a traceback."""
    rel, target, data = case
    files = {p: p.read_bytes() for p in scenario_copy.rglob("*.yaml")}
    mutated = scenario_copy / target
    files[mutated] = data
    with written(mutated, data):
        status, out, err = cli("validate", str(scenario_copy / rel))
    event(f"exit {status}")
    if status == 0:
        assert err == "" and out.startswith(f"ok {scenario_copy / rel}: "), out + err
        assert out.count("\n") == 1, out
    else:
        check_cli_error(status, out, err, files, mutated)


def short_version(rel: Path) -> dict:
    """A shipped scenario merged over its bases, shortened to 2 s with its events inside."""
    data = load_scenario(SCENARIOS / rel).data
    data["duration_s"] = 2.0
    data["target"] = "sil"
    for k, item in enumerate(data.get("timeline") or []):
        item["at_s"] = 0.5 + 0.25 * k
        if item.get("duration_s"):
            item["duration_s"] = 0.5
    data.setdefault("criteria", {}).pop("settle_s", None)
    return data


SHORT = {rel: short_version(rel) for rel in SHIPPED}


@pytest.mark.slow
@settings(FUZZ, max_examples=8)
@given(
    case=st.sampled_from(sorted(SHORT)).flatmap(
        lambda rel: st.tuples(st.just(rel), data_nudges(SHORT[rel]))
    )
)
def test_mutated_scenario_that_validates_runs(tmp_path_factory, case) -> None:
    """A nudged scenario (a value changed within its type) that validates also runs
    (2 s, SIL): exit 0, 1 or a clear 2, and its run folder has a summary.json that parses."""
    rel, doc = case
    folder = tmp_path_factory.mktemp("run")
    path = folder / rel.name
    path.write_bytes(dump(doc))
    status, out, err = cli("validate", str(path))
    event(f"validate exit {status}")
    if status != 0:
        check_cli_error(status, out, err, {path: path.read_bytes()}, path)
        return
    run = folder / "run"
    status, out, err = cli("run", str(path), "--target", "sil", "--duration-s", "2",
                           "--out", str(run), limit=60)  # fmt: skip
    assert "Traceback" not in out + err
    event(f"run exit {status}")
    assert status in (0, 1, 2), f"exit {status}: {out}{err}"
    if status == 2:  # e.g. an event the mutation moved beyond the 2 s
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: "), err
        return
    summary = json.loads((run / "summary.json").read_text(encoding="utf-8"), parse_constant=_strict)
    assert summary["verdict"] in ("PASS", "FAIL", "XFAIL", "XPASS")
    assert (summary["verdict"] in ("PASS", "XFAIL")) == (status == 0)


def _strict(constant: str) -> None:
    raise AssertionError(f"summary.json holds {constant}: not strict JSON")


# ------------------------------------------------------------------ tags
TAGS_TEXT = TAGS_FILE.read_text(encoding="utf-8")


def check_tags(tags: list) -> None:
    """What a tag file that loads must give: unique names, registers that fit and do not
    overlap, known types and directions."""
    assert tags
    names = [t.tag.lower() for t in tags]
    assert len(set(names)) == len(names)
    used: set[int] = set()
    for t in tags:
        assert isinstance(t.tag, str) and isinstance(t.opcua, str)
        regs = set(range(t.modbus, t.modbus + t.registers))
        assert t.modbus >= 0 and t.modbus + t.registers <= 65536, t
        assert not regs & used
        used |= regs
        assert t.tolerance is None or (0 < t.tolerance < float("inf"))


@pytest.mark.slow
@settings(FUZZ, max_examples=120)
@given(data=mutated_file(TAGS_TEXT))
def test_mutated_tag_file_loads_or_names_file_and_line(tmp_path_factory, data: bytes) -> None:
    """``load_tags``: a valid list of tags, or a ParameterError naming the file and line."""
    path = tmp_path_factory.mktemp("tags") / "tags.yaml"
    path.write_bytes(data)
    try:
        with time_limit(10):
            tags = load_tags(path)
    except ParameterError as exc:
        m = check_message(str(exc), {path: data}, path)
        if "tags[" in m["rest"] and parses(data):
            # inside a tag entry: the key path names the entry
            assert re.match(r"tags\[\d+\]", m["rest"]), str(exc)
    else:
        event("loads")
        check_tags(tags)


@settings(FUZZ, max_examples=15)
@given(data=mutated_file(TAGS_TEXT), how=st.sampled_from(["validate", "probe"]))
def test_mutated_tag_file_through_the_command_line(scenario_copy: Path, data, how) -> None:
    """The tag file named by a scenario's ``link.tags`` (``validate``) or by ``probe
    --tags``: exit 2 with one line naming the tag file, or (tags good) no complaint of it."""
    tags = scenario_copy / "fuzz_tags.yaml"
    scenario = scenario_copy / "fuzz_link.yaml"
    text = (
        "name: link\nvessel: psv\ntarget: modbus://127.0.0.1:5020\nduration_s: 10\n"
        f"link: {{tags: {tags.name}}}\n"
    )
    with written(tags, data), written(scenario, text.encode()):
        try:
            roles = load_roles(tags)
            good = True
        except ParameterError:
            good = False
        try:  # and declares every role a run of the psv needs
            complete = good and roles.require_all(needed_roles(read_vessel_file("psv"), {})) is None
        except ParameterError:
            complete = False
        if how == "validate":
            status, out, err = cli("validate", str(scenario))
        else:  # no such scheme: refused after the tags are read, without any network
            status, out, err = cli("probe", "nowhere://x", "--tags", str(tags))
    assert "Traceback" not in out + err
    if how == "validate" and complete:
        assert status == 0, out + err
    elif how == "validate":  # the scenario's file, line and key, then the tag file's message
        check_cli_error(status, out, err, {scenario: text.encode()}, scenario)
        head = f"error: {scenario}:5: link.tags: "
        assert err.startswith(head), err
        check_message(err.removeprefix(head).strip(), {tags: data}, tags)
    elif good:
        assert status == 2 and "expected modbus://" in err, out + err
    else:
        check_cli_error(status, out, err, {tags: data}, tags)


# ------------------------------------------------------------------ vessel
VESSEL_TEXT = VESSEL.read_text(encoding="utf-8")
VESSEL_DOC = yaml.safe_load(VESSEL_TEXT)
vessel_files = st.one_of(
    st.tuples(st.just(False), mutated_file(VESSEL_TEXT)),
    st.tuples(st.just(True), data_nudges(VESSEL_DOC).map(dump)),
)
"""``(nudged, bytes)``: mutated vessel files, and nudged ones (one value scaled by at most
10 or deleted: mostly valid, for the steps after loading)."""


@settings(FUZZ, max_examples=150)
@given(case=vessel_files)
def test_mutated_vessel_file_loads_and_steps_or_names_file_and_line(vessel_dir, case) -> None:
    """``load_vessel``: a vessel that steps (with finite states if only nudged), or a
    ParameterError naming the file and the line."""
    nudged, data = case
    path = vessel_dir / "psv.yaml"
    with written(path, data):
        try:
            with time_limit(10):
                vessel = load_vessel(path)
        except ParameterError as exc:
            check_message(str(exc), {path: data}, path)
            return
    event("loads")
    with time_limit(10):
        vessel.commands.values[:] = 10.0
        for _ in range(5):
            vessel.step(0.05)
    if nudged:  # an edge value (a damping of 2**63, say) may make the state diverge
        assert np.all(np.isfinite(vessel.eta)) and np.all(np.isfinite(vessel.nu))


@settings(FUZZ, max_examples=10)
@given(case=vessel_files)
def test_mutated_vessel_file_through_validate(scenario_copy: Path, vessel_dir, case) -> None:
    """A scenario naming a mutated vessel file: exit 0, or exit 2 naming the scenario's
    ``vessel`` key and the vessel file."""
    _, data = case
    vessel = vessel_dir / "psv.yaml"
    scenario = scenario_copy / "fuzz_vessel.yaml"
    text = f"name: v\nvessel: {vessel}\ntarget: sil\nduration_s: 10\n".encode()
    with written(vessel, data), written(scenario, text):
        status, out, err = cli("validate", str(scenario))
    if status == 0:
        assert out.startswith(f"ok {scenario}"), out + err
        return
    check_cli_error(status, out, err, {scenario: text, vessel: data}, scenario)
    assert f"{scenario}:2: vessel: " in err, err
    check_message(err.split(" vessel: ", 1)[1].strip(), {vessel: data}, vessel)


# ------------------------------------------------------------------ regressions
# Each bug the fuzzers (or the probing around them) found, with the exact message now.
# Line numbers are found in the text written, never typed in.
HEAD = "name: r\nvessel: psv\ntarget: sil\nduration_s: 10\n"


def refused(path: Path) -> str:
    """``hil-bench validate PATH``: exit 2, no traceback, one line; that line."""
    status, out, err = cli("validate", str(path))
    assert status == 2 and "Traceback" not in out + err, out + err
    lines = err.splitlines()
    assert len(lines) == 1, err
    return lines[0]


def test_bytes_that_are_not_utf8_name_file_and_line(tmp_path: Path) -> None:
    """Was: UnicodeDecodeError traceback."""
    path = tmp_path / "s.yaml"
    path.write_bytes(HEAD.encode() + b"description: caf\xe9\n")
    assert refused(path) == f"error: {path}:5: not UTF-8 text (byte 0xe9)"


@pytest.mark.parametrize("char", ["\x00", "\x07", "\x1f"])
def test_a_control_character_gets_one_line_with_its_line(tmp_path: Path, char: str) -> None:
    """Was: the YAML reader's two-line message, without a line number."""
    path = tmp_path / "s.yaml"
    path.write_text(HEAD + f"description: a{char}b\n", encoding="utf-8")
    assert refused(path) == (
        f"error: {path}:5: invalid YAML (character #x{ord(char):04x} is not allowed)"
    )


@pytest.mark.parametrize(("key", "kind"), [("[a, b]", "list"), ("{a: 1}", "LineDict")])
def test_a_list_or_mapping_as_key_names_file_and_line(tmp_path: Path, key, kind) -> None:
    """Was: TypeError (unhashable type) traceback."""
    path = tmp_path / "s.yaml"
    path.write_text(HEAD + f"? {key}\n: 1\n", encoding="utf-8")
    assert refused(path) == f"error: {path}:5: invalid YAML (a {kind} cannot be a key)"


@pytest.mark.parametrize(
    ("value", "reason"),
    [
        ("2001-13-45", "'2001-13-45' as timestamp (month must be in 1..12)"),
        ("!!int ten", "'ten' as int (invalid literal for int() with base 10: 'ten')"),
        ("!!float ten", "'ten' as float (could not convert string to float: 'ten')"),
    ],
)
def test_a_scalar_yaml_cannot_convert_names_file_and_line(tmp_path: Path, value, reason) -> None:
    """Was: a bare ValueError from int(), float() or date(): a traceback."""
    path = tmp_path / "s.yaml"
    text = HEAD + f"description: {value}\n"
    path.write_text(text, encoding="utf-8")
    line = line_of(text, value)
    assert refused(path) == f"error: {path}:{line}: invalid YAML (cannot read {reason})"


def test_nesting_too_deep_is_an_error_not_a_recursion_error(tmp_path: Path) -> None:
    """Was: RecursionError traceback."""
    path = tmp_path / "s.yaml"
    path.write_text(HEAD + "description: " + "[" * 5000 + "]" * 5000 + "\n", encoding="utf-8")
    assert refused(path) == f"error: {path}:5: invalid YAML (nested too deeply)"


@pytest.mark.parametrize(
    ("text", "marker", "key"),
    [
        (HEAD.replace("duration_s: 10", "duration_s: 1" + "0" * 400), "duration_s", "duration_s"),
        (HEAD + "initial: {north_m: -1" + "0" * 400 + "}\n", "initial", "initial.north_m"),
    ],
)
def test_an_integer_beyond_a_float_is_not_finite(tmp_path: Path, text, marker, key) -> None:
    """Was: OverflowError traceback (int too large to convert to float)."""
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    assert refused(path) == f"error: {path}:{line_of(text, marker)}: {key}: must be finite"


@pytest.mark.parametrize("base", ["''", ".", "/"])
def test_extends_a_folder_names_the_scenario_and_key(tmp_path: Path, base: str) -> None:
    """Was: "FOLDER: cannot read file (Is a directory)", neither the file nor the key."""
    path = tmp_path / "s.yaml"
    text = HEAD + f"extends: {base}\n"
    path.write_text(text, encoding="utf-8")
    folder = tmp_path / base.strip("'")
    assert refused(path) == f"error: {path}:5: extends: no scenario file {folder}"


def test_an_empty_mapping_gets_its_line(tmp_path: Path) -> None:
    """Was: no line number for a key missing from an empty mapping."""
    path = tmp_path / "s.yaml"
    text = HEAD + "environment:\n  wind: {}\n"
    path.write_text(text, encoding="utf-8")
    assert refused(path) == (
        f"error: {path}:{line_of(text, 'wind')}: environment.wind.speed_kn: required key is missing"
    )
    tags = tmp_path / "tags.yaml"
    tags.write_text("# no tags\n{}\n", encoding="utf-8")
    with pytest.raises(ParameterError) as info:
        load_tags(tags)
    assert str(info.value) == f"{tags}:2: tags: required key is missing"


def test_a_bad_tag_file_of_a_scenario_names_the_scenario_key_then_the_tag(tmp_path) -> None:
    """Was: only the tag file's message, not the scenario's file, line and key."""
    tags = tmp_path / "t.yaml"
    tags.write_text("tags:\n  - {tag: A, type: REAL, dir: to_plc, modbus: 1}\n", encoding="utf-8")
    path = tmp_path / "s.yaml"
    path.write_text(HEAD + "link: {tags: t.yaml}\n", encoding="utf-8")
    assert refused(path) == (
        f"error: {path}:5: link.tags: {tags}:2: tags[0] (A).modbus: "
        "A: a REAL must start on an even register"
    )


def test_a_register_beyond_16_bits_is_refused(tmp_path: Path) -> None:
    """Was: loaded (a Modbus address is 16 bits); now one clear error."""
    tags = tmp_path / "t.yaml"
    tags.write_text("tags:\n  - {tag: A, type: INT, dir: to_plc, modbus: 65536}\n", "utf-8")
    with pytest.raises(ParameterError) as info:
        load_tags(tags)
    assert str(info.value) == f"{tags}:2: tags[0] (A).modbus: must be <= 65535, got 65536"
    status, out, err = cli("probe", "nowhere://x", "--tags", str(tags))
    assert status == 2 and err.strip() == f"error: {info.value}", out + err


def test_a_log_interval_shorter_than_a_step_is_refused(tmp_path: Path) -> None:
    """Was: accepted (0 steps), logged every step, and recorded as asked in run.json."""
    path = tmp_path / "s.yaml"
    path.write_text(HEAD + "log_interval_s: 1.0e-9\n", encoding="utf-8")
    assert refused(path) == (
        f"error: {path}:5: log_interval_s: must be a whole number of steps (0.05 s)"
    )


@pytest.mark.parametrize("dt", ["5.0e-324", "1.0e-9"])
def test_a_step_below_a_millisecond_is_refused(tmp_path: Path, dt: str) -> None:
    """Was: 5e-324 an OverflowError traceback; 1e-9 accepted, a run of 2e9 steps a second."""
    path = tmp_path / "s.yaml"
    path.write_text(HEAD + f"dt_s: {dt}\n", encoding="utf-8")
    assert refused(path) == f"error: {path}:5: dt_s: must be >= 0.001, got {float(dt):g}"


def test_too_many_wave_components_are_refused(tmp_path: Path) -> None:
    """Was: validated, then the run died of a MemoryError traceback."""
    path = tmp_path / "s.yaml"
    text = HEAD + "environment:\n  waves: {hs_m: 2, tp_s: 8, from_deg: 0, components: 10000000}\n"
    path.write_text(text, encoding="utf-8")
    assert refused(path) == (
        f"error: {path}:6: environment.waves.components: must be <= 1000, got 10000000"
    )


def _vessel_variant(tmp_path: Path, old: str, new: str) -> Path:
    text = VESSEL_TEXT.replace("hydro_tables: psv_shipx_hydro.json", f"hydro_tables: {HYDRO}")
    assert old in text
    path = tmp_path / "v.yaml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def test_too_many_crossflow_strips_are_refused(tmp_path: Path) -> None:
    """Was: an array of that many strips allocated while loading (a MemoryError)."""
    path = _vessel_variant(tmp_path, "crossflow_strips: 20", "crossflow_strips: 1000000000000")
    line = line_of(path.read_text(), "crossflow_strips")
    with pytest.raises(ParameterError) as info:
        load_vessel(path)
    assert str(info.value) == (
        f"{path}:{line}: hull.crossflow_strips: must be <= 1000, got 1000000000000"
    )


def test_hydro_tables_that_are_not_text_name_the_key(tmp_path: Path) -> None:
    """Was: UnicodeDecodeError traceback."""
    binary = tmp_path / "h.json"
    binary.write_bytes(b"\x89PNG\r\n")
    path = _vessel_variant(tmp_path, f"hydro_tables: {HYDRO}", f"hydro_tables: {binary}")
    line = line_of(path.read_text(), "hydro_tables")
    with pytest.raises(ParameterError) as info:
        load_vessel(path)
    assert str(info.value) == (
        f"{path}:{line}: hydro_tables: {binary}: not a JSON text file (byte 0)"
    )


@pytest.mark.parametrize("key", ["a\\x85b", "a\\nb", "a\\u2028b"])
def test_an_unprintable_key_is_escaped_on_one_line(tmp_path: Path, key: str) -> None:
    """Was: the key printed raw, so a line break in it split the message."""
    path = tmp_path / "s.yaml"
    path.write_text(HEAD + f'"{key}": 1\n', encoding="utf-8")
    assert refused(path) == f"error: {path}:5: {key}: unknown key"


# ------------------------------------------------------------------ printed as written
# Found by the vessel fuzzer through ``validate``: the command line printed each message
# (and a scenario's name) as rich markup with emoji codes, so ":100:" (an error on line
# 100) became an emoji, "[bold]" vanished, and "[/x]" raised MarkupError out of main().


@pytest.mark.parametrize(
    ("text", "key"),
    [
        (HEAD + '"[/x]": 1\n', "[/x]"),
        (HEAD + '"[bold]k": 1\n', "[bold]k"),
        (HEAD + "# -\n" * 95 + "zz: 1\n", "zz"),  # line 100
    ],
)
def test_a_message_is_printed_as_written(tmp_path: Path, text: str, key: str) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    assert refused(path) == f"error: {path}:{line_of(text, key)}: {key}: unknown key"


def test_a_scenario_name_is_printed_as_written(tmp_path: Path) -> None:
    """Markup in a name is text ('/' cannot be in a name: it names the run folder)."""
    path = tmp_path / "s.yaml"
    path.write_text(HEAD.replace("name: r", 'name: "[bold red]x[x]"'), encoding="utf-8")
    status, out, err = cli("validate", str(path))
    assert status == 0 and out == f"ok {path}: [bold red]x[x], 10 s on sil\n", out + err
