"""capability.html in a real browser (issue 15): headless Chromium from Debian loads the
page without console errors, lays out every figure with a size, and every link (the table's
and the time-domain points' in the SVG plots) resolves to a run report on disk."""

from __future__ import annotations

import json
import re
import urllib.parse
from pathlib import Path

import pytest
from browser import CHROMIUM, load_page
from clirun import hil_bench

TABLE = """name: two
steps:
  - {number: 1, wind_m_s: 1.5, hs_m: 0.1, tp_s: 3.5, current_m_s: 0.25}
  - {number: 2, wind_m_s: 60.0, hs_m: 16.0, tp_s: 14.0, current_m_s: 3.0}
"""

pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="chromium is not installed (Debian: apt-get install -y chromium)"
)


@pytest.mark.slow
def test_the_page_loads_draws_its_figures_and_its_links_resolve(tmp_path):
    qs = tmp_path / "qs"
    r = hil_bench("capability", "--headings-step", "30", "--out", str(qs))
    assert r.returncode == 0, r.stderr
    table = tmp_path / "two.yaml"
    table.write_text(TABLE)
    td = tmp_path / "td"
    r = hil_bench(
        "capability", "--method", "time-domain", "--table", str(table), "--headings-step",
        "180", "--cases", "intact", "--duration-s", "30", "--preroll-s", "20",
        "--scheduler", "serial", "--out", str(td), "--overlay", str(qs / "capability.json"),
        timeout=900,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    page = td / "capability.html"
    dom, console = load_page(page, tmp_path / "profile")
    assert console == [], console
    sizes = json.loads(
        re.search(r'data-figure-sizes="([^"]*)"', dom).group(1).replace("&quot;", '"')
    )
    assert len(sizes) == 2 and all(w > 200 and h > 200 for w, h in sizes), sizes
    links = re.findall(r'(?:xlink:)?href="([^"#]+)"', dom)
    reports = [x for x in links if x.endswith("report.html")]
    # per heading (2): a link in the table and a point in each of the two plots
    assert len(reports) == 2 * 3, links
    for link in links:
        target = (page.parent / urllib.parse.unquote(link)).resolve()
        assert target.is_file(), link
    doc = json.loads((td / "capability.json").read_text())
    limits = {r["folder"] for r in doc["runs"] if r["step"] == 1}
    assert {str(Path(x).parent) for x in reports} == limits
    # both methods are on the page: the quasi-static study's table too
    assert "quasi-static, optimal" in dom and "time-domain, regulator" in dom
