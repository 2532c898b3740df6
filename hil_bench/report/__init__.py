"""The paper's figures and the verdict of a run as one self-contained HTML page, and the
SIL-against-HIL overlay of several runs.

``write_report(read_run(folder), folder)`` writes ``report.html``;
``write_comparison(runs, path)`` writes ``compare.html``; ``metric_differences(runs)``
gives the rows ``hil-bench compare`` prints.
"""

from hil_bench.report.metrics import MetricRow, metric_differences
from hil_bench.report.pages import FIGURES, write_comparison, write_report

__all__ = ["FIGURES", "MetricRow", "metric_differences", "write_comparison", "write_report"]
