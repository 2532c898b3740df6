"""Issue 12, case 8, as the engineer met it: a soft-PLC serving a moved register map (every
register +1000, little word order), and ``hil-bench run`` told so on its command line
with ``--tags`` and ``--word-order``, no wrapper scenario needed."""

from __future__ import annotations

import json
import re

import pytest
from clirun import ROOT, hil_bench

from hil_bench.local_plc import softplc

SPEED = 5.0


def _moved_map(folder):
    """plc/tags.yaml with every holding register 1000 further on."""
    text = (ROOT / "plc" / "tags.yaml").read_text(encoding="utf-8")
    moved = re.sub(r"modbus: (\d+)", lambda m: f"modbus: {int(m.group(1)) + 1000}", text)
    assert moved != text
    path = folder / "moved.yaml"
    path.write_text(moved, encoding="utf-8")
    return path


@pytest.mark.slow
@pytest.mark.network
@pytest.mark.wallclock
def test_run_takes_the_tag_file_and_word_order_on_its_command_line(tmp_path):
    tags = _moved_map(tmp_path)
    with softplc("--tags", str(tags), "--word-order", "little", "--speed", str(SPEED),
                 opcua=False) as plc:  # fmt: skip
        scenario = tmp_path / "s.yaml"
        scenario.write_text(
            f"name: moved\ntarget: 'modbus://127.0.0.1:{plc['modbus']}'\nduration_s: 10\n"
            f"link: {{speed: {SPEED}, timeout_s: 0.1}}\n"
            "environment:\n  wind: {speed_kn: 10, from_deg: 90}\n  seed: 5\n"
            "criteria: {realtime_held: false}\n",
            encoding="utf-8",
        )
        out = tmp_path / "run"
        done = hil_bench("run", str(scenario), "--tags", str(tags), "--word-order", "little",
                         "--out", str(out))  # fmt: skip
    assert done.returncode in (0, 1), done.stderr
    meta = json.loads((out / "run.json").read_text())
    assert meta["overrides"] == {"link.tags": str(tags.resolve()), "link.word_order": "little"}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"]
    rows = {r["name"]: r for r in summary["criteria"]}
    # the map and the word order were right: the PLC took every write, came to auto with
    # its references admitted, and its commands were valid numbers throughout
    assert rows["plc_link_held"]["passed"] and rows["valid_commands"]["passed"]
    kinds = [e["event"] for e in summary["events"]]
    assert "plc_ready" in kinds and "auto" in [
        e["detail"] for e in summary["events"] if e["event"] == "plc_mode"
    ]
    # the scenario as run says it, so that it runs again the same
    as_run = (out / "scenario.yaml").read_text()
    assert "word_order: little" in as_run and f"tags: {tags.resolve()}" in as_run
    assert "link.word_order little" in as_run.splitlines()[1]


@pytest.mark.parametrize("command", ["run", "suite"])
def test_a_tag_file_that_is_not_there_is_one_line_naming_the_option(tmp_path, command):
    done = hil_bench(command, "scenarios/calm_box.yaml", "--target", "sil", "--tags",
                     str(tmp_path / "none.yaml"))  # fmt: skip
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"error: --tags: no such tag file {tmp_path / 'none.yaml'}"
    ]
