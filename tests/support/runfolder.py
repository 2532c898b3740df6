"""Write a synthetic run folder that follows ``docs/run-folder.md``, from closed-form signals.

The signals are sines of known amplitude and period, so a test can check what a
reader gives back against the formula rather than against the writer.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

LPP_M = 82.8
SP_NORTH_M = 10.0
SP_EAST_M = -5.0
ERR_MEAN_M, ERR_AMP_M, ERR_PERIOD_S = 4.0, 3.0, 120.0
HDG_AMP_DEG, HDG_PERIOD_S = 2.0, 90.0
POS2_DROPOUT_S = (100.0, 110.0)
COMMS_LOSS_S = (400.0, 405.0)

THRUSTERS: list[dict[str, Any]] = [
    {"name": "az_ps", "kind": "azimuth", "bus": "A", "max_rpm": 130.0, "max_thrust_kn": 554.0,
     "rated_power_kw": 3900.0},
    {"name": "az_sb", "kind": "azimuth", "bus": "B", "max_rpm": 130.0, "max_thrust_kn": 554.0,
     "rated_power_kw": 3900.0},
    {"name": "bt1", "kind": "tunnel", "bus": "A", "max_rpm": 300.0, "max_thrust_kn": 296.0,
     "rated_power_kw": 2760.0},
    {"name": "bt2", "kind": "tunnel", "bus": "B", "max_rpm": 300.0, "max_thrust_kn": 296.0,
     "rated_power_kw": 2760.0},
]  # fmt: skip
BUSES = ["A", "B"]
GENERATORS = [{"name": f"DG{i}", "bus": "AABB"[i - 1], "rated_kw": 2800.0} for i in (1, 2, 3, 4)]
EVENTS: list[tuple[float, str, str]] = [
    (0.0, "run_start", "target softplc"),
    (300.0, "sensor_jump", "pos1 north_m=10, east_m=2"),
    (COMMS_LOSS_S[0], "comms_loss", "duration_s=5"),
    (COMMS_LOSS_S[1], "comms_restored", ""),
]
STATUS_TAGS = {
    "scans": "SYS.udiScans", "overruns": "SYS.udiOverruns", "cycle_min_ms": "SYS.rCycleMinMs",
    "cycle_mean_ms": "SYS.rCycleAvgMs", "cycle_max_ms": "SYS.rCycleMaxMs",
    "stopped": "SYS.xStopped",
}  # fmt: skip
"""The runtime status tags by role, as the shipped tag file names them."""
ESTIMATE_TAGS = {
    "north_m": "GVL_IO.rEstNorth", "east_m": "GVL_IO.rEstEast",
    "heading_deg": "GVL_IO.rEstHeading", "bias_x_kn": "GVL_IO.rBiasX",
    "bias_y_kn": "GVL_IO.rBiasY", "bias_n_knm": "GVL_IO.rBiasN",
}  # fmt: skip
"""The estimator's outputs by role, as the shipped tag file names them."""
WAVE_TP_S = 10.4
BIAS_KN = (30.0, -800.0, 1000.0)
"""The synthetic bias estimate's mean, X and Y (kN), N (kN·m)."""
PLC_CYCLE_S = 0.05
PRE_RUN_SCANS, PRE_RUN_MEAN_MS, PRE_RUN_OVERRUNS = 10_000, 2.0, 3
RUN_SCAN_MS, PRE_RUN_MIN_MS, PRE_RUN_MAX_MS, RUN_MAX_MS = 0.5, 0.4, 3.0, 4.0
OVERRUN_AT_S = 300.0
CRITERIA = {
    "settle_s": 60, "position_max_m": LPP_M / 4, "position_p95_m": LPP_M / 4,
    "heading_max_deg": 15, "thrusters_within_limits": True, "no_watchdog_trip": True,
    "expected_alarms": ["posref1"],
}  # fmt: skip


def camel(name: str) -> str:
    """``az_ps`` -> ``AzPs``, as the PLC's tags spell a thruster."""
    return "".join(part.capitalize() for part in name.split("_"))


def demand_tag(name: str) -> str:
    """The tag of thruster ``name``'s thrust demand, as ``run.json``'s roles record it."""
    return f"GVL_IO.r{camel(name)}ThrustSp"


def _sine(t: np.ndarray, amp: float, period_s: float, phase: float = 0.0) -> np.ndarray:
    return amp * np.sin(2.0 * math.pi * t / period_s + phase)


def signals(
    t: np.ndarray,
    thrusters: list[dict[str, Any]] = THRUSTERS,
    *,
    in_process: bool = True,
    extra_plc_tags: int = 0,
    status_tags: dict[str, str] = STATUS_TAGS,
    estimates: bool = True,
) -> dict[str, np.ndarray]:
    """Every column of ``log.csv`` at times ``t`` (s), in file order; NaN where a field is empty.

    ``error.position_m`` is ``4 + 3 sin(2πt/120)`` m, ``error.heading_deg`` is
    ``2 sin(2πt/90)`` deg; the LF pose lies that far from the set-point (10 N, -5 E).
    ``sensor.pos2_*`` is missing during 100 <= t < 110 s, ``timing.rtt_ms`` throughout when
    ``in_process``, and ``link.up`` is 0 during the comms loss 400 <= t < 405 s. With
    ``estimates``, the estimator's outputs: the LF pose and :data:`BIAS_KN` plus a sine.
    """
    one = np.ones_like(t)
    err = ERR_MEAN_M + _sine(t, ERR_AMP_M, ERR_PERIOD_S)
    bearing = 2.0 * math.pi * t / 300.0
    hdg_err = _sine(t, HDG_AMP_DEG, HDG_PERIOD_S)
    north = SP_NORTH_M + err * np.cos(bearing)
    east = SP_EAST_M + err * np.sin(bearing)
    cols: dict[str, np.ndarray] = {
        "t_s": t,
        "sp.north_m": SP_NORTH_M * one,
        "sp.east_m": SP_EAST_M * one,
        "sp.heading_deg": 270.0 * one,
        "sp.mode": one,
        "vessel.north_m": north,
        "vessel.east_m": east,
        "vessel.heading_deg": 270.0 + hdg_err,
        "vessel.total_north_m": north + _sine(t, 0.4, 10.4),
        "vessel.total_east_m": east + _sine(t, 0.6, 10.4, 1.0),
        "vessel.total_heading_deg": 270.0 + hdg_err + _sine(t, 0.2, 10.4, 2.0),
        "vessel.u_m_s": _sine(t, 0.05, 300.0),
        "vessel.v_m_s": _sine(t, 0.08, 300.0, 1.0),
        "vessel.r_deg_s": _sine(t, 0.1, 90.0, 1.0),
        "error.position_m": err,
        "error.heading_deg": hdg_err,
    }
    for load in ("wind", "waves", "thrust"):
        for axis, amp in (("x_kn", 50.0), ("y_kn", 400.0), ("n_knm", 2000.0)):
            cols[f"load.{load}_{axis}"] = _sine(t, amp, 77.0, len(cols))
    for i, thr in enumerate(thrusters):
        name, phase = thr["name"], 0.7 * i
        if thr["kind"] == "azimuth":
            rpm = 70.0 + _sine(t, 30.0, 200.0, phase)
            pitch = 100.0 * one
        else:
            rpm = thr["max_rpm"] * one
            pitch = _sine(t, 60.0, 150.0, phase)
        thrust = _sine(t, 0.5 * thr["max_thrust_kn"], 200.0, phase) + (
            0.5 * thr["max_thrust_kn"] if thr["kind"] == "azimuth" else 0.0
        )
        cols[f"thr.{name}.rpm"] = rpm
        cols[f"thr.{name}.angle_deg"] = 90.0 + _sine(t, 20.0, 250.0, phase)
        cols[f"thr.{name}.pitch_pct"] = pitch
        cols[f"thr.{name}.thrust_kn"] = thrust
        cols[f"thr.{name}.power_kw"] = 0.5 * thr["rated_power_kw"] + _sine(t, 500.0, 200.0, phase)
        cols[f"cmd.{name}_rpm_sp"] = rpm + 1.5
        cols[f"cmd.{name}_angle_sp_deg"] = 90.0 + _sine(t, 20.0, 250.0, phase + 0.05)
        cols[f"cmd.{name}_pitch_sp_pct"] = pitch + 2.5
    for ref in ("pos1", "pos2"):
        dropout = (ref == "pos2") & (t >= POS2_DROPOUT_S[0]) & (t < POS2_DROPOUT_S[1])
        cols[f"sensor.{ref}_north_m"] = np.where(dropout, np.nan, north + 0.1)
        cols[f"sensor.{ref}_east_m"] = np.where(dropout, np.nan, east - 0.1)
        cols[f"sensor.{ref}_valid"] = np.where(dropout, 0.0, 1.0)
    for gyro in ("gyro1", "gyro2"):
        cols[f"sensor.{gyro}_heading_deg"] = 270.0 + hdg_err
        cols[f"sensor.{gyro}_valid"] = one
    cols["sensor.wind_speed_m_s"] = 10.3 + _sine(t, 2.0, 33.0)
    cols["sensor.wind_from_deg"] = 90.0 + _sine(t, 5.0, 47.0)
    for bus in BUSES:
        cols[f"power.bus_{bus}_load_kw"] = 4000.0 + _sine(t, 800.0, 200.0, ord(bus))
        cols[f"power.bus_{bus}_available_kw"] = 5600.0 * one
    for gen in GENERATORS:
        cols[f"power.{gen['name']}_load_kw"] = 2000.0 + _sine(t, 400.0, 200.0, ord(gen["bus"]))
    for thr in thrusters:
        cols[f"plc.{demand_tag(thr['name'])}"] = cols[f"thr.{thr['name']}.thrust_kn"] + 3.0
    for i in range(extra_plc_tags):
        cols[f"plc.GVL_IO.rSpare{i}"] = _sine(t, 1.0 + i, 60.0 + i)
    link_up = np.where((t >= COMMS_LOSS_S[0]) & (t < COMMS_LOSS_S[1]), 0.0, 1.0)
    cols["plc.GVL_IO.xAlmPosRef1"] = np.where(t >= 300.0, 1.0, 0.0)
    if estimates:
        pose = (north, east, 270.0 + hdg_err)
        for k, tag in enumerate(ESTIMATE_TAGS.values()):
            cols[f"plc.{tag}"] = pose[k] if k < 3 else BIAS_KN[k - 3] + _sine(t, 20.0, 250.0, k)
    cols.update(plc_status(t, status_tags))
    cols["timing.lateness_ms"] = np.abs(_sine(t, 1.5, 13.0))
    cols["timing.compute_ms"] = 0.3 + _sine(t, 0.05, 17.0)
    cols["timing.rtt_ms"] = np.nan * one if in_process else 4.0 + _sine(t, 1.0, 21.0)
    cols["link.up"] = link_up
    return cols


def plc_status(t: np.ndarray, status_tags: dict[str, str] = STATUS_TAGS) -> dict[str, np.ndarray]:
    """The PLC's runtime status columns at times ``t`` (s), by ``status_tags`` (role name to tag).

    The PLC ran :data:`PRE_RUN_SCANS` scans of :data:`PRE_RUN_MEAN_MS` on average before the
    run (minimum :data:`PRE_RUN_MIN_MS`, maximum :data:`PRE_RUN_MAX_MS`, with
    :data:`PRE_RUN_OVERRUNS` overruns); in the run it scans every :data:`PLC_CYCLE_S` for
    :data:`RUN_SCAN_MS`, but for one scan of :data:`RUN_MAX_MS`, an overrun, at
    :data:`OVERRUN_AT_S`. The columns are the PLC's statistics since it started.
    """
    scans = PRE_RUN_SCANS + np.round(t / PLC_CYCLE_S)
    late = t >= OVERRUN_AT_S
    total_ms = PRE_RUN_SCANS * PRE_RUN_MEAN_MS + (scans - PRE_RUN_SCANS) * RUN_SCAN_MS
    total_ms += np.where(late, RUN_MAX_MS - RUN_SCAN_MS, 0.0)
    values = {
        "scans": scans,
        "overruns": PRE_RUN_OVERRUNS + late.astype(float),
        "cycle_min_ms": np.full_like(t, PRE_RUN_MIN_MS),
        "cycle_mean_ms": total_ms / scans,
        "cycle_max_ms": np.where(late, RUN_MAX_MS, PRE_RUN_MAX_MS),
        "stopped": np.zeros_like(t),
    }
    return {f"plc.{tag}": values[name] for name, tag in status_tags.items()}


def write_run(
    run_dir: Path,
    *,
    duration_s: float = 600.0,
    log_interval_s: float = 0.1,
    mode: str = "SIL-ST",
    scenario: str = "paper_beam_sea",
    thrusters: list[dict[str, Any]] = THRUSTERS,
    events: list[tuple[float, str, str]] = EVENTS,
    graded: bool = False,
    complete: bool = True,
    extra_plc_tags: int = 0,
    status_tags: dict[str, str] = STATUS_TAGS,
    estimates: bool = True,
    estimator: str | None = "observer",
) -> dict[str, np.ndarray]:
    """Write a run folder to ``run_dir``; returns the columns as computed (before rounding).

    ``graded`` writes ``summary.json`` from :func:`summary_for`, saying ``complete``;
    ``estimates`` logs the estimator's outputs (with their roles), ``estimator`` says
    which ran.
    """
    run_dir.mkdir(parents=True, exist_ok=True)
    target = {"SIL": "sil", "SIL-ST": "softplc", "HIL": "opcua"}[mode]
    meta = {
        "scenario": scenario, "description": "synthetic run",
        "source": f"scenarios/{scenario}.yaml", "sha256": "0" * 64, "target": target,
        "mode": mode, "estimator": estimator, "overrides": {},
        "started_utc": "2026-12-14T18:40:00Z", "duration_s": duration_s, "dt_s": 0.05,
        "log_interval_s": log_interval_s,
        "versions": {"dp-hil-bench": "0.1.0", "python": "3.11.2"},
        "vessel": {"name": "psv", "lpp_m": LPP_M, "thrusters": thrusters, "buses": BUSES,
                   "antennas_m": {"pos1": [0.0, 0.0], "pos2": [0.0, 0.0]},
                   "generators": GENERATORS},
        "waves": {"hs_m": 6.2, "tp_s": WAVE_TP_S, "from_deg": 90.0},
        "criteria": CRITERIA,
        "roles": {"demands": {thr["name"]: demand_tag(thr["name"]) for thr in thrusters},
                  "alarms": {"posref1": "GVL_IO.xAlmPosRef1"}, "status": status_tags,
                  "estimates": ESTIMATE_TAGS if estimates else {}},
    }  # fmt: skip
    (run_dir / "scenario.yaml").write_text(f"name: {scenario}\n", encoding="utf-8")
    (run_dir / "run.json").write_text(json.dumps(meta, indent=2), encoding="utf-8")
    n = round(duration_s / log_interval_s)
    t = log_interval_s * np.arange(1, n + 1)
    cols = signals(t, thrusters, in_process=mode != "HIL", extra_plc_tags=extra_plc_tags,
                   status_tags=status_tags, estimates=estimates)  # fmt: skip
    body = io.StringIO()
    np.savetxt(body, np.column_stack(list(cols.values())), fmt="%.6g", delimiter=",")
    # A value that does not exist is an empty field; savetxt wrote it as "nan".
    text = ",".join(cols) + "\n" + body.getvalue().replace("nan", "")
    (run_dir / "log.csv").write_text(text, encoding="utf-8")
    with (run_dir / "events.csv").open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["t_s", "event", "detail"])
        writer.writerows((f"{t_s:.6g}", kind, detail) for t_s, kind, detail in events)
    if graded:
        summary = summary_for(cols, complete=complete)
        (run_dir / "summary.json").write_text(json.dumps(summary, indent=2), encoding="utf-8")
    return cols


def summary_for(
    cols: dict[str, np.ndarray], *, complete: bool = True, position_limit_m: float = LPP_M / 4
) -> dict[str, Any]:
    """A ``summary.json`` for ``cols`` (maxima of the closed-form errors, after settling)."""
    t = cols["t_s"]
    graded = t >= CRITERIA["settle_s"]
    err, hdg = cols["error.position_m"][graded], np.abs(cols["error.heading_deg"][graded])
    pos_max, hdg_max = float(err.max()), float(hdg.max())
    criteria = [
        {"name": "position_max_m", "limit": position_limit_m, "value": pos_max,
         "at_s": float(t[graded][err.argmax()]), "passed": pos_max <= position_limit_m},
        {"name": "position_p95_m", "limit": position_limit_m,
         "value": float(np.percentile(err, 95)), "at_s": None, "passed": True},
        {"name": "heading_max_deg", "limit": 15.0, "value": hdg_max,
         "at_s": float(t[graded][hdg.argmax()]), "passed": True},
        {"name": "thrusters_within_limits", "limit": None, "value": 0, "at_s": None,
         "passed": True},
        {"name": "alarm posref1", "limit": None, "value": 1, "at_s": 300.0, "passed": True},
    ]  # fmt: skip
    return {
        "scenario": "paper_beam_sea", "target": "softplc", "complete": complete,
        "passed": all(c["passed"] for c in criteria), "simulated_s": float(t[-1]),
        "wall_s": 3.9, "rtf": 307.0, "criteria": criteria,
        "timing": {"lateness_p99_ms": 1.5, "rtt_p50_ms": None, "plc_cycle_max_ms": 0.6},
    }  # fmt: skip
