"""A FAT engineer's own tag file and variable names: the bench finds its signals by role.

The regulator's ST and tag file are copied with the GVL and the variables the bench relies
on renamed (heartbeats, alarms, thrust demands): nothing in the new names says what they
are. The same short SIL-ST run on the original files is the independent answer: the
renamed run must log the same values under the new names, and be graded the same.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from hil_bench.report.figures import thrust
from hil_bench.report.style import single_style
from hil_bench.runlog import read_run
from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario
from plc.tags import TAGS_FILE

ST_DIR = Path(__file__).resolve().parents[2] / "plc" / "st"
GVL = ("GVL_IO", "GVL_FAT")
RENAMED = {
    "udiPlcHeartbeat": "udiLifeSign",
    "udiBenchHeartbeat": "udiBenchLife",
    "xAlmPosRef1": "xDgps1Rejected",
    "xAlmWatchdog": "xCommsAlarm",
    "rAzPsThrustSp": "rPortDemand",
    "rAzSbThrustSp": "rStbdDemand",
    "rBt1ThrustSp": "rBowFwdDemand",
    "rBt2ThrustSp": "rBowAftDemand",
}
JUMP_S, LOSS_S, LOSS_FOR_S = 30.0, 60.0, 5.0
SCENARIO = f"""\
name: fat_tags
vessel: psv
target: softplc
duration_s: 90
dt_s: 0.05
environment: {{seed: 3}}
timeline:
  - {{at_s: {JUMP_S}, event: sensor_jump, sensor: pos1, size: {{north_m: 10.0}}}}
  - {{at_s: {LOSS_S}, event: comms_loss, duration_s: {LOSS_FOR_S}}}
criteria:
  settle_s: 20
  expected_alarms: [posref1]
"""


def _rename(text: str) -> str:
    for old, new in RENAMED.items():
        text = re.sub(rf"\b{old}\b", new, text)
    return re.sub(rf"\b{GVL[0]}\b", GVL[1], text)


def _fat_copy(folder: Path) -> tuple[Path, Path]:
    """The ST folder and tag file with the renames; the tag file keeps its roles."""
    st = folder / "st"
    st.mkdir(parents=True)
    for src in ST_DIR.glob("*.st"):
        (st / _rename(src.name)).write_text(_rename(src.read_text(encoding="utf-8")))
    tags = folder / "fat_tags.yaml"
    tags.write_text(_rename(TAGS_FILE.read_text(encoding="utf-8")), encoding="utf-8")
    return st, tags


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """The same scenario on the original files and on the renamed copy."""
    base = tmp_path_factory.mktemp("fat")
    _fat_copy(base)
    out = {}
    for name, extra in (("original", ""), ("fat", "plc: {st: st}\nlink: {tags: fat_tags.yaml}\n")):
        path = base / f"{name}.yaml"
        path.write_text(SCENARIO + extra, encoding="utf-8")
        out[name] = run_scenario(load_scenario(path), base / name, report=False).folder
    return out


def test_the_copy_has_none_of_the_original_names(tmp_path) -> None:
    st, tags = _fat_copy(tmp_path)
    text = tags.read_text() + "".join(p.read_text() for p in st.glob("*.st"))
    for old in (*RENAMED, GVL[0]):
        assert not re.search(rf"\b{old}\b", text), old
    assert (st / "GVL_FAT.st").is_file() and not (st / "GVL_IO.st").exists()


def test_renamed_run_logs_the_same_signals_under_the_new_names(runs) -> None:
    original, fat = read_run(runs["original"]), read_run(runs["fat"])
    for old, new in RENAMED.items():
        a = original.columns.get(f"plc.{GVL[0]}.{old}")
        b = fat.columns.get(f"plc.{GVL[1]}.{new}")
        if old.endswith("BenchHeartbeat"):  # an input: not logged among the PLC's outputs
            assert a is None and b is None
            continue
        assert a is not None and b is not None, old
        np.testing.assert_array_equal(a, b)
    # the PLC's heartbeat moved, so the bench's did too (else the watchdog stands)
    beat = fat.columns[f"plc.{GVL[1]}.udiLifeSign"]
    assert beat[-1] > beat[0]
    np.testing.assert_array_equal(original.columns["vessel.north_m"], fat.columns["vessel.north_m"])


def test_renamed_run_is_graded_the_same_and_by_its_roles(runs) -> None:
    rows = {}
    for name, folder in runs.items():
        summary = json.loads((folder / "summary.json").read_text())
        rows[name] = {r["name"]: r for r in summary["criteria"]}
    assert rows["fat"] == rows["original"]
    fat = rows["fat"]
    # the jump of DGNSS 1 raised its alarm (renamed xDgps1Rejected) after the jump
    assert fat["alarm posref1"]["passed"]
    assert JUMP_S <= fat["alarm posref1"]["at_s"] < LOSS_S
    # the comms loss tripped the watchdog (renamed xCommsAlarm): a trip the grader saw
    assert not fat["no_watchdog_trip"]["passed"]
    assert LOSS_S < fat["no_watchdog_trip"]["at_s"] <= LOSS_S + LOSS_FOR_S
    meta = json.loads((runs["fat"] / "run.json").read_text())
    assert meta["roles"]["alarms"]["posref1"] == "GVL_FAT.xDgps1Rejected"
    assert meta["roles"]["plc_heartbeat"] == "GVL_FAT.udiLifeSign"


def test_report_draws_the_renamed_thrust_demand(runs) -> None:
    run = read_run(runs["fat"])
    fig = thrust(single_style(run), "azimuth")
    for ax, tag in zip(fig.axes, ("rPortDemand", "rStbdDemand"), strict=True):
        (demand,) = [ln for ln in ax.get_lines() if ln.get_label().endswith("PLC demand")]
        np.testing.assert_array_equal(demand.get_ydata(), run.columns[f"plc.{GVL[1]}.{tag}"])


def test_a_tag_file_without_a_needed_role_is_refused(tmp_path) -> None:
    _, tags = _fat_copy(tmp_path)
    text = tags.read_text().replace(", role: demand:bt2", "")
    tags.write_text(text, encoding="utf-8")
    path = tmp_path / "s.yaml"
    path.write_text(SCENARIO + "link: {tags: fat_tags.yaml}\n", encoding="utf-8")
    with pytest.raises(ValueError) as exc:
        load_scenario(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}:") and "link.tags" in msg
    assert f"{tags}:" in msg and "no tag has role demand:bt2" in msg
