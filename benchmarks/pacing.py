"""The wall-clock runner at 100 Hz for 60 s against the soft-PLC process on this machine.

The vessel (paper's case) is stepped at dt 0.01 s on absolute deadlines; every
step exchanges the full I/O image with the soft-PLC over Modbus TCP on
loopback; the soft-PLC runs the regulator's 50 ms task (its ``cycle_s``) in its own
process. The last line printed is JSON: the lateness of each step against its
deadline, overruns.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from hil_bench.clock import WallClock
from hil_bench.links.modbus import ModbusLink
from hil_bench.local_plc import softplc
from hil_bench.runner import run
from hil_bench.scenario import load_scenario
from plc.reference.params import load_parameters
from plc.tags import load_tags
from vessel_model import load_vessel

PAPER_CASE = load_scenario(
    Path(__file__).resolve().parents[1] / "scenarios" / "paper_beam_sea.yaml"
).environment
"""The paper's Section 5 environment, as its scenario file gives it."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--rate-hz", type=float, default=100.0)
    args = parser.parse_args()
    dt = 1.0 / args.rate_hz
    tags = load_tags()
    # the PLC's heartbeat moves once a scan: exchanges oftener than that find it standing
    period_s = max(dt, load_parameters().cycle_s)
    with softplc(opcua=False) as ports:
        link = ModbusLink(
            tags, "127.0.0.1", ports["modbus"], period_s=period_s, connect_wait_s=10.0
        )
        vessel = load_vessel("psv", seed=1)
        vessel.set_environment(PAPER_CASE)
        vessel.step(dt)  # compile the kernels before the clock starts
        try:
            stats = run(vessel, link, tags, args.seconds, dt, (0.0, 0.0, 0.0), clock=WallClock())
        finally:
            link.close()
    late_ms = stats.lateness_s * 1e3
    rtt_ms = link.health.round_trips() * 1e3
    print(
        f"{stats.steps} steps at {args.rate_hz:g} Hz in {stats.wall_s:.2f} s (rtf {stats.rtf:.3f});"
        f" compute p50 {np.percentile(stats.compute_s, 50) * 1e3:.3f} ms,"
        f" exchange p50 {np.percentile(rtt_ms, 50):.3f} ms, link losses {link.health.losses}"
    )
    print(
        json.dumps(
            {
                "lateness_p50_ms": round(float(np.percentile(late_ms, 50)), 4),
                "lateness_p99_ms": round(float(np.percentile(late_ms, 99)), 4),
                "lateness_max_ms": round(float(late_ms.max()), 4),
                "overruns": stats.overruns,
                "steps": stats.steps,
            }
        )
    )


if __name__ == "__main__":
    main()
