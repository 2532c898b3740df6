"""The report's wave-filtering figure on real SIL-ST runs of the paper's case, one with each
estimator, and ``hil-bench compare`` of the two.

Independent answers: the sea's peak 1/Tp from the scenario file (the figure marks it, and
the low-pass run's thrust demands peak there, where the observer's notch leaves 1 % of the
power on the thrusters that carry the wave motion); the measured position against the
vessel's total motion (the DGNSS antenna's 10 m lever arm taken out, its noise left); the
bias estimate with the wind feed-forward against the thrust the vessel's thrusters give;
each overlaid series against the run's ``log.csv`` read here with the csv module.
"""

from __future__ import annotations

import csv
import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
from clirun import hil_bench
from runfolder import write_run

from hil_bench.report import write_comparison, write_report
from hil_bench.report.style import overlay_styles, single_style
from hil_bench.report.wave_filter import WAVE_PEAK_GID, wave_filtering
from hil_bench.runlog import read_run
from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "paper_beam_sea_observer.yaml"
DURATION_S = 600.0  # graded from the paper's 300 s: 300 s of spectrum, 0.005 Hz bins
ESTIMATORS = ("lowpass", "observer")
WAVE_THRUSTERS = ("az_ps", "bt1", "bt2")  # they carry the beam sea's sway and yaw
AXES = ("north", "east", "heading", "bias X", "bias Y", "bias N")


@pytest.fixture(scope="module")
def folders(tmp_path_factory) -> dict[str, Path]:
    """The paper's case in SIL-ST for 600 s with each estimator: {estimator: run folder}."""
    root = tmp_path_factory.mktemp("wave")
    scenario = load_scenario(SCENARIO)
    out = {}
    for name in ESTIMATORS:
        run = dataclasses.replace(scenario, estimator=name, duration_s=DURATION_S)
        out[name] = run_scenario(run, root / name, report=False).folder
    return out


@pytest.fixture(scope="module")
def overlay(folders):
    """The figure of the two runs overlaid, low-pass first, as compare draws it."""
    return wave_filtering(overlay_styles([read_run(folders[name]) for name in ESTIMATORS]))


def _log(folder: Path) -> dict[str, np.ndarray]:
    with (folder / "log.csv").open(newline="") as f:
        rows = list(csv.reader(f))
    return {name: np.array([float(r[k] or "nan") for r in rows[1:]])
            for k, name in enumerate(rows[0])}  # fmt: skip


def _axis(fig, ylabel: str):
    return next(ax for ax in fig.axes if ax.get_ylabel().startswith(ylabel))


def _line(ax, label: str):
    return next(line for line in ax.get_lines() if line.get_label() == label)


def _spectrum_axes(fig) -> dict[str, object]:
    return {ax.get_title().split()[0]: ax for ax in fig.axes if ax.get_title()}


@pytest.mark.slow
def test_figure_says_which_estimator_ran(folders, overlay):
    assert overlay.get_suptitle() == "run 1: lowpass, run 2: observer"
    for name in ESTIMATORS:
        single = wave_filtering(single_style(read_run(folders[name])))
        assert single.get_suptitle() == f"estimator: {name}"


def test_wave_peak_marked_at_the_scenarios_tp_and_lowpass_demands_peak_there(overlay):
    tp_s = load_scenario(SCENARIO).environment.waves.tp_s
    spectra = _spectrum_axes(overlay)
    assert set(spectra) == {"az_ps", "az_sb", "bt1", "bt2"}
    for thruster, ax in spectra.items():
        marks = [line for line in ax.get_lines() if line.get_gid() == WAVE_PEAK_GID]
        assert [float(line.get_xdata()[0]) for line in marks] == [pytest.approx(1.0 / tp_s)]
        if thruster in WAVE_THRUSTERS:
            f_hz, psd = _line(ax, "run 1 lowpass").get_data()
            above = f_hz > 0.05  # the wave band, clear of the slow motion
            peak_hz = f_hz[above][np.argmax(psd[above])]
            assert abs(peak_hz - 1.0 / tp_s) <= 0.006, (thruster, peak_hz)  # about a bin


def test_observer_notch_takes_the_wave_peak_out_of_the_thrust(overlay):
    """At 1/Tp the observer's demands keep at most a tenth of the low-pass's power (the
    notch is 20 dB deep or more); az_sb, on surge in a beam sea, has no wave peak to lose."""
    tp_s = load_scenario(SCENARIO).environment.waves.tp_s
    spectra = _spectrum_axes(overlay)
    for thruster in WAVE_THRUSTERS:
        ax = spectra[thruster]
        at_peak = {}
        for k, name in enumerate(ESTIMATORS, start=1):
            f_hz, psd = _line(ax, f"run {k} {name}").get_data()
            at_peak[name] = psd[np.argmin(np.abs(f_hz - 1.0 / tp_s))]
        assert at_peak["observer"] <= 0.1 * at_peak["lowpass"], (thruster, at_peak)


def test_overlay_draws_both_runs_series_from_their_logs(folders, overlay):
    for k, name in enumerate(ESTIMATORS, start=1):
        log = _log(folders[name])
        t = log["t_s"]
        for ylabel, column in (("north", "plc.GVL_IO.rEstNorth"), ("east", "plc.GVL_IO.rEstEast"),
                               ("bias Y", "plc.GVL_IO.rBiasY")):  # fmt: skip
            what = "bias" if ylabel.startswith("bias") else "estimated"
            x, y = _line(_axis(overlay, ylabel), f"run {k} {what}").get_data()
            np.testing.assert_array_equal(x, t)
            np.testing.assert_allclose(y, log[column], rtol=1e-9, atol=1e-9)
        # heading near its set-point of 0: the logged 0..360 written within ±180 of it
        _, heading = _line(_axis(overlay, "heading"), f"run {k} estimated").get_data()
        wrapped = (log["plc.GVL_IO.rEstHeading"] + 180.0) % 360.0 - 180.0
        np.testing.assert_allclose(heading, wrapped, atol=1e-9)
        assert np.max(np.abs(heading)) < 20.0


def test_measured_position_is_the_dgnss_at_the_vessels_origin(folders, overlay):
    """DGNSS 1's antenna is 10 m forward: its fix less the lever arm lies within the
    receiver's noise and bias (0.3 and 0.5 m) of the vessel's total position."""
    log = _log(folders["lowpass"])
    for ylabel, total in (("north", "vessel.total_north_m"), ("east", "vessel.total_east_m")):
        _, measured = _line(_axis(overlay, ylabel), "run 1 measured").get_data()
        off = np.abs(measured - log[total])
        assert np.nanmedian(off) < 1.0, (ylabel, np.nanmedian(off))
    raw = np.abs(log["sensor.pos1_north_m"] - log["vessel.total_north_m"])
    assert np.nanmedian(raw) > 9.0  # what it would be without the lever arm


def test_bias_estimate_with_the_wind_feedforward_is_the_thrust_the_vessel_gets(overlay, folders):
    """Settled (the last 200 s), the bias feed-forward plus the wind's is the mean force the
    thrusters give (X and Y, body frame), within 5 % of it: the PD's mean is small."""
    for k, name in enumerate(ESTIMATORS, start=1):
        log = _log(folders[name])
        late = log["t_s"] > DURATION_S - 200.0
        drawn = {}
        for axis in ("X", "Y"):
            _, bias = _line(_axis(overlay, f"bias {axis}"), f"run {k} bias").get_data()
            drawn[axis] = np.mean(bias[late] + log[f"plc.GVL_IO.rTauWind{axis}"][late])
        thrust = np.array([np.mean(log[f"load.thrust_{a}_kn"][late]) for a in ("x", "y")])
        miss = np.hypot(drawn["X"] - thrust[0], drawn["Y"] - thrust[1])
        assert miss <= 0.05 * np.hypot(*thrust), (name, drawn, thrust)


def test_hil_bench_compare_overlays_the_two_estimators(folders, tmp_path):
    out = tmp_path / "compare.html"
    done = hil_bench("compare", str(folders["lowpass"]), str(folders["observer"]),
                     "--out", str(out))  # fmt: skip
    assert done.returncode == 0, done.stderr
    page = out.read_text()
    assert re.search(r'<figure id="wave-filtering"><img alt="[^"]*" src="data:image/png;base64,'
                     r"[A-Za-z0-9+/=]{5000,}", page)  # fmt: skip
    notes = page.split('<figure id="wave-filtering">')[1].split("<figure")[0]
    assert "run 1: estimator lowpass; wave peak 1/Tp = 0.0962 Hz (Tp 10.4 s)." in notes
    assert "run 2: estimator observer; wave peak 1/Tp = 0.0962 Hz (Tp 10.4 s)." in notes


def test_not_drawn_with_a_reason_when_no_log_has_the_estimates(tmp_path):
    write_run(tmp_path / "old", duration_s=60.0, estimates=False, estimator=None)
    page = write_report(read_run(tmp_path / "old"), tmp_path).read_text()
    assert '<figure id="wave-filtering">' not in page
    assert re.search(r'<section id="wave-filtering"><p class="caption">Wave filtering[^<]*</p>'
                     r"<p>Not drawn: no run&#x27;s log has the estimator&#x27;s outputs \(the "
                     r"tags with the roles estimate:north_m, [^<]*estimate:bias_n_knm in the tag "
                     r"file the run used\)\.</p></section>", page)  # fmt: skip


def test_an_overlay_names_a_run_without_estimates_and_an_unknown_estimator(tmp_path, folders):
    write_run(tmp_path / "old", duration_s=60.0, estimates=False, estimator=None)
    runs = [read_run(folders["observer"]), read_run(tmp_path / "old")]
    text = write_comparison(runs, tmp_path / "c.html").read_text()
    assert '<figure id="wave-filtering">' in text  # one run has them: drawn
    assert "run 2: estimator not known (the PLC&#x27;s own parameters)" in text
    assert "run 2: its log has no north_m, east_m, heading_deg, bias_x_kn, bias_y_kn, " in text
