"""The vessel's whole step as one compiled call: commands, thrusters, hull, then waves,
wind, sensed pose and sensors at the new time (:meth:`vessel_model.vessel.Vessel.step`).

It calls the same kernels as the parts do alone, with the same operations between them
in the same order, so that a step gives the same bits as the parts called one by one;
only the Python between them is gone. The arrays and constants it works on (in the order
of :meth:`vessel_model.vessel.Vessel._bind_kernel`) are bound once into a compiled
struct (:func:`bind`): a call then hands over one object instead of some eighty arrays,
each of which would cost its conversion on every call.
"""

from __future__ import annotations

import math

from numba import njit, types
from numba.experimental import structref

from vessel_model.hull import rk4_kernel
from vessel_model.sensors import sensor_kernel
from vessel_model.thrusters import commands_from_frame, thruster_kernel
from vessel_model.waves import wave_kernel
from vessel_model.wind import harmonic_sum, wind_load_kernel


@njit(cache=True, nogil=True)
def vessel_kernel(
    advance, lost, resample, dt, t, cursor,
    # commands
    values, idx_rpm, idx_steer, cmd_kind,
    # thrusters and power plant
    rho, p, curve, curve_len, cmd, fault, policy, s, bus, island, gen_bus, gen_rating,
    gen_online, consumer_w, bus_load, bus_avail, gen_load, demand, limit, power, scratch,
    force,
    # hull
    state, tau, current_ned, m, xg, ma, minv, dl, xuu, sx, sw, k, tmp,
    # waves
    has_waves, travel, beta_step, omega, amp, phase, rao, qtf, slow, wave_motion, wave_load,
    # wind
    has_gusts, g_omega, g_amp, g_phase, wind_mean, wind_to_n, wind_to_e, windage, wind_load,
    # sensed pose and sensors
    eta_total, src, arg, wrap, sensor, noise_std, bias_std, bias_tau, bias, period,
    next_sample, flag_index, flag_good, mode, fault_t0, fault_until, amount, truth, noise,
    sensed,
):  # pragma: no cover - compiled  # fmt: skip
    """Step from ``t`` by ``dt`` (s) if ``advance``, then evaluate the outputs at the
    time reached. Returns (that time (s), relative wind speed (m/s), the direction it
    comes from relative to the bow (rad), whether the state is finite)."""
    if advance:
        if not lost:  # while lost, the latched commands stand (or go to zero)
            commands_from_frame(values, idx_rpm, idx_steer, cmd_kind, cmd)
        vc0 = current_ned[0]
        vc1 = current_ned[1]
        c = math.cos(state[2])
        sn = math.sin(state[2])
        ur = state[3] - (c * vc0 + sn * vc1)
        vr = state[4] - (-sn * vc0 + c * vc1)
        thruster_kernel(
            dt, ur, vr, state[5], lost, rho, p, curve, curve_len, cmd, fault, policy, s, bus,
            island, gen_bus, gen_rating, gen_online, consumer_w, bus_load, bus_avail, gen_load,
            demand, limit, power, scratch, force,
        )  # fmt: skip
        for i in range(3):
            tau[i] = force[i] + wind_load[i] + wave_load[i]
        rk4_kernel(state, tau, vc0, vc1, dt, m, xg, ma, minv, dl, xuu, sx, sw, k, tmp)
        t += dt
    if has_waves:
        wave_kernel(
            t, state[2], travel, beta_step, omega, amp, phase, rao, qtf, slow, wave_motion,
            wave_load,
        )  # fmt: skip
    speed = wind_mean
    if has_gusts:
        speed += harmonic_sum(t, g_omega, g_amp, g_phase)
        if not speed > 0.0:  # as Python's max(0.0, speed)
            speed = 0.0
    rel_speed, gamma = wind_load_kernel(
        state[3], state[4], state[2], speed * wind_to_n, speed * wind_to_e, windage, wind_load
    )
    wind_from = (-gamma) % (2.0 * math.pi)
    psi = state[2]
    c = math.cos(psi)
    sn = math.sin(psi)
    eta_total[0] = state[0] + c * wave_motion[0] - sn * wave_motion[1]
    eta_total[1] = state[1] + sn * wave_motion[0] + c * wave_motion[1]
    eta_total[2] = psi + wave_motion[2]
    if resample:
        next_sample[:] = t
    sensor_kernel(
        t, eta_total, rel_speed, wind_from, s, src, arg, wrap, sensor, noise_std, bias_std,
        bias_tau, bias, period, next_sample, flag_index, flag_good, mode, fault_t0, fault_until,
        amount, truth, noise[cursor], sensed,
    )  # fmt: skip
    finite = True
    for i in range(state.shape[0]):
        finite = finite and math.isfinite(state[i])
    return t, rel_speed, wind_from, finite


@structref.register
class _BoundType(types.StructRef):
    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class Bound(structref.StructRefProxy):
    """The arguments of :func:`vessel_kernel` after the per-call ones, held by the compiled
    code (the arrays shared, not copied)."""


structref.define_constructor(Bound, _BoundType, ("args",))
structref.define_boxing(_BoundType, Bound)


@njit(cache=True)
def bind(args):  # pragma: no cover - compiled
    """A :class:`Bound` of the tuple ``args``."""
    return Bound(args)


@njit(cache=True, nogil=True)
def step_bound(advance, lost, resample, dt, t, cursor, bound):  # pragma: no cover - compiled
    """:func:`vessel_kernel` on the arguments ``bound`` holds."""
    return vessel_kernel(advance, lost, resample, dt, t, cursor, *bound.args)
