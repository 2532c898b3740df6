"""``hil-bench suite`` with broken scenarios among good ones (issue 20): each file that
cannot be loaded, and each scenario whose ST does not compile, is an ``<error>`` case of
the JUnit file with its one-line message and is named on screen; the good ones run; the
exit status is 2. Serially and on Dask alike.
"""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from clirun import ROOT, hil_bench

CALM_BOX = ROOT / "scenarios" / "calm_box.yaml"
GOOD = (
    f"extends: {CALM_BOX}\nname: {{name}}\ntarget: sil\nduration_s: 20\n"
    "initial: {{state: rest}}\ncriteria: {{settle_s: 10}}\ntimeline: []\n"
)
"""Calm water at rest on its set-point, 20 s in SIL: it passes."""


def _line_of(path: Path, marker: str) -> int:
    hits = [k for k, ln in enumerate(path.read_text().splitlines(), 1) if marker in ln]
    assert len(hits) == 1, marker
    return hits[0]


def _folder(tmp_path: Path) -> tuple[Path, dict[str, tuple[Path, str]]]:
    """A suite folder: two good scenarios, and three broken ones, each with the start of
    the message it must get (``FILE:LINE: ...``)."""
    cases = tmp_path / "cases"
    cases.mkdir()
    st = tmp_path / "st"
    shutil.copytree(ROOT / "plc" / "st", st)
    wrap = st / "FC_WrapPi.st"
    text = wrap.read_text()
    wrap.write_text(text.replace("END_VAR", "END_VAR\n    x := := 1;", 1))
    (cases / "a_good.yaml").write_text(GOOD.format(name="a_good"))
    (cases / "e_good.yaml").write_text(GOOD.format(name="e_good"))
    bad_yaml = cases / "b_bad_yaml.yaml"
    bad_yaml.write_text("name: b\ntarget: sil\nduration_s: [1, 2\nvessel: psv\n")
    bad_key = cases / "c_bad_key.yaml"
    bad_key.write_text(GOOD.format(name="c_bad_key") + "speeed: 3\n")
    bad_st = cases / "d_bad_st.yaml"
    bad_st.write_text(
        GOOD.format(name="d_bad_st").replace("target: sil", "target: softplc")
        + f"plc: {{st: {st}, backend: python}}\n"
    )
    want = {
        "b_bad_yaml": (bad_yaml, f"{bad_yaml}:"),
        "c_bad_key": (bad_key, f"{bad_key}:{_line_of(bad_key, 'speeed')}: speeed: unknown key"),
        "d_bad_st [softplc]": (
            bad_st,
            f"{bad_st}: {wrap}:{_line_of(wrap, 'x := := 1')}:",
        ),
    }
    return cases, want


def _check(tmp_path: Path, *scheduler: str) -> None:
    cases, want = _folder(tmp_path)
    junit = tmp_path / "junit.xml"
    runs = tmp_path / "runs"
    res = hil_bench("suite", str(cases), *scheduler, "--out", str(runs), "--junit", str(junit),
                    timeout=900)  # fmt: skip
    assert res.returncode == 2, res.stdout + res.stderr
    assert "Traceback" not in res.stdout + res.stderr
    errors = [ln for ln in res.stderr.splitlines() if ln.startswith("error: ")]
    assert len(errors) == 3, res.stderr
    for _, start in want.values():
        assert sum(ln.startswith(f"error: {start}") for ln in errors) == 1, (start, errors)
    root = ET.parse(junit).getroot()
    suite = root.find("testsuite")
    assert (suite.get("tests"), suite.get("errors"), suite.get("failures")) == ("5", "3", "0")
    by_name = {c.get("name"): c for c in root.iter("testcase")}
    assert set(by_name) == {"a_good [sil]", "e_good [sil]", *want}
    for name in ("a_good [sil]", "e_good [sil]"):
        assert by_name[name].find("error") is None and by_name[name].find("failure") is None
    for name, (path, start) in want.items():
        error = by_name[name].find("error")
        assert error is not None and error.get("type") == "INVALID", name
        assert error.get("message").startswith(start), error.get("message")
        assert "\n" not in error.get("message")
        assert by_name[name].get("file") == str(path)
    assert (runs / "00-a_good" / "summary.json").exists()
    assert (runs / "04-e_good" / "summary.json").exists()


@pytest.mark.slow
def test_serial_suite_runs_the_good_and_names_every_broken_one(tmp_path: Path) -> None:
    _check(tmp_path, "--scheduler", "serial")


@pytest.mark.slow
@pytest.mark.network
def test_dask_suite_runs_the_good_and_names_every_broken_one(tmp_path: Path) -> None:
    """On an embedded LocalCluster of one worker: the ST error is found on the worker."""
    _check(tmp_path, "--workers", "1")
