"""report.html and compare.html: every figure present and decodable, events numbered on every
time axis and clear of the curves, the verdict table, SIL dotted against HIL solid, set-points
dashed under solid feedback, short legends, the description table, metric differences and
their precision by hand, the PLC's cycle statistics over the run by hand."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np
import pytest
from clirun import hil_bench
from matplotlib.patches import Circle
from runfolder import (
    EVENTS,
    LPP_M,
    PLC_CYCLE_S,
    PRE_RUN_MIN_MS,
    PRE_RUN_SCANS,
    RUN_MAX_MS,
    RUN_SCAN_MS,
    SP_EAST_M,
    SP_NORTH_M,
    STATUS_TAGS,
    summary_for,
    write_run,
)

from hil_bench.criteria import Criteria, NoWatchdogTrip
from hil_bench.grading import Grader
from hil_bench.plc_cycle import RunCycle, interval_mean_ms, status_tags
from hil_bench.report import FIGURES, metric_differences, write_comparison, write_report
from hil_bench.report.axes import EVENT_GID, event_key
from hil_bench.report.cycle import cycle_notes
from hil_bench.report.figures import (
    errors,
    plc_thrust_demand,
    setpoint_feedback,
    thrust,
    trajectory,
)
from hil_bench.report.style import overlay_styles, single_style
from hil_bench.runlog import iter_log, read_run

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PAPER_FIGURES = {  # anchor -> the paper's figure its caption must name
    "fig3-trajectory": "Fig. 3",
    "fig4-errors": "Fig. 4",
    "fig5-azimuth-rpm": "Fig. 5",
    "fig6-bow-pitch": "Fig. 6",
    "fig7-azimuth-thrust": "Fig. 7",
    "fig8-bow-thrust": "Fig. 8",
}
OTHER_FIGURES = ("power", "wave-filtering", "timing")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A graded SIL, SIL-ST and HIL run of 600 s each."""
    root = tmp_path_factory.mktemp("runs")
    for mode in ("SIL", "SIL-ST", "HIL"):
        write_run(root / mode.lower(), mode=mode, duration_s=600.0, graded=True)
    return {mode: read_run(root / mode.lower()) for mode in ("SIL", "SIL-ST", "HIL")}


def _figures(page: str) -> dict[str, tuple[bytes, str]]:
    """anchor -> (decoded image, caption) of every <figure> of the page."""
    found = re.findall(
        r'<figure id="([^"]+)"><img alt="[^"]*" src="data:image/png;base64,([A-Za-z0-9+/=]+)">'
        r"<figcaption>([^<]*)</figcaption></figure>",
        page,
    )
    return {anchor: (base64.b64decode(data, validate=True), cap) for anchor, data, cap in found}


def _assert_every_figure(page: str, skipped: tuple[str, ...] = ()) -> None:
    """Every figure drawn, but ``skipped``: each of those not drawn, saying why."""
    figures = _figures(page)
    assert set(figures) == (set(PAPER_FIGURES) | set(OTHER_FIGURES)) - set(skipped)
    for anchor in skipped:
        assert re.search(f'<section id="{anchor}"><p class="caption">[^<]+</p><p>Not drawn: ',
                         page), anchor  # fmt: skip
    for anchor, paper_fig in PAPER_FIGURES.items():
        assert figures[anchor][1].startswith(paper_fig), anchor
    for png, _ in figures.values():
        assert png.startswith(PNG_SIGNATURE)
        assert len(png) > 5000  # a drawn figure, not an empty canvas
    assert page.count("<img") == len(figures)
    # self-contained: no scripts, no links or images from elsewhere
    assert "<script" not in page
    assert not re.search(r'(src|href)="(?!data:|#)', page)


@pytest.fixture(scope="module")
def sil_st_report(runs, tmp_path_factory) -> tuple[Path, Path]:
    """(folder, page) of the SIL-ST run's report, drawn once for the tests that read it."""
    folder = tmp_path_factory.mktemp("report")
    return folder, write_report(runs["SIL-ST"], folder)


@pytest.fixture(scope="module")
def comparison(runs, tmp_path_factory) -> tuple[Path, Path]:
    """(folder, page) of the SIL and HIL runs' comparison, drawn once for its readers."""
    folder = tmp_path_factory.mktemp("compare")
    return folder, write_comparison([runs["SIL"], runs["HIL"]], folder)


def test_report_has_every_figure(sil_st_report):
    folder, path = sil_st_report
    assert path == folder / "report.html"
    page = path.read_text()
    _assert_every_figure(page)
    assert '<div class="banner pass">PASS</div>' in page
    assert "INCOMPLETE" not in page


def test_report_lists_events(sil_st_report):
    page = sil_st_report[1].read_text()
    assert f"Events ({len(EVENTS)})" in page
    for t_s, kind, detail in EVENTS:
        assert f'<td class="num">{t_s:g}</td><td>{kind}</td><td>{detail}</td>' in page


# every figure: how many time axes it has for the fixture vessel (2 azimuths, 2 tunnels,
# 2 buses); the trajectory has none, the timing panel's histogram is not one
TIME_AXES = {
    "fig3-trajectory": 0,
    "fig4-errors": 2,
    "fig5-azimuth-rpm": 2,
    "fig6-bow-pitch": 2,
    "fig7-azimuth-thrust": 2,
    "fig8-bow-thrust": 2,
    "power": 2,
    "wave-filtering": 6,  # north, east, heading, bias X, Y, N; the spectra are not
    "timing": 3,  # schedule lag, round trip, PLC cycle
}


@pytest.mark.parametrize("spec", FIGURES, ids=lambda spec: spec.anchor)
def test_events_marked_on_every_time_axis(runs, spec):
    fig = spec.draw(overlay_styles([runs["SIL"], runs["HIL"]]))
    marked = 0
    for ax in fig.axes:
        marks = [line for line in ax.get_lines() if line.get_gid() == EVENT_GID]
        times = sorted(float(line.get_xdata()[0]) for line in marks)
        if times:
            marked += 1
            # both runs had the same events: each is drawn once
            assert times == sorted(t_s for t_s, _, _ in EVENTS)
            numbers = [t for t in ax.texts if t.get_gid() == EVENT_GID]
            # numbered in time order, each at its event's time
            assert [t.get_text() for t in numbers] == [str(n) for n in range(1, len(times) + 1)]
            assert [t.xy[0] for t in numbers] == times
    assert marked == TIME_AXES[spec.anchor]


def test_event_numbers_sit_above_the_axes_clear_of_the_curves(runs):
    """Drawn, every number is outside the plotting area, above it, and no two overlap (the
    comms loss and its end are 5 s apart on a 600 s axis)."""
    fig = setpoint_feedback(overlay_styles([runs["SIL"], runs["HIL"]]), "azimuth")
    renderer = fig.canvas.get_renderer()
    fig.draw(renderer)
    for ax in fig.axes:
        frame = ax.get_window_extent(renderer)
        boxes = [t.get_window_extent(renderer) for t in ax.texts if t.get_gid() == EVENT_GID]
        assert len(boxes) == len(EVENTS)
        for box in boxes:
            assert box.y0 >= frame.y1 - 0.5  # above the top of the axes: no curve there
        for i, a in enumerate(boxes):
            for b in boxes[i + 1 :]:
                assert not a.overlaps(b)


def test_event_key_and_table_use_the_figures_numbers(runs, comparison):
    styled = overlay_styles([runs["SIL"], runs["HIL"]])
    key = event_key(styled)
    # by hand: EVENTS in time order
    assert key == (
        "Events: 1 run_start at 0 s, 2 sensor_jump at 300 s, 3 comms_loss at 400 s, "
        "4 comms_restored at 405 s."
    )
    page = comparison[1].read_text()
    assert page.count(f"<p>{key}</p>") == 8  # under every figure with time axes
    assert '<td class="num">3</td><td class="num">400</td><td>comms_loss</td><td>run 2</td>' in page


def test_trajectory_circle_is_lpp_over_4_around_setpoint(runs):
    fig = trajectory(single_style(runs["SIL"]))
    (ax,) = fig.axes
    circles = [p for p in ax.patches if isinstance(p, Circle)]
    assert len(circles) == 1
    assert circles[0].center == pytest.approx((SP_EAST_M, SP_NORTH_M))  # east on x
    assert circles[0].radius == pytest.approx(82.8 / 4)
    (track,) = [line for line in ax.get_lines() if line.get_label() == "LF position"]
    np.testing.assert_array_equal(track.get_xdata(), runs["SIL"].columns["vessel.east_m"])
    np.testing.assert_array_equal(track.get_ydata(), runs["SIL"].columns["vessel.north_m"])


def test_error_limits_from_criteria(runs):
    fig = errors(single_style(runs["SIL"]))
    pos_ax, hdg_ax = fig.axes

    def horizontal(ax):
        return sorted(
            float(line.get_ydata()[0])
            for line in ax.get_lines()
            if len(set(line.get_ydata())) == 1 and len(line.get_ydata()) == 2
        )

    assert horizontal(pos_ax) == pytest.approx([LPP_M / 4])
    assert horizontal(hdg_ax) == pytest.approx([-15.0, 15.0])


def test_plc_thrust_demand_by_the_recorded_role():
    class Run:  # a FAT engineer's tag names: nothing in them spells the thruster
        def __init__(self) -> None:
            demands = {"az_ps": "GVL_IO.rDemandPort", "bt1": "GVL_IO.rBowOne"}
            self.meta = {"roles": {"demands": demands}}
            self.columns = dict.fromkeys(["plc.GVL_IO.rDemandPort", "plc.GVL_IO.rAzPsThrustSp"])

    run = Run()

    assert plc_thrust_demand(run, "az_ps") == "plc.GVL_IO.rDemandPort"
    assert plc_thrust_demand(run, "bt1") is None  # declared, not logged
    assert plc_thrust_demand(run, "az_sb") is None  # no role


def test_thrusters_come_from_run_json(tmp_path):
    vessel = [
        {"name": "az_fwd", "kind": "azimuth", "max_rpm": 150.0, "max_thrust_kn": 400.0,
         "rated_power_kw": 3000.0, "bus": "A"},
        {"name": "az_mid", "kind": "azimuth", "max_rpm": 150.0, "max_thrust_kn": 400.0,
         "rated_power_kw": 3000.0, "bus": "A"},
        {"name": "az_aft", "kind": "azimuth", "max_rpm": 150.0, "max_thrust_kn": 400.0,
         "rated_power_kw": 3000.0, "bus": "B"},
        {"name": "stern_tunnel", "kind": "tunnel", "max_rpm": 250.0, "max_thrust_kn": 150.0,
         "rated_power_kw": 1000.0, "bus": "B"},
    ]  # fmt: skip
    write_run(tmp_path / "run", thrusters=vessel, duration_s=60.0)
    run = read_run(tmp_path / "run")
    styled = single_style(run)

    rpm = setpoint_feedback(styled, "azimuth")
    assert [ax.get_ylabel() for ax in rpm.axes] == ["az_fwd RPM", "az_mid RPM", "az_aft RPM"]
    for ax, name in zip(rpm.axes, ["az_fwd", "az_mid", "az_aft"], strict=True):
        data = {line.get_label().rsplit(" ", 1)[-1]: line.get_ydata() for line in ax.get_lines()}
        np.testing.assert_array_equal(data["set-point"], run.columns[f"cmd.{name}_rpm_sp"])
        np.testing.assert_array_equal(data["feedback"], run.columns[f"thr.{name}.rpm"])

    pitch = setpoint_feedback(styled, "tunnel")
    assert [ax.get_ylabel() for ax in pitch.axes] == ["stern_tunnel pitch (%)"]

    azimuth_thrust = thrust(styled, "azimuth")
    ax = azimuth_thrust.axes[2]
    (demand,) = [line for line in ax.get_lines() if line.get_label().endswith("PLC demand")]
    np.testing.assert_array_equal(demand.get_ydata(), run.columns["plc.GVL_IO.rAzAftThrustSp"])
    rated = [line.get_ydata()[0] for line in ax.get_lines() if line.get_linestyle() == "-."]
    assert rated == [400.0]
    tunnel_thrust = thrust(styled, "tunnel")
    rated = [line.get_ydata()[0] for line in tunnel_thrust.axes[0].get_lines()]
    assert sorted(y for y in rated if abs(y) == 150.0) == [-150.0, 150.0]


@pytest.mark.slow
def test_failed_criterion_in_verdict_table(tmp_path):
    cols = write_run(tmp_path / "run", duration_s=600.0)
    summary = summary_for(cols, position_limit_m=5.0)
    (tmp_path / "run" / "summary.json").write_text(json.dumps(summary))
    page = write_report(read_run(tmp_path / "run"), tmp_path).read_text()
    assert '<div class="banner fail">FAIL</div>' in page
    # error.position_m = 4 + 3 sin(2πt/120): worst 7 m at t = 30 + 120 k, first after 60 s
    assert (
        '<tr class="fail"><td>position_max_m</td><td class="num">5</td>'
        '<td class="num">7</td><td class="num">150</td><td>FAIL</td></tr>'
    ) in page
    assert '<tr class="pass"><td>heading_max_deg</td>' in page


def test_incomplete_run_says_so(tmp_path):
    write_run(tmp_path / "run", duration_s=600.0)
    log = tmp_path / "run" / "log.csv"
    lines = log.read_text().split("\n")
    log.write_text("\n".join(lines[:2501]) + "\n" + lines[2501][:9])  # killed after 250 s
    run = read_run(tmp_path / "run")
    page = write_report(run, tmp_path).read_text()
    assert "NOT GRADED" in page
    assert "INCOMPLETE RUN" in page
    assert "the log ends at t = 250 s of the 600 s planned" in page
    _assert_every_figure(page)


@pytest.mark.parametrize("log", ["header only", "nothing"])
def test_report_of_a_run_that_logged_no_row(tmp_path, log):
    write_run(tmp_path / "run", duration_s=10.0)
    path = tmp_path / "run" / "log.csv"
    path.write_text(path.read_text().split("\n")[0] + "\n" if log == "header only" else "")
    page = write_report(read_run(tmp_path / "run"), tmp_path).read_text()
    _assert_every_figure(page, skipped=("wave-filtering",))  # no estimate logged either
    assert "INCOMPLETE RUN" in page and "no row logged" in page


def test_summary_set_after_reading(tmp_path):
    """A run read before it was graded, then given its summary, is complete."""
    cols = write_run(tmp_path / "run", duration_s=120.0)
    run = read_run(tmp_path / "run")
    assert not run.complete
    run.summary = summary_for(cols)
    page = write_report(run, tmp_path).read_text()
    assert '<div class="banner pass">PASS</div>' in page and "INCOMPLETE" not in page


def test_verdict_word_of_the_summary(tmp_path):
    cols = write_run(tmp_path / "run", duration_s=120.0)
    run = read_run(tmp_path / "run")
    run.summary = {**summary_for(cols, complete=False), "passed": False, "verdict": "INCOMPLETE"}
    page = write_report(run, tmp_path).read_text()
    assert '<div class="banner warn">INCOMPLETE</div>' in page
    assert "the log ends at t = 120 s of the 120 s planned" in page
    run.summary = {**summary_for(cols), "passed": True, "verdict": "XFAIL"}
    assert '<div class="banner pass">XFAIL</div>' in write_report(run, tmp_path).read_text()


def test_round_trip_note(runs, sil_st_report, tmp_path):
    note = "in process: no round trip"
    assert note in sil_st_report[1].read_text()
    assert note not in write_report(runs["HIL"], tmp_path / "b.html").read_text()


@pytest.mark.parametrize("spec", FIGURES, ids=lambda spec: spec.anchor)
def test_overlay_sil_dotted_hil_solid(runs, spec):
    ordered = [runs["SIL"], runs["SIL-ST"], runs["HIL"]]
    styled = overlay_styles(ordered)
    fig = spec.draw(styled)
    expected = {"SIL": ":", "SIL-ST": ":", "HIL": "-"}
    seen = set()
    for ax in fig.axes:
        for line in ax.get_lines():
            for k, mode in enumerate(("SIL", "SIL-ST", "HIL"), start=1):
                label = line.get_label()
                if label == f"run {k}" or label.startswith(f"run {k} "):
                    want = "--" if _is_setpoint(label) else expected[mode]
                    assert line.get_linestyle() == want, (mode, label)
                    seen.add(mode)
    assert seen == set(expected)


def _is_setpoint(label: str) -> bool:
    """A line that a feedback follows: set-point, PLC demand, available power, running max."""
    return label.endswith(("set-point", "PLC demand", "available", "running max"))


@pytest.mark.parametrize("overlay", [False, True])
@pytest.mark.parametrize("kind", ["azimuth", "tunnel"])
def test_setpoint_dashed_feedback_solid(runs, kind, overlay):
    """Figs. 5-6: on every thruster's axis the set-point is dashed and its feedback solid
    (a HIL run; in an overlay, each run's own pair)."""
    styled = (overlay_styles([runs["HIL"], runs["HIL"]]) if overlay
              else single_style(runs["HIL"]))  # fmt: skip
    fig = setpoint_feedback(styled, kind)
    for ax in fig.axes:
        drawn = {line.get_label(): line.get_linestyle() for line in ax.get_lines()
                 if line.get_gid() != EVENT_GID}  # fmt: skip
        prefixes = ["run 1 ", "run 2 "] if overlay else [""]
        assert drawn == {f"{p}{what}": style for p in prefixes
                         for what, style in (("set-point", "--"), ("feedback", "-"))}  # fmt: skip


def test_single_run_legend_has_no_run_name(runs):
    fig = thrust(single_style(runs["HIL"]), "azimuth")
    legend = [text.get_text() for text in fig.axes[0].get_legend().get_texts()]
    assert legend == ["PLC demand", "thrust"]


def test_overlay_legend_numbers_runs_and_the_run_table_names_them(runs, comparison):
    fig = trajectory(overlay_styles([runs["SIL"], runs["HIL"]]))
    legend = [text.get_text() for text in fig.axes[0].get_legend().get_texts()]
    assert legend[:2] == ["run 1 LF position", "run 2 LF position"]
    for spec in FIGURES:  # no legend entry anywhere carries a run's full name
        for ax in spec.draw(overlay_styles([runs["SIL"], runs["HIL"]])).axes:
            entries = ax.get_legend().get_texts() if ax.get_legend() else []
            assert all(t.get_text().startswith(("run 1", "run 2", "limit", "Lpp/4"))
                       for t in entries), spec.anchor  # fmt: skip
    page = comparison[1].read_text()
    for k, mode in ((1, "SIL"), (2, "HIL")):
        assert (f"<tr class=\"\"><td>run {k}</td><td>{runs[mode].name}</td>"
                f"<td>paper_beam_sea</td><td>{mode}</td>") in page  # fmt: skip


def test_comparison_page(runs, comparison):
    folder, path = comparison
    assert path == folder / "compare.html"
    page = path.read_text()
    _assert_every_figure(page)
    assert runs["SIL"].name in page and runs["HIL"].name in page
    assert "<td>timing.rtt_p50_ms</td>" in page


def _summary(criteria: dict[str, float | None], timing: dict[str, float | None]) -> dict:
    return {
        "complete": True,
        "passed": True,
        "criteria": [{"name": k, "limit": None, "value": v, "at_s": None, "passed": True}
                     for k, v in criteria.items()],
        "timing": timing,
    }  # fmt: skip


def test_metric_differences_by_hand(tmp_path):
    summaries = [
        _summary(
            {"position_max_m": 3.1, "heading_max_deg": 0.7, "alarm posref1": 1},
            {"lateness_p99_ms": 0.0, "rtt_p50_ms": None},
        ),
        _summary(
            {"position_max_m": 4.6, "heading_max_deg": 0.2, "no_watchdog_trip": 0},
            {"lateness_p99_ms": 2.5, "rtt_p50_ms": 3.0},
        ),
        None,
    ]
    runs = []
    for i, summary in enumerate(summaries):
        write_run(tmp_path / f"r{i}", duration_s=1.0)
        if summary is not None:
            (tmp_path / f"r{i}" / "summary.json").write_text(json.dumps(summary))
        runs.append(read_run(tmp_path / f"r{i}"))
    rows = {row.name: row for row in metric_differences(runs)}
    assert list(rows) == [
        "position_max_m",
        "heading_max_deg",
        "alarm posref1",
        "no_watchdog_trip",
        "timing.lateness_p99_ms",
        "timing.rtt_p50_ms",
    ]
    expected = {  # name: (values, differences), worked out by hand
        "position_max_m": ([3.1, 4.6, None], [0.0, 1.5, None]),
        "heading_max_deg": ([0.7, 0.2, None], [0.0, -0.5, None]),
        "alarm posref1": ([1.0, None, None], [0.0, None, None]),
        "no_watchdog_trip": ([None, 0.0, None], [None, None, None]),
        "timing.lateness_p99_ms": ([0.0, 2.5, None], [0.0, 2.5, None]),
        "timing.rtt_p50_ms": ([None, 3.0, None], [None, None, None]),
    }
    for name, (values, differences) in expected.items():
        assert rows[name].values == pytest.approx(values), name
        assert rows[name].differences == pytest.approx(differences), name
    # printed: name, a value per run, a difference for each run after the first
    assert list(rows["position_max_m"]) == ["position_max_m", "3.10", "4.60", "—", "+1.50", "—"]
    assert list(rows["heading_max_deg"])[4] == "-0.50"


def test_hour_long_report_draws_every_figure(tmp_path):
    """An hour-long run is drawn whole (its speed: benchmarks/run_folder.py)."""
    write_run(tmp_path / "run", duration_s=3600.0, extra_plc_tags=42, graded=True)
    run = read_run(tmp_path / "run")
    page = write_report(run, tmp_path).read_text()
    _assert_every_figure(page)


def test_description_is_a_table_of_its_keys(tmp_path):
    """run.json's keys, nested sections flattened: one row each, no printed Python dict."""
    write_run(tmp_path / "run", duration_s=10.0)
    meta_path = tmp_path / "run" / "run.json"
    meta = json.loads(meta_path.read_text())
    meta["overrides"] = {"duration_s": 10.0, "settle_s": 5.0}
    meta["initial"] = {"state": "settled", "duration_s": 600.0, "ramp_s": 300.0}
    meta["inputs"] = {"params": {"path": "plc/params.yaml", "sha256": "ab" * 32}}
    meta_path.write_text(json.dumps(meta))
    page = write_report(read_run(tmp_path / "run"), tmp_path).read_text()
    expected = {  # key: value as the table shows it, by hand from the meta above
        "description": "synthetic run",
        "source": "scenarios/paper_beam_sea.yaml",
        "sha256": "000000000000…",  # run.json has it whole
        "estimator": "observer",
        "overrides.duration_s": "10",
        "overrides.settle_s": "5",
        "duration_s": "10",
        "dt_s": "0.05",
        "log_interval_s": "0.1",
        "versions.dp-hil-bench": "0.1.0",
        "versions.python": "3.11.2",
        "initial": "settled, after a 600 s pre-roll (environment ramped in over 300 s)",
        "waves.hs_m": "6.2",
        "waves.tp_s": "10.4",
        "waves.from_deg": "90",
        "inputs.params": "plc/params.yaml (sha256 abababababab…)",  # an input file: one row
    }
    section = page.split("<h3>Description (run.json)</h3>")[1].split("</table>")[0]
    rows = re.findall(r"<tr[^>]*><td>([^<]*)</td><td>([^<]*)</td></tr>", section)
    assert dict(rows) == expected
    assert len(rows) == len(expected)  # a row per key, once
    assert "{" not in section  # no dict printed


def test_compare_description_marks_what_differs(runs, tmp_path):
    page = write_comparison([runs["SIL"], runs["HIL"]], tmp_path).read_text()
    section = page.split("<h3>Description (run.json)</h3>")[1].split("</table>")[0]
    assert "<th>key</th><th>run 1</th><th>run 2</th>" in section
    assert '<tr class="warn"><td>source</td>' not in section  # same scenario
    assert '<tr class=""><td>dt_s</td><td>0.05</td><td>0.05</td></tr>' in section


def test_compare_one_precision_per_metric(tmp_path):
    """Each metric's values and differences to one precision, from its unit, in the terminal
    table's rows and in compare.html alike."""
    summaries = [
        _summary({"position_max_m": 1.41, "heading_max_deg": 0.123456, "valid_commands": 0,
                  "realtime_held late_fraction": 0.00125},
                 {"rtt_p99_ms": 12.3456789, "plc_scans": 11998, "speed": 5.0}),
        _summary({"position_max_m": 12.7, "heading_max_deg": 0.123455, "valid_commands": 3,
                  "realtime_held late_fraction": 0.5},
                 {"rtt_p99_ms": 0.0412, "plc_scans": 12000, "speed": 1.0}),
    ]  # fmt: skip
    runs = []
    for i, summary in enumerate(summaries):
        write_run(tmp_path / f"r{i}", duration_s=1.0)
        (tmp_path / f"r{i}" / "summary.json").write_text(json.dumps(summary))
        runs.append(read_run(tmp_path / f"r{i}"))
    printed = {row.name: list(row)[1:] for row in metric_differences(runs)}
    assert printed == {  # by hand: m and deg to 0.01, ms to 0.001, counts whole
        "position_max_m": ["1.41", "12.70", "+11.29"],
        "heading_max_deg": ["0.12", "0.12", "+0.00"],  # -1e-6 rounds to +0.00
        "valid_commands": ["0", "3", "+3"],
        "realtime_held late_fraction": ["0.0013", "0.5000", "+0.4988"],
        "timing.rtt_p99_ms": ["12.346", "0.041", "-12.304"],  # 0.0412 - 12.3456789
        "timing.plc_scans": ["11998", "12000", "+2"],
        "timing.speed": ["5.0", "1.0", "-4.0"],
    }
    page = write_comparison(runs, tmp_path).read_text()
    for name, texts in printed.items():
        cells = "".join(f'<td class="num">{t}</td>' for t in texts)
        assert f"<td>{name}</td>{cells}" in page, name
    # the terminal table of `hil-bench compare`: the same texts, a row per metric
    done = hil_bench("compare", str(tmp_path / "r0"), str(tmp_path / "r1"),
                     "--out", str(tmp_path / "c.html"))  # fmt: skip
    assert done.returncode == 0, done.stderr
    lines = {line.split("│")[1].strip(): line for line in done.stdout.splitlines()
             if line.count("│") == 5}  # fmt: skip
    for name, texts in printed.items():
        assert [cell.strip() for cell in lines[name].split("│")[2:5]] == texts, name


def _hand_cycle(cols: dict, t_end_s: float) -> dict:
    """The PLC's task over the run, by hand from the closed form of ``plc_status``."""
    first = PRE_RUN_SCANS + round(LOG_INTERVAL_S / PLC_CYCLE_S)
    last = PRE_RUN_SCANS + round(t_end_s / PLC_CYCLE_S)
    scans = last - first
    return {
        "plc_scans": scans,
        "plc_overruns": 1,
        "plc_cycle_min_ms": PRE_RUN_MIN_MS,
        # every scan of the run took RUN_SCAN_MS but one, RUN_MAX_MS
        "plc_cycle_mean_ms": (scans * RUN_SCAN_MS + RUN_MAX_MS - RUN_SCAN_MS) / scans,
        "plc_cycle_max_ms": RUN_MAX_MS,
    }


STATUS_RENAMED = {  # a FAT engineer's names: the bench finds them by role, not by SYS.*
    "scans": "RT.nScanCount", "overruns": "RT.nLateScans", "cycle_min_ms": "RT.fMinMs",
    "cycle_mean_ms": "RT.fAvgMs", "cycle_max_ms": "RT.fPeakMs", "stopped": "RT.bHalted",
}  # fmt: skip
LOG_INTERVAL_S = 0.1


@pytest.mark.parametrize("status", [STATUS_TAGS, STATUS_RENAMED], ids=["shipped", "renamed"])
def test_plc_cycle_over_the_run_by_hand(tmp_path, status):
    """The PLC ran 10 000 scans of 2 ms on average before the run; the run's own scans are
    counted and averaged, in the summary's timing and in the report's note."""
    cols = write_run(tmp_path / "run", duration_s=600.0, status_tags=status)
    hand = _hand_cycle(cols, 600.0)
    since_start = cols[f"plc.{status['cycle_mean_ms']}"][-1]
    assert since_start > 1.1 * hand["plc_cycle_mean_ms"]  # the number the issue met
    meta = json.loads((tmp_path / "run" / "run.json").read_text())
    names, blocks = iter_log(tmp_path / "run")
    grader = Grader(names, Criteria(0.0, "pass", ()), meta["vessel"], {},
                    status=status_tags(meta))  # fmt: skip
    for block in blocks:
        grader.feed(block)
    timing = grader.timing()
    # the log holds the mean since start to 6 significant digits (< 10 ms: 5e-6 ms), so the
    # total scan time at each end is known to 5e-6 ms times the scans since start
    total_error_ms = 2 * 5e-6 * (PRE_RUN_SCANS + round(600.0 / PLC_CYCLE_S))
    assert timing["plc_cycle_mean_ms"] == pytest.approx(
        hand["plc_cycle_mean_ms"], abs=total_error_ms / hand["plc_scans"]
    )
    assert {k: timing[k] for k in hand if k != "plc_cycle_mean_ms"} == {
        k: v for k, v in hand.items() if k != "plc_cycle_mean_ms"
    }
    (note,) = cycle_notes(single_style(read_run(tmp_path / "run")))
    assert note == (
        f"PLC task over the run: {hand['plc_scans']} scans; scan time mean "
        f"{hand['plc_cycle_mean_ms']:.3f} ms; min 0.400 ms, max 4.000 ms (the PLC's running "
        "extremes, read in the run); 1 overrun."
    )


def test_plc_cycle_over_a_restart_by_hand():
    """Blocks of rows (scans, overruns, mean since start): the PLC restarts between the
    third and fourth rows, and its counters start again from 0."""
    columns = {"plc.S": 0, "plc.O": 1, "plc.M": 2}
    status = {"scans": "S", "overruns": "O", "cycle_mean_ms": "M"}
    rows = np.array([
        [100.0, 2.0, 1.0],  # baseline: 100 scans of 1 ms before the run
        [110.0, 2.0, (100 * 1.0 + 10 * 3.0) / 110],  # 10 scans of 3 ms
        [np.nan, np.nan, np.nan],  # no status read
        [120.0, 3.0, (100 * 1.0 + 20 * 3.0) / 120],  # 10 more of 3 ms, one overrun
        [5.0, 0.0, 2.0],  # restarted: 5 scans of 2 ms since
        [15.0, 1.0, (5 * 2.0 + 10 * 4.0) / 15],  # 10 scans of 4 ms, one overrun
    ])  # fmt: skip
    stats = RunCycle(columns, status)
    stats.feed(rows[:3])
    stats.feed(rows[3:])
    result = stats.result()
    # by hand: 10 + 10 + 5 + 10 scans, of 3, 3, 2 and 4 ms; overruns 1 + 1
    assert result["plc_scans"] == 35 and result["plc_overruns"] == 2
    assert result["plc_cycle_mean_ms"] == pytest.approx((20 * 3.0 + 5 * 2.0 + 10 * 4.0) / 35)
    means = interval_mean_ms(rows[:, 0], rows[:, 2])
    np.testing.assert_allclose(means, [np.nan, 3.0, np.nan, 3.0, 2.0, 4.0])


def test_a_stopped_plc_is_found_by_its_role():
    """no_watchdog_trip reads the PLC's stopped flag from the tag with role status:stopped,
    whatever its name: rows 3 and 4 of 5 have it set (by hand: 2 rows, first at t = 0.3 s)."""
    columns = ["t_s", "plc.GVL_IO.xAlmWatchdog", "plc.RT.bHalted", "plc.SYS.xStopped"]
    block = np.array([[0.1, 0, 0, 1], [0.2, 0, 0, 1], [0.3, 0, 1, 1], [0.4, 0, 1, 1],
                      [0.5, 0, 0, 1]], dtype=float)  # fmt: skip
    grader = Grader(columns, Criteria(0.0, "pass", (NoWatchdogTrip(),)),
                    {"thrusters": [], "generators": []}, {"watchdog": "GVL_IO.xAlmWatchdog"},
                    status={"stopped": "RT.bHalted"})  # fmt: skip
    grader.feed(block)
    verdict, (row,) = grader.result()
    assert (verdict, row["value"], row["at_s"], row["passed"]) == ("FAIL", 2, 0.3, False)
