"""hil-bench regress (issue 23), each against an answer known before it runs.

The scenarios are the shipped ones cut short (a settled start of 20-60 s, the fault early)
on the Python ST backend, so that a new version costs a compile of a second or two; the
runs share one output folder, so a version already run is read back (as "regress against
main" reuses BASE).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import tarfile
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from browser import CHROMIUM, load_page
from clirun import ROOT, hil_bench

CALM = """extends: {root}/scenarios/calm_box.yaml
name: calm_turn
duration_s: 30
initial: {{state: settled, preroll_s: 20, ramp_s: 10}}
timeline:
  - {{at_s: 2, event: setpoint, heading_deg: 5.0}}
criteria: {{settle_s: 0, position_max_m: 12.0, position_p95_m: 10.0, heading_max_deg: 12.0}}
plc: {{backend: python}}
"""
TUNNEL_TRIP_AT_S = 10.0
TUNNEL = """extends: {root}/scenarios/dp2/worst_thruster.yaml
name: tunnel_trip
description: bt1 trips in moderate beam weather; bt2 and both azimuths hold.
duration_s: 60
environment:
  wind: {{speed_kn: 10, from_deg: 90}}
  current: {{speed_kn: 0.5, from_deg: 90}}
  waves: {{hs_m: 1.5, tp_s: 7.0, from_deg: 90, gamma: 3.3, slow_drift: false}}
initial: {{state: settled, preroll_s: 60, ramp_s: 30}}
timeline:
  - {{at_s: {trip}, event: thruster_trip, thruster: bt1}}
criteria: {{settle_s: 0, expect: pass, expected_alarms: [thruster], position_max_m: 5.0,
           heading_max_deg: 3.0}}
plc: {{backend: python}}
"""
FAST = ["--scheduler", "serial"]


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    """The scenarios (one folder each, and both) and the shared output folder."""
    root = tmp_path_factory.mktemp("regress")
    for name, text in (("calm", CALM), ("tunnel", TUNNEL)):
        (root / name).mkdir()
        (root / name / f"{name}.yaml").write_text(text.format(root=ROOT, trip=TUNNEL_TRIP_AT_S))
    return root


def regress(bench: Path, base: str, new: str, *scenarios: str, extra=()) -> tuple:
    """Run regress into the shared folder; (process, regress.json)."""
    folders = [str(bench / s) for s in scenarios]
    r = hil_bench("regress", base, new, "--scenarios", *folders, "--out", str(bench / "out"),
                  *FAST, *extra, timeout=900)  # fmt: skip
    doc = bench / "out" / "regress.json"
    if r.returncode not in (0, 1):
        return r, None
    assert "Traceback" not in r.stderr, r.stderr
    return r, json.loads(doc.read_text())


def st_copy(tmp: Path, name: str) -> Path:
    folder = tmp / name
    shutil.copytree(ROOT / "plc" / "st", folder)
    return folder


def numstat(a: Path, b: Path) -> tuple[int, int]:
    """(added, removed) lines from ``a`` to ``b`` as git counts them: a second count."""
    out = subprocess.run(["git", "diff", "--no-index", "--numstat", str(a), str(b)],
                         capture_output=True, text=True, check=False).stdout  # fmt: skip
    added, removed, _ = out.split("\t", 2)
    return int(added), int(removed)


def test_identical_versions_are_no_behavioural_change(bench, tmp_path):
    copy = st_copy(tmp_path, "same")
    r, doc = regress(bench, "plc/st", str(copy), "calm", "tunnel", extra=["--capability", "none",
                     "--junit", str(tmp_path / "j.xml")])  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "no behavioural change in 2 scenarios" in r.stdout
    assert doc["base"]["digest"] == doc["new"]["digest"]
    assert doc["change"] == {"pous": [], "params": [], "tags": None}
    cases = ET.parse(tmp_path / "j.xml").getroot().iter("testcase")
    names = sorted(c.get("name").split(" [")[0] for c in cases)
    assert names == sorted(f"{s} {c}" for s in ("calm_turn", "tunnel_trip")
                           for c in ("behaviour", "verdict", "cost"))  # fmt: skip


def test_a_pure_refactor_is_bit_for_bit_the_same(bench, tmp_path):
    copy = st_copy(tmp_path, "refactor")
    path = copy / "FC_WrapPi.st"
    text = path.read_text(encoding="utf-8")
    # a comment, and the function's local renamed everywhere (a whole word, not a keyword)
    locals_ = re.findall(r"^\s+(\w+)\s*:\s*\w+;", text.split("VAR", 1)[1], flags=re.M)
    assert locals_, text
    old = locals_[0]
    text = re.sub(rf"\b{old}\b", f"{old}Renamed", text)
    text = text.replace("END_FUNCTION", "(* a comment: no behaviour *)\nEND_FUNCTION")
    path.write_text(text, encoding="utf-8")
    # and two declarations of FB_FAL's VAR_TEMP in the other order
    fal = copy / "FB_FAL.st"
    t = fal.read_text(encoding="utf-8")
    a, b = "    rCapBt : REAL;\n", "    rXbt : REAL;\n"
    assert a + b in t
    fal.write_text(t.replace(a + b, b + a), encoding="utf-8")
    r, doc = regress(bench, "plc/st", str(copy), "calm", "tunnel", extra=["--capability", "none"])
    assert r.returncode == 0, r.stderr
    assert "no behavioural change in 2 scenarios" in r.stdout
    assert doc["base"]["digest"] != doc["new"]["digest"]  # other software, run anew
    pous = {c["name"]: c for c in doc["change"]["pous"]}
    assert set(pous) == {"FC_WrapPi.st", "FB_FAL.st"}
    for name, c in pous.items():
        assert (c["lines_added"], c["lines_removed"]) == numstat(ROOT / "plc/st" / name,
                                                                 copy / name), name  # fmt: skip
    assert doc["change"]["params"] == []


@pytest.mark.slow
def test_a_yaw_gain_moves_the_heading_and_cannot_reach_the_counts(bench, tmp_path):
    """kp of heading x1.6: the heading metric differs. The heartbeat watchdog, the invalid
    commands, the link and the thruster limits are counts the gain cannot reach in calm
    water (a PD gain scales a force well inside the thrusters' range; the watchdog follows the
    bench's heartbeat, the link is in process): they stay 0 in both."""
    copy = st_copy(tmp_path, "gain")
    params = (ROOT / "plc" / "params.yaml").read_text(encoding="utf-8")
    old = "kp: [30.0, 40.0, 25000.0]"
    assert old in params
    (copy / "params.yaml").write_text(params.replace(old, "kp: [30.0, 40.0, 40000.0]"))
    r, doc = regress(bench, "plc/st", str(copy), "calm", extra=["--capability", "none"])
    assert r.returncode == 0, r.stderr  # a change, no regression: still PASS
    assert doc["change"]["params"] == [
        {"key": "controller.kp", "base": [30.0, 40.0, 25000.0], "new": [30.0, 40.0, 40000.0]}
    ]
    # GVL_PAR.st written from it: kp is one line of GVL_PAR (arKp), changed
    assert doc["change"]["pous"] == [
        {"name": "GVL_PAR.st", "status": "changed", "lines_added": 1, "lines_removed": 1}
    ]
    (s,) = doc["scenarios"]
    assert not s["identical"] and s["verdicts"] == [
        {"base": "PASS", "new": "PASS", "change": "same"}
    ]
    metrics = {m["name"]: m for m in s["metrics"]}
    assert metrics["heading_max_deg"]["differs"]
    for name in ("no_watchdog_trip", "valid_commands", "plc_link_held", "thrusters_within_limits"):
        assert not metrics[name]["differs"] and metrics[name]["base"] == [0.0], name


@pytest.fixture(scope="module")
def broken(bench, tmp_path_factory):
    """NEW: FB_FAL counts a tunnel only while the other is ready too, so that with one tunnel
    lost the allocation has none (the one-tunnel degraded mode broken)."""
    copy = st_copy(tmp_path_factory.mktemp("broken"), "broken")
    fal = copy / "FB_FAL.st"
    text = fal.read_text(encoding="utf-8")
    old = "        IF axReady[2 + k] THEN\n            arCap[k] := GVL_PAR.arBtMax[k];"
    assert text.count(old) == 1
    fal.write_text(text.replace(old, old.replace("axReady[2 + k]",
                                                 "axReady[2 + k] AND axReady[5 - k]")))  # fmt: skip
    junit = bench / "broken.xml"
    r, doc = regress(bench, "plc/st", str(copy), "tunnel", extra=["--headings-step", "90",
                     "--junit", str(junit)])  # fmt: skip
    shutil.copyfile(bench / "out" / "regress.html", bench / "broken.html")  # others write there
    return r, doc, junit


@pytest.mark.slow
def test_a_broken_degraded_mode_is_a_regression_of_its_scenario_and_capability(broken):
    r, doc, junit = broken
    assert r.returncode == 1, r.stderr
    (s,) = doc["scenarios"]
    assert s["verdicts"] == [{"base": "PASS", "new": "FAIL", "change": "regression"}]
    # the break acts only once a tunnel is lost: the outputs are the same until the trip
    (d,) = s["divergences"]
    assert TUNNEL_TRIP_AT_S < d["t_s"] <= TUNNEL_TRIP_AT_S + 0.5, d
    # intact, both tunnels are ready: no heading of the intact case may change; after a bus
    # section's failure one tunnel is left, which NEW does not use: the worst case drops
    cap = doc["capability"]
    assert not [c for c in cap["changes"] if c["case"] == "intact"]
    worst = [c for c in cap["changes"] if c["case"] == "worst"]
    assert worst and all(c["regression"] for c in worst)
    assert doc["regressions"] == ["tunnel_trip", "capability"]
    failed = {c.get("name").split(" [")[0] for c in ET.parse(junit).getroot().iter("testcase")
              if c.find("failure") is not None}  # fmt: skip
    assert failed == {"tunnel_trip verdict", "capability worst", "capability bus_A",
                      "capability bus_B"}  # fmt: skip


def test_the_version_s_own_allocation_gives_the_reference_s_capability(broken):
    """BASE's quasi-static study ran the shipped ST's FB_FAL; the Python reference's
    allocation (its twin, hil-bench capability --allocation regulator) gives the same numbers."""
    from hil_bench.capability.capacity import capacity
    from hil_bench.capability.regulator import make_regulator_allocator
    from hil_bench.capability.study import QuasiStatic
    from hil_bench.capability.table import DEFAULT_TABLE, read_table
    from plc.reference.params import load_parameters
    from vessel_model.vessel import load_vessel

    _, doc, _ = broken
    base = doc["capability"]["base"]
    vessel = load_vessel("psv")
    allocate = make_regulator_allocator(load_parameters(), ("az_ps", "az_sb", "bt1", "bt2"))
    study = QuasiStatic(vessel, read_table(DEFAULT_TABLE), allocate, 1.25)
    names = [t.name for t in vessel.params.thrusters]
    for group in (None, *vessel.params.redundancy_groups):
        case = "intact" if group is None else group.name
        ref = study.case(capacity(vessel.params, group, 0.10), base["headings_deg"], names)
        assert base["cases"][case]["number"] == ref.number, case


def test_on_the_suite_s_cluster_the_answer_is_the_serial_one(broken, bench, tmp_path):
    """On a LocalCluster (the runs on two workers; the programs compiled and the quasi-static
    studies made in this process meanwhile), into a fresh folder: the serial answer. The
    modelled scan time's mean is left out: its last digit is not the same from run to run."""
    _, serial, _ = broken
    r = hil_bench("regress", "plc/st", serial["new"]["spec"], "--scenarios", str(bench / "tunnel"),
                  "--out", str(tmp_path), "--headings-step", "90", "--workers", "2",
                  timeout=900)  # fmt: skip
    assert r.returncode == 1, r.stderr
    doc = json.loads((tmp_path / "regress.json").read_text())
    for key in ("change", "headline", "capability", "regressions", "broken"):
        assert doc[key] == serial[key], key

    def steady(s: dict) -> dict:
        cost = {side: {k: v for k, v in s["cost"][side].items() if k != "plc_cycle_mean_ms"}
                for side in ("base", "new")}  # fmt: skip
        return {**s, "folders": None, "cost": {**s["cost"], **cost}}

    assert [steady(s) for s in doc["scenarios"]] == [steady(s) for s in serial["scenarios"]]


def test_a_revision_of_this_repository_is_read_with_git(bench, tmp_path):
    """git:HEAD against HEAD's plc/st taken out by git archive (another reader of the same
    revision), with HEAD's params.yaml and tags.yaml beside it: the same version."""
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()  # fmt: skip
    archive = tmp_path / "head.tar"
    subprocess.run(["git", "-C", str(ROOT), "archive", "-o", str(archive), head, "plc/st",
                    "plc/params.yaml", "plc/tags.yaml"], check=True)  # fmt: skip
    with tarfile.open(archive) as tar:
        tar.extractall(tmp_path / "x", filter="data")
    folder = tmp_path / "x" / "plc" / "st"
    for name in ("params.yaml", "tags.yaml"):
        shutil.copyfile(tmp_path / "x" / "plc" / name, folder / name)
    r, doc = regress(bench, f"git:{head}", str(folder), "calm", extra=["--capability", "none"])
    assert r.returncode == 0, r.stderr
    assert doc["base"]["digest"] == doc["new"]["digest"]
    assert "no behavioural change in 1 scenarios" in r.stdout


def test_the_change_between_two_revisions_is_git_s(tmp_path):
    """df54303 set the observer's bias time constant from 1000 s to 20000 s in params.yaml
    (and so one line of GVL_PAR.st); nothing else of the regulator changed."""
    from hil_bench.regress.change import change_between
    from hil_bench.regress.versions import read_version

    base = read_version("git:df54303^", tmp_path)
    new = read_version("git:df54303", tmp_path)
    change = change_between(base, new).to_dict()
    assert change["params"] == [
        {"key": "observer.bias_time_constant_s", "base": 1000.0, "new": 20000.0}
    ]
    assert change["pous"] == [
        {"name": "GVL_PAR.st", "status": "changed", "lines_added": 1, "lines_removed": 1}
    ]
    assert change["tags"] is None


@pytest.mark.parametrize(
    ("base", "expect"),
    [("git:no-such-revision-23", "git:no-such-revision-23: no such revision"),
     ("no/such/folder", "no/such/folder: not a version")],
)  # fmt: skip
def test_a_version_that_is_none_is_one_line_and_status_2(tmp_path, base, expect):
    r = hil_bench("regress", base, "plc/st", "--out", str(tmp_path), "--capability", "none")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and expect in lines[0], r.stderr


def test_an_st_error_names_its_version_file_and_line(tmp_path):
    copy = st_copy(tmp_path, "bad")
    path = copy / "FC_WrapPi.st"
    lines = path.read_text(encoding="utf-8").splitlines()
    at = next(k for k, line in enumerate(lines) if ":=" in line)
    lines[at] = lines[at].replace(":=", ":= :=", 1)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    r = hil_bench("regress", "plc/st", str(copy), "--out", str(tmp_path / "o"),
                  "--capability", "none")  # fmt: skip
    assert r.returncode == 2
    (line,) = r.stderr.strip().splitlines()
    assert f"{copy}/FC_WrapPi.st:{at + 1}:" in line, line


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")
def test_regress_html_loads_in_a_browser_with_every_figure_drawn(broken, bench, tmp_path):
    page = bench / "broken.html"
    dom, console = load_page(page, tmp_path / "profile")
    assert console == [], console
    sizes = json.loads(
        re.search(r'data-figure-sizes="([^"]*)"', dom).group(1).replace("&quot;", '"')
    )
    # the changed scenario's overlaid figures (as compare draws them) and the two polars
    assert len(sizes) >= 2 + 5 and all(w > 200 and h > 150 for w, h in sizes), sizes
    assert dom.index("tunnel_trip") < dom.index("Fig. 3 (paper)") < dom.index("Capability (")


@pytest.mark.parametrize(
    ("base", "new", "differs"),
    [([1.0, 2.0, 3.0], [2.5, 4.0, 5.0], False),  # NEW's lowest inside BASE's range
     ([1.0, 2.0, 3.0], [3.5, 4.0, 5.0], True),  # wholly above
     ([1.0, 2.0, 3.0], [-1.0, 0.0, 0.5], True),  # wholly below
     ([1.0, 2.0, 3.0], [3.0, 4.0, 5.0], False),  # touching is overlapping
     ([1.0], [1.0000001], True),  # one seed: any difference is reported
     ([1.0, 2.0], [1.0, 2.0], False)],
)  # fmt: skip
def test_with_three_seeds_a_metric_differs_only_outside_their_ranges(base, new, differs):
    from hil_bench.regress.outcome import metric_change

    m = metric_change("position_max_m", base, new)
    assert m.differs is differs
    assert m.difference == pytest.approx(sum(new) / len(new) - sum(base) / len(base))


@pytest.mark.parametrize(
    ("base", "new", "change"),
    [("PASS", "FAIL", "regression"), ("XFAIL", "XPASS", "regression"),
     ("XFAIL", "FAIL", "regression"), ("PASS", "INCOMPLETE", "regression"),
     ("FAIL", "PASS", "improvement"), ("XPASS", "XFAIL", "improvement"),
     ("FAIL", "XPASS", "changed"), ("XFAIL", "XFAIL", "same")],
)  # fmt: skip
def test_verdict_changes_as_the_issue_names_them(base, new, change):
    from hil_bench.regress.outcome import verdict_change

    assert verdict_change(base, new) == change


def test_a_scan_that_overruns_the_cycle_is_a_cost_regression():
    from hil_bench.regress.outcome import cost_regression

    def cost(max_ms, overruns):
        return {"plc_cycle_mean_ms": 1.0, "plc_cycle_max_ms": max_ms, "plc_overruns": overruns}

    assert not cost_regression(cost(10.0, 0), cost(49.0, 0), 50)  # dearer, within the cycle
    assert cost_regression(cost(10.0, 0), cost(51.0, 0), 50)
    assert cost_regression(cost(60.0, 1), cost(60.0, 2), 50)  # overruns more often
    assert not cost_regression(cost(60.0, 2), cost(60.0, 2), 50)


def test_a_run_that_broke_is_status_3_and_an_error_of_each_check(bench, tmp_path):
    """Nothing listens at the target's port: the scenario's runs break, and say so."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    junit = tmp_path / "j.xml"
    r = hil_bench("regress", "plc/st", "plc/st", "--scenarios", str(bench / "calm"),
                  "--out", str(tmp_path / "o"), "--capability", "none", "--scheduler", "serial",
                  "--target", f"modbus://127.0.0.1:{port}", "--junit", str(junit))  # fmt: skip
    assert r.returncode == 3, r.stderr
    assert "1 scenarios broke and were not compared" in r.stdout
    errors = [c for c in ET.parse(junit).getroot().iter("testcase") if c.find("error") is not None]
    assert len(errors) == 3 and all(str(port) in c.find("error").get("message") for c in errors)
