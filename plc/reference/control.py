"""Controller, Eq. (2): reference filter, PD, moving-average estimate, wind feed-forward.

Mirrors ``FB_RefFilter``, ``FB_MovingAverage``, ``FB_WindFF`` and the PD part of
``DP_MAIN`` in ``plc/st``. Forces in kN, moments in kN·m.
"""

from __future__ import annotations

import math

from plc.reference.measurement import real_finite, wrap_pi


def interp(x: float, xs: tuple[float, ...], ys: tuple[float, ...]) -> float:
    """Linear interpolation in a table, clamped at its ends (``FC_Interp``)."""
    n = len(xs)
    if x <= xs[0]:
        return ys[0]
    for k in range(1, n):
        if x <= xs[k]:
            return ys[k - 1] + (ys[k] - ys[k - 1]) * (x - xs[k - 1]) / (xs[k] - xs[k - 1])
    return ys[n - 1]


def limit(lo: float, x: float, hi: float) -> float:
    """IEC LIMIT(MN, IN, MX)."""
    return min(max(x, lo), hi)


class ReferenceFilter:
    """Critically damped second-order reference with speed limits (``FB_RefFilter``).

    State: desired north, east (m), heading (rad) and their rates. A step that
    leaves the REAL range (a velocity or position that is not finite) starts the
    reference again at rest at the start pose, with :attr:`fault` for the call:
    what the speed limit makes of a NaN is never kept.
    """

    def __init__(self) -> None:
        self.pos = [0.0, 0.0, 0.0]
        self.vel = [0.0, 0.0, 0.0]
        self.start = (0.0, 0.0, 0.0)
        self.fault = False

    def reset(self, north: float, east: float, psi: float) -> None:
        """Start at rest at the given pose."""
        self.start = (north, east, psi)
        self.pos = [north, east, psi]
        self.vel = [0.0, 0.0, 0.0]
        self.fault = False

    def update(
        self, sp_n: float, sp_e: float, sp_psi: float, p,
        start: tuple[float, float, float] | None = None,
    ) -> None:  # fmt: skip
        """Move toward the set-point (m, m, rad) by one cycle.

        ``start`` (m, m, rad), as the FB's ``arStart`` input: where to restart after a
        fault; without it the last one given (or the last reset pose) stands.
        """
        if start is not None:
            self.start = start
        self.fault = False
        w = 2.0 * math.pi / p.ref_period_s
        dt = p.cycle_s
        err = (sp_n - self.pos[0], sp_e - self.pos[1], wrap_pi(sp_psi - self.pos[2]))
        vmax = (p.ref_max_speed_m_s, p.ref_max_speed_m_s, math.radians(p.ref_max_yaw_rate_deg_s))
        for k in range(3):
            acc = w * w * err[k] - 2.0 * w * self.vel[k]
            vel = self.vel[k] + acc * dt
            self.fault = self.fault or not real_finite(vel)
            self.vel[k] = limit(-vmax[k], vel, vmax[k])
            self.pos[k] = self.pos[k] + self.vel[k] * dt
            self.fault = self.fault or not real_finite(self.pos[k])
        if self.fault:
            self.pos = list(self.start)
            self.vel = [0.0, 0.0, 0.0]
        self.pos[2] = wrap_pi(self.pos[2])


class MovingAverage:
    """τ̄_PD: mean over the window of the forces asked for, in bins (``FB_MovingAverage``).

    Each bin averages ``average_bin_s`` of samples; the estimate is the sum of the
    last N completed bins over N (history starts at zero), kept in double
    precision, and limited to what the thrusters can give. A sample that is not a
    finite REAL counts as zero, with :attr:`fault` for the call.
    """

    MAX_BINS = 600

    def __init__(self) -> None:
        self.bins = [[0.0, 0.0, 0.0] for _ in range(self.MAX_BINS)]
        self.acc = [0.0, 0.0, 0.0]
        self.total = [0.0, 0.0, 0.0]
        self.out = [0.0, 0.0, 0.0]
        self.count = 0
        self.head = 0
        self.clear = True
        self.fault = False

    def reset(self) -> None:
        """Forget the history (at once if it is already clear)."""
        if not self.clear:
            self.__init__()

    def update(self, sample: tuple[float, float, float], p) -> None:
        """Add one scan's sample (kN, kN, kN·m)."""
        self.clear = False
        self.fault = False
        per_bin = max(1, round(p.average_bin_s / p.cycle_s))
        n_bins = min(self.MAX_BINS, max(1, round(p.average_window_s / p.average_bin_s)))
        for k in range(3):
            if real_finite(sample[k]):
                self.acc[k] = self.acc[k] + sample[k]
            else:
                self.fault = True
        self.count += 1
        if self.count >= per_bin:
            for k in range(3):
                mean = self.acc[k] / per_bin
                self.total[k] = self.total[k] + mean - self.bins[self.head][k]
                self.bins[self.head][k] = mean
                self.acc[k] = 0.0
            self.count = 0
            self.head = (self.head + 1) % n_bins
            for k in range(3):
                self.out[k] = limit(-p.average_limit[k], self.total[k] / n_bins, p.average_limit[k])


def wind_feedforward(u: float, v: float, p) -> tuple[float, float, float]:
    """τ_W (kN, kN, kN·m): minus the wind load of the filtered relative wind (``FB_WindFF``).

    (u, v) is the filtered relative wind vector: speed times cos and sin of the
    direction it comes from, relative to the bow. A load that is not finite (a
    wind beyond the REAL range, or not a number) gives no feed-forward: see
    :func:`wind_feedforward_checked`.
    """
    speed = math.hypot(u, v)
    if speed < 1e-3:
        return 0.0, 0.0, 0.0
    ang = math.degrees(math.atan2(abs(v), u))  # 0..180, from-direction off the bow
    side = 1.0 if v >= 0.0 else -1.0
    q_kn = 0.5 * p.rho_air * speed * speed / 1000.0
    g = p.wind_ff_gain
    return (
        -g * q_kn * interp(ang, p.wind_deg, p.wind_x_m2),
        -g * q_kn * side * interp(ang, p.wind_deg, p.wind_y_m2),
        -g * q_kn * side * interp(ang, p.wind_deg, p.wind_n_m3),
    )


def wind_feedforward_checked(u: float, v: float, p) -> tuple[tuple[float, float, float], bool]:
    """:func:`wind_feedforward` with ``FB_WindFF``'s guard: (τ_W, fault).

    A load that is not a finite REAL gives no feed-forward (zeros), and ``fault``.
    """
    tau = wind_feedforward(u, v, p)
    if all(real_finite(x) for x in tau):
        return tau, False
    return (0.0, 0.0, 0.0), True
