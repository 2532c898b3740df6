"""Scenario values that used to get through (issue 20): a name that cannot name a run
folder, numbers that are not finite, and counts without bound, each refused at its file,
line and key.

Line numbers are found in the text each test writes, never typed in.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from textlines import line_of

from dpkit.yamlfile import ParameterError
from hil_bench.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
HEAD = "name: v\nvessel: psv\ntarget: sil\nduration_s: 100\n"


def refused(tmp_path: Path, text: str) -> str:
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ParameterError) as err:
        load_scenario(path)
    message = str(err.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize(
    "name",
    [
        '""',
        "' '",
        '"a\\nb"',
        '"a\\tb"',
        '"a\\eb"',
        '"a\\x7fb"',
        '"a\\u200bb"',
        '"a\\u2028b"',
        "a/b",
        "'a\\b'",
        "../up",
        "x" * 101,
    ],
    ids=[
        "empty",
        "blank",
        "newline",
        "tab",
        "escape",
        "delete",
        "zero-width space",
        "line separator",
        "slash",
        "backslash",
        "parent",
        "101 characters",
    ],
)
def test_a_name_that_cannot_name_a_run_folder_is_refused(tmp_path: Path, name: str) -> None:
    text = HEAD.replace("name: v", f"name: {name}")
    message = refused(tmp_path, text)
    assert message.startswith(f"{tmp_path / 's.yaml'}:{line_of(text, 'name:')}: name: "), message


@pytest.mark.parametrize("name", ["calm box 2", "DP-2 bt1 trip (Höegh)", "x" * 100])
def test_a_name_of_one_printable_line_loads(tmp_path: Path, name: str) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(HEAD.replace("name: v", f"name: {name}"), encoding="utf-8")
    assert load_scenario(path).name == name


NUMBERS = [
    ("duration_s", "duration_s: {}"),
    ("dt_s", "dt_s: {}"),
    ("log_interval_s", "log_interval_s: {}"),
    ("initial.north_m", "initial: {{north_m: {}}}"),
    ("setpoint.heading_deg", "setpoint: {{heading_deg: {}}}"),
    ("environment.wind.speed_kn", "environment: {{wind: {{speed_kn: {}, from_deg: 90}}}}"),
    ("environment.waves.tp_s", "environment: {{waves: {{hs_m: 2, tp_s: {}, from_deg: 0}}}}"),
    ("environment.current.speed_kn", "environment: {{current: {{speed_kn: {}, from_deg: 0}}}}"),
    ("link.speed", "link: {{speed: {}}}"),
    ("link.timeout_s", "target: 'modbus://127.0.0.1:5020'\nlink: {{timeout_s: {}}}"),
    ("plc.input_jitter_ms", "target: softplc\nplc: {{input_jitter_ms: {}}}"),
    ("plc.execution_scale", "target: softplc\nplc: {{execution_scale: {}}}"),
    ("criteria.position_max_m", "criteria: {{position_max_m: {}}}"),
    ("criteria.settle_s", "criteria: {{settle_s: {}}}"),
    ("timeline[0].at_s", "timeline:\n  - {{at_s: {}, event: mode, mode: standby}}"),
    ("timeline[0].north_m", "timeline:\n  - {{at_s: 5, event: setpoint, north_m: {}}}"),
    ("timeline[0].rate.north_m",
     "timeline:\n  - {{at_s: 5, event: sensor_drift, sensor: pos1, rate: {{north_m: {}}}}}"),
]  # fmt: skip


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf", "1e999"])
@pytest.mark.parametrize(("key", "snippet"), NUMBERS, ids=[k for k, _ in NUMBERS])
def test_a_number_that_is_not_finite_is_refused(tmp_path: Path, key, snippet, value) -> None:
    body = snippet.format(value)
    head = HEAD.replace("target: sil\n", "") if "target:" in body else HEAD
    head = head.replace("duration_s: 100\n", "") if key == "duration_s" else head
    text = head + body + "\n"
    message = refused(tmp_path, text)
    marker = body.splitlines()[-1].strip()
    want = f"{tmp_path / 's.yaml'}:{line_of(text, marker)}: {key}: "
    assert message.startswith(want), message
    assert "finite" in message or "a number" in message, message


@pytest.mark.parametrize(
    ("body", "key", "words"),
    [
        ("duration_s: 1e12\n", "duration_s", "must be <= 604800"),
        ("duration_s: 604800\ndt_s: 0.01\nlog_interval_s: 0.01\n", "log_interval_s",
         "6.05e+07 log rows"),
        ("link: {speed: 1e-300}\n", "link.speed", "must be >= 0.01"),
        ("target: embedded\nplc: {speed: 1e-300}\n", "plc.speed", "must be >= 0.01"),
    ],
)  # fmt: skip
def test_counts_have_bounds(tmp_path: Path, body: str, key: str, words: str) -> None:
    head = HEAD
    for line in body.splitlines():
        head = "".join(
            ln + "\n" for ln in head.splitlines() if ln.split(":")[0] != line.split(":")[0]
        )
    text = head + body
    message = refused(tmp_path, text)
    marker = {"link.speed": "link:", "plc.speed": "plc:"}.get(key, f"{key}:")
    assert message.startswith(f"{tmp_path / 's.yaml'}:{line_of(text, marker)}: {key}: "), message
    assert words in message, message


def test_every_number_of_a_shipped_scenario_set_to_nan_is_refused(tmp_path: Path) -> None:
    """The calm box's every numeric leaf, one at a time, as ``.nan``: refused at its key."""
    base = yaml.safe_load((ROOT / "scenarios" / "calm_box.yaml").read_text(encoding="utf-8"))

    def leaves(d, path=()):
        items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else ()
        for k, v in items:
            if isinstance(v, int | float) and not isinstance(v, bool):
                yield (*path, k)
            else:
                yield from leaves(v, (*path, k))

    paths = list(leaves(base))
    assert len(paths) > 15
    for path in paths:
        doc = yaml.safe_load(yaml.safe_dump(base))
        at = doc
        for k in path[:-1]:
            at = at[k]
        at[path[-1]] = float("nan")
        file = tmp_path / "s.yaml"
        file.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
        with pytest.raises(ParameterError) as err:
            load_scenario(file)
        assert str(err.value).startswith(f"{file}:"), (path, err.value)
        assert "finite" in str(err.value) or "an integer" in str(err.value), (path, err.value)
