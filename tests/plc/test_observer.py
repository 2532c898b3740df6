"""The passive wave-filtering observer (plc/reference/observer.py, FB_PassiveObserver.st).

Independent answers: the linearised observer's transfer function from measurement to
filtered position, built here from the gain formulas of Fossen & Strand (1999) with
scipy.signal, against the implementation's response to sinusoids; the observer's own
model simulated here, for convergence from wrong initial conditions; the closed-form
motion of the low-frequency model under a known load, for dead reckoning; and the ST
against the reference over the equivalence walk of 10,000 scans, a loss of every
position reference included.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import signal
from scipy.integrate import solve_ivp

from plc.reference import Regulator
from plc.reference.observer import PassiveObserver
from plc.reference.params import load_parameters
from plc.softplc.tagged import TaggedProgram
from plc.tags import load_tags

P = load_parameters()
DT = P.cycle_s
W0 = 2.0 * math.pi / P.observer_wave_period_s
OBSERVER = 1


def _linear_dof(k: int) -> signal.StateSpace:
    """Degree of freedom ``k`` at fixed heading 0, from the gain formulas (continuous).

    States ξ₁, ξ₂, η, ν, b; input y; output η.
    """
    zn, lam = P.observer_notch_damping, P.observer_wave_damping
    wc = P.observer_cutoff_ratio * W0
    k1a, k1b, k2 = -2.0 * (zn - lam) * wc / W0, 2.0 * W0 * (zn - lam), wc
    m, d = P.observer_mass[k], P.observer_damping[k]
    k3, k4 = P.observer_k3[k] * m, P.observer_k4[k] * m
    gain = np.array([k1a, k1b, k2, k4 / m, k3])  # of ỹ = y − η − ξ₂, by state
    a = np.array([
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [-W0 * W0, -2.0 * lam * W0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, -d / m, 1.0 / m],
        [0.0, 0.0, 0.0, 0.0, -1.0 / P.observer_bias_t_s],
    ])  # fmt: skip
    a -= np.outer(gain, [0.0, 1.0, 1.0, 0.0, 0.0])
    return signal.StateSpace(a, gain.reshape(5, 1), np.array([[0.0, 0.0, 1.0, 0.0, 0.0]]), 0.0)


def _discrete_gain(k: int, w: float) -> complex:
    """The linearised transfer function at ``w`` (rad/s), forward-Euler at the cycle."""
    ss = _linear_dof(k)
    ad, bd, cd, dd, _ = signal.cont2discrete((ss.A, ss.B, ss.C, ss.D), DT, method="euler")
    z = np.exp(1j * w * DT)  # C (zI − A)⁻¹ B + D, without the ill-conditioned polynomials
    return complex((cd @ np.linalg.solve(z * np.eye(5) - ad, bd) + dd)[0, 0])


def _measured_gain(k: int, w: float, periods: int = 12) -> complex:
    """The implementation's response to y_k = sin(w t), fitted over the last periods."""
    obs = PassiveObserver()
    obs.reset(0.0, 0.0, 0.0)
    period_n = round(2.0 * math.pi / w / DT)
    settle_n = max(4 * period_n, round(400.0 / DT))  # the slow bias loop settles too
    n = settle_n + periods * period_n
    t = np.arange(n) * DT
    out = np.empty(n)
    for i in range(n):
        y = [0.0, 0.0, 0.0]
        y[k] = math.sin(w * t[i])
        obs.update(tuple(y), True, True, (0.0, 0.0, 0.0), P)
        out[i] = obs.pos[k]
    tt, yy = t[settle_n:] + DT, out[settle_n:]  # the state after the step on y(t) is at t + dt
    basis = np.column_stack([np.sin(w * tt), np.cos(w * tt)])
    (s, c), *_ = np.linalg.lstsq(basis, yy, rcond=None)
    return complex(s, c)  # |H| sin(wt + φ) = |H| cos φ sin wt + |H| sin φ cos wt


@pytest.mark.slow
@pytest.mark.parametrize("k", [0, 1, 2])
def test_transfer_function_notches_the_wave_peak_and_passes_low_frequencies(k: int) -> None:
    notch = _discrete_gain(k, W0)
    assert 20.0 * math.log10(abs(notch)) <= -20.0
    low = _discrete_gain(k, 0.002)
    assert abs(low) == pytest.approx(1.0, abs=0.01)
    # the implementation against the transfer function built from the gains (each response
    # measured once: 0.002 rad/s takes half a million steps)
    measured = {w: _measured_gain(k, w) for w in (0.002, 0.05, W0, 1.5 * W0)}
    for w, got in measured.items():
        want = _discrete_gain(k, w)
        assert abs(got - want) <= 0.02 * max(abs(want), 0.05), (w, got, want)
    assert 20.0 * math.log10(abs(measured[W0])) <= -20.0
    assert abs(measured[0.002]) == pytest.approx(1.0, abs=0.01)


def test_converges_on_its_own_models_noise_free_output_from_wrong_initial_conditions() -> None:
    """The observer's model without the innovation (η' = Rν, Mν' = −Dν + Rᵀb + τ, b' = −b/T,
    a decaying wave on north and east), simulated here: the estimation error dies."""
    m = np.array(P.observer_mass)
    d = np.array(P.observer_damping)
    tau = np.array([40.0, -160.0, 1500.0])  # body, kN, kN.m
    eta = np.array([3.0, -2.0, 0.3])
    nu = np.zeros(3)
    b = np.array([-50.0, 180.0, -1500.0])  # earth, kN, kN.m
    xi1 = np.array([1.2, -0.8, 0.0])  # wave motion (m), decaying by λ
    xi2 = np.zeros(3)
    lw0 = P.observer_wave_damping * W0
    obs = PassiveObserver()
    obs.reset(0.0, 0.0, 0.0)  # 3.6 m and 17° off, no wave, no bias, at rest
    for _ in range(round(1500.0 / DT)):
        y = eta + xi2
        obs.update((y[0], y[1], y[2]), True, True, tuple(tau), P)
        c, s = math.cos(eta[2]), math.sin(eta[2])
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        xi1, xi2 = xi1 + DT * xi2, xi2 + DT * (-W0 * W0 * xi1 - 2.0 * lw0 * xi2)
        eta, nu, b = (
            eta + DT * (rot @ nu),
            nu + DT * (-d * nu + rot.T @ b + tau) / m,
            b + DT * (-b / P.observer_bias_t_s),
        )
        eta[2] = (eta[2] + math.pi) % (2.0 * math.pi) - math.pi
    c, s = math.cos(eta[2]), math.sin(eta[2])
    assert np.allclose(obs.pos, eta, atol=1e-3)
    assert np.allclose(obs.vel, [c * nu[0] - s * nu[1], s * nu[0] + c * nu[1], nu[2]], atol=1e-4)
    assert np.allclose(obs.bias, b, rtol=1e-2, atol=1.0)


def test_dead_reckoning_in_calm_water_drifts_as_the_low_frequency_model_predicts() -> None:
    """Held on station against a steady north load, then every reference lost, thrust off."""
    load_kn = 60.0
    obs = PassiveObserver()
    obs.reset(0.0, 0.0, 0.0)
    hold = (-load_kn, 0.0, 0.0)  # the thrusters balance the load: the vessel stays put
    for _ in range(round(3000.0 / DT)):
        obs.update((0.0, 0.0, 0.0), True, True, hold, P)
    b0 = obs.bias[0]
    # at steady state b = T K3 ỹ, ν = −K2 ỹ (η' = 0) and 0 = −Dν + b + τ + K4 ỹ: the bias
    # leak keeps part of the load in ỹ
    wc = P.observer_cutoff_ratio * W0
    m0, d0 = P.observer_mass[0], P.observer_damping[0]
    leak = (P.observer_k4[0] * m0 + d0 * wc) / (P.observer_bias_t_s * P.observer_k3[0] * m0)
    assert b0 == pytest.approx(load_kn / (1.0 + leak), rel=5e-3)  # the learned load
    m, d, t_b = P.observer_mass[0], P.observer_damping[0], P.observer_bias_t_s
    # predicted: M x'' = −D x' + b0·exp(−t/T), from the estimate at the loss (x0, v0)
    x0, v0 = obs.pos[0], obs.vel[0]
    pred = solve_ivp(
        lambda t, s: [s[1], (-d * s[1] + b0 * math.exp(-t / t_b)) / m],
        (0.0, 120.0), [x0, v0], t_eval=[30.0, 60.0, 120.0], rtol=1e-10, atol=1e-12,
    )  # fmt: skip
    got = {}
    for n in range(1, round(120.0 / DT) + 1):
        obs.update((123.0, -45.0, 0.0), False, True, (0.0, 0.0, 0.0), P)  # fix ignored
        for t in (30.0, 60.0, 120.0):
            if n == round(t / DT):
                got[t] = obs.pos[0]
    for t, want in zip((30.0, 60.0, 120.0), pred.y[0], strict=True):
        assert got[t] == pytest.approx(want, rel=0.01, abs=0.02), t
    assert got[120.0] > 10.0  # it does drift: no held input


def _walk():
    path = Path(__file__).with_name("test_equivalence.py")
    spec = importlib.util.spec_from_file_location("equivalence_walk", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.input_walk


POSITIONS = ("rEstNorth", "rEstEast", "rRefNorth", "rRefEast", "rPosError")
"""Outputs made from positions: they share one scale."""


REL_OF_SCALE = 5e-5
"""Half an ulp of float32 (6e-8 relative) per scan, accumulated as a random walk over 10⁴
scans, is about 6e-6 of a state's size; this is eight times that (the first 1e-5 miss is
at scan 9932, at 1.001e-5)."""


def test_st_observer_matches_reference_over_the_equivalence_walk(regulator) -> None:
    """Every output, every scan, with ``estimator: observer``; the walk loses every
    position reference (reference 1 off by 10 m, reference 2 frozen).

    Every BOOL and INT output agrees on all 10,000 scans. A REAL output agrees to
    REL_OF_SCALE of its scale, the largest magnitude it (or, for positions, any position)
    has had so far in the walk, or to the tag's tolerance: the observer integrates its 15
    states in REAL over thousands of scans, so its rounding is relative to the states'
    size, not to the output's value of the scan. (The walk is open loop: the thrust it
    commands never moves its scripted vessel, and the observer's model wanders 100 m and
    more on it.)
    """
    tags = {t.tag: t for t in load_tags()}
    inst = regulator.instance("DP_MAIN", cycle_ms=50)
    inst["GVL_PAR.iEstimator"] = OBSERVER
    st = TaggedProgram(inst, tags.values())
    ref = Regulator(dataclasses.replace(P, estimator=OBSERVER))
    scale: dict[str, float] = {}
    lost = 0
    for k, inputs in _walk()():
        got = st.step(inputs)
        want = ref.step(inputs)
        for name, w in want.items():
            short = name.removeprefix("GVL_IO.")
            key = "positions" if short in POSITIONS else name
            scale[key] = max(scale.get(key, 0.0), abs(w))
        for name, w in want.items():
            g = got[name]
            if tags[name].iec_type in ("BOOL", "INT", "UDINT"):
                assert g == w, f"scan {k}: {name} ST {g} reference {w}"
                continue
            short = name.removeprefix("GVL_IO.")
            size = scale["positions" if short in POSITIONS else name]
            allowed = max(REL_OF_SCALE * size, tags[name].tolerance or 0.0, 1e-6)
            assert abs(g - w) <= allowed, f"scan {k}: {name} ST {g} reference {w}"
        lost += bool(want["GVL_IO.xAlmPosRefLost"]) and want["GVL_IO.iModeActive"] == 1
    assert lost >= 20  # the walk did dead-reckon on DP
