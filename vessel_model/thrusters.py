"""Azimuth and tunnel thrusters: drive dynamics, thrust and power from K_T/K_Q curves.

Azimuths carry a fixed-pitch propeller whose shaft speed n is set by an
electric motor; the steering angle α (direction of the thrust on the hull,
from the bow, positive to starboard) slews at a limited rate. Tunnels turn at
constant speed and vary their pitch p (fraction of full pitch, positive pushes
to starboard) at a limited rate.

Speed and pitch follow x' = clip((x_cmd − x)/T, ±rate), discretised exactly for
the lag part, so no sub-step is needed at any step size. Thrust is
ρK_T n²D⁴ and shaft power 2πρK_Q n³D⁵, with K_T and K_Q tabulated against
advance ratio J (azimuths) or pitch (tunnels). Electrical power is shaft power
over the drive efficiency; where it exceeds what the bus allows, speed (or
pitch) is phased back until it fits.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from vessel_model.power import PowerPlant, account_loads, share_power

if TYPE_CHECKING:
    from vessel_model.thruster_params import ThrusterParameters

AZIMUTH, TUNNEL = 0, 1

HOLD, ZERO = 0, 1
"""What a thruster does when commands stop: hold the last command, or go to zero."""


# columns of ThrusterSet.p
P_KIND, P_X, P_Y, P_D, P_NMAX, P_TN, P_NRATE, P_SLEW, P_TP, P_PRATE, P_PRATED, P_EFF, P_WAKE = (
    range(13)
)
# columns of ThrusterSet.s
S_N, S_ANGLE, S_PITCH, S_THRUST, S_POWER, S_DEMAND, S_LIMIT, S_READY, S_RUNNING = range(9)
# columns of ThrusterSet.cmd and ThrusterSet.fault
C_N, C_ANGLE, C_PITCH = range(3)
F_TRIP, F_STUCK_ANGLE, F_STUCK_PITCH = range(3)
THRUSTER_FAULTS = ("trip", "stuck_angle", "stuck_pitch")


class ThrusterSet:
    """All thrusters of a vessel, with their states, commands and faults.

    Attributes
    ----------
    cmd : ndarray, shape (n, 3)
        Set-points: shaft speed (rev/s), angle (rad), pitch fraction.
    s : ndarray, shape (n, 9)
        State: speed (rev/s), angle (rad), pitch, thrust (N), electrical power (W),
        demanded power (W), allowed power (W), ready (0/1), running (0/1).
    fault : ndarray of bool, shape (n, 3)
        Tripped, stuck angle, stuck pitch.
    force : ndarray, shape (3,)
        Total thruster load on the hull, body axes (N, N, N·m).
    """

    def __init__(self, params: list[ThrusterParameters], rho_kg_m3: float, plant: PowerPlant):
        self.params = params
        self.names = [t.name for t in params]
        self.rho = float(rho_kg_m3)
        self.plant = plant
        n = len(params)
        self.p = np.array(
            [
                [
                    AZIMUTH if t.kind == "azimuth" else TUNNEL, t.x_m, t.y_m, t.diameter_m,
                    t.max_speed_rps, t.speed_time_constant_s, t.speed_rate_rps_s,
                    t.slew_rate_rad_s, t.pitch_time_constant_s, t.pitch_rate_per_s,
                    t.rated_power_w, t.efficiency, t.wake_fraction,
                ]
                for t in params
            ]
        )  # fmt: skip
        width = max(t.curve_x.size for t in params)
        self.curve = np.zeros((n, 3, width))
        self.curve_len = np.array([t.curve_x.size for t in params], np.int64)
        for i, t in enumerate(params):
            m = t.curve_x.size
            self.curve[i, 0, :m], self.curve[i, 1, :m], self.curve[i, 2, :m] = (
                t.curve_x, t.curve_kt, t.curve_kq
            )  # fmt: skip
        self.bus = np.array([plant.bus_index(t.bus) for t in params], np.int64)
        self.loss_policy = np.array(
            [HOLD if t.on_command_loss == "hold" else ZERO for t in params], np.int64
        )
        self.cmd = np.zeros((n, 3))
        self.s = np.zeros((n, 9))
        self.fault = np.zeros((n, 3), np.bool_)
        self.command_lost = False
        self.force = np.zeros(3)
        self._demand = np.zeros(n)
        self._limit = np.zeros(n)
        self._power = np.zeros(n)
        self._scratch = np.zeros((3, len(plant.params.buses)))
        self.s[:, S_READY] = 1.0
        tunnels = self.p[:, P_KIND] == TUNNEL
        self.s[tunnels, S_N] = self.p[tunnels, P_NMAX]
        self.cmd[tunnels, C_N] = self.p[tunnels, P_NMAX]
        pl = plant
        self.kernel_args = (
            self.rho, self.p, self.curve, self.curve_len, self.cmd, self.fault, self.loss_policy,
            self.s, self.bus, pl.island, pl.gen_bus, pl.gen_rating_w, pl.gen_online,
            pl.consumer_w, pl.bus_load_w, pl.bus_available_w, pl.gen_load_w, self._demand,
            self._limit, self._power, self._scratch, self.force,
        )  # fmt: skip
        """What :func:`thruster_kernel` takes after the step, inflow and command loss: the
        parameters, commands, faults and states, the power plant's, and scratch."""

    def index(self, name: str) -> int:
        """Index of thruster ``name``."""
        return self.names.index(name)

    def step(self, dt_s: float, nu: np.ndarray, current_body: tuple[float, float]) -> None:
        """Advance drives and steering by ``dt_s``, limited by the power plant.

        Parameters
        ----------
        nu : ndarray, shape (3,)
            Hull velocity [u, v, r].
        current_body : tuple of float
            Current velocity in body axes (m/s), for the propeller inflow.
        """
        ur = nu[0] - current_body[0]
        vr = nu[1] - current_body[1]
        thruster_kernel(dt_s, ur, vr, nu[2], self.command_lost, *self.kernel_args)


@njit(cache=True, nogil=True)
def _lag_rate(x, target, dt, tc, rate):  # pragma: no cover - compiled
    """x moved toward ``target`` by a first-order lag ``tc`` and a rate limit."""
    dx = (1.0 - math.exp(-dt / tc)) * (target - x) if tc > 0.0 else target - x
    lim = rate * dt
    if rate > 0.0 and dx > lim:
        dx = lim
    elif rate > 0.0 and dx < -lim:
        dx = -lim
    return x + dx


@njit(cache=True, nogil=True)
def _slew(angle, target, dt, rate):  # pragma: no cover - compiled
    """Angle turned toward ``target`` the short way, at most ``rate·dt``; in [−π, π)."""
    err = (target - angle + math.pi) % (2.0 * math.pi) - math.pi
    lim = rate * dt
    if err > lim:
        err = lim
    elif err < -lim:
        err = -lim
    return (angle + err + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, nogil=True)
def _interp(x, xs, ys, m):  # pragma: no cover - compiled
    """Linear interpolation in a short table, clamped at its ends."""
    if x <= xs[0]:
        return ys[0]
    for k in range(1, m):
        if x <= xs[k]:
            w = (x - xs[k - 1]) / (xs[k] - xs[k - 1])
            return ys[k - 1] + w * (ys[k] - ys[k - 1])
    return ys[m - 1]


@njit(cache=True, nogil=True)
def _coefficients(i, x, curve, curve_len):  # pragma: no cover - compiled
    m = curve_len[i]
    return _interp(x, curve[i, 0], curve[i, 1], m), _interp(x, curve[i, 0], curve[i, 2], m)


@njit(cache=True, nogil=True)
def _thrust_power(i, ur, vr, r, rho, p, s, curve, curve_len):  # pragma: no cover - compiled
    """Thrust (N) and electrical power (W) of thruster ``i`` in its present state."""
    n = s[i, S_N]
    d = p[i, P_D]
    if p[i, P_KIND] == AZIMUTH:
        a = s[i, S_ANGLE]
        inflow = (ur - p[i, P_Y] * r) * math.cos(a) + (vr + p[i, P_X] * r) * math.sin(a)
        j = 0.0
        if n > 1e-6:
            j = max(0.0, (1.0 - p[i, P_WAKE]) * inflow / (n * d))
        kt, kq = _coefficients(i, j, curve, curve_len)
        kt = max(kt, 0.0)
    else:
        kt, kq = _coefficients(i, s[i, S_PITCH], curve, curve_len)
    an = abs(n)
    thrust = rho * kt * an * n * d**4
    power = 2.0 * math.pi * rho * kq * an**3 * d**5 / p[i, P_EFF]
    return thrust, power


@njit(cache=True, nogil=True)
def _fit_power(i, power, allowed, ur, vr, r, rho, p, s, curve, curve_len):  # pragma: no cover
    """Phase thruster ``i``, now drawing ``power`` (W), back until it is within ``allowed``."""
    for it in range(3):
        if it > 0:
            power = _thrust_power(i, ur, vr, r, rho, p, s, curve, curve_len)[1]
        if power <= allowed * (1.0 + 1e-9) or power <= 0.0:
            return
        ratio = max(allowed, 0.0) / power
        if p[i, P_KIND] == AZIMUTH:
            s[i, S_N] *= ratio ** (1.0 / 3.0)
            continue
        # tunnel at constant speed: cut pitch so that K_Q fits, if idle power fits
        n = s[i, S_N]
        kq_allowed = max(allowed, 0.0) * p[i, P_EFF] / (2.0 * math.pi * rho * n**3 * p[i, P_D] ** 5)
        m = curve_len[i]
        px = curve[i, 0]
        kq = curve[i, 2]
        k0 = _interp(0.0, px, kq, m)
        if kq_allowed <= k0:
            s[i, S_PITCH] = 0.0
            s[i, S_N] *= (kq_allowed / k0) ** (1.0 / 3.0)
            continue
        # |pitch| where K_Q(|p|) = kq_allowed, on the side of the present pitch
        sign = 1.0 if s[i, S_PITCH] >= 0.0 else -1.0
        lo = 0.0
        hi = abs(s[i, S_PITCH])
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if _interp(sign * mid, px, kq, m) > kq_allowed:
                hi = mid
            else:
                lo = mid
        s[i, S_PITCH] = sign * lo


@njit(cache=True, nogil=True)
def thruster_kernel(
    dt, ur, vr, r, lost, rho, p, curve, curve_len, cmd, fault, policy, s, bus, island,
    gen_bus, gen_rating, gen_online, consumer_w, bus_load, bus_avail, gen_load,
    demand, limit, power, scratch, force,
):  # pragma: no cover - compiled  # fmt: skip
    """One step of all thrusters; see :meth:`ThrusterSet.step`."""
    nt = p.shape[0]
    for i in range(nt):
        powered = False  # does any online generator feed this thruster's island?
        for g in range(gen_bus.shape[0]):
            if gen_online[g] and island[gen_bus[g]] == island[bus[i]]:
                powered = True
        if not powered:
            s[i, S_READY] = 0.0
        tripped = fault[i, F_TRIP]
        n_target = cmd[i, C_N]
        a_target = cmd[i, C_ANGLE]
        p_target = cmd[i, C_PITCH]
        if lost and policy[i] == ZERO:
            n_target = 0.0 if p[i, P_KIND] == AZIMUTH else n_target
            p_target = 0.0
        if p[i, P_KIND] == AZIMUTH:
            n_target = min(max(n_target, 0.0), p[i, P_NMAX])
        else:
            n_target = p[i, P_NMAX]
            p_target = min(max(p_target, -1.0), 1.0)
        if tripped or not powered:
            n_target = 0.0
        s[i, S_N] = _lag_rate(s[i, S_N], n_target, dt, p[i, P_TN], p[i, P_NRATE])
        if p[i, P_KIND] == AZIMUTH:
            if not fault[i, F_STUCK_ANGLE]:
                s[i, S_ANGLE] = _slew(s[i, S_ANGLE], a_target, dt, p[i, P_SLEW])
        elif not fault[i, F_STUCK_PITCH]:
            s[i, S_PITCH] = _lag_rate(s[i, S_PITCH], p_target, dt, p[i, P_TP], p[i, P_PRATE])
        demand[i] = _thrust_power(i, ur, vr, r, rho, p, s, curve, curve_len)[1]
    share_power(
        demand, bus, island, gen_bus, gen_rating, gen_online, consumer_w, limit, bus_avail, scratch
    )
    force[0] = 0.0
    force[1] = 0.0
    force[2] = 0.0
    for i in range(nt):
        allowed = min(limit[i], p[i, P_PRATED])
        dead = limit[i] < 0.0
        s[i, S_READY] = 0.0 if (fault[i, F_TRIP] or dead) else 1.0
        if dead:  # no voltage: the shaft coasts down and draws nothing
            allowed = 0.0
        elif demand[i] > allowed * (1.0 + 1e-9):
            _fit_power(i, demand[i], allowed, ur, vr, r, rho, p, s, curve, curve_len)
        thrust, pw = _thrust_power(i, ur, vr, r, rho, p, s, curve, curve_len)
        if dead:
            pw = 0.0
        power[i] = pw
        s[i, S_THRUST] = thrust
        s[i, S_POWER] = pw
        s[i, S_DEMAND] = demand[i]
        s[i, S_LIMIT] = max(allowed, 0.0)
        s[i, S_RUNNING] = (
            1.0 if (s[i, S_READY] == 1.0 and abs(s[i, S_N]) > 0.01 * p[i, P_NMAX]) else 0.0
        )
        if p[i, P_KIND] == AZIMUTH:
            fx = thrust * math.cos(s[i, S_ANGLE])
            fy = thrust * math.sin(s[i, S_ANGLE])
        else:
            fx = 0.0
            fy = thrust
        force[0] += fx
        force[1] += fy
        force[2] += p[i, P_X] * fy - p[i, P_Y] * fx
    account_loads(
        power, bus, island, gen_bus, gen_rating, gen_online, consumer_w, bus_load, gen_load, scratch
    )


@njit(cache=True, nogil=True)
def commands_from_frame(values, idx_rpm, idx_steer, kind, cmd):  # pragma: no cover - compiled
    """Set-points in tag units (rpm, deg, %) from a command frame into SI ``cmd``."""
    for i in range(kind.shape[0]):
        if kind[i] == AZIMUTH:
            cmd[i, C_N] = values[idx_rpm[i]] / 60.0
            cmd[i, C_ANGLE] = math.radians(values[idx_steer[i]])
        else:
            cmd[i, C_PITCH] = values[idx_steer[i]] / 100.0
