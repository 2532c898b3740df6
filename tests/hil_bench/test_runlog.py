"""Reading a run folder back: values as written, a run killed mid-line, bad input located."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from runfolder import (
    ERR_AMP_M,
    ERR_MEAN_M,
    ERR_PERIOD_S,
    EVENTS,
    HDG_AMP_DEG,
    HDG_PERIOD_S,
    POS2_DROPOUT_S,
    summary_for,
    write_run,
)

from dpkit.yamlfile import ParameterError
from hil_bench.runlog import iter_log, read_events, read_meta, read_run


def test_values_read_back_as_written(tmp_path):
    written = write_run(tmp_path / "run", duration_s=120.0)
    run = read_run(tmp_path / "run")
    assert list(run.columns) == list(written)
    for name, values in written.items():
        # six significant digits: relative error at most 5e-6
        np.testing.assert_allclose(run.columns[name], values, rtol=5e-6, atol=0, err_msg=name)
        assert run.columns[name].dtype == np.float64


def test_closed_form_signals(tmp_path):
    write_run(tmp_path / "run", duration_s=60.0, log_interval_s=0.5)
    run = read_run(tmp_path / "run")
    t = run.columns["t_s"]
    np.testing.assert_array_equal(t, 0.5 * np.arange(1, 121))
    # the formulas of tests/runfolder.py, at a few times by hand
    for k in (0, 29, 59, 119):
        t_s = 0.5 * (k + 1)
        err = ERR_MEAN_M + ERR_AMP_M * math.sin(2 * math.pi * t_s / ERR_PERIOD_S)
        hdg = HDG_AMP_DEG * math.sin(2 * math.pi * t_s / HDG_PERIOD_S)
        assert run.columns["error.position_m"][k] == pytest.approx(err, rel=5e-6)
        assert run.columns["error.heading_deg"][k] == pytest.approx(hdg, rel=5e-6, abs=1e-12)
    # error.position_m is the distance of the pose from the set-point, as the spec says
    distance = np.hypot(
        run.columns["vessel.north_m"] - run.columns["sp.north_m"],
        run.columns["vessel.east_m"] - run.columns["sp.east_m"],
    )
    np.testing.assert_allclose(distance, run.columns["error.position_m"], rtol=1e-5)


def test_empty_fields_are_nan(tmp_path):
    write_run(tmp_path / "run", duration_s=200.0)
    text = (tmp_path / "run" / "log.csv").read_text()
    assert ",," in text  # the writer did leave fields empty
    run = read_run(tmp_path / "run")
    assert np.isnan(run.columns["timing.rtt_ms"]).all()  # last-but-one column, every row
    t = run.columns["t_s"]
    gone = (t >= POS2_DROPOUT_S[0]) & (t < POS2_DROPOUT_S[1])
    assert gone.sum() == 100
    north2 = run.columns["sensor.pos2_north_m"]
    assert np.isnan(north2[gone]).all() and np.isfinite(north2[~gone]).all()
    assert np.isfinite(run.columns["sensor.pos1_north_m"]).all()


def test_empty_first_and_last_fields(tmp_path):
    write_run(tmp_path / "run", duration_s=1.0)
    (tmp_path / "run" / "log.csv").write_text("a,t_s,b\n,1,\n2,,\n,3,7\n")
    run = read_run(tmp_path / "run")
    np.testing.assert_array_equal(run.columns["a"], [np.nan, 2.0, np.nan])
    np.testing.assert_array_equal(run.columns["t_s"], [1.0, np.nan, 3.0])
    np.testing.assert_array_equal(run.columns["b"], [np.nan, np.nan, 7.0])


def test_meta_events_summary(tmp_path):
    cols = write_run(tmp_path / "run", duration_s=120.0, graded=True)
    run = read_run(tmp_path / "run")
    assert run.meta["mode"] == "SIL-ST"
    assert run.meta["vessel"]["lpp_m"] == 82.8
    names = [thr["name"] for thr in run.meta["vessel"]["thrusters"]]
    assert names == ["az_ps", "az_sb", "bt1", "bt2"]
    assert run.events == EVENTS  # a detail with a comma is quoted and comes back whole
    assert run.events[1][2] == "pos1 north_m=10, east_m=2"
    assert run.summary == summary_for(cols)
    assert run.complete is True
    assert run.name == "run"


def test_incomplete_summary_flag(tmp_path):
    write_run(tmp_path / "a", duration_s=120.0)
    assert read_run(tmp_path / "a").complete is False  # no summary.json
    write_run(tmp_path / "b", duration_s=120.0, graded=True, complete=False)
    run = read_run(tmp_path / "b")
    assert run.summary is not None and run.complete is False


def test_cut_summary_is_treated_as_missing(tmp_path):
    cols = write_run(tmp_path / "run", duration_s=120.0)
    text = json.dumps(summary_for(cols))
    (tmp_path / "run" / "summary.json").write_text(text[: len(text) // 2])
    run = read_run(tmp_path / "run")
    assert run.summary is None and run.complete is False


def test_last_line_cut_mid_way_is_dropped(tmp_path):
    written = write_run(tmp_path / "run", duration_s=30.0)
    log = tmp_path / "run" / "log.csv"
    data = log.read_bytes()
    last_start = data.rstrip(b"\n").rfind(b"\n") + 1
    log.write_bytes(data[: last_start + 17])  # SIGKILL during the write of the last row
    events = tmp_path / "run" / "events.csv"
    events.write_bytes(events.read_bytes()[:-4])  # and of the last event
    run = read_run(tmp_path / "run")
    assert len(run.columns["t_s"]) == len(written["t_s"]) - 1 == 299
    north = written["vessel.north_m"][:-1]
    np.testing.assert_allclose(run.columns["vessel.north_m"], north, rtol=5e-6)
    assert run.events == EVENTS[:-1]


def test_cut_inside_the_header(tmp_path):
    write_run(tmp_path / "run", duration_s=1.0)
    (tmp_path / "run" / "log.csv").write_text("t_s,sp.nor")
    assert read_run(tmp_path / "run").columns == {}


def test_header_only_gives_empty_arrays(tmp_path):
    written = write_run(tmp_path / "run", duration_s=1.0)
    log = tmp_path / "run" / "log.csv"
    log.write_text(log.read_text().splitlines()[0] + "\n")
    (tmp_path / "run" / "events.csv").write_text("t_s,event,detail\n")
    run = read_run(tmp_path / "run")
    assert list(run.columns) == list(written)
    assert all(v.shape == (0,) for v in run.columns.values())
    assert run.events == []


def test_crlf_line_ends(tmp_path):
    written = write_run(tmp_path / "run", duration_s=5.0)
    log = tmp_path / "run" / "log.csv"
    log.write_bytes(log.read_bytes().replace(b"\n", b"\r\n"))
    run = read_run(tmp_path / "run")
    np.testing.assert_allclose(run.columns["error.position_m"], written["error.position_m"], 5e-6)


def test_missing_run_json(tmp_path):
    write_run(tmp_path / "run", duration_s=1.0)
    (tmp_path / "run" / "run.json").unlink()
    with pytest.raises(ParameterError, match=r"run\.json.*not a run folder"):
        read_run(tmp_path / "run")


def test_not_a_folder(tmp_path):
    with pytest.raises(ParameterError, match="not a run folder"):
        read_run(tmp_path / "nowhere")


def test_missing_log(tmp_path):
    write_run(tmp_path / "run", duration_s=1.0)
    (tmp_path / "run" / "log.csv").unlink()
    with pytest.raises(ParameterError, match=r"log\.csv: missing"):
        read_run(tmp_path / "run")


def test_bad_run_json_names_line(tmp_path):
    write_run(tmp_path / "run", duration_s=1.0)
    (tmp_path / "run" / "run.json").write_text('{\n  "scenario": "x",\n  "mode": \n}\n')
    with pytest.raises(ParameterError, match=r"run\.json:4: invalid JSON"):
        read_run(tmp_path / "run")


def _replace_line(path, line_no: int, new: str) -> None:
    lines = path.read_text().split("\n")
    lines[line_no - 1] = new
    path.write_text("\n".join(lines))


def test_short_middle_line_names_file_and_line(tmp_path):
    write_run(tmp_path / "run", duration_s=10.0)
    log = tmp_path / "run" / "log.csv"
    fields = log.read_text().split("\n")[49].split(",")
    _replace_line(log, 50, ",".join(fields[:-2]))
    n = len(fields)
    with pytest.raises(ParameterError, match=rf"log\.csv:50: {n - 2} fields, the header names {n}"):
        read_run(tmp_path / "run")


def test_long_middle_line_names_file_and_line(tmp_path):
    write_run(tmp_path / "run", duration_s=10.0)
    log = tmp_path / "run" / "log.csv"
    _replace_line(log, 7, log.read_text().split("\n")[6] + ",1")
    with pytest.raises(ParameterError, match=r"log\.csv:7: "):
        read_run(tmp_path / "run")


def test_every_line_short_is_an_error(tmp_path):
    write_run(tmp_path / "run", duration_s=1.0)
    (tmp_path / "run" / "log.csv").write_text("t_s,a,b\n1,2\n2,3\n")
    with pytest.raises(ParameterError, match=r"log\.csv:2: 2 fields"):
        read_run(tmp_path / "run")


def test_blank_middle_line_is_an_error(tmp_path):
    write_run(tmp_path / "run", duration_s=1.0)
    (tmp_path / "run" / "log.csv").write_text("t_s,a\n1,2\n\n3,4\n")
    with pytest.raises(ParameterError, match=r"log\.csv:3: 1 fields"):
        read_run(tmp_path / "run")


def test_not_a_number_names_column(tmp_path):
    write_run(tmp_path / "run", duration_s=1.0)
    (tmp_path / "run" / "log.csv").write_text("t_s,a,b\n1,2,3\n2,x,4\n3,4,5\n")
    with pytest.raises(ParameterError, match=r"log\.csv:3: column a: not a number: 'x'"):
        read_run(tmp_path / "run")


@pytest.mark.parametrize("header", ["t_s,a,a", "a,b", "t_s,,b"])
def test_bad_header(tmp_path, header):
    write_run(tmp_path / "run", duration_s=1.0)
    (tmp_path / "run" / "log.csv").write_text(f"{header}\n1,2,3\n")
    with pytest.raises(ParameterError, match=r"log\.csv:1: header"):
        read_run(tmp_path / "run")


def test_bad_event_names_file_and_line(tmp_path):
    write_run(tmp_path / "run", duration_s=1.0)
    events = tmp_path / "run" / "events.csv"
    events.write_text("t_s,event,detail\n0.0,run_start,x\nsoon,comms_loss,\n5.0,comms_restored,\n")
    with pytest.raises(ParameterError, match=r"events\.csv:3: time is not a number"):
        read_events(tmp_path / "run")
    # a run folder is read past it: the row is named and passed over
    run = read_run(tmp_path / "run")
    assert [kind for _, kind, _ in run.events] == ["run_start", "comms_restored"]
    assert run.damaged == [f"{events}:3: time is not a number: 'soon'"]
    events.write_text("t_s,event,detail\n0.0,run_start\n")
    with pytest.raises(ParameterError, match=r"events\.csv:2: 2 fields"):
        read_events(tmp_path / "run")
    events.write_text("time,kind\n")
    with pytest.raises(ParameterError, match=r"events\.csv:1: header"):
        read_run(tmp_path / "run")


def test_log_in_blocks_equals_whole(tmp_path):
    written = write_run(tmp_path / "run", duration_s=60.0)
    log = tmp_path / "run" / "log.csv"
    log.write_bytes(log.read_bytes()[:-30])  # and the last line cut
    names, blocks = iter_log(tmp_path / "run", block_bytes=20_000)
    blocks = list(blocks)
    assert names == list(written)
    assert len(blocks) > 10  # lines straddle block boundaries
    rows = np.concatenate(blocks)
    assert rows.shape == (599, len(names))
    whole = read_run(tmp_path / "run").columns
    for j, name in enumerate(names):
        np.testing.assert_array_equal(rows[:, j], whole[name])


def test_bad_line_in_a_later_block_names_its_line(tmp_path):
    write_run(tmp_path / "run", duration_s=60.0)
    log = tmp_path / "run" / "log.csv"
    _replace_line(log, 431, "1,2,3")
    names, blocks = iter_log(tmp_path / "run", block_bytes=20_000)
    with pytest.raises(
        ParameterError, match=rf"log\.csv:431: 3 fields, the header names {len(names)}"
    ):
        list(blocks)


def test_meta_and_events_alone(tmp_path):
    write_run(tmp_path / "run", duration_s=1.0)
    assert read_meta(tmp_path / "run")["scenario"] == "paper_beam_sea"
    assert read_events(tmp_path / "run") == EVENTS
    (tmp_path / "run" / "events.csv").unlink()
    assert read_events(tmp_path / "run") == []


def test_hour_long_run_loads_whole(tmp_path):
    """Every row and column of an hour-long log comes back (its speed: benchmarks/run_folder.py)."""
    written = write_run(tmp_path / "run", duration_s=3600.0, extra_plc_tags=42)
    assert len(written["t_s"]) == 36_000
    run = read_run(tmp_path / "run")
    assert set(run.columns) == set(written)
    assert len(run.columns["t_s"]) == 36_000 and run.columns["t_s"][-1] == 3600.0
