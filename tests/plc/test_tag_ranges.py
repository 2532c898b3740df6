"""A tag's ``range: [lo, hi]``: the values it can plausibly take, which probe checks."""

from __future__ import annotations

import pytest
import yaml

from dpkit.yamlfile import ParameterError
from plc.tags import TAGS_FILE, load_tags

HEAD = "tags:\n  - {tag: GVL_IO.rA, type: REAL, dir: from_plc, unit: ms, modbus: 0}\n"


def _file(tmp_path, entry: str):
    path = tmp_path / "tags.yaml"
    path.write_text(HEAD + f"  - {{tag: GVL_IO.rB, type: REAL, dir: from_plc, unit: ms, "
                    f"modbus: 2{entry}}}\n", encoding="utf-8")  # fmt: skip
    return path


def test_a_range_is_read_and_a_tag_without_one_has_none(tmp_path) -> None:
    a, b = load_tags(_file(tmp_path, ", range: [0, 60000]"))
    assert a.plausible is None and b.plausible == (0.0, 60000.0)


@pytest.mark.parametrize(
    "value, said",
    [
        ("[5, 1]", "expected [lo, hi] with lo < hi, got [5, 1]"),
        ("[1, 1]", "expected [lo, hi] with lo < hi, got [1, 1]"),
        ("[0, 1, 2]", "expected 2 numbers, got 3"),
        ("[0, .nan]", "expected a list of finite numbers"),
        ("low", "expected a list of finite numbers"),
    ],
)
def test_a_bad_range_is_one_line_naming_file_line_and_tag(tmp_path, value, said) -> None:
    path = _file(tmp_path, f", range: {value}")
    with pytest.raises(ParameterError) as exc:
        load_tags(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}:3: ") and "(GVL_IO.rB).range" in msg and said in msg, msg
    assert "\n" not in msg


def test_the_shipped_ranges_hold_what_the_regulator_can_give() -> None:
    """Each shipped range as the file writes it, and the bounds the regulator's signals
    have by construction: a mode 0..2, a pitch within ±100 %, a cycle time not negative."""
    raw = {e["tag"]: e for e in yaml.safe_load(TAGS_FILE.read_text(encoding="utf-8"))["tags"]}
    tags = {t.tag: t for t in load_tags()}
    for name, entry in raw.items():
        expected = tuple(float(v) for v in entry["range"]) if "range" in entry else None
        assert tags[name].plausible == expected, name
    assert tags["GVL_IO.iModeActive"].plausible == (0.0, 2.0)
    assert tags["GVL_IO.rBt1PitchSp"].plausible == (-100.0, 100.0)
    assert all(tags[f"SYS.rCycle{k}Ms"].plausible[0] == 0.0 for k in ("Min", "Avg", "Max"))
