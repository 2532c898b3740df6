"""Scenario files: what loads, and the one clear error for what does not."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from hil_bench.scenario import load_scenario
from vessel_model import ParameterError

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper_beam_sea.yaml"


def test_paper_case_matches_section_5():
    """The shipped scenario is the paper's Section 5 case, all from 90° true."""
    s = load_scenario(PAPER)
    env = s.environment
    assert (env.wind.speed_kn, env.wind.from_deg) == (20, 90)
    assert (env.current.speed_kn, env.current.from_deg) == (1.5, 90)
    assert (env.waves.hs_m, env.waves.tp_s, env.waves.from_deg) == (6.2, 10.4, 90)
    assert s.dt_s == 0.05
    assert s.initial_eta == (0.0, 0.0, 0.0)
    assert len(s.sha256) == 64


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "case.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("body", "line", "key"),
    [
        ("name: x\nduration_s: 10\nspeed: 3\n", 3, "speed"),
        ("name: x\nduration_s: -1\n", 2, "duration_s"),
        ("name: x\nduration_s: 10\nenvironment:\n  waves: {hs_m: 2, tp_s: 8, from: 3}\n", 4,
         "environment.waves.from"),
        ("name: x\nduration_s: 10\nenvironment:\n  wind:\n    speed_kn: fast\n    from_deg: 3\n",
         5, "environment.wind.speed_kn"),
        ("name: x\nduration_s: 10\ninitial: {heading_deg: 400}\n", 3, "initial.heading_deg"),
        ("name: x\nduration_s: 10\nvessel: no_such_ship\n", 3, "vessel"),
    ],
)  # fmt: skip
def test_bad_scenarios_name_file_line_and_key(tmp_path, body, line, key):
    """Each error message carries file:line and the dotted key."""
    path = _write(tmp_path, body)
    with pytest.raises(ParameterError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert f"{path}:{line}:" in msg
    assert key in msg


def test_heading_is_converted_to_radians(tmp_path):
    """heading_deg 90 in the file is π/2 inside."""
    s = load_scenario(_write(tmp_path, "name: x\nduration_s: 5\ninitial: {heading_deg: 90}\n"))
    assert s.initial_eta[2] == pytest.approx(math.pi / 2)
