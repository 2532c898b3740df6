"""The HTML of a report page: figures embedded as base64 PNG, tables, one page with its own
style sheet (no external files, no scripts)."""

from __future__ import annotations

import base64
import io
from collections.abc import Iterable, Sequence
from html import escape

from matplotlib.figure import Figure

_CSS = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 78em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.6em; text-align: left; }
td { overflow-wrap: anywhere; max-width: 40em; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.banner { font-size: 1.4em; font-weight: bold; padding: 0.4em 0.8em; margin: 0.5em 0; }
.pass { background: #d6f5d6; color: #145214; } .fail { background: #f8d0d0; color: #7a1010; }
.warn { background: #fff0c2; color: #6b4c00; } .none { background: #e4e4e4; color: #333; }
figure { margin: 1em 0; } figure img { max-width: 100%; }
figcaption { font-size: 0.9em; color: #444; }
nav a { margin-right: 0.8em; }
"""


def png_base64(fig: Figure, dpi: int = 90) -> str:
    """``fig`` rendered by its Agg canvas as PNG, base64 encoded; the figure is cleared after."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    fig.clear()
    return base64.b64encode(buf.getvalue()).decode("ascii")


def figure_section(anchor: str, caption: str, fig: Figure, notes: Iterable[str] = ()) -> str:
    """A ``<figure id=anchor>`` with ``fig`` embedded and its caption, then ``notes``."""
    paragraphs = "".join(f"<p>{escape(n)}</p>" for n in notes)
    return (
        f'<figure id="{escape(anchor)}">'
        f'<img alt="{escape(caption)}" src="data:image/png;base64,{png_base64(fig)}">'
        f"<figcaption>{escape(caption)}</figcaption></figure>{paragraphs}"
    )


def skipped_section(anchor: str, caption: str, reason: str) -> str:
    """What stands for a figure that is not drawn: its caption and ``Not drawn: reason.``"""
    return (f'<section id="{escape(anchor)}"><p class="caption">{escape(caption)}</p>'
            f"<p>Not drawn: {escape(reason)}.</p></section>")  # fmt: skip


class Num(str):
    """A number already written to its precision: a right-aligned cell, as it is."""


def cell(value: object) -> str:
    """A table cell; numbers right-aligned with four significant digits (a :class:`Num` as
    written), None as a dash."""
    if isinstance(value, Num):
        return f'<td class="num">{escape(value)}</td>'
    if value is None:
        return "<td>—</td>"
    if isinstance(value, bool):
        return f"<td>{'yes' if value else 'no'}</td>"
    if isinstance(value, int | float):
        return f'<td class="num">{value:.4g}</td>'
    return f"<td>{escape(str(value))}</td>"


def table(
    header: Sequence[str], rows: Iterable[Sequence[object]], row_classes: Iterable[str] = ()
) -> str:
    """An HTML table of ``rows`` (values through :func:`cell`), ``row_classes`` a class each."""
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    classes = iter(row_classes)
    body = "".join(
        f'<tr class="{next(classes, "")}">{"".join(cell(v) for v in row)}</tr>' for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def page(title: str, body: str) -> str:
    """A whole HTML document."""
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{escape(title)}</title><style>{_CSS}</style></head>"
        f"<body><h1>{escape(title)}</h1>{body}</body></html>\n"
    )
