"""Write ``plc/st/GVL_PAR.st``, the regulator's parameter list, from ``plc/params.yaml``.

Run ``python -m plc.gvl_par`` after changing the parameters; a test checks the ST
file is current, so the ST and the Python reference always share their numbers.
Tables are padded to a fixed length so that one interpolation function serves all.
"""

from __future__ import annotations

import sys
from pathlib import Path

from plc.reference.params import PARAMS_FILE, RegulatorParameters, load_parameters

GVL_FILE = Path(__file__).resolve().parent / "st" / "GVL_PAR.st"
TABLE_LEN = 20
"""Length of every lookup table in the GVL (``ARRAY[1..20] OF REAL``)."""


def _real(x: float) -> str:
    text = repr(float(x))
    return text if ("." in text or "e" in text) else text + ".0"


def _array(name: str, values: tuple[float, ...], length: int, comment: str) -> str:
    padded = list(values) + [0.0] * (length - len(values))
    body = ", ".join(_real(v) for v in padded)
    return f"    {name} : ARRAY[1..{length}] OF REAL := [{body}]; (* {comment} *)"


def render(p: RegulatorParameters) -> str:
    """The ST text of GVL_PAR for parameters ``p``."""
    if max(len(p.wind_deg), len(p.az_curve_kn), len(p.bt_curve_kn)) > TABLE_LEN:
        raise ValueError(f"tables are limited to {TABLE_LEN} points")
    scalars = [
        ("rCycleS", p.cycle_s, "task interval the regulator integrates over (s)"),
        ("rFilterTs", p.filter_t_s, "low-pass stage time constant (s)"),
        ("rPosFreezeS", p.pos_freeze_s, "DGNSS unchanged this long: frozen (s)"),
        ("rPosJumpM", p.pos_jump_m, "DGNSS change beyond the prediction: jump (m)"),
        ("rPosDisagreeM", p.pos_disagree_m, "DGNSS further apart: disagree (m)"),
        ("rPosRecoverS", p.pos_recover_s, "good this long: re-admitted (s)"),
        ("rGyroFreezeS", p.gyro_freeze_s, "gyro frozen after (s)"),
        ("rGyroJumpDeg", p.gyro_jump_deg, "gyro jump (deg)"),
        ("rGyroDisagreeDeg", p.gyro_disagree_deg, "gyros disagree (deg)"),
        ("rGyroRecoverS", p.gyro_recover_s, "gyro re-admitted after (s)"),
        ("rWindFreezeS", p.wind_freeze_s, "wind sensor frozen after (s)"),
        ("rWindFilterTs", p.wind_filter_t_s, "mean-wind filter time constant (s)"),
        ("rRefPeriodS", p.ref_period_s, "reference filter natural period (s)"),
        ("rRefMaxSpeed", p.ref_max_speed_m_s, "reference speed limit (m/s)"),
        ("rRefMaxYawRateDeg", p.ref_max_yaw_rate_deg_s, "reference yaw-rate limit (deg/s)"),
        ("rAvgWindowS", p.average_window_s, "moving-average window (s)"),
        ("rAvgBinS", p.average_bin_s, "moving-average bin (s)"),
        ("rWindFfGain", p.wind_ff_gain, "wind feed-forward gain (-)"),
        ("rRhoAir", p.rho_air, "air density (kg/m3)"),
        ("rHystKnm", p.hysteresis_knm, "switching margin a of Eq. (6) (kN.m)"),
        ("rMinDwellS", p.min_dwell_s, "minimum time in a configuration (s)"),
        ("rReverseBandKn", p.reverse_band_kn, "azimuth keeps its angle below this thrust (kN)"),
        ("rPosAlarmM", p.position_alarm_m, "position error alarm (m)"),
        ("rHeadAlarmDeg", p.heading_alarm_deg, "heading error alarm (deg)"),
        ("rWatchdogS", p.watchdog_s, "bench heartbeat stale after (s)"),
        ("rWatchdogHoldS", p.watchdog_hold_s, "hold set-points this long, then zero (s)"),
    ]
    lines = [
        "(* Parameters of the DP regulator. GENERATED from plc/params.yaml by",
        "   `python -m plc.gvl_par`: edit the YAML, not this file. *)",
        "VAR_GLOBAL",
    ]
    lines += [f"    {n} : REAL := {_real(v)}; (* {c} *)" for n, v, c in scalars]
    lines.append(
        f"    iPosMinQuality : INT := {p.pos_min_quality}; (* GGA quality below: invalid *)"
    )
    lines.append(_array("arAntX", tuple(a[0] for a in p.antenna_m), 2, "DGNSS antenna x (m)"))
    lines.append(_array("arAntY", tuple(a[1] for a in p.antenna_m), 2, "DGNSS antenna y (m)"))
    lines.append(_array("arKp", p.kp, 3, "kN/m, kN/m, kN.m/rad"))
    lines.append(_array("arKd", p.kd, 3, "kN.s/m, kN.s/m, kN.m.s/rad"))
    lines.append(_array("arAvgLimit", p.average_limit, 3, "moving-average limits (kN, kN, kN.m)"))
    lines.append(_array("arAzX", tuple(a[0] for a in p.az_xy_m), 2, "azimuth x (m)"))
    lines.append(_array("arAzY", tuple(a[1] for a in p.az_xy_m), 2, "azimuth y (m)"))
    lines.append(_array("arAzMax", p.az_max_kn, 2, "azimuth max thrust (kN)"))
    lines.append(_array("arBtX", p.bt_x_m, 2, "tunnel x (m)"))
    lines.append(_array("arBtMax", p.bt_max_kn, 2, "tunnel max thrust (kN)"))
    tables = [
        ("Wind", len(p.wind_deg), [
            ("arWindDeg", p.wind_deg, "relative wind from (deg)"),
            ("arWindX", p.wind_x_m2, "X per dynamic pressure (m2)"),
            ("arWindY", p.wind_y_m2, "Y per dynamic pressure (m2)"),
            ("arWindN", p.wind_n_m3, "N per dynamic pressure (m3)"),
        ]),
        ("AzCurve", len(p.az_curve_kn), [
            ("arAzCurveKn", p.az_curve_kn, "azimuth thrust (kN)"),
            ("arAzCurveRpm", p.az_curve_rpm, "azimuth rpm"),
        ]),
        ("BtCurve", len(p.bt_curve_kn), [
            ("arBtCurveKn", p.bt_curve_kn, "tunnel thrust (kN)"),
            ("arBtCurvePct", p.bt_curve_pct, "tunnel pitch (%)"),
        ]),
    ]  # fmt: skip
    for name, n, arrays in tables:
        lines.append(f"    i{name}N : INT := {n}; (* points used in the {name} tables *)")
        lines += [_array(a, v, TABLE_LEN, c) for a, v, c in arrays]
    lines.append("END_VAR")
    return "\n".join(lines) + "\n"


def main() -> int:
    """Write GVL_PAR.st; with ``--check``, exit 1 if it is out of date."""
    text = render(load_parameters(PARAMS_FILE))
    if "--check" in sys.argv[1:]:
        current = GVL_FILE.read_text(encoding="utf-8") if GVL_FILE.exists() else ""
        if current != text:
            print(f"{GVL_FILE.name} is out of date: run python -m plc.gvl_par", file=sys.stderr)
            return 1
        return 0
    GVL_FILE.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
