"""The ``criteria`` section of a scenario: the DP design criteria a run is graded against."""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass

from dpkit.yamlfile import Section
from plc.tags import FROM_PLC, Tag

SETTLE_S = 300.0
HEADING_LIMIT_DEG = 15.0
EXPECTS = ("pass", "fail")
_ALARM = re.compile(r"\.xAlm(\w+)$")


def alarm_tags(tags: list[Tag]) -> dict[str, str]:
    """Alarm name (lower case, e.g. ``posref1``) to its output tag (``GVL_IO.xAlmPosRef1``)."""
    out = {}
    for t in tags:
        m = _ALARM.search(t.tag)
        if m and t.direction == FROM_PLC:
            out[m.group(1).lower()] = t.tag
    return out


@dataclass(frozen=True)
class Criteria:
    """What a run must show after its settling time.

    Attributes
    ----------
    settle_s : float
        Time before position and heading are graded (s).
    position_max_m, position_p95_m : float
        Limits of the true low-frequency position error (m); Lpp/4 by default.
    heading_max_deg : float
        Limit of the heading error (deg).
    thrusters_within_limits : bool
        Set-points within each thruster's range, and no generator loaded beyond its rating.
    no_watchdog_trip : bool
        Neither the PLC's comms watchdog alarm nor a task stop at any time.
    expected_alarms : tuple of str
        Alarms (names as in :func:`alarm_tags`) the faults must raise.
    expect : str
        ``pass``, or ``fail`` where the design predicts station keeping is lost
        (a single failure beyond the vessel's capability); the alarms must still come.
    valid_commands : bool
        No set-point from the PLC was NaN or infinite (the bench holds the last good one).
    plc_link_held : bool
        A network PLC was never lost: no run of missed exchanges beyond the link's
        tolerance (its commands were then not applied).
    """

    settle_s: float
    position_max_m: float
    position_p95_m: float
    heading_max_deg: float
    thrusters_within_limits: bool
    no_watchdog_trip: bool
    expected_alarms: tuple[str, ...]
    expect: str
    valid_commands: bool = True
    plc_link_held: bool = True

    def to_dict(self) -> dict:
        """As plain data, for ``run.json``."""
        out = asdict(self)
        out["expected_alarms"] = list(self.expected_alarms)
        return out


def read_criteria(s: Section, duration_s: float, lpp_m: float, alarms: dict[str, str]) -> Criteria:
    """Read the ``criteria`` section, filling in the defaults.

    Raises
    ------
    ParameterError
        Naming the file, line and key of a bad value.
    """
    settle = s.number("settle_s", min(SETTLE_S, 0.5 * duration_s), min_value=0.0)
    if settle >= duration_s:
        raise s.error("settle_s", f"{settle:g} s leaves nothing of a {duration_s:g} s run to grade")
    expected = s.raw("expected_alarms", [])
    if not isinstance(expected, list) or not all(isinstance(a, str) for a in expected):
        raise s.error("expected_alarms", f"expected a list of alarm names, got {expected!r}")
    for name in expected:
        if name.lower() not in alarms:
            raise s.error(
                "expected_alarms",
                f"no alarm {name!r} in the tag file; alarms are {', '.join(sorted(alarms))}",
            )
    criteria = Criteria(
        settle_s=settle,
        position_max_m=s.number("position_max_m", lpp_m / 4.0, positive=True),
        position_p95_m=s.number("position_p95_m", lpp_m / 4.0, positive=True),
        heading_max_deg=s.number(
            "heading_max_deg", HEADING_LIMIT_DEG, positive=True, max_value=180.0
        ),
        thrusters_within_limits=s.flag("thrusters_within_limits", True),
        no_watchdog_trip=s.flag("no_watchdog_trip", True),
        expected_alarms=tuple(a.lower() for a in expected),
        expect=s.text("expect", "pass", choices=EXPECTS),
        valid_commands=s.flag("valid_commands", True),
        plc_link_held=s.flag("plc_link_held", True),
    )
    s.done()
    return criteria
