"""The vessel's step in one compiled call gives the bits of its parts called one by one.

The reference below steps a twin vessel the way the model did before the fused kernel:
each part's own method (thrusters, hull, current, waves, gusts, wind loads, sensors) from
Python, with the glue between them written out here. Both vessels start alike and take
the same commands; after every step every state, load, output and sensor value must be
equal to the bit, over weather with and without waves, gusts and a varying current, a
command loss and a sensor fault.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vessel_model import Environment, load_vessel
from vessel_model.environment import Current, Waves, Wind
from vessel_model.thrusters import commands_from_frame
from vessel_model.wind import wind_load_kernel

DT = 0.05


def reference_step(v, dt_s: float) -> None:
    """One step of ``v`` part by part (the model's step before it was one call)."""
    th = v.thrusters
    if not th.command_lost:
        commands_from_frame(v.commands.values, v._cmd_rpm, v._cmd_steer, v._cmd_kind, th.cmd)
    vc = v.current.velocity_ned
    psi = v.hull.state[2]
    c, s = math.cos(psi), math.sin(psi)
    th.step(dt_s, v.hull.nu, (c * vc[0] + s * vc[1], -s * vc[0] + c * vc[1]))
    tau = np.array(th.force)
    tau += v.loads["wind"]
    tau += v.loads["waves"]
    v.hull.step(tau, vc, dt_s)
    v.t += dt_s
    v.current.advance(dt_s)
    st = v.hull.state
    if v._waves is not None:
        v._waves.evaluate(v.t, st, v.wave_motion, v.loads["waves"])
    speed = v._wind_mean
    if v._gusts is not None:
        speed = max(0.0, speed + v._gusts.speed_m_s(v.t))
    rel_speed, gamma = wind_load_kernel(
        st[3], st[4], st[2], speed * v._wind_to[0], speed * v._wind_to[1], v._windage,
        v.loads["wind"],
    )  # fmt: skip
    v.wind_relative = (rel_speed, (-gamma) % (2.0 * math.pi))
    c, s = math.cos(st[2]), math.sin(st[2])
    wm, et = v.wave_motion, v.eta_total
    et[0] = st[0] + c * wm[0] - s * wm[1]
    et[1] = st[1] + s * wm[0] + c * wm[1]
    et[2] = st[2] + wm[2]
    v.sensors.sample(v.t, et, v.wind_relative, th.s)


def observed(v) -> np.ndarray:
    """Everything a step writes, in one array."""
    parts = [v.hull.state, v.eta_total, v.wave_motion, v.loads["wind"], v.loads["waves"],
             v.thrusters.force, v.thrusters.s.ravel(), v.thrusters.cmd.ravel(),
             v.sensors.frame.values, v.sensors.bias, v.sensors.next_sample,
             v.plant.bus_load_w, v.plant.bus_available_w, v.plant.gen_load_w,
             v.current.velocity_ned, np.array([v.t, *v.wind_relative])]  # fmt: skip
    return np.concatenate([np.asarray(p, float).ravel() for p in parts])


WEATHER = {
    "beam sea, gusts, varying current": Environment(
        wind=Wind(25.0, 80.0),
        current=Current(1.2, 100.0, 0.3, 20.0, 200.0),
        waves=Waves(4.0, 9.0, 95.0, components=60),
        seed=3,
    ),
    "mean drift only, steady wind": Environment(
        wind=Wind(15.0, 200.0, gusts=False),
        current=Current(0.8, 190.0),
        waves=Waves(3.0, 8.0, 210.0, slow_drift=False),
        seed=4,
    ),
    "calm": Environment(),
}


@pytest.mark.parametrize("weather", sorted(WEATHER))
def test_one_call_step_is_its_parts_bit_for_bit(weather):
    env = WEATHER[weather]
    fused, parts = load_vessel("psv", seed=7), load_vessel("psv", seed=7)
    for v in (fused, parts):
        v.set_state([5.0, -3.0, math.radians(20.0)], [0.4, -0.2, 0.01])
        v.set_environment(env)
    assert np.array_equal(observed(fused), observed(parts))
    rng = np.random.default_rng(11)
    for k in range(400):
        if k % 40 == 0:  # new set-points: rpm, degrees, percent as the PLC sends them
            cmd = rng.uniform(-50.0, 150.0, len(fused.commands))
            for v in (fused, parts):
                v.commands.values[:] = cmd
        lost = 150 <= k < 200
        if k == 250:
            for v in (fused, parts):
                v.fail_sensor("pos1", "drift", {"north_m": 0.5})
        for v in (fused, parts):
            v.set_command_loss(lost)
        fused.step(DT)
        reference_step(parts, DT)
        assert np.array_equal(observed(fused), observed(parts), equal_nan=True), f"step {k}"
        assert fused.finite


def test_a_state_that_is_not_finite_is_flagged():
    v = load_vessel("psv")
    v.step(DT)
    assert v.finite
    v.set_state([math.nan, 0.0, 0.0])
    assert not v.finite
    v.step(DT)
    assert not v.finite
