"""regress.html: the table of changes first, then the change itself, each changed scenario's
metrics and its runs overlaid on the paper's figures (as ``hil-bench compare`` draws them),
then both versions' capability on one polar (BASE dashed, NEW solid)."""

from __future__ import annotations

import io
import math
from html import escape
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from hil_bench.atomic import write_text_atomic
from hil_bench.report.html import Num, page, table

SIZES_SCRIPT = """<script>
window.addEventListener("load", () => {
  const sizes = [...document.querySelectorAll("figure svg, figure img")].map((f) => {
    const r = f.getBoundingClientRect();
    return [Math.round(r.width), Math.round(r.height)];
  });
  document.body.dataset.figureSizes = JSON.stringify(sizes);
});
</script>"""
"""Writes each figure's laid-out size into ``body[data-figure-sizes]`` (for a browser test)."""
CASE_COLOURS = {"intact": "tab:blue", "worst": "tab:red"}


def _verdicts(s: dict) -> str:
    return "; ".join(f"{v['base']} → {v['new']}" for v in s["verdicts"])


def _divergence(s: dict) -> str:
    first = next((d for d in s["divergences"] if d is not None), None)
    if first is None:
        return "bit for bit the same"
    return f"t = {first['t_s']:g} s, {first['tag']} ({first['base']} → {first['new']})"


def _outcome(s: dict) -> str:
    return "REGRESSION" if s["regression"] else "improvement" if s["improvement"] else "ok"


def changes_table(doc: dict) -> str:
    rows, classes = [], []
    for s in doc["scenarios"]:
        c = s["cost"]
        cost = (f"{c['base']['plc_cycle_max_ms']} → {c['new']['plc_cycle_max_ms']} ms, "
                f"overruns {c['base']['plc_overruns']} → {c['new']['plc_overruns']}")  # fmt: skip
        rows.append((s["name"], _divergence(s), _verdicts(s), cost, _outcome(s)))
        classes.append("fail" if s["regression"] else "")
    if doc.get("capability"):
        cap = doc["capability"]
        drops = [c for c in cap["changes"] if c["regression"]]
        rows.append((f"capability ({cap['method']})", f"{len(cap['changes'])} headings differ",
                     f"{cap['base']['notation']['text']} → {cap['new']['notation']['text']}",
                     "", "REGRESSION" if drops else "ok"))  # fmt: skip
        classes.append("fail" if drops else "")
    header = ["scenario", "first divergence of the outputs", "verdict BASE → NEW (per seed)",
              "PLC scan time max (modelled)", "outcome"]  # fmt: skip
    return table(header, rows, classes)


def change_section(doc: dict) -> str:
    ch = doc["change"]
    pous = table(["POU (file)", "status", "lines added", "lines removed"],
                 ((c["name"], c["status"], Num(c["lines_added"]), Num(c["lines_removed"]))
                  for c in ch["pous"]))  # fmt: skip
    params = table(["parameter", "BASE", "NEW"],
                   ((p["key"], str(p["base"]), str(p["new"])) for p in ch["params"]))  # fmt: skip
    tags = "the same" if ch["tags"] is None else (
        f"changed, +{ch['tags']['lines_added']} −{ch['tags']['lines_removed']} lines")  # fmt: skip
    notes = "".join(f"<li>{escape(side)}: {escape(n)}</li>" for side in ("base", "new")
                    for n in doc[side]["notes"])  # fmt: skip
    return (f"<h2>The change</h2><p>BASE {escape(doc['base']['spec'])}, NEW "
            f"{escape(doc['new']['spec'])}; tag file {escape(tags)}.</p>"
            f"<h3>POUs ({len(ch['pous'])})</h3>{pous}"
            f"<h3>Parameters ({len(ch['params'])})</h3>{params}"
            + (f"<ul>{notes}</ul>" if notes else ""))  # fmt: skip


def metrics_section(s: dict) -> str:
    rows = (
        (m["name"], " ".join(f"{v:.6g}" for v in m["base"]), " ".join(f"{v:.6g}" for v in m["new"]),
         Num(f"{m['difference']:+.6g}"), "differs" if m["differs"] else "—")
        for m in s["metrics"]
    )  # fmt: skip
    header = ["criterion", "BASE (per seed)", "NEW (per seed)", "Δ of means", s["metrics_test"]]
    return table(header, rows)


def polar(doc: dict, key: str, label: str) -> str:
    """Both versions' ``key`` (``number`` or ``limiting_wind_m_s``) on one polar, as SVG."""
    fig = plt.figure(figsize=(5.2, 5.2))
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    for side, style in (("base", "--"), ("new", "-")):
        study = doc[side]
        th = [math.radians(h) for h in study["headings_deg"]]
        for case, colour in CASE_COLOURS.items():
            r = [float(x) for x in study["cases"][case][key]]
            ax.plot([*th, th[0]], [*r, r[0]], style, color=colour,
                    label=f"{side.upper()} {case}")  # fmt: skip
    ax.set_title(f"{label}, {doc['method']}\nweather FROM, relative to the bow", fontsize=9)
    ax.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.2), fontsize=7)
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight")
    plt.close(fig)
    svg = buf.getvalue()
    return f"<figure>{svg[svg.index('<svg') :]}</figure>"


def capability_section(cap: dict) -> str:
    rows = ((c["case"], Num(f"{c['heading_deg']:g}"), Num(c["base_number"]),
             Num(c["new_number"]), Num(f"{c['base_wind_m_s']:.1f}"),
             Num(f"{c['new_wind_m_s']:.1f}"), "REGRESSION" if c["regression"] else "")
            for c in cap["changes"])  # fmt: skip
    header = ["case", "from (°)", "BASE number", "NEW number", "BASE wind (m/s)",
              "NEW wind (m/s)", ""]  # fmt: skip
    return (f"<h2>Capability ({escape(cap['method'])})</h2>"
            + polar(cap, "number", "capability number")
            + polar(cap, "limiting_wind_m_s", "limiting wind (m/s)")
            + f"<h3>Headings that differ ({len(cap['changes'])})</h3>"
            + table(header, rows))  # fmt: skip


def write_page(path: Path, doc: dict, overlays: dict[str, str]) -> Path:
    """Write regress.html for the regress.json document ``doc``; ``overlays`` maps a
    changed scenario's name to its overlaid figures (HTML)."""
    body = (f'<p class="headline">{escape(doc["headline"])}</p>'
            + "<h2>Changes</h2>" + changes_table(doc) + change_section(doc))  # fmt: skip
    for s in doc["scenarios"]:
        if s["identical"]:
            continue
        body += f"<h2>{escape(s['name'])}</h2>" + metrics_section(s)
        body += overlays.get(s["name"], "")
    if doc.get("capability"):
        body += capability_section(doc["capability"])
    text = page("DP-HIL bench: regression", body + SIZES_SCRIPT)
    write_text_atomic(path, text)
    return path
