"""Soak: the paper's case hardware-in-the-loop against the soft-PLC over OPC UA (the
``embedded`` target, a child process on loopback), on the wall clock at a speed factor,
for hours of simulated time.

It checks the three things a long run must keep:

- no exchange missed beyond the link's tolerance: the PLC is never declared lost
  (three exchanges in a row without fresh outputs); single misses are counted;
- memory flat: the resident memory of the bench and of the soft-PLC, sampled every
  few seconds, grows by at most 2 % after the first tenth of the run;
- the log complete: one row per log interval, its ``step`` column without a gap.

Prints one JSON line last, and exits 1 if a check failed. The link is OPC UA at ×2, the
fastest at which it holds real time here (the case itself runs Modbus TCP at ×8), unless
``--protocol`` and ``--speed`` say otherwise: ``--sim-s 21600 --speed 10`` (6 h in 36 min)
is the long soak; CI runs ``--sim-s 240`` (2 min at ×2).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hil_bench.overrides import override  # noqa: E402
from hil_bench.scenario import load_scenario  # noqa: E402
from hil_bench.session import finish, run_scenario  # noqa: E402
from hil_bench.targets.embedded import PROTOCOLS  # noqa: E402
from plc.softplc.cli import quiet_protocol_libraries  # noqa: E402

GROWTH_LIMIT = 0.02
"""Largest memory growth after the first tenth of the run."""
_PAGE_MB = os.sysconf("SC_PAGE_SIZE") / 1e6


def rss_mb(pid: int) -> float:
    """Resident memory of process ``pid`` (MB); 0 if it is gone."""
    try:
        with open(f"/proc/{pid}/statm") as f:
            return int(f.read().split()[1]) * _PAGE_MB
    except (OSError, IndexError, ValueError):
        return 0.0


def children(pid: int) -> list[tuple[int, str]]:
    """The direct children of ``pid``: (pid, command line)."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            if ppid == pid:
                with open(f"/proc/{entry}/cmdline", "rb") as f:
                    out.append((int(entry), f.read().replace(b"\0", b" ").decode()))
        except (OSError, IndexError, ValueError):
            continue
    return out


class MemorySampler(threading.Thread):
    """Samples the bench's and the soft-PLC child's resident memory every ``every_s``."""

    def __init__(self, every_s: float) -> None:
        super().__init__(daemon=True)
        self.every_s = every_s
        self.samples: list[tuple[float, float, float]] = []  # (wall s, bench MB, PLC MB)
        self._done = threading.Event()

    def run(self) -> None:
        me, start = os.getpid(), time.perf_counter()
        while not self._done.wait(self.every_s):
            plc = [p for p, cmd in children(me) if "plc.softplc" in cmd]
            self.samples.append(
                (time.perf_counter() - start, rss_mb(me), rss_mb(plc[0]) if plc else 0.0)
            )

    def stop(self) -> None:
        self._done.set()
        self.join()

    def growth(self, column: int) -> tuple[float, float, float]:
        """Memory at the first tenth of the run, the most after it (MB), and the growth."""
        x = np.array([s[column] for s in self.samples if s[column] > 0])
        if len(x) < 2:
            return float("nan"), float("nan"), float("nan")
        base = x[len(x) // 10]
        peak = x[len(x) // 10 :].max()
        return float(base), float(peak), float(peak / base - 1.0)


def log_gaps(log: Path, every: int) -> tuple[int, int]:
    """Rows of the log and the gaps in its ``step`` column (steps not ``every`` apart)."""
    with open(log, newline="") as f:
        reader = csv.reader(f)
        k = next(reader).index("step")
        steps = np.array([float(row[k]) for row in reader])
    if not len(steps):
        return 0, 0
    expected = every * np.arange(1, len(steps) + 1)
    return len(steps), int(np.count_nonzero(steps != expected))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sim-s", type=float, default=21600.0, help="simulated duration (s)")
    parser.add_argument("--speed", type=float, default=2.0, help="wall-clock speed factor")
    parser.add_argument("--protocol", choices=PROTOCOLS, default="opcua",
                        help="what the bench talks to the soft-PLC")  # fmt: skip
    parser.add_argument("--sample-s", type=float, default=5.0, help="memory sample interval")
    parser.add_argument("--out", type=Path, help="keep the run folder here (default: dropped)")
    args = parser.parse_args()
    quiet_protocol_libraries()  # the link counts its timeouts; the library need not print them
    paper = load_scenario(ROOT / "scenarios" / "paper_beam_sea.yaml",
                          {"link.protocol": args.protocol})  # fmt: skip
    scenario = override(paper, target="embedded", duration_s=args.sim_s, speed=args.speed)
    speed = scenario.link["speed"]
    every = max(1, round(scenario.log_interval_s / scenario.dt_s))
    sampler = MemorySampler(args.sample_s)
    with tempfile.TemporaryDirectory() as tmp:
        sampler.start()
        start = time.perf_counter()
        out = args.out or Path(tmp) / "run"
        result = run_scenario(scenario, out, report=False)
        wall = time.perf_counter() - start
        sampler.stop()
        if args.out is not None:  # drawn once the memory is measured: it reads the whole log
            finish(out, wall_s=wall)
        rows, gaps = log_gaps(result.folder / "log.csv", every)
    link, timing = result.summary["link"], result.summary["timing"]
    base, peak, growth = sampler.growth(1)
    plc_base, plc_peak, plc_growth = sampler.growth(2)
    want_rows = round(args.sim_s / scenario.dt_s) // every
    failed = [r["name"] for r in result.summary["criteria"] if r["passed"] is False]
    ok = (
        link["losses"] == 0
        and gaps == 0
        and rows == want_rows
        and growth <= GROWTH_LIMIT
        and plc_growth <= GROWTH_LIMIT
        and result.summary["complete"]
    )
    print(
        f"{scenario.name}: {args.sim_s:g} s at x{speed:g} in {wall:.0f} s wall, "
        f"verdict {result.verdict}; {link['missed_exchanges']} exchanges missed, "
        f"{link['losses']} beyond tolerance; {rows} rows, {gaps} gaps; memory bench "
        f"{base:.0f} -> {peak:.0f} MB, soft-PLC {plc_base:.0f} -> {plc_peak:.0f} MB"
    )
    print(json.dumps({
        "ok": ok, "sim_s": args.sim_s, "speed": speed, "wall_s": round(wall, 1),
        "verdict": result.verdict, "failed": failed, "missed_exchanges": link["missed_exchanges"],
        "losses": link["losses"], "rows": rows, "rows_expected": want_rows, "step_gaps": gaps,
        "bench_rss_mb": [round(base, 1), round(peak, 1)],
        "bench_rss_growth_pct": round(100 * growth, 2),
        "plc_rss_mb": [round(plc_base, 1), round(plc_peak, 1)],
        "plc_rss_growth_pct": round(100 * plc_growth, 2),
        "lateness_p99_ms": timing["lateness_p99_ms"], "lateness_max_ms": timing["lateness_max_ms"],
        "rtt_p50_ms": timing["rtt_p50_ms"], "rtt_p99_ms": timing["rtt_p99_ms"],
        "overruns": timing.get("overruns"),
    }))  # fmt: skip
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
