"""What the wave-filtering observer buys against the low-pass filter, in SIL-ST.

Three cases, each run with ``estimator: lowpass`` and ``estimator: observer``: the paper's
beam sea, the same weather ahead (head sea), and Beaufort 7 of DNV-ST-0111 Table 2-1 on
the beam. Each run is the paper's 300 s start-up, 600 s graded (300..900 s), then both
DGNSS drop out for 120 s. From the run's log it reports position p95 and max and heading
max (the grader's error columns), per thruster the thrust above 0.05 Hz (rms, after a
zero-phase Butterworth high-pass) and its total variation per minute, the mean and
standard deviation of total thruster power, and the position error 30, 60 and 120 s into
the loss. Prints one JSON line last:
``{"cases": {CASE: {"lowpass": {...}, "observer": {...}}}}``; exits non-zero if a run did
not complete, ran another estimator (``summary.json``) or did not see the loss (no
``posreflost`` alarm).

Each run is a scenario extending ``scenarios/paper_beam_sea.yaml`` with its weather and
``plc.estimator``; ``--target sil`` runs the Python reference instead of the ST.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml
from scipy import signal

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hil_bench.scenario import load_scenario  # noqa: E402
from hil_bench.session import run_scenario  # noqa: E402

ESTIMATORS = ("lowpass", "observer")
THRUSTERS = ("az_ps", "az_sb", "bt1", "bt2")
GRADED_S = (300.0, 900.0)
LOSS_AT_S = 900.0
DR_AFTER_S = (30, 60, 120)
HF_HZ = 0.05
BF7 = {"wind_m_s": 17.1, "hs_m": 4.2, "tp_s": 9.0, "current_m_s": 0.75}  # DNV-ST-0111 T2-1
KN_PER_M_S = 1.0 / 0.514444
CASES = {
    "paper_beam_sea": {},
    "head_sea": {"wind": {"from_deg": 0.0}, "current": {"from_deg": 0.0},
                 "waves": {"from_deg": 0.0}},
    "beaufort7_beam": {
        "wind": {"speed_kn": BF7["wind_m_s"] * KN_PER_M_S},
        "current": {"speed_kn": BF7["current_m_s"] * KN_PER_M_S},
        "waves": {"hs_m": BF7["hs_m"], "tp_s": BF7["tp_s"]},
    },
}  # fmt: skip
"""Each case: what it changes in the paper's environment."""


def _scenario_file(case: str, estimator: str, target: str, folder: Path) -> Path:
    """The case as a scenario extending the paper's: its weather, the estimator, the loss."""
    paper = yaml.safe_load((ROOT / "scenarios" / "paper_beam_sea.yaml").read_text())
    env = paper["environment"]
    for part, change in CASES[case].items():
        env[part] = {**env[part], **change}
    loss = [{"at_s": LOSS_AT_S, "event": "sensor_dropout", "sensor": s} for s in ("pos1", "pos2")]
    data = {
        "extends": str(ROOT / "scenarios" / "paper_beam_sea.yaml"),
        "name": f"wave_filter_{case}_{estimator}",
        "target": target,
        "plc": {"estimator": estimator},
        "duration_s": LOSS_AT_S + max(DR_AFTER_S),
        "environment": env,
        "timeline": loss,
        "criteria": {"expected_alarms": ["posreflost"]},
    }
    path = folder / f"{case}_{estimator}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _log(folder: Path) -> dict[str, np.ndarray]:
    with (folder / "log.csv").open(newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    cols = {}
    for k, name in enumerate(head):
        try:
            cols[name] = np.array([float(r[k]) for r in body])
        except ValueError:
            continue
    return cols


def metrics(log: dict[str, np.ndarray]) -> dict:
    """The benchmark's measures of one run's log."""
    t = log["t_s"]
    w = (t >= GRADED_S[0]) & (t <= GRADED_S[1])
    dt = float(np.median(np.diff(t)))
    minutes = (GRADED_S[1] - GRADED_S[0]) / 60.0
    sos = signal.butter(4, HF_HZ, "highpass", fs=1.0 / dt, output="sos")
    hf, tv = {}, {}
    for th in THRUSTERS:
        x = log[f"thr.{th}.thrust_kn"][w]
        hf[th] = float(np.sqrt(np.mean(signal.sosfiltfilt(sos, x) ** 2)))
        tv[th] = float(np.sum(np.abs(np.diff(x))) / minutes)
    power = sum(log[f"thr.{th}.power_kw"][w] for th in THRUSTERS)
    pos = log["error.position_m"]
    dr = {}
    for after in DR_AFTER_S:
        k = int(np.argmin(np.abs(t - (LOSS_AT_S + after))))
        dr[str(after)] = float(pos[k])
    return {
        "position_p95_m": float(np.percentile(pos[w], 95)),
        "position_max_m": float(np.max(pos[w])),
        "heading_max_deg": float(np.max(np.abs(log["error.heading_deg"][w]))),
        "thrust_hf_rms_kn": hf,
        "thrust_tv_kn_per_min": tv,
        "power_mean_kw": float(np.mean(power)),
        "power_std_kw": float(np.std(power)),
        "dr_error_m": dr,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--target", choices=("softplc", "sil"), default="softplc")
    parser.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    args = parser.parse_args()
    out: dict = {"target": args.target, "cases": {}}
    ok = True
    for case in args.cases:
        out["cases"][case] = {}
        for name in ESTIMATORS:
            with tempfile.TemporaryDirectory() as tmp:
                scenario = load_scenario(_scenario_file(case, name, args.target, Path(tmp)))
                result = run_scenario(scenario, Path(tmp) / "run", report=False)
                log = _log(result.folder)
            lost = log.get("plc.GVL_IO.xAlmPosRefLost")
            seen = lost is not None and bool(np.any(lost[log["t_s"] > LOSS_AT_S] > 0.5))
            ran = result.summary["estimator"] == name
            ok = ok and bool(result.summary["complete"]) and seen and ran
            out["cases"][case][name] = metrics(log)
            print(f"{case} {name}: {json.dumps(out['cases'][case][name])}", flush=True)
    print(json.dumps(out))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
