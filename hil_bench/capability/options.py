"""The options of ``hil-bench capability``, apart from what runs it: reading them (and
``--help``) loads no study, solver or plotting library."""

from __future__ import annotations

import argparse
from pathlib import Path

from dpkit.options import WORKERS_RANGE, within
from hil_bench.capability.table import DEFAULT_TABLE
from hil_bench.limits import MAX_DURATION_S, MAX_PREROLL_S

CRITERIA = {
    "paper": "the paper's: position within Lpp/4, heading within 15 deg",
    "l3-secondary": "5 m and 3 deg: a secondary source's reading of DNV-ST-0111 Level 3, "
    "not confirmed against the standard",
}
"""Pass criteria presets (``--criteria``); ``paper`` is the default."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``hil-bench capability``."""
    p.add_argument(
        "vessel",
        nargs="?",
        default="psv",
        help="bundled vessel name, vessel file, or a scenario file (its vessel)",
    )
    p.add_argument(
        "--method",
        choices=("quasi-static", "time-domain"),
        default="quasi-static",
        help="quasi-static: DNV-ST-0111 Level 2 style, the vessel's mean loads; "
        "time-domain: Level 3 style, SIL-ST trials of the ST regulator on Dask",
    )
    p.add_argument(
        "--allocation",
        choices=("optimal", "regulator"),
        default="optimal",
        help="optimal: an LP over the thrusters (what the hardware can do); regulator: "
        "the reference regulator's own allocation and saturation (what it can do)",
    )
    p.add_argument(
        "--cases",
        default="intact,worst",
        help="comma-separated: intact, worst, or redundancy group names",
    )
    p.add_argument(
        "--headings-step",
        type=float,
        default=10.0,
        action=within(1.0, 180.0),
        help="heading step (deg); headings are where the weather comes FROM, relative "
        "to the bow: 0 head-on, 90 from starboard",
    )
    p.add_argument(
        "--table",
        type=Path,
        default=DEFAULT_TABLE,
        help="environment table YAML (name; steps of number, wind_m_s, hs_m, tp_s, current_m_s)",
    )
    p.add_argument(
        "--dynamic-allowance",
        type=float,
        default=1.25,
        action=within(1.0, 10.0),
        help="factor on the summed mean loads",
    )
    p.add_argument(
        "--power-reserve",
        type=float,
        default=0.10,
        action=within(0.0, 1.0, high_open=True),
        help="fraction of each island's generator rating held in reserve",
    )
    p.add_argument(
        "--seeds",
        type=int,
        default=1,
        action=within(1, 1000),
        help="time-domain: seeds per step (all must hold)",
    )
    p.add_argument(
        "--duration-s",
        type=float,
        default=1200.0,
        action=within(0.0, MAX_DURATION_S, low_open=True),
        help="time-domain: each trial's duration (s); the failure comes at a quarter of it",
    )
    p.add_argument(
        "--preroll-s",
        type=float,
        action=within(0.0, MAX_PREROLL_S, low_open=True),
        help="time-domain: each trial's settling pre-roll before t = 0 (s) (default: the "
        "bench's, as initial.preroll_s)",
    )
    p.add_argument(
        "--criteria",
        choices=tuple(CRITERIA),
        default="paper",
        help="time-domain pass criteria: paper (Lpp/4 and 15 deg) or l3-secondary (5 m "
        "and 3 deg, a secondary source's reading of DNV-ST-0111 Level 3, unconfirmed)",
    )
    p.add_argument(
        "--scheduler",
        help="time-domain: tcp://HOST:PORT of a running dask scheduler, or 'serial' to run "
        "in this process (default: an embedded LocalCluster, one worker per core)",
    )
    p.add_argument(
        "--workers",
        type=int,
        action=within(*WORKERS_RANGE),
        help="time-domain: LocalCluster worker processes (default: cores)",
    )
    p.add_argument(
        "--overlay",
        type=Path,
        action="append",
        default=[],
        help="another study's capability.json to draw on the same page (e.g. the other "
        "method); may be repeated (default: none)",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("runs/capability"),
        help="output folder (a time-domain campaign resumes in it)",
    )
