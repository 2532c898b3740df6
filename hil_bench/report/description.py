"""The run description of a page: ``run.json`` as a table with a row per key and a column per
run, nested sections flattened to dotted keys (``plc.cycle_ms``, ``versions.python``); an
input file is one row, its path and its hash, hashes cut to :data:`HASH_DIGITS` (``run.json``
has them whole)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from hil_bench.report.html import table
from hil_bench.runlog import RunData

SHOWN_ELSEWHERE = frozenset(
    {"scenario", "mode", "target", "started_utc", "vessel", "criteria", "alarms", "roles"}
)
"""Keys of ``run.json`` a page shows elsewhere: the run table (scenario, mode, target,
start), the figures (vessel), the verdict (criteria); the roles stay in ``run.json``."""
HASH_DIGITS = 12
"""Hex digits of a SHA-256 shown: enough to tell two files apart at a glance."""


def _hash(sha256: str) -> str:
    return f"{sha256[:HASH_DIGITS]}…" if len(sha256) > HASH_DIGITS else sha256


def start_text(meta: Mapping) -> str:
    """How the run started: at rest, or settled after a pre-roll (``run.json``'s initial)."""
    initial = meta.get("initial", {"state": "rest"})
    if initial["state"] != "settled":
        return "at rest"
    return (f"settled, after a {initial['duration_s']:g} s pre-roll (environment ramped in "
            f"over {initial['ramp_s']:g} s)")  # fmt: skip


def _text(value: object) -> str:
    """A leaf value as a cell's text: a list of sections one per line, a list joined."""
    if isinstance(value, list):
        return "; ".join(
            ", ".join(f"{k} {v}" for k, v in item.items()) if isinstance(item, dict) else str(item)
            for item in value
        )
    if isinstance(value, float):
        return f"{value:g}"
    return "—" if value is None else str(value)


def _flatten(section: Mapping, prefix: str = "") -> dict[str, str]:
    """Dotted key to text for every leaf of ``section``; an empty section is one row."""
    rows: dict[str, str] = {}
    for key, value in section.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping) and set(value) == {"path", "sha256"}:
            rows[name] = f"{value['path']} (sha256 {_hash(str(value['sha256']))})"
        elif isinstance(value, Mapping) and value:
            rows.update(_flatten(value, f"{name}."))
        elif key == "sha256":
            rows[name] = _hash(str(value))
        else:
            rows[name] = "none" if isinstance(value, Mapping) else _text(value)
    return rows


def description(meta: Mapping) -> dict[str, str]:
    """The rows of one run's description: every key of ``meta`` not shown elsewhere,
    flattened, with ``initial`` said in words."""
    rows = _flatten({k: v for k, v in meta.items() if k not in SHOWN_ELSEWHERE and k != "initial"})
    if "initial" in meta:
        rows["initial"] = start_text(meta)
    return rows


def description_table(runs: Sequence[RunData]) -> str:
    """A row per key of the runs' descriptions (in the order first met), a column per run;
    with several runs, a row whose value differs between them is marked ``warn``."""
    tables = [description(run.meta) for run in runs]
    keys = list(dict.fromkeys(k for t in tables for k in t))
    if not keys:
        return "<p>run.json holds no description.</p>"
    header = ["key", *(["value"] if len(runs) == 1 else [f"run {i + 1}" for i in range(len(runs))])]
    rows = [[k, *(t.get(k, "—") for t in tables)] for k in keys]
    differ = ["warn" if len({t.get(k) for t in tables}) > 1 else "" for k in keys]
    return table(header, rows, differ)
