"""Sensors: DGNSS position references, gyros, a wind sensor and thruster feedback.

Each sensor samples at its own rate and holds its output between samples.
Each output channel adds white noise and a first-order Gauss–Markov bias.
Every sensor can fail: freeze (output held, still flagged good), drift
(offset growing at a rate), jump (a step offset), dropout (output held and
flagged bad) or nan (channels read NaN or an infinity, still flagged good, as a
faulty driver or fieldbus can deliver; for a while or until cleared). The sensor
frame is in the units its names carry.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from vessel_model.sensor_params import (
    SRC_ANGLE,
    SRC_EAST,
    SRC_HEADING,
    SRC_NORTH,
    SRC_PITCH,
    SRC_POWER,
    SRC_READY,
    SRC_RPM,
    SRC_WIND_FROM,
    SRC_WIND_SPEED,
    channels_of,
    flag_of,
)
from vessel_model.signals import SignalFrame
from vessel_model.thrusters import S_ANGLE, S_N, S_PITCH, S_POWER, S_READY, S_RUNNING

if TYPE_CHECKING:
    from vessel_model.sensor_params import SensorParameters

FAULT_MODES = ("none", "freeze", "drift", "jump", "dropout", "nan")
NONE, FREEZE, DRIFT, JUMP, DROPOUT, NONFINITE = range(6)
NOISE_BLOCK = 1024


class SensorSuite:
    """All sensors of a vessel and the frame they write.

    Parameters
    ----------
    params : list of SensorParameters
    rng : numpy.random.Generator
        Source of noise and bias.
    """

    def __init__(self, params: list[SensorParameters], rng: np.random.Generator) -> None:
        self.params = params
        self.names = [p.name for p in params]
        names, src, arg, wrap, sensor, noise, bias, tau = [], [], [], [], [], [], [], []
        flags = []
        for k, p in enumerate(params):
            for ch, source, wr in channels_of(p):
                names.append(f"{p.name}_{ch}")
                src.append(source)
                arg.append(
                    (p.antenna_m[0], p.antenna_m[1]) if p.kind == "dgnss" else (p.thruster, 0.0)
                )
                wrap.append(wr)
                sensor.append(k)
                noise.append(p.noise_std.get(ch, 0.0))
                bias.append(p.bias_std.get(ch, 0.0))
                tau.append(p.bias_time_constant_s)
            flag, good = flag_of(p)
            flags.append((f"{p.name}_{flag}", good))
        self.channel_names = names
        self.frame = SignalFrame(names + [f for f, _ in flags])
        nc = len(names)
        self.src = np.array(src, np.int64)
        self.arg = np.array(arg, float).reshape(nc, 2)
        self.wrap = np.array(wrap)
        self.sensor = np.array(sensor, np.int64)
        self.noise_std = np.array(noise)
        self.bias_std = np.array(bias)
        self.bias_tau = np.array(tau)
        self.bias = self.bias_std * rng.standard_normal(nc)  # start stationary
        self.period = np.array([1.0 / p.rate_hz for p in params])
        self.next_sample = np.zeros(len(params))
        self.flag_index = np.array([self.frame.index[f] for f, _ in flags], np.int64)
        self.flag_good = np.array([g for _, g in flags])
        self.mode = np.zeros(len(params), np.int64)
        self.fault_t0 = np.zeros(len(params))
        self.fault_until = np.full(len(params), math.inf)
        self.fault_amount = np.zeros(nc)
        self.truth = np.zeros(nc)
        self._rng = rng
        self.noise = np.empty((NOISE_BLOCK, 2 * nc))
        """Standard normal draws, a row per sample: white noise, then the bias's driving noise."""
        self._cursor = NOISE_BLOCK
        self.kernel_args = (
            self.src, self.arg, self.wrap, self.sensor, self.noise_std, self.bias_std,
            self.bias_tau, self.bias, self.period, self.next_sample, self.flag_index,
            self.flag_good, self.mode, self.fault_t0, self.fault_until, self.fault_amount,
            self.truth,
        )  # fmt: skip
        """What :func:`sensor_kernel` takes after the time, pose, wind and thruster state,
        and before the noise row and the frame."""

    def channel(self, sensor: str, channel: str) -> int:
        """Index of ``{sensor}_{channel}`` in the frame."""
        return self.frame.index[f"{sensor}_{channel}"]

    def inject(
        self, sensor: str, mode: str, t_s: float, amount: dict[str, float] | None = None,
        duration_s: float = math.inf,
    ) -> None:  # fmt: skip
        """Start a failure of ``sensor`` at ``t_s``.

        Parameters
        ----------
        mode : str
            ``freeze``, ``drift``, ``jump``, ``dropout``, ``nan``, or ``none`` to clear.
        amount : dict, optional
            Per channel: the drift rate (unit/s), the jump size (unit), or for ``nan``
            the value read instead (NaN or an infinity; a channel not given reads as usual).
        duration_s : float
            ``nan`` only: the sensor reads as usual again after this long (s).
        """
        if sensor not in self.names:
            raise ValueError(f"unknown sensor {sensor!r}; have {', '.join(self.names)}")
        if mode not in FAULT_MODES:
            raise ValueError(f"unknown sensor fault {mode!r}; use {', '.join(FAULT_MODES)}")
        k = self.names.index(sensor)
        chans = {n: i for i, n in enumerate(self.channel_names) if self.sensor[i] == k}
        self.fault_amount[list(chans.values())] = 0.0
        for ch, value in (amount or {}).items():
            key = f"{sensor}_{ch}"
            if key not in chans:
                raise ValueError(f"sensor {sensor!r} has no channel {ch!r}")
            if mode == "nan" and math.isfinite(value):
                raise ValueError(f"a nan fault reads NaN or an infinity, not {value!r}")
            self.fault_amount[chans[key]] = float(value)
        self.mode[k] = FAULT_MODES.index(mode)
        self.fault_t0[k] = t_s
        self.fault_until[k] = t_s + duration_s if mode == "nan" else math.inf
        self.next_sample[k] = t_s  # a jump or dropout shows at the next sample call

    def sample(
        self,
        t_s: float,
        eta_total: np.ndarray,
        wind_rel: tuple[float, float],
        thruster_state: np.ndarray,
        resample: bool = False,
    ) -> None:
        """Update the frame at time ``t_s``.

        Parameters
        ----------
        eta_total : ndarray, shape (3,)
            Position and heading with wave-frequency motion (m, m, rad).
        wind_rel : tuple of float
            Relative wind speed (m/s) and direction it comes from relative to the bow (rad).
        thruster_state : ndarray
            :attr:`ThrusterSet.s`.
        resample : bool
            Sample every sensor now, due or not (after the state was set by hand).
        """
        if resample:
            self.next_sample[:] = t_s
        row = self.noise[self.noise_row()]
        sensor_kernel(
            t_s, eta_total, wind_rel[0], wind_rel[1], thruster_state, *self.kernel_args, row,
            self.frame.values,
        )  # fmt: skip

    def noise_row(self) -> int:
        """The row of :attr:`noise` for the next sample (the block drawn anew when used up)."""
        if self._cursor >= NOISE_BLOCK:
            self._rng.standard_normal(out=self.noise)
            self._cursor = 0
        self._cursor += 1
        return self._cursor - 1


@njit(cache=True, nogil=True)
def sensor_kernel(
    t, eta, wind_speed, wind_from, ts, src, arg, wrap, sensor, noise_std, bias_std, bias_tau,
    bias, period, next_sample, flag_index, flag_good, mode, fault_t0, fault_until, amount, truth,
    noise, out,
):  # pragma: no cover - compiled  # fmt: skip
    """Truth, sampling, noise, bias and faults for every channel; see :meth:`SensorSuite.sample`."""
    for k in range(mode.shape[0]):
        if mode[k] == NONFINITE and t + 1e-9 >= fault_until[k]:  # the burst is over
            mode[k] = NONE
            next_sample[k] = t
    c = math.cos(eta[2])
    s = math.sin(eta[2])
    nc = src.shape[0]
    for i in range(nc):
        k = src[i]
        if k == SRC_NORTH:
            truth[i] = eta[0] + c * arg[i, 0] - s * arg[i, 1]
        elif k == SRC_EAST:
            truth[i] = eta[1] + s * arg[i, 0] + c * arg[i, 1]
        elif k == SRC_HEADING:
            truth[i] = math.degrees(eta[2])
        elif k == SRC_WIND_SPEED:
            truth[i] = wind_speed
        elif k == SRC_WIND_FROM:
            truth[i] = math.degrees(wind_from)
        else:
            j = int(arg[i, 0])
            if k == SRC_RPM:
                truth[i] = 60.0 * ts[j, S_N]
            elif k == SRC_ANGLE:
                truth[i] = math.degrees(ts[j, S_ANGLE])
            elif k == SRC_PITCH:
                truth[i] = 100.0 * ts[j, S_PITCH]
            elif k == SRC_POWER:
                truth[i] = 1e-3 * ts[j, S_POWER]
            elif k == SRC_READY:
                truth[i] = ts[j, S_READY]
            else:
                truth[i] = ts[j, S_RUNNING]
    for i in range(nc):
        k = sensor[i]
        if t + 1e-9 < next_sample[k]:
            continue
        if bias_std[i] > 0.0:
            phi = math.exp(-period[k] / bias_tau[i])
            bias[i] = phi * bias[i] + bias_std[i] * math.sqrt(1.0 - phi * phi) * noise[nc + i]
        m = mode[k]
        if m in (FREEZE, DROPOUT):
            continue
        if m == NONFINITE and not math.isfinite(amount[i]):
            out[i] = amount[i]
            continue
        y = truth[i] + bias[i] + noise_std[i] * noise[i]
        if m == DRIFT:
            y += amount[i] * (t - fault_t0[k])
        elif m == JUMP:
            y += amount[i]
        if wrap[i] > 0.0:
            y = y % wrap[i]
            if y >= wrap[i]:  # a tiny negative y rounds up to the wrap itself
                y = 0.0
        out[i] = y
    for k in range(next_sample.shape[0]):
        if t + 1e-9 >= next_sample[k]:
            while next_sample[k] <= t + 1e-9:
                next_sample[k] += period[k]
        out[flag_index[k]] = 0.0 if mode[k] == DROPOUT else flag_good[k]
