"""The JUnit cases of a regression: one per scenario and check, and one per capability case.

The checks of a scenario are ``verdict`` (a failure when a seed's verdict regressed),
``cost`` (a failure when NEW's scans overrun the task where BASE's did not) and
``behaviour`` (passes either way; its output says whether the outputs were bit for bit
the same, or where they first diverged). A run that broke is an error of every check of
its scenario.
"""

from __future__ import annotations

from hil_bench.junit import CaseResult

CHECKS = ("behaviour", "verdict", "cost")


def junit_cases(doc: dict, target: str, broken: dict[str, str]) -> list[CaseResult]:
    """The cases of the regress.json document ``doc``; ``broken`` maps a scenario's name to
    what broke in its runs (its scenario is not in ``doc``)."""
    cases = [CaseResult(f"{name} {check}", "", target, "BROKEN", 0.0, why)
             for name, why in broken.items() for check in CHECKS]  # fmt: skip
    for s in doc["scenarios"]:
        name, source = s["name"], s["source"]
        first = next((d for d in s["divergences"] if d is not None), None)
        said = ("bit for bit the same" if first is None
                else f"outputs diverge at t = {first['t_s']:g} s in {first['tag']}")  # fmt: skip
        cases.append(CaseResult(f"{name} behaviour", source, target, "PASS", 0.0, said))
        regressed = [v for v in s["verdicts"] if v["change"] == "regression"]
        message = "; ".join(f"{v['base']} -> {v['new']}" for v in s["verdicts"])
        cases.append(CaseResult(f"{name} verdict", source, target,
                                "FAIL" if regressed else "PASS", 0.0, message))  # fmt: skip
        c = s["cost"]
        cost = (f"scan time max {c['base']['plc_cycle_max_ms']} -> "
                f"{c['new']['plc_cycle_max_ms']} ms, overruns {c['base']['plc_overruns']} -> "
                f"{c['new']['plc_overruns']}")  # fmt: skip
        cases.append(CaseResult(f"{name} cost", source, target,
                                "FAIL" if c["regression"] else "PASS", 0.0, cost))  # fmt: skip
    cap = doc.get("capability")
    if cap:
        for case in cap["base"]["cases"]:
            drops = [c for c in cap["changes"] if c["case"] == case and c["regression"]]
            text = ", ".join(f"{c['heading_deg']:g}° {c['base_number']} -> {c['new_number']}"
                             for c in drops)  # fmt: skip
            cases.append(CaseResult(f"capability {case}", "", cap["method"],
                                    "FAIL" if drops else "PASS", 0.0, text))  # fmt: skip
    return cases
