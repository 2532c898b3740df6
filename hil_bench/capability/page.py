"""capability.html: polar plots of the capability number and the limiting wind, and a table.

The plots are inline SVG drawn by matplotlib (vector, with PNG copies), north up and clockwise,
so that a heading reads as on a compass of the bow: 0° head-on, 90° from starboard. Each
study in the page (one per method run) draws its intact and worst cases; a time-domain
point links to the report of its trial at the limit, so clicking it opens that run.
"""

from __future__ import annotations

import html
import io
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from hil_bench.atomic import write_text_atomic

STYLE = {"quasi-static": "-", "time-domain": "--"}
COLOURS = {"intact": "tab:blue", "worst": "tab:red"}


def _worst_group(doc: dict, i: int) -> str:
    return doc["cases"]["worst"].get("group", [""] * len(doc["headings_deg"]))[i]


def limiting_runs(doc: dict, case: str) -> list[dict | None]:
    """Per heading: the trial at the limit of ``case`` (or at the first step, which
    failed), from a time-domain study's ``runs``; None where none ran."""
    out = []
    r = doc["cases"][case]
    for i, h in enumerate(doc["headings_deg"]):
        owner = _worst_group(doc, i) if case == "worst" else case
        step = r["number"][i] if r["number"][i] > 0 else 1
        found = (t for t in doc.get("runs", [])
                 if t["case"] == owner and t["heading_deg"] == h and t["step"] == step)  # fmt: skip
        out.append(next(found, None))
    return out


def _point_links(doc: dict, case: str, base: Path) -> list[str | None]:
    """Per heading: the report of the trial at the limit (or the step that failed)."""
    return [None if t is None else f"{base.as_posix()}/{t['folder']}/report.html"
            for t in limiting_runs(doc, case)]  # fmt: skip


def _polar(studies: list[tuple[dict, Path]], key: str, label: str, png: Path | None = None) -> str:
    """The polar plot of ``key`` as inline SVG text (and as a PNG at ``png`` if given)."""
    fig = plt.figure(figsize=(5.2, 5.2))
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    for doc, base in studies:
        th = [math.radians(h) for h in doc["headings_deg"]]
        for case in ("intact", "worst"):
            if case not in doc["cases"]:
                continue
            r = [float(x) for x in doc["cases"][case][key]]
            name = f"{case}, {doc['method']} ({doc['allocation'].split(' ')[0]})"
            ax.plot([*th, th[0]], [*r, r[0]], STYLE[doc["method"]], color=COLOURS[case],
                    label=name)  # fmt: skip
            if doc["method"] == "time-domain":
                points = ax.scatter(th, r, color=COLOURS[case], s=18, zorder=3)
                points.set_urls(_point_links(doc, case, base))
    ax.set_title(f"{label}\nweather FROM, relative to the bow (0° head-on, 90° from starboard)",
                 fontsize=9)  # fmt: skip
    ax.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.2), fontsize=7)
    if png is not None:
        fig.savefig(png, format="png", dpi=90, bbox_inches="tight")
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight")
    plt.close(fig)
    svg = buf.getvalue()
    return svg[svg.index("<svg") :]


def _table(doc: dict, base: Path) -> str:
    cases = list(doc["cases"])
    head = "".join(
        f"<th>{html.escape(c)} number</th><th>{html.escape(c)} wind (m/s)</th>" for c in cases
    )
    rows = []
    links = {c: _point_links(doc, c, base) for c in cases}
    for i, h in enumerate(doc["headings_deg"]):
        cells = []
        for c in cases:
            r = doc["cases"][c]
            number = str(r["number"][i])
            if links[c][i]:
                number = f'<a href="{html.escape(links[c][i])}">{number}</a>'
            group = f" ({html.escape(_worst_group(doc, i))})" if c == "worst" else ""
            cells.append(f"<td>{number}{group}</td><td>{r['limiting_wind_m_s'][i]:.1f}</td>")
        rows.append(f"<tr><td>{h:g}</td>{''.join(cells)}</tr>")
    notation = doc["notation"]["text"] if doc.get("notation") else "no notation"
    return (
        f"<h2>{html.escape(doc['method'])}, {html.escape(doc['allocation'])}: "
        f"{html.escape(notation)}</h2><table><tr><th>from (°)</th>{head}</tr>"
        + "".join(rows)
        + "</table>"
    )


SIZES_SCRIPT = """<script>
window.addEventListener("load", () => {
  const sizes = [...document.querySelectorAll("figure svg")].map((f) => {
    const r = f.getBoundingClientRect();
    return [Math.round(r.width), Math.round(r.height)];
  });
  document.body.dataset.figureSizes = JSON.stringify(sizes);
});
</script>"""
"""Writes each figure's laid-out size into ``body[data-figure-sizes]`` (for a browser test)."""


def write_page(out_dir: Path, studies: list[tuple[dict, Path]]) -> Path:
    """Write ``out_dir/capability.html`` for ``studies``: (capability.json document,
    its folder relative to ``out_dir``, against which its trial folders resolve).

    The two plots are also written as ``capability_number.png`` and ``capability_wind.png``.
    """
    first = studies[0][0]
    figures = "".join(
        f"<figure>{_polar(studies, key, label, out_dir / f'capability_{name}.png')}</figure>"
        for key, label, name in (("number", "capability number", "number"),
                                 ("limiting_wind_m_s", "limiting wind (m/s)", "wind"))
    )  # fmt: skip
    tables = "".join(_table(doc, base) for doc, base in studies)
    text = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>DP capability: {html.escape(first["vessel"])}</title>
<style>body{{font-family:sans-serif;margin:1.5em}} figure{{display:inline-block;margin:0 1em}}
table{{border-collapse:collapse;margin:1em 0}} td,th{{border:1px solid #bbb;padding:2px 6px;
text-align:right}}</style></head>
<body><h1>DP capability: {html.escape(first["vessel"])}</h1>
<p>{html.escape(first["direction_convention"])}. Table: {html.escape(first["table"]["name"])}.
Solid lines: quasi-static; dashed lines and points: time-domain (click a point for its run).</p>
{figures}{tables}{SIZES_SCRIPT}</body></html>
"""
    path = out_dir / "capability.html"
    write_text_atomic(path, text)
    return path
