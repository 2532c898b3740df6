"""A settled start (``initial: {state: settled}``): after the pre-roll the thrusters carry
the environment's mean load at t = 0 and the vessel holds station from the first row,
where a start at rest shows tens of metres; in SIL and SIL-ST.

The load to balance is the vessel model's quasi-static one
(:meth:`Vessel.mean_environment_loads`: mean wind, current and mean wave drift on the hull
at rest), independent of the closed loop that the run integrates.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dpkit.yamlfile import ParameterError
from hil_bench.clock import FastClock
from hil_bench.links import SilLink
from hil_bench.overrides import override
from hil_bench.preroll import Preroll, run_preroll, scaled
from hil_bench.runlog import read_run
from hil_bench.runner import Bench, run
from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario
from plc.tags import TAGS_FILE, load_tags
from vessel_model import Environment, load_vessel
from vessel_model.environment import Waves, Wind

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper_beam_sea.yaml"
FIRST_S = 60.0


def _case(folder: Path, target: str, state: str) -> Path:
    path = folder / f"{target}_{state}.yaml"
    path.write_text(
        f"extends: {PAPER}\nname: {state}_{target}\ntarget: {target}\nduration_s: {FIRST_S}\n"
        f"initial: {{state: {state}}}\ntimeline: []\ncriteria: {{settle_s: 0}}\n",
        encoding="utf-8",
    )
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """{(target, state): RunData} of 60 s of the paper's case, started settled or at rest."""
    folder = tmp_path_factory.mktemp("settled")
    out = {}
    for target in ("sil", "softplc"):
        for state in ("settled", "rest"):
            scenario = load_scenario(_case(folder, target, state))
            result = run_scenario(scenario, folder / f"run_{target}_{state}", report=False)
            out[target, state] = read_run(result.folder)
    return out


def _beam_load_kn() -> float:
    """The paper's weather's mean sway load on the PSV heading north (kN), at rest."""
    env = load_scenario(PAPER).environment
    return load_vessel("psv").mean_environment_loads(env, 0.0)[1] / 1e3


@pytest.mark.slow
@pytest.mark.parametrize("target", ["sil", "softplc"])
def test_settled_start_has_the_thrusters_loaded_at_t0(runs, target):
    data = runs[target, "settled"]
    t, thrust = data.columns["t_s"], data.columns["load.thrust_y_kn"]
    load = _beam_load_kn()
    assert load < -800.0  # the weather pushes to port, hard
    assert t[0] == pytest.approx(data.meta["log_interval_s"])  # no pre-roll rows
    # the balance: the thrust pushes back against the mean load, from the first row on
    assert thrust[0] == pytest.approx(-load, rel=0.2)
    assert np.mean(thrust[t <= FIRST_S]) == pytest.approx(-load, rel=0.05)


@pytest.mark.parametrize("target", ["sil", "softplc"])
def test_settled_start_holds_station_where_a_start_at_rest_drifts(runs, target):
    settled, rest = runs[target, "settled"], runs[target, "rest"]
    assert np.max(settled.columns["error.position_m"]) < 2.0
    assert np.max(rest.columns["error.position_m"]) > 10.0  # idle thrusters in full weather
    assert abs(rest.columns["load.thrust_y_kn"][0]) < 0.05 * abs(_beam_load_kn())


@pytest.mark.parametrize("target", ["sil", "softplc"])
def test_the_preroll_is_an_event_at_t0_and_recorded(runs, target):
    settled, rest = runs[target, "settled"], runs[target, "rest"]
    kinds = [(t_s, kind) for t_s, kind, _ in settled.events]
    assert kinds[:2] == [(0.0, "run_start"), (0.0, "preroll_end")]
    assert "preroll_end" not in {kind for _, kind, _ in rest.events}
    assert settled.meta["initial"] == {"state": "settled", "duration_s": 600.0, "ramp_s": 300.0}
    assert rest.meta["initial"] == {"state": "rest"}


def test_ramp_scales_wind_and_wave_loads_linearly():
    """Wind load goes with the speed squared, mean wave drift with Hs squared: a fraction
    f of the ramp is f of each mean load."""
    vessel = load_vessel("psv")
    env = Environment(wind=Wind(20.0, 90.0), waves=Waves(6.2, 10.4, 90.0, gamma=3.3))
    full = vessel.mean_environment_loads(env, 0.0)
    for f in (0.0, 0.05, 0.3, 1.0):
        part = vessel.mean_environment_loads(scaled(env, f), 0.0)
        assert part == pytest.approx(f * full, rel=1e-9, abs=1e-6)
    assert scaled(env, 1.0) == env
    assert scaled(env, 0.25).wind.speed_kn == pytest.approx(20.0 * math.sqrt(0.25))


@pytest.mark.parametrize(
    ("initial", "key"),
    [
        ("{preroll_s: 300}", "initial.preroll_s"),
        ("{state: settled, preroll_s: 100, ramp_s: 200}", "initial.ramp_s"),
        ("{state: calm}", "initial.state"),
    ],
)
def test_bad_initial_state_names_its_key(tmp_path, initial, key):
    path = tmp_path / "bad.yaml"
    path.write_text(f"extends: {PAPER}\ninitial: {initial}\n", encoding="utf-8")
    with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
        load_scenario(path)


class _LateClock(FastClock):
    """Fast time whose every step reports itself 5 s late (a starved pre-roll)."""

    def wait(self) -> float:
        return 5.0


def test_the_run_inherits_no_lateness_from_the_preroll():
    """The first step of the run sees its own timing, not the pre-roll's last step's."""
    scenario = load_scenario(ROOT / "scenarios" / "dp2" / "posref1_jump.yaml")
    vessel = load_vessel(scenario.vessel, seed=scenario.environment.seed)
    vessel.set_environment(scenario.environment)
    tags, link = load_tags(TAGS_FILE), SilLink()
    bench = Bench(vessel, {})
    preroll = Preroll(duration_s=20.0, ramp_s=10.0)
    run_preroll(preroll, bench, link, tags, scenario.dt_s, scenario.setpoint,
                scenario.environment, clock=_LateClock())  # fmt: skip
    assert vessel.t == 0.0 and vessel.environment == scenario.environment
    seen: list[float] = []
    run(vessel, link, tags, 2 * scenario.dt_s, scenario.dt_s, scenario.setpoint,
        [lambda *_: seen.append(bench.lateness_s)], bench=bench)  # fmt: skip
    assert seen == [0.0, 0.0]


def test_a_settled_start_is_graded_from_t0_by_default(tmp_path):
    """Nothing to settle from: settle_s is 0 unless the file says otherwise; at rest the
    start-up (300 s, or half a shorter run) is not graded."""
    path = tmp_path / "settled.yaml"
    path.write_text(f"extends: {PAPER}\ninitial: {{state: settled}}\n", encoding="utf-8")
    assert load_scenario(path).criteria.settle_s == 0.0
    assert override(load_scenario(path), duration_s=400.0).criteria.settle_s == 0.0
    assert load_scenario(PAPER).criteria.settle_s == 300.0
    assert override(load_scenario(PAPER), duration_s=400.0).criteria.settle_s == 200.0
