"""Measurement handling: reference voting, rejection and low-pass filtering.

Mirrors ``FB_RefCheck``, ``FB_PosRefs``, ``FB_Gyros``, ``FB_WindSensor`` and
``FB_LowPass2`` in ``plc/st``.
"""

from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi


WRAP_LIMIT_RAD = 1.0e6
"""Beyond this (or not finite) a value is no angle and ``wrap_pi`` leaves it as it is."""

REAL_INF_FROM = 2.0**128 - 2.0**103
"""Magnitude from which a float rounds to an infinite REAL (float32 max plus half an ulp)."""


def real_finite(x: float) -> bool:
    """Whether ``x`` is a finite number as a REAL holds it; the ST's ``FC_IsFinite``.

    NaN fails the comparison (every comparison with NaN is false), and so does every
    value that float32 rounding makes infinite.
    """
    return abs(x) < REAL_INF_FROM


def wrap_pi(a: float) -> float:
    """Wrap to [−π, π) by whole turns; the ST's ``FC_WrapPi``.

    Many turns come off at once; beyond :data:`WRAP_LIMIT_RAD`, infinite or NaN, the
    value comes back unchanged (a loop of turns would never end on it).
    """
    if not abs(a) <= WRAP_LIMIT_RAD:
        return a
    if abs(a) > 2.0 * TWO_PI:
        a -= TWO_PI * round(a / TWO_PI)
    while a >= math.pi:
        a -= TWO_PI
    while a < -math.pi:
        a += TWO_PI
    return a


class RefCheck:
    """Health of one redundant reference: flag, number, freeze, jump, recovery (``FB_RefCheck``).

    A reference is *usable* when its flag is good, its values are finite, its value
    changed within the freeze time, and its last change was no bigger than the jump
    limit; once rejected it comes back only after the recovery time of good behaviour.
    A scan whose values are NaN or infinite is a gap: the last finite values are
    kept and the gap is timed like a held value, so that the jump test on return
    measures against them. Times are counted in scans, so that the ST and this
    reference decide on the same scan.
    """

    def __init__(self) -> None:
        self.last1 = 0.0
        self.last2 = 0.0
        self.still_n = 0
        self.good_n = 0
        self.jumped = False
        self.usable = False
        self.rejected = False
        self.started = False

    def update(
        self, good: bool, v1: float, v2: float, rate1: float, rate2: float, angular: bool,
        jump: float, freeze_n: int, recover_n: int, dt: float,
    ) -> bool:  # fmt: skip
        """Feed the new values; returns whether the reference is usable.

        A change counts as a jump when it differs by more than ``jump`` from what the
        predicted rates (rate1, rate2 per second) explain since the last change.
        With ``angular``, v1 is an angle in degrees and its change is taken on the
        circle.
        """
        finite = real_finite(v1) and real_finite(v2)
        if not finite or (self.started and v1 == self.last1 and v2 == self.last2):
            self.still_n = min(self.still_n + 1, 1_000_000)
        else:
            if self.started:
                span = (self.still_n + 1) * dt
                d1 = v1 - self.last1
                if angular and d1 > 180.0:
                    d1 -= 360.0
                elif angular and d1 < -180.0:
                    d1 += 360.0
                e1 = d1 - rate1 * span
                e2 = v2 - self.last2 - rate2 * span
                # not (<=): a prediction that is no number counts as a jump
                self.jumped = not math.sqrt(e1 * e1 + e2 * e2) <= jump
            self.still_n = 0
        if finite:
            self.started = True
            self.last1 = v1
            self.last2 = v2
        ok = good and finite and self.still_n < freeze_n and not self.jumped
        self.good_n = min(self.good_n + 1, 1_000_000) if ok else 0
        if not ok:
            self.rejected = True
        elif self.rejected and self.good_n >= recover_n:
            self.rejected = False
        self.usable = ok and not self.rejected
        return self.usable


def scans(seconds: float, cycle_s: float) -> int:
    """A duration in whole scans (nearest); the ST's ``REAL_TO_DINT(t / cycle)``."""
    return round(seconds / cycle_s)


class LowPass2:
    """Two cascaded first-order stages; velocity is (x1 − x2)/T (``FB_LowPass2``).

    Numbers only: an input that is not finite is not followed (the states hold), and
    states that a step takes beyond the REAL range start again at rest at the input;
    :attr:`fault` says so for the call.
    """

    def __init__(self) -> None:
        self.x1 = 0.0
        self.x2 = 0.0
        self.fault = False

    def reset(self, value: float) -> None:
        """Start at rest at ``value`` (a value that is not finite is not taken)."""
        self.fault = not real_finite(value)
        if not self.fault:
            self.x1 = value
            self.x2 = value

    def update(self, u: float, a: float, wrap: bool = False) -> float:
        """One step with gain a = 1 − exp(−dt/T); returns the turn taken off (rad).

        With ``wrap`` (a heading), both states are moved by a whole turn when the
        output leaves [−π, π), and that shift is returned.
        """
        self.fault = not real_finite(u)
        if self.fault:
            return 0.0
        self.x1 = self.x1 + a * (u - self.x1)
        self.x2 = self.x2 + a * (self.x1 - self.x2)
        if not (real_finite(self.x1) and real_finite(self.x2)):
            self.fault = True
            self.x1 = u
            self.x2 = u
        shift = 0.0
        if wrap and self.x2 >= math.pi:
            shift = TWO_PI
        elif wrap and self.x2 < -math.pi:
            shift = -TWO_PI
        self.x1 = self.x1 - shift
        self.x2 = self.x2 - shift
        return shift


class PositionReferences:
    """Two DGNSS: lever-arm correction, rejection, averaging (``FB_PosRefs``)."""

    def __init__(self) -> None:
        self.checks = (RefCheck(), RefCheck())
        self.north = 0.0
        self.east = 0.0
        self.valid = False
        self.disagree = False

    def update(self, meas, psi: float, pred_n: float, pred_e: float, vel_n: float, vel_e: float, p):
        """``meas``: ((north, east, quality), (north, east, quality)) in m; velocity in m/s."""
        c = math.cos(psi)
        s = math.sin(psi)
        n = [0.0, 0.0]
        e = [0.0, 0.0]
        use = [False, False]
        for i in range(2):
            ax, ay = p.antenna_m[i]
            n[i] = meas[i][0] - (c * ax - s * ay)
            e[i] = meas[i][1] - (s * ax + c * ay)
            use[i] = self.checks[i].update(
                meas[i][2] >= p.pos_min_quality, meas[i][0], meas[i][1], vel_n, vel_e, False,
                p.pos_jump_m, scans(p.pos_freeze_s, p.cycle_s), scans(p.pos_recover_s, p.cycle_s),
                p.cycle_s,
            )  # fmt: skip
        self.disagree = (
            use[0] and use[1] and math.hypot(n[0] - n[1], e[0] - e[1]) > p.pos_disagree_m
        )
        if use[0] and use[1] and not self.disagree:
            self.north = 0.5 * (n[0] + n[1])
            self.east = 0.5 * (e[0] + e[1])
        elif use[0] and use[1]:  # disagreeing: take the one nearer the prediction
            k = 0 if math.hypot(n[0] - pred_n, e[0] - pred_e) <= math.hypot(
                n[1] - pred_n, e[1] - pred_e
            ) else 1  # fmt: skip
            self.north = n[k]
            self.east = e[k]
        elif use[0] or use[1]:
            k = 0 if use[0] else 1
            self.north = n[k]
            self.east = e[k]
        self.valid = use[0] or use[1]


class Gyros:
    """Two gyros: rejection and averaging on the circle (``FB_Gyros``)."""

    def __init__(self) -> None:
        self.checks = (RefCheck(), RefCheck())
        self.heading = 0.0
        self.valid = False
        self.disagree = False

    def update(self, meas, pred: float, rate: float, p) -> None:
        """``meas``: ((heading_deg, valid), (heading_deg, valid)); rate in rad/s; out in rad."""
        h = [math.radians(meas[0][0]), math.radians(meas[1][0])]
        use = [False, False]
        for i in range(2):
            use[i] = self.checks[i].update(
                meas[i][1], meas[i][0], 0.0, math.degrees(rate), 0.0, True, p.gyro_jump_deg,
                scans(p.gyro_freeze_s, p.cycle_s), scans(p.gyro_recover_s, p.cycle_s), p.cycle_s,
            )  # fmt: skip
        diff = wrap_pi(h[1] - h[0])
        self.disagree = use[0] and use[1] and abs(diff) > math.radians(p.gyro_disagree_deg)
        if use[0] and use[1] and not self.disagree:
            self.heading = wrap_pi(h[0] + 0.5 * diff)
        elif use[0] and use[1]:
            k = 0 if abs(wrap_pi(h[0] - pred)) <= abs(wrap_pi(h[1] - pred)) else 1
            self.heading = wrap_pi(h[k])
        elif use[0] or use[1]:
            self.heading = wrap_pi(h[0] if use[0] else h[1])
        self.valid = use[0] or use[1]


class WindSensor:
    """Anemometer check and mean-wind filter on the wind vector (``FB_WindSensor``).

    A filtered wind that a step takes beyond the REAL range starts again at calm,
    with :attr:`fault` for the call.
    """

    def __init__(self) -> None:
        self.check = RefCheck()
        self.u = 0.0
        self.v = 0.0
        self.valid = False
        self.fault = False

    def update(self, speed: float, from_rel_deg: float, good: bool, p) -> None:
        """Filter the relative wind as a vector; hold it while the sensor is unusable."""
        self.valid = self.check.update(
            good, speed, from_rel_deg, 0.0, 0.0, False, 1.0e6, scans(p.wind_freeze_s, p.cycle_s),
            scans(p.gyro_recover_s, p.cycle_s), p.cycle_s,
        )  # fmt: skip
        if self.valid:
            a = 1.0 - math.exp(-p.cycle_s / p.wind_filter_t_s)
            g = math.radians(from_rel_deg)
            self.u = self.u + a * (speed * math.cos(g) - self.u)
            self.v = self.v + a * (speed * math.sin(g) - self.v)
        self.fault = not (real_finite(self.u) and real_finite(self.v))
        if self.fault:
            self.u = 0.0
            self.v = 0.0
