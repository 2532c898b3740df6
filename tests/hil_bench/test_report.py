"""report.html and compare.html: every figure present and decodable, events on every time
axis, the verdict table, SIL dotted against HIL solid, metric differences by hand."""

from __future__ import annotations

import base64
import json
import re

import numpy as np
import pytest
from matplotlib.patches import Circle
from runfolder import EVENTS, LPP_M, SP_EAST_M, SP_NORTH_M, summary_for, write_run

from hil_bench.report import FIGURES, metric_differences, write_comparison, write_report
from hil_bench.report.axes import EVENT_GID
from hil_bench.report.figures import (
    errors,
    plc_thrust_demand,
    setpoint_feedback,
    thrust,
    trajectory,
)
from hil_bench.report.style import overlay_styles, single_style
from hil_bench.runlog import read_run

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PAPER_FIGURES = {  # anchor -> the paper's figure its caption must name
    "fig3-trajectory": "Fig. 3",
    "fig4-errors": "Fig. 4",
    "fig5-azimuth-rpm": "Fig. 5",
    "fig6-bow-pitch": "Fig. 6",
    "fig7-azimuth-thrust": "Fig. 7",
    "fig8-bow-thrust": "Fig. 8",
}
OTHER_FIGURES = ("power", "timing")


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


def _assert_every_figure(page: str) -> None:
    figures = _figures(page)
    assert set(figures) == set(PAPER_FIGURES) | set(OTHER_FIGURES)
    for anchor, paper_fig in PAPER_FIGURES.items():
        assert figures[anchor][1].startswith(paper_fig), anchor
    for png, _ in figures.values():
        assert png.startswith(PNG_SIGNATURE)
        assert len(png) > 5000  # a drawn figure, not an empty canvas
    assert page.count("<img") == len(figures)
    # self-contained: no scripts, no links or images from elsewhere
    assert "<script" not in page
    assert not re.search(r'(src|href)="(?!data:|#)', page)


def test_report_has_every_figure(runs, tmp_path):
    run = runs["SIL-ST"]
    path = write_report(run, tmp_path)
    assert path == tmp_path / "report.html"
    page = path.read_text()
    _assert_every_figure(page)
    assert '<div class="banner pass">PASS</div>' in page
    assert "INCOMPLETE" not in page


def test_report_lists_events(runs, tmp_path):
    page = write_report(runs["SIL-ST"], tmp_path / "r.html").read_text()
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
            labels = {text.get_text().strip() for text in ax.texts}
            assert {kind for _, kind, _ in EVENTS} <= labels
    assert marked == TIME_AXES[spec.anchor]


def test_trajectory_circle_is_lpp_over_4_around_setpoint(runs):
    fig = trajectory(single_style(runs["SIL"]))
    (ax,) = fig.axes
    circles = [p for p in ax.patches if isinstance(p, Circle)]
    assert len(circles) == 1
    assert circles[0].center == pytest.approx((SP_EAST_M, SP_NORTH_M))  # east on x
    assert circles[0].radius == pytest.approx(82.8 / 4)
    (track,) = [line for line in ax.get_lines() if "SIL" in line.get_label()]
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
    _assert_every_figure(page)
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


def test_round_trip_note(runs, tmp_path):
    note = "in process: no round trip"
    assert note in write_report(runs["SIL-ST"], tmp_path / "a.html").read_text()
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
            for mode, run in runs.items():
                if line.get_label().startswith(f"paper_beam_sea {mode} ({run.name})"):
                    assert line.get_linestyle() == expected[mode], (mode, line.get_label())
                    seen.add(mode)
    assert seen == set(expected)


def test_overlay_legend_names_runs(runs):
    fig = trajectory(overlay_styles([runs["SIL"], runs["HIL"]]))
    legend = [text.get_text() for text in fig.axes[0].get_legend().get_texts()]
    assert legend[:2] == [
        f"paper_beam_sea SIL ({runs['SIL'].name})",
        f"paper_beam_sea HIL ({runs['HIL'].name})",
    ]


def test_comparison_page(runs, tmp_path):
    path = write_comparison([runs["SIL"], runs["HIL"]], tmp_path)
    assert path == tmp_path / "compare.html"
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
    assert list(rows["position_max_m"]) == ["position_max_m", "3.1", "4.6", "—", "+1.5", "—"]
    assert list(rows["heading_max_deg"])[4] == "-0.5"


def test_hour_long_report_draws_every_figure(tmp_path):
    """An hour-long run is drawn whole (its speed: benchmarks/run_folder.py)."""
    write_run(tmp_path / "run", duration_s=3600.0, extra_plc_tags=42, graded=True)
    run = read_run(tmp_path / "run")
    page = write_report(run, tmp_path).read_text()
    _assert_every_figure(page)
