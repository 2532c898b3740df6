"""Force allocation (FAL, Eqs. 3–6) and thrust allocation (TAL, combinator curves).

Mirrors ``FB_FAL`` and ``FB_TAL`` in ``plc/st``. Forces in kN, moments in kN·m,
positions in m. Thrust acts on the hull; an azimuth's angle is the direction of
its thrust, from the bow, positive to starboard.

Configurations (``config``):

1. (6a) port azimuth along x, starboard azimuth across: sway to port at the stern;
2. (6b) port azimuth across, starboard azimuth along x: sway to starboard;
3. (6c) both along x;
4. only the port azimuth is ready: it steers freely (X and Y), with the tunnels;
5. only the starboard azimuth is ready, likewise;
6. no tunnel is ready: both azimuths steer, sharing sway equally;
7. one azimuth alone: it gives X and Y, the yaw moment is not controlled;
8. tunnels alone: Y and N (two tunnels) or Y (one); X is not controlled;
0. nothing is ready: no thrust.

Degraded mode (4–8, and 0) raises the allocation alarm. The paper's switching
(1–3) needs both azimuths and at least one tunnel; when a tunnel is lost the
equivalent bow thruster moves to the remaining one.
"""

from __future__ import annotations

import math

from plc.reference.control import interp, limit
from plc.reference.measurement import real_finite, scans


def solve3(
    a: list[list[float]], b: tuple[float, float, float]
) -> tuple[float, float, float] | None:
    """Cramer's rule for a 3×3 system; None when singular (``FC_Solve3``)."""
    det = (
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    )
    if abs(det) < 1e-6:
        return None
    x0 = (
        b[0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (b[1] * a[2][2] - a[1][2] * b[2])
        + a[0][2] * (b[1] * a[2][1] - a[1][1] * b[2])
    ) / det
    x1 = (
        a[0][0] * (b[1] * a[2][2] - a[1][2] * b[2])
        - b[0] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * b[2] - b[1] * a[2][0])
    ) / det
    x2 = (
        a[0][0] * (a[1][1] * b[2] - b[1] * a[2][1])
        - a[0][1] * (a[1][0] * b[2] - b[1] * a[2][0])
        + b[0] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    ) / det
    return x0, x1, x2


class ForceAllocation:
    """Switching allocation with hysteresis, degraded modes and saturation (``FB_FAL``)."""

    def __init__(self) -> None:
        self.config = 3
        self.dwell_n = 0
        self.angle = [0.0, 0.0]  # last azimuth angle set-points (rad)
        self.az_thrust = [0.0, 0.0]
        self.bt_thrust = [0.0, 0.0]
        self.fault = False
        """A share, thrust component or tunnel split was not a finite REAL this call."""
        self.saturated = False
        self.degraded = False
        self.achieved = (0.0, 0.0, 0.0)

    def _switch(self, tau, x_bt: float, p) -> int:
        """Eq. (6) with the margin a on entering and leaving, and a minimum dwell."""
        a = p.hysteresis_knm
        d = x_bt * tau[1] - tau[2]
        s = abs(p.az_xy_m[0][1] * tau[0])
        if d < -a and s <= abs(d) - a:
            cand = 1
        elif d >= a and s <= abs(d) - a:
            cand = 2
        else:
            cand = 3
        keep = False
        if self.config == 1:
            keep = d < 0.0 and s <= abs(d) + a
        elif self.config == 2:
            keep = d > 0.0 and s <= abs(d) + a
        elif self.config == 3:
            keep = cand == 3
        if self.dwell_n < scans(p.min_dwell_s, p.cycle_s) or keep:
            return self.config
        return cand

    def update(self, tau, ready, angle_fb, p) -> None:
        """Allocate τ_R (kN, kN, kN·m) over the ready thrusters.

        ``ready`` is (az_ps, az_sb, bt1, bt2); ``angle_fb`` the azimuths' angles (rad).
        """
        caps = [p.bt_max_kn[k] if ready[2 + k] else 0.0 for k in range(2)]
        cap_bt = caps[0] + caps[1]
        x_bt = (p.bt_x_m[0] * caps[0] + p.bt_x_m[1] * caps[1]) / cap_bt if cap_bt > 0 else 0.0
        az_ok = (ready[0], ready[1])
        if az_ok[0] and az_ok[1] and cap_bt > 0.0:
            if self.config > 3 or self.config == 0:
                self.config = 3
                self.dwell_n = 0
            new = self._switch(tau, x_bt, p)
        elif cap_bt > 0.0 and (az_ok[0] or az_ok[1]):
            new = 4 if az_ok[0] else 5
        elif az_ok[0] and az_ok[1]:
            new = 6
        elif az_ok[0] or az_ok[1]:
            new = 7
        elif cap_bt > 0.0:
            new = 8
        else:
            new = 0
        if new != self.config:
            self.config = new
            self.dwell_n = 0
        else:
            self.dwell_n = min(self.dwell_n + 1, 1_000_000)
        self.degraded = self.config > 3 or self.config == 0
        fx, fy, t_bt = self._distribute(tau, 1.0, x_bt, az_ok, p)
        self.saturated = not self._within(fx, fy, t_bt, cap_bt, p)
        if self.saturated and self.config <= 6:
            fx, fy, t_bt = self._heading_first(tau, fx, fy, t_bt, x_bt, az_ok, cap_bt, p)
        self.fault = not all(real_finite(v) for v in (*fx, *fy, t_bt))
        if self.fault:  # a demand the thrusters' arithmetic cannot hold: none
            fx, fy, t_bt = [0.0, 0.0], [0.0, 0.0], 0.0
        for k in range(2):
            mag = math.hypot(fx[k], fy[k])
            if mag > p.reverse_band_kn and real_finite(mag):  # the kept angle stays a number
                self.angle[k] = math.atan2(fy[k], fx[k])
                thrust = mag
            else:  # small demand: keep the angle, push only along it
                thrust = max(0.0, fx[k] * math.cos(self.angle[k]) + fy[k] * math.sin(self.angle[k]))
            thrust = min(thrust, p.az_max_kn[k])
            err = self.angle[k] - angle_fb[k]
            self.az_thrust[k] = thrust * max(0.0, math.cos(err)) if az_ok[k] else 0.0
        split = self._split_bow(tau, t_bt, caps, cap_bt, p)
        over = max(abs(split[k]) / p.bt_max_kn[k] for k in range(2))
        if over > 1.0:  # tunnels alone: scale both, so that Y and N keep their signs
            self.saturated = True
            split = (split[0] / over, split[1] / over)
        for k in range(2):
            if not real_finite(split[k]):  # a split that is no number: no tunnel thrust
                self.fault = True
                self.bt_thrust[k] = 0.0
            else:
                t = limit(-p.bt_max_kn[k], split[k], p.bt_max_kn[k])
                self.bt_thrust[k] = t if ready[2 + k] else 0.0
        self._achieved(p)

    def _distribute(self, tau, share: float, x_bt: float, az_ok, p):
        """Unsaturated thrust components for (share·X, share·Y, N) in the present configuration."""
        b = (share * tau[0], share * tau[1], tau[2])
        fx = [0.0, 0.0]
        fy = [0.0, 0.0]
        t_bt = 0.0
        (xp, yp), (xs, ys) = p.az_xy_m
        cols = {
            1: ([1.0, 0.0, -yp], [0.0, 1.0, xs], [0.0, 1.0, x_bt]),
            2: ([0.0, 1.0, xp], [1.0, 0.0, -ys], [0.0, 1.0, x_bt]),
            3: ([1.0, 0.0, -yp], [1.0, 0.0, -ys], [0.0, 1.0, x_bt]),
            4: ([1.0, 0.0, -yp], [0.0, 1.0, xp], [0.0, 1.0, x_bt]),
            5: ([1.0, 0.0, -ys], [0.0, 1.0, xs], [0.0, 1.0, x_bt]),
            6: ([1.0, 0.0, -yp], [1.0, 0.0, -ys], [0.0, 2.0, xp + xs]),
        }.get(self.config)
        if cols is not None:
            a = [[cols[j][i] for j in range(3)] for i in range(3)]
            u = solve3(a, b)
            if u is None:
                u = (0.0, 0.0, 0.0)
            if self.config == 1:
                fx[0], fy[1], t_bt = u
            elif self.config == 2:
                fy[0], fx[1], t_bt = u
            elif self.config == 3:
                fx[0], fx[1], t_bt = u
            elif self.config == 4:
                fx[0], fy[0], t_bt = u
            elif self.config == 5:
                fx[1], fy[1], t_bt = u
            else:
                fx[0], fx[1], fy[0] = u
                fy[1] = fy[0]
        elif self.config == 7:
            k = 0 if az_ok[0] else 1
            fx[k] = b[0]
            fy[k] = b[1]
        elif self.config == 8:
            t_bt = b[1]
        return fx, fy, t_bt

    def _heading_first(self, tau, fx, fy, t_bt, x_bt, az_ok, cap_bt, p):
        """Keep N and scale X and Y by the largest share s in [0, 1] that fits.

        The solution is linear in s, u(s) = u(0) + s·(u(1) − u(0)), so each
        thruster's limit gives s in closed form (a line for the tunnels, a
        quadratic for an azimuth's thrust circle); s is the smallest of them.
        """
        gx, gy, g_bt = self._distribute(tau, 0.0, x_bt, az_ok, p)
        share = 1.0
        d_bt = t_bt - g_bt
        if abs(g_bt) > cap_bt:
            share = 0.0
        elif d_bt != 0.0:
            bound = cap_bt if d_bt > 0.0 else -cap_bt
            share = _least(share, (bound - g_bt) / d_bt)
        for k in range(2):
            dx = fx[k] - gx[k]
            dy = fy[k] - gy[k]
            qa = dx * dx + dy * dy
            qb = 2.0 * (gx[k] * dx + gy[k] * dy)
            qc = gx[k] * gx[k] + gy[k] * gy[k] - p.az_max_kn[k] * p.az_max_kn[k]
            if qc > 0.0:
                share = 0.0
            elif qa > 0.0:
                share = _least(share, (-qb + math.sqrt(qb * qb - 4.0 * qa * qc)) / (2.0 * qa))
        share = max(0.0, share)
        return (
            [gx[k] + share * (fx[k] - gx[k]) for k in range(2)],
            [gy[k] + share * (fy[k] - gy[k]) for k in range(2)],
            g_bt + share * d_bt,
        )

    @staticmethod
    def _within(fx, fy, t_bt, cap_bt, p) -> bool:
        """Whether every thruster can give its share (tunnels share by capacity)."""
        for k in range(2):
            if math.hypot(fx[k], fy[k]) > p.az_max_kn[k]:
                return False
        return abs(t_bt) <= cap_bt

    def _split_bow(self, tau, t_bt, caps, cap_bt, p) -> tuple[float, float]:
        """The equivalent bow thrust back over the tunnels, by capacity (kN).

        Tunnels alone (configuration 8) with both ready give Y and N together.
        """
        if cap_bt <= 0.0:
            return 0.0, 0.0
        if self.config == 8 and caps[0] > 0.0 and caps[1] > 0.0:
            x1, x2 = p.bt_x_m
            t1 = (tau[2] - x2 * tau[1]) / (x1 - x2)
            return t1, tau[1] - t1
        return t_bt * caps[0] / cap_bt, t_bt * caps[1] / cap_bt

    def _achieved(self, p) -> None:
        """Body loads (kN, kN, kN·m) the set thrusts give, for the moving average."""
        (xp, yp), (xs, ys) = p.az_xy_m
        gx = [self.az_thrust[k] * math.cos(self.angle[k]) for k in range(2)]
        gy = [self.az_thrust[k] * math.sin(self.angle[k]) for k in range(2)]
        bt = self.bt_thrust
        self.achieved = (
            gx[0] + gx[1],
            gy[0] + gy[1] + bt[0] + bt[1],
            xp * gy[0] - yp * gx[0] + xs * gy[1] - ys * gx[1]
            + p.bt_x_m[0] * bt[0] + p.bt_x_m[1] * bt[1],
        )  # fmt: skip


def _least(share: float, candidate: float) -> float:
    """The smaller share; a candidate that is NaN is no share (0), as ``FB_FAL`` has it."""
    return min(share, candidate) if candidate == candidate else 0.0


def thrust_to_setpoints(fal: ForceAllocation, p) -> tuple[float, float, float, float, float, float]:
    """TAL: (ps rpm, ps angle deg, sb rpm, sb angle deg, bt1 pitch %, bt2 pitch %)."""
    return (
        interp(fal.az_thrust[0], p.az_curve_kn, p.az_curve_rpm),
        math.degrees(fal.angle[0]),
        interp(fal.az_thrust[1], p.az_curve_kn, p.az_curve_rpm),
        math.degrees(fal.angle[1]),
        interp(fal.bt_thrust[0], p.bt_curve_kn, p.bt_curve_pct),
        interp(fal.bt_thrust[1], p.bt_curve_kn, p.bt_curve_pct),
    )
