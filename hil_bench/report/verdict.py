"""The verdict: a PASS/FAIL banner, a warning when the run did not reach its end (with the
summary's reason: no ``run_end``, or a log short of it), and the table of criteria from
``summary.json``."""

from __future__ import annotations

from html import escape

from hil_bench.report.html import table
from hil_bench.runlog import RunData

RESULT = {True: ("pass", "pass"), False: ("FAIL", "fail"), None: ("not graded", "none")}
"""A criterion row's ``passed`` as the result shown and its row class."""


def last_time_s(run: RunData) -> float | None:
    """Simulated time of the last logged row (s), None if no row was logged."""
    t = run.columns.get("t_s")
    return float(t[-1]) if t is not None and len(t) else None


def verdict_word(run: RunData) -> str:
    """PASS or FAIL from the summary's ``passed``, or its ``verdict`` word when it has one
    (e.g. XFAIL, INCOMPLETE); NOT GRADED without a summary."""
    if run.summary is None:
        return "NOT GRADED"
    passed = bool(run.summary.get("passed"))
    return str(run.summary.get("verdict", "PASS" if passed else "FAIL"))


def banners(run: RunData) -> str:
    """The verdict banner, and the incomplete-run banner when the run did not finish."""
    word = verdict_word(run)
    if run.summary is None:
        kind, word = "none", "NOT GRADED: no summary.json"
    elif run.summary.get("passed"):
        kind = "pass"
    else:
        kind = "warn" if word == "INCOMPLETE" else "fail"
    verdict = f'<div class="banner {kind}">{escape(word)}</div>'
    if run.complete:
        return verdict
    if run.summary is not None and run.summary.get("incomplete"):
        why = f"{escape(run.summary['incomplete'])}; the verdict covers only what it kept"
    else:
        last = last_time_s(run)
        planned = run.meta.get("duration_s")
        reached = "no row logged" if last is None else f"the log ends at t = {last:.6g} s"
        of = f" of the {planned:g} s planned" if isinstance(planned, int | float) else ""
        graded = (
            "the verdict covers only what it kept"
            if run.summary is not None
            else "run `hil-bench report` on the folder to grade what it kept"
        )
        why = f"it stopped before its end; {reached}{of}; {graded}"
    return f'{verdict}<div class="banner warn">INCOMPLETE RUN: {why}.</div>'


def verdict_table(run: RunData) -> str:
    """Criterion, limit, value, time of the worst value, pass/FAIL/not graded (neither) and,
    when a row has one, its note; one row per criterion."""
    if run.summary is None:
        return "<p>No verdict: the run has no summary.json.</p>"
    criteria = run.summary.get("criteria", [])
    notes = any("note" in c for c in criteria)
    rows = [
        [c.get(key) for key in ("name", "limit", "value", "at_s")]
        + [RESULT[c.get("passed")][0]]
        + ([c.get("note", "")] if notes else [])
        for c in criteria
    ]
    classes = [RESULT[c.get("passed")][1] for c in criteria]
    header = ["criterion", "limit", "value", "at (s)", "result"] + (["note"] if notes else [])
    return table(header, rows, classes)


def simulated_s(run: RunData) -> str:
    """``last logged time / planned duration`` as text, for the run table."""
    last, planned = last_time_s(run), run.meta.get("duration_s")
    text = "—" if last is None else f"{last:.6g} s"
    return f"{text} of {planned:g} s" if isinstance(planned, int | float) else text
