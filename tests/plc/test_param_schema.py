"""The regulator's parameter schema (plc/params_schema.yaml) and params.yaml read by it.

Independent answers: the parameter file walked with plain yaml.safe_load, the GVL_PAR
variables as the soft-PLC compiles them, FB_MovingAverage's bin array as its ST source
declares it, and small bad copies of params.yaml with the offending line known.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from dpkit.yamlfile import ParameterError
from plc.param_schema import SCHEMA, SCHEMA_FILE, load_schema
from plc.reference.params import PARAMS_FILE, RegulatorParameters, load_parameters

ST_DIR = Path(__file__).resolve().parents[2] / "plc" / "st"
TEXT = PARAMS_FILE.read_text(encoding="utf-8")


def _leaves(d: dict, prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        out += _leaves(v, key + ".") if isinstance(v, dict) else [key]
    return out


def test_schema_names_every_parameter_of_the_file_once() -> None:
    """Every leaf of the file but ``vessel`` (the file the vessel entries come from)."""
    keys = [p.key for p in SCHEMA.params if p.vessel is None]
    leaves = _leaves(yaml.safe_load(TEXT))
    assert sorted(keys) == sorted(k for k in leaves if k != "vessel")
    assert len(set(keys)) == len(keys)


def test_observer_mass_and_damping_are_the_vessel_files_diagonals_in_t_and_kn() -> None:
    """Independent answer: the vessel model's own M = M_RB + M_A(0) and D_L(0), in SI."""
    from vessel_model.params import read_vessel_file

    hull = read_vessel_file(yaml.safe_load(TEXT)["vessel"]).hull
    p = load_parameters()
    assert p.observer_mass == pytest.approx(np.diag(hull.mass_matrix) / 1000.0, rel=1e-12)
    assert p.observer_damping == pytest.approx(np.diag(hull.linear_damping) / 1000.0, rel=1e-12)
    assert "lf_mass" not in yaml.safe_load(TEXT)["observer"]  # never copied by hand


def test_estimator_is_given_by_name_and_becomes_its_index(tmp_path: Path) -> None:
    assert load_parameters().estimator == ("lowpass", "observer").index(
        yaml.safe_load(TEXT)["estimator"]
    )
    bad = tmp_path / "params.yaml"
    bad.write_text(TEXT.replace("estimator: lowpass", "estimator: kalman"), encoding="utf-8")
    with pytest.raises(ParameterError, match=r"params.yaml:\d+: estimator: must be one of"):
        load_parameters(bad)


def test_dataclass_has_one_field_per_schema_entry_with_the_files_values() -> None:
    p = load_parameters()
    fields = [f.name for f in dataclasses.fields(RegulatorParameters)]
    assert fields == [q.field for q in SCHEMA.params]
    raw = yaml.safe_load(TEXT)
    assert p.cycle_s == raw["cycle_s"] == 0.05
    assert p.kp == tuple(raw["controller"]["kp"])
    assert p.antenna_m == ((10.0, -2.0), (10.0, 2.0))
    assert p.pos_min_quality == 1 and isinstance(p.pos_min_quality, int)
    assert p.wind_n_m3 == tuple(raw["wind_model"]["n_m3"])
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.cycle_s = 0.1  # type: ignore[misc]


def test_gvl_par_declares_exactly_the_schemas_variables(regulator) -> None:
    prog = regulator.instance("DP_MAIN", cycle_ms=50)
    declared = {
        re.sub(r"\[.*", "", k.split(".", 1)[1])
        for k in prog.variables()
        if k.upper().startswith("GVL_PAR.")
    }
    names = {name for p in SCHEMA.params for name, _ in p.gvl}
    counts = {f"i{p.table}N" for p in SCHEMA.params if p.table is not None}
    assert {n.lower() for n in declared} == {n.lower() for n in names | counts}
    p = load_parameters()
    assert prog["GVL_PAR.iWindN"] == len(p.wind_deg) == 13
    assert prog["GVL_PAR.arAntY[2]"] == 2.0
    assert prog["GVL_PAR.arAzCurveRpm[11]"] == 130.0
    assert prog["GVL_PAR.arAzCurveRpm[12]"] == 0.0  # padded
    assert prog["GVL_PAR.rRhoAir"] == float(np.float32(1.224))


def test_the_window_bound_is_fb_moving_averages_array() -> None:
    source = (ST_DIR / "FB_MovingAverage.st").read_text(encoding="utf-8")
    lo, hi = re.search(r"alrBins\s*:\s*ARRAY\[(\d+)\.\.(\d+),", source).groups()
    (fits,) = [p.fits for p in SCHEMA.params if p.fits is not None]
    assert fits.at_most == int(hi) - int(lo) + 1 == 600
    assert fits.pou == "FB_MovingAverage" and fits.per == "controller.average_bin_s"


def _bad(tmp_path, old: str, new: str) -> tuple[Path, int]:
    assert TEXT.count(old) == 1, old
    path = tmp_path / "params.yaml"
    path.write_text(TEXT.replace(old, new), encoding="utf-8")
    line = TEXT[: TEXT.index(old)].count("\n") + 1
    return path, line


@pytest.mark.parametrize(
    ("old", "new", "key", "words"),
    [
        ("average_window_s: 240.0", "average_window_s: 601.0", "controller.average_window_s",
         "601 s is 601 times controller.average_bin_s; FB_MovingAverage holds at most 600"),
        ("average_bin_s: 1.0", "average_bin_s: 0.2", "controller.average_window_s",
         "1200 times"),
        ("cycle_s: 0.05", "cycle_s: 0.0", "cycle_s", "must be >= 0.001"),
        ("min_quality: 1", "min_quality: 10", "position_references.min_quality", "<= 9"),
        ("kp: [30.0, 40.0, 25000.0]", "kp: [30.0, -40.0, 25000.0]", "controller.kp", ">= 0"),
        ("kp: [30.0, 40.0, 25000.0]", "kp: [30.0, 40.0]", "controller.kp", "expected 3"),
        ("x_m2: [-143.0, ", "x_m2: [", "wind_model.x_m2",
         "expected 13 points, as wind_model.from_rel_deg has, got 12"),
        ("from_rel_deg: [0, 15, 30,", "from_rel_deg: [0, 30, 15,", "wind_model.from_rel_deg",
         "increase strictly"),
        ("antenna_m: [[10.0, -2.0], [10.0, 2.0]]", "antenna_m: [[10.0, -2.0]]",
         "position_references.antenna_m", "expected 2 rows of 2 numbers"),
        ("time_constant_s: 4.0", "time_constant_s: 4.0\n  order: 2", "filter.order",
         "unknown key"),
    ],
)  # fmt: skip
def test_a_bad_value_names_file_line_and_key(tmp_path, old, new, key, words) -> None:
    path, line = _bad(tmp_path, old, new)
    if key == "controller.average_window_s" and "average_bin_s" in old:
        line = TEXT[: TEXT.index("average_window_s")].count("\n") + 1  # the window is refused
    if key == "filter.order":
        line += 1
    with pytest.raises(ParameterError) as exc:
        load_parameters(path)
    assert str(exc.value).startswith(f"{path}:{line}: {key}: "), str(exc.value)
    assert words in str(exc.value)


def test_the_window_that_just_fits_loads(tmp_path) -> None:
    path, _ = _bad(tmp_path, "average_window_s: 240.0", "average_window_s: 600.0")
    assert load_parameters(path).average_window_s == 600.0


def test_a_bad_schema_names_its_line(tmp_path) -> None:
    text = SCHEMA_FILE.read_text(encoding="utf-8")
    path = tmp_path / "schema.yaml"
    path.write_text(text.replace("gvl: rFilterTs, unit: s,", "gvl: rFilterTs,", 1))
    line = text[: text.index("gvl: rFilterTs")].count("\n") + 1
    with pytest.raises(ParameterError, match=rf"^{re.escape(str(path))}:{line}: .*unit"):
        load_schema(path)
