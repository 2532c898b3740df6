"""Vessel files: the bundled psv, a second vessel, and errors that name file, line and key."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from vessel_model import ParameterError, load_vessel
from vessel_model.params import DATA_DIR
from vessel_model.thrusters import S_THRUST

PSV = (DATA_DIR / "psv.yaml").read_text(encoding="utf-8")
HYDRO = DATA_DIR / "psv_shipx_hydro.json"


def variant(tmp_path: Path, edits: list[tuple], name: str = "bad.yaml") -> Path:
    """psv.yaml with exact line ``old`` (its ``nth`` occurrence, default 0) replaced by ``new``.

    Edits are ``(old, new)`` or ``(old, new, nth)``; ``new`` may hold several lines, or be
    empty to delete the line. hydro_tables is made absolute so the copy can live anywhere.
    """
    lines = PSV.splitlines()
    edits = [("hydro_tables: psv_shipx_hydro.json", f"hydro_tables: {HYDRO}"), *edits]
    for old, new, *nth in edits:
        i = [k for k, ln in enumerate(lines) if ln == old][nth[0] if nth else 0]
        lines[i : i + 1] = new.splitlines()
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def line_of(path: Path, text: str, nth: int = 0) -> int:
    """1-based line of the ``nth`` line of ``path`` that equals ``text`` (found independently)."""
    hits = [k + 1 for k, ln in enumerate(path.read_text().splitlines()) if ln == text]
    return hits[nth]


def error_of(path: Path) -> str:
    with pytest.raises(ParameterError) as info:
        load_vessel(path)
    assert isinstance(info.value, ValueError)
    return str(info.value)


def test_bundled_psv_loads():
    """psv: 4 thrusters, 4 generators, 2 sections; bollard thrusts from the yaml by hand."""
    v = load_vessel("psv")
    assert v.name == "psv"
    assert v.thrusters.names == ["az_ps", "az_sb", "bt1", "bt2"]
    assert v.plant.gen_names == ["DG1", "DG2", "DG3", "DG4"]
    assert v.plant.total_online_w() == pytest.approx(4 * 2800e3)
    t = v.max_thrust_n()
    assert t["az_ps"] == pytest.approx(1025 * 0.45 * (130 / 60) ** 2 * 4.0**4, rel=1e-12)
    assert t["bt2"] == pytest.approx(1025 * 0.45 * (225 / 60) ** 2 * 2.6**4, rel=1e-12)
    assert v.params.tables.lpp_m == pytest.approx(82.8, abs=1e-4)
    # same as loading the file by path
    w = load_vessel(DATA_DIR / "psv.yaml")
    assert w.thrusters.names == v.thrusters.names
    assert np.array_equal(w.params.hull.mass_matrix, v.params.hull.mass_matrix)


def test_second_vessel_file_loads_without_code_change(tmp_path):
    """3 thrusters (no bt2), 3.5 m azimuths at 140 rpm, C_d 0.5, own tables beside the file."""
    lines = PSV.splitlines()
    start = lines.index("  - name: bt2")
    end = lines.index("power_plant:")
    text = "\n".join(lines[:start] + lines[end - 1 :]) + "\n"
    text = text.replace("    diameter_m: 4.0", "    diameter_m: 3.5")
    text = text.replace("    max_rpm: 130.0               #", "    max_rpm: 140.0  #")
    text = text.replace("    max_rpm: 130.0\n", "    max_rpm: 140.0\n")
    text = text.replace("crossflow_cd: 0.25", "crossflow_cd: 0.5")
    text = text.replace("thrusters: [az_sb, bt2]", "thrusters: [az_sb]")  # its bus B group
    text = text.replace("name: psv", "name: small_psv")
    folder = tmp_path / "ships"
    folder.mkdir()
    shutil.copy(HYDRO, folder / "psv_shipx_hydro.json")  # relative hydro_tables
    path = folder / "small_psv.yaml"
    path.write_text(text, encoding="utf-8")

    v = load_vessel(path)
    assert v.name == "small_psv"
    assert v.thrusters.names == ["az_ps", "az_sb", "bt1"]
    assert "bt2_pitch_sp_pct" not in v.commands.index
    assert "bt2_rpm" not in v.sensors.frame.index and "bt1_rpm" in v.sensors.frame.index
    full = 1025 * 0.45 * (140 / 60) ** 2 * 3.5**4
    assert v.max_thrust_n()["az_sb"] == pytest.approx(full, rel=1e-12)
    # strips: ½ ρ T C_d dx with T 6.0 m, Lpp 82.8 m over 20 strips
    w = v.params.hull.strip_weight
    assert w == pytest.approx(np.full(20, 0.5 * 1025 * 6.0 * 0.5 * 82.8 / 20), rel=1e-6)
    v.commands["az_sb_rpm_sp"] = 140.0
    for _ in range(800):
        v.set_state([0.0, 0.0, 0.0])
        v.step()
    assert v.thrusters.s[1, S_THRUST] == pytest.approx(full, rel=1e-6)


def test_unknown_key(tmp_path):
    """An extra key inside a thruster: file, its line, thrusters[0].diameter_inch, unknown key."""
    p = variant(
        tmp_path, [("    diameter_m: 4.0", "    diameter_m: 4.0\n    diameter_inch: 157.5")]
    )
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, '    diameter_inch: 157.5')}:")
    assert "thrusters[0].diameter_inch" in msg and "unknown key" in msg


def test_unknown_top_level_key(tmp_path):
    """A misspelt top-level key is reported at its line."""
    p = variant(tmp_path, [("  crossflow_strips: 20", "  crossflow_strips: 20\nhul_colour: red")])
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, 'hul_colour: red')}: hul_colour: unknown key")


def test_missing_required_key(tmp_path):
    """No diameter_m on az_ps: reported at the thruster's mapping (its first line) and key."""
    p = variant(tmp_path, [("    diameter_m: 4.0", "")])
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, '  - name: az_ps')}:")
    assert "thrusters[0].diameter_m" in msg and "required key is missing" in msg


def test_wrong_type_string_for_number(tmp_path):
    """diameter_m: four is not a number."""
    p = variant(tmp_path, [("    diameter_m: 4.0", "    diameter_m: four")])
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, '    diameter_m: four')}: thrusters[0].diameter_m:")
    assert "expected a number" in msg and "four" in msg


def test_negative_diameter(tmp_path):
    """A negative diameter on the second tunnel is refused at its line."""
    p = variant(tmp_path, [("    diameter_m: 2.6", "    diameter_m: -2.6", 1)])  # bt2
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, '    diameter_m: -2.6')}: thrusters[3].diameter_m:")
    assert "must be > 0" in msg
    assert line_of(p, "    diameter_m: -2.6") > line_of(p, "  - name: bt2")


def test_unknown_bus(tmp_path):
    """az_sb on bus C, which the plant does not have."""
    p = variant(tmp_path, [("    bus: B", "    bus: C")])
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, '    bus: C')}: thrusters[1].bus:")
    assert "unknown bus 'C'" in msg


def test_generator_on_unknown_bus(tmp_path):
    """A generator on section Z, in a flow mapping: line of that generator."""
    old = "    - {name: DG3, bus: B, rated_kw: 2800.0}"
    new = "    - {name: DG3, bus: Z, rated_kw: 2800.0}"
    p = variant(tmp_path, [(old, new)])
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, new)}: power_plant.generators[2].bus:")


def test_tunnel_curve_must_span_full_pitch(tmp_path):
    """A tunnel curve from −0.5 to 1 is refused at its pitch line."""
    old = "    pitch: [-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0]"
    new = "    pitch: [-0.5, -0.4, -0.3, -0.2, 0.0, 0.25, 0.5, 0.75, 1.0]"
    p = variant(tmp_path, [(old, new)])
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, new)}: curves.tunnel_cpp.pitch:")
    assert "-1 to 1" in msg


def test_invalid_yaml_syntax(tmp_path):
    """A stray colon in a value: invalid YAML at that line."""
    p = variant(tmp_path, [("  crossflow_cd: 0.25", "  crossflow_cd: 0.25: 0.3")])
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, '  crossflow_cd: 0.25: 0.3')}: invalid YAML")


def test_duplicate_key(tmp_path):
    """A key given twice in one mapping: the second one's line."""
    p = variant(
        tmp_path, [("  crossflow_strips: 20", "  crossflow_strips: 20\n  crossflow_cd: 0.3")]
    )
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, '  crossflow_cd: 0.3')}:")
    assert "duplicate key 'crossflow_cd'" in msg


def test_missing_hydro_tables_file_names_it(tmp_path):
    """hydro_tables pointing nowhere: ParameterError naming the missing file."""
    p = variant(
        tmp_path, [(f"hydro_tables: {HYDRO}", f"hydro_tables: {tmp_path / 'nowhere.json'}")]
    )
    msg = error_of(p)
    assert "nowhere.json" in msg


def test_missing_hydro_tables_error_names_vessel_file_line_and_key(tmp_path):
    """Like every other bad parameter, the error names the vessel file, line and key."""
    p = variant(tmp_path, [(f"hydro_tables: {HYDRO}", "hydro_tables: nowhere.json")])
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, 'hydro_tables: nowhere.json')}: hydro_tables")


def test_unknown_bundled_vessel():
    """An unknown vessel name lists the bundled ones."""
    with pytest.raises(ParameterError, match=r"unknown vessel 'trawler'.*psv"):
        load_vessel("trawler")


def test_missing_yaml_path(tmp_path):
    """A .yaml path that does not exist: ParameterError naming it."""
    missing = tmp_path / "ghost.yaml"
    with pytest.raises(ParameterError, match=r"ghost\.yaml"):
        load_vessel(missing)


@pytest.mark.parametrize(
    ("old", "new", "key", "words"),
    [
        ("    efficiency: 0.95             # motor and drive", "    efficiency: 1.5",
         "thrusters[0].efficiency", "must be <= 1"),
        ("    type: azimuth", "    type: cycloidal", "thrusters[0].type", "must be one of"),
        ("  crossflow_strips: 20", "  crossflow_strips: 2.5", "hull.crossflow_strips",
         "expected an integer"),
        ("    rate_hz: 1.0", "    rate_hz: 0", "sensors[0].rate_hz", "must be > 0"),
    ],
)  # fmt: skip
def test_bounded_values(tmp_path, old, new, key, words):
    """Out-of-range and wrong-choice values are refused at their line with their key."""
    p = variant(tmp_path, [(old, new)])
    msg = error_of(p)
    assert msg.startswith(f"{p}:{line_of(p, new)}: {key}:")
    assert words in msg
