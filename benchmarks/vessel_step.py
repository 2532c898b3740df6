"""Speed of the full vessel model: one simulated hour of the paper's case at dt 0.05 s.

All subsystems run: hull, wind with gusts, current, waves (first-order motion
and slow drift) with the default number of components, four thrusters with
the power plant, and every sensor. The thrusters are commanded so that they
work (and the power plant shares real load). Compilation is done before the
clock starts. The last line printed is JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import time

from vessel_model import DEFAULT_DT_S, Environment, load_vessel
from vessel_model.environment import DEFAULT_WAVE_COMPONENTS

PAPER_CASE = {
    "wind": {"speed_kn": 20, "from_deg": 90},
    "current": {"speed_kn": 1.5, "from_deg": 90},
    "waves": {"hs_m": 6.2, "tp_s": 10.4, "from_deg": 90, "gamma": 3.3},
    "seed": 1,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sim-s", type=float, default=3600.0, help="simulated seconds")
    parser.add_argument("--dt-s", type=float, default=DEFAULT_DT_S)
    parser.add_argument(
        "--components", type=int, default=max(100, DEFAULT_WAVE_COMPONENTS), help="wave components"
    )
    args = parser.parse_args()
    env_dict = dict(PAPER_CASE)
    env_dict["waves"] = dict(PAPER_CASE["waves"], components=args.components)
    vessel = load_vessel("psv", seed=1)
    vessel.set_environment(Environment.from_dict(env_dict))
    cmd = vessel.commands
    for name, value in (
        ("az_ps_rpm_sp", 60.0), ("az_ps_angle_sp_deg", 90.0), ("az_sb_rpm_sp", 40.0),
        ("az_sb_angle_sp_deg", 0.0), ("bt1_pitch_sp_pct", -60.0), ("bt2_pitch_sp_pct", -60.0),
    ):  # fmt: skip
        cmd[name] = value
    t_compile = time.perf_counter()
    vessel.step(args.dt_s)  # compiles (or loads cached) kernels
    compile_s = time.perf_counter() - t_compile
    steps = math.ceil(args.sim_s / args.dt_s)
    step = vessel.step
    dt = args.dt_s
    start = time.perf_counter()
    for _ in range(steps):
        step(dt)
    wall = time.perf_counter() - start
    print(
        f"{steps} steps of {dt} s with {args.components} wave components in {wall:.2f} s; "
        f"vessel at ({vessel.eta[0]:.1f}, {vessel.eta[1]:.1f}) m"
    )
    print(
        json.dumps(
            {
                "dt_s": dt,
                "us_per_step": round(wall / steps * 1e6, 2),
                "rtf": round(steps * dt / wall, 1),
                "sim_s": steps * dt,
                "wave_components": args.components,
                "first_step_s": round(compile_s, 3),
            }
        )
    )


if __name__ == "__main__":
    main()
