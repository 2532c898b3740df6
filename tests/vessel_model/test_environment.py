"""Environment.from_dict / to_dict: the scenario's environment mapping and its validation.

Independent answers: the values written in the scenario mapping itself (the paper's
Section 5 case), the breaking-steepness limit Hs/λp ≤ 1/7 computed by hand, and the
rule that every rejected value's message names its key path.
"""

from __future__ import annotations

import copy
import math

import pytest

from vessel_model import Current, Environment, ParameterError, Waves, Wind

PAPER_CASE = {
    "wind": {"speed_kn": 20.0, "from_deg": 90.0},
    "current": {"speed_kn": 1.5, "from_deg": 90.0},
    "waves": {"hs_m": 6.2, "tp_s": 10.4, "from_deg": 90.0, "gamma": 3.3},
    "seed": 1,
}


def _with(path: str, value) -> dict:
    """The paper case with ``path`` (dotted) set to ``value``."""
    d = copy.deepcopy(PAPER_CASE)
    *parents, key = path.split(".")
    node = d
    for k in parents:
        node = node[k]
    node[key] = value
    return d


def test_paper_case_values() -> None:
    """The issue's example gives back exactly the numbers written in it, with the defaults."""
    env = Environment.from_dict(PAPER_CASE)
    assert env.wind == Wind(speed_kn=20.0, from_deg=90.0, gusts=True)
    assert env.current == Current(
        speed_kn=1.5, from_deg=90.0, speed_std_kn=0.0, from_std_deg=0.0, time_constant_s=600.0
    )
    assert env.waves == Waves(hs_m=6.2, tp_s=10.4, from_deg=90.0, gamma=3.3, components=100)
    assert env.seed == 1


def test_empty_is_calm() -> None:
    """An empty mapping (or None) is calm: no wind, current or waves; seed 0."""
    for d in ({}, None):
        env = Environment.from_dict(d)
        assert env.wind is None
        assert env.current is None
        assert env.waves is None
        assert env.seed == 0
        assert env == Environment()


def test_partial_environment() -> None:
    """Only waves given: wind and current stay None; γ absent means DNV's rule (None)."""
    env = Environment.from_dict({"waves": {"hs_m": 2.0, "tp_s": 8.0, "from_deg": 0}})
    assert env.wind is None and env.current is None
    assert env.waves == Waves(hs_m=2.0, tp_s=8.0, from_deg=0.0, gamma=None, components=100)


def test_integers_accepted_as_numbers() -> None:
    """YAML integers are numbers: speed_kn: 20 reads as 20.0."""
    env = Environment.from_dict({"wind": {"speed_kn": 20, "from_deg": 270}})
    assert env.wind.speed_kn == 20.0
    assert isinstance(env.wind.speed_kn, float)
    assert env.wind.from_deg == 270.0


def test_from_deg_360_is_north() -> None:
    """from_deg 360 is the same direction as 0."""
    env = Environment.from_dict({"current": {"speed_kn": 1.0, "from_deg": 360}})
    assert env.current.from_deg == 0.0


@pytest.mark.parametrize(
    "d",
    [
        PAPER_CASE,
        {},
        {"wind": {"speed_kn": 35.0, "from_deg": 10.0, "gusts": False}, "seed": 7},
        {
            "current": {
                "speed_kn": 2.0,
                "from_deg": 200.0,
                "speed_std_kn": 0.2,
                "from_std_deg": 10.0,
                "time_constant_s": 300.0,
            }
        },
        {"waves": {"hs_m": 3.0, "tp_s": 9.0, "from_deg": 45.0, "components": 250}},
    ],
)
def test_to_dict_round_trip(d: dict) -> None:
    """from_dict(to_dict(env)) == env, and to_dict is stable."""
    env = Environment.from_dict(d)
    again = Environment.from_dict(env.to_dict())
    assert again == env
    assert again.to_dict() == env.to_dict()


def test_to_dict_content() -> None:
    """to_dict carries the values that were written."""
    out = Environment.from_dict(PAPER_CASE).to_dict()
    assert out["seed"] == 1
    assert out["wind"]["speed_kn"] == 20.0
    assert out["current"]["speed_kn"] == 1.5
    assert out["waves"]["hs_m"] == 6.2
    assert out["waves"]["tp_s"] == 10.4
    assert out["waves"]["gamma"] == 3.3


@pytest.mark.parametrize(
    ("d", "name"),
    [
        ({**PAPER_CASE, "wnd": {}}, "wnd"),
        ({**PAPER_CASE, "sea_state": 5}, "sea_state"),
        (_with("waves.hsm", 6.2), "waves.hsm"),
        (_with("wind.direction", 90.0), "wind.direction"),
        (_with("current.spd", 1.0), "current.spd"),
    ],
)
def test_unknown_keys_rejected(d: dict, name: str) -> None:
    """Misspelt or unknown keys, at the top level and nested, raise ValueError naming the key."""
    with pytest.raises(ValueError, match=r"unknown key") as exc:
        Environment.from_dict(d)
    assert name in str(exc.value)
    assert isinstance(exc.value, ParameterError)


@pytest.mark.parametrize(
    ("path", "value"),
    [
        ("wind.speed_kn", -1.0),  # negative speed
        ("current.speed_kn", -0.5),
        ("wind.from_deg", 400.0),  # beyond 360
        ("waves.from_deg", -10.0),
        ("waves.tp_s", 0.0),  # no such sea
        ("waves.hs_m", -1.0),
        ("waves.gamma", 0.5),  # γ < 1 would be a trough, not a peak
        ("waves.components", 3),  # too few components for a sea
        ("waves.components", 100.5),  # not an integer
        ("wind.speed_kn", "fast"),  # not a number
        ("waves.hs_m", "6.2"),  # a number in quotes is still a string
        ("wind.speed_kn", math.nan),
        ("current.from_deg", math.inf),
        ("wind.gusts", "yes"),  # not a bool
        ("seed", -1),
        ("seed", 1.5),
        ("current.time_constant_s", 0.0),
    ],
)
def test_impossible_values_rejected(path: str, value) -> None:
    """Each impossible value raises ValueError whose message names the dotted key."""
    with pytest.raises(ValueError) as exc:
        Environment.from_dict(_with(path, value))
    assert path in str(exc.value)


@pytest.mark.parametrize(
    "path", ["wind.speed_kn", "wind.from_deg", "waves.hs_m", "waves.tp_s", "waves.gamma", "seed"]
)
def test_bool_is_not_a_number(path: str) -> None:
    """True is an int in Python, but a scenario's `speed_kn: true` is a mistake."""
    with pytest.raises(ValueError) as exc:
        Environment.from_dict(_with(path, True))
    assert path in str(exc.value)


def test_waves_steeper_than_breaking_rejected() -> None:
    """Hs 20 m at Tp 5 s: λp = gTp²/2π = 39 m, Hs/λp = 0.51 > 1/7, so it cannot exist."""
    lam = 9.81 * 5.0**2 / (2.0 * math.pi)
    assert 20.0 / lam > 1.0 / 7.0
    with pytest.raises(ValueError) as exc:
        Environment.from_dict({"waves": {"hs_m": 20.0, "tp_s": 5.0, "from_deg": 0.0}})
    assert "waves.hs_m" in str(exc.value)


def test_steep_but_not_breaking_accepted() -> None:
    """Hs 5 m at Tp 5 s: Hs/λp = 5/39.0 = 0.128 < 1/7 = 0.143, a possible (steep) sea."""
    lam = 9.81 * 5.0**2 / (2.0 * math.pi)
    assert 5.0 / lam < 1.0 / 7.0
    env = Environment.from_dict({"waves": {"hs_m": 5.0, "tp_s": 5.0, "from_deg": 0.0}})
    assert env.waves.hs_m == 5.0


@pytest.mark.parametrize("part", ["wind", "current", "waves"])
def test_missing_required_key_named(part: str) -> None:
    """A part without from_deg is rejected, naming part.from_deg."""
    d = copy.deepcopy(PAPER_CASE)
    del d[part]["from_deg"]
    with pytest.raises(ValueError, match="required") as exc:
        Environment.from_dict(d)
    assert f"{part}.from_deg" in str(exc.value)


@pytest.mark.parametrize("part", ["wind", "current", "waves"])
def test_part_must_be_a_mapping(part: str) -> None:
    """`waves: 6.2` (a scalar where a mapping belongs) is rejected naming the part."""
    with pytest.raises(ValueError, match="mapping") as exc:
        Environment.from_dict({part: 6.2})
    assert part in str(exc.value)


def test_where_names_the_file() -> None:
    """The origin passed as ``where`` starts the message, for file-located errors."""
    with pytest.raises(ValueError) as exc:
        Environment.from_dict(_with("waves.tp_s", 0.0), where="scenarios/beam.yaml")
    assert str(exc.value).startswith("scenarios/beam.yaml")
