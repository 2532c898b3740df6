"""The rich tables the command line prints: verdicts, suites, free drift and probes."""

from __future__ import annotations

import math
from collections.abc import Sequence
from urllib.parse import urlparse

from rich.markup import escape
from rich.table import Table

from hil_bench.simulate import DriftSummary
from plc.tags import Tag

VERDICT_STYLE = {
    "PASS": "green",
    "XFAIL": "green",
    "FAIL": "red",
    "XPASS": "red",
    "INCOMPLETE": "yellow",
    "BROKEN": "red",
    "INVALID": "red",
}
VERDICT_MEANING = {
    "XFAIL": "station keeping lost, as the scenario predicts",
    "XPASS": "held, though the scenario predicts it is lost",
    "INCOMPLETE": "graded as far as the run got",
}
_UNITS = {"_m": " m", "_deg": "°", "realtime_held": " s"}


def verdict_text(verdict: str) -> str:
    """The verdict in its colour, with what it means if it is not plain."""
    meaning = VERDICT_MEANING.get(verdict)
    text = f"[bold {VERDICT_STYLE.get(verdict, 'white')}]{verdict}[/]"
    return f"{text} ({meaning})" if meaning else text


def result_text(row: dict) -> str:
    """A criterion row's result: pass, FAIL, or not graded (neither) with its reason."""
    if row["passed"] is None:
        return f"[yellow]{escape(row.get('note') or 'not graded')}[/]"
    return "[green]pass[/]" if row["passed"] else "[red]FAIL[/]"


def _number(name: str, x) -> str:
    if x is None:
        return ""
    if (isinstance(x, float) and not x.is_integer()) or name.endswith(tuple(_UNITS)):
        unit = next((u for s, u in _UNITS.items() if name.endswith(s)), "")
        return f"{x:.3g}{unit}" if unit == " s" else f"{x:.2f}{unit}"
    return f"{x:g}"


def verdict_table(summary: dict) -> Table:
    """One run's criteria: limit, measured value, when the worst came, pass or fail."""
    done = "" if summary["complete"] else " (incomplete run)"
    table = Table(
        title=escape(
            f"{summary['scenario']} on {summary['target']} ({summary['mode']}), "
            f"{summary['simulated_s']:g} s{done}"
        )
    )
    for column in ("criterion", "limit", "measured", "worst at", "verdict"):
        table.add_column(column, justify="left" if column in ("criterion", "verdict") else "right")
    for row in summary["criteria"]:
        name = row["name"]
        at = f"{row['at_s']:.1f} s" if row["at_s"] is not None else ""
        table.add_row(name, _number(name, row["limit"]), _number(name, row["value"]), at,
                      result_text(row))  # fmt: skip
    timing = summary["timing"]
    if timing.get("speed"):
        table.add_row("wall clock", "", f"{timing['speed']:g}× real time", "", "")
    if summary.get("rtf"):
        table.add_row("real-time factor", "", f"{summary['rtf']:.1f}×", "", "")
    for key, label in (
        ("lateness_p99_ms", "step lateness p99"),
        ("lateness_max_ms", "behind schedule, worst"),
        ("compute_step_p99_ms", "step compute p99"),
        ("rtt_p50_ms", "link RTT p50"),
        ("plc_cycle_max_ms", "PLC cycle max"),
    ):
        if timing.get(key) is not None:
            table.add_row(label, "", f"{timing[key]:.3f} ms", "", "")
    return table


def suite_table(rows: Sequence[tuple[str, str, str, float | None, str]]) -> Table:
    """Scenario, target, verdict, wall time and run folder (or error) of each suite run."""
    table = Table(title="Suite")
    for column in ("scenario", "target", "verdict", "wall", "folder"):
        table.add_column(column, justify="right" if column == "wall" else "left")
    for name, target, verdict, wall, folder in rows:
        style = VERDICT_STYLE.get(verdict, "white")
        shown = f"{wall:.1f} s" if wall is not None else ""
        table.add_row(escape(name), escape(target), f"[{style}]{verdict}[/]", shown, escape(folder))
    return table


def probe_table(
    url: str,
    tags: Sequence[Tag],
    values: dict,
    rtt_s: float,
    where: dict[str, str] | None = None,
    word_order: str | None = None,
) -> Table:
    """Every tag's value as read from a PLC; with ``where``, each tag's registers (Modbus,
    read in ``word_order``) or node id (OPC UA)."""
    shown_url = urlparse(url)._replace(netloc=urlparse(url).netloc.rpartition("@")[2]).geturl()
    title = f"{shown_url}: {len(values)} tags read in {rtt_s * 1e3:.2f} ms"
    if word_order is not None:
        title += f", word order {word_order}"
    table = Table(title=escape(title))
    address = [] if where is None else ["registers" if word_order is not None else "node id"]
    for column in ("tag", *address, "type", "dir", "value", "unit"):
        table.add_column(column, justify="right" if column == "value" else "left")
    for t in tags:
        v = values[t.tag]
        if not math.isfinite(v):
            shown = "[red]unreadable[/]"
        else:
            shown = f"{v:.4g}" if t.iec_type == "REAL" else f"{int(v)}"
        at = [] if where is None else [escape(where[t.tag])]
        table.add_row(t.tag, *at, t.iec_type, t.direction, shown, t.unit)
    return table


def drift_table(s: DriftSummary) -> Table:
    """What a free drift in the scenario's environment shows."""
    x, y, n = s.mean_loads_n
    table = Table(title="Free drift in the scenario's environment")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    amp = s.wave_motion_sig_amp
    rows = [
        ("mean environment load X / Y", f"{x / 1e3:.1f} kN / {y / 1e3:.1f} kN"),
        ("mean environment load N", f"{n / 1e3:.0f} kN·m"),
        ("sway capacity (tunnels + one azimuth)", f"{s.sway_capacity_n / 1e3:.0f} kN"),
        ("sway load / capacity", f"{100 * abs(y) / s.sway_capacity_n:.0f} %"),
        ("offset after the run", f"{s.offset_m:.1f} m"),
        ("drift speed at the end", f"{s.drift_speed_m_s:.2f} m/s"),
        ("heading change", f"{s.heading_change_deg:.1f}°"),
        (
            "wave motion significant amplitude (2σ) surge / sway / yaw",
            f"{amp[0]:.2f} m / {amp[1]:.2f} m / {math.degrees(amp[2]):.2f}°",
        ),
        (
            "wave drift Y mean ± std",
            f"{s.drift_force_y_mean_n / 1e3:.0f} ± {s.drift_force_y_std_n / 1e3:.0f} kN",
        ),
        ("relative wind mean", f"{s.relative_wind_mean_m_s:.1f} m/s"),
        ("electrical load at the end", f"{s.electrical_load_w / 1e3:.0f} kW"),
        ("steps", f"{s.steps}"),
        ("real-time factor", f"{s.rtf:.0f}×"),
    ]
    for row in rows:
        table.add_row(*row)
    return table
