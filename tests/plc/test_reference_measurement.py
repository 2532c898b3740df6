"""Measurement handling of the reference regulator (plc/reference/measurement.py).

Independent answers: scan counts from the parameter file (round(t / cycle)),
lever arms rotated by hand at 90° and 180° heading, circular means worked out by
hand, and the step response of two cascaded first-order stages in closed form,
discrete (1 − (1 + k·a)(1 − a)^k) and continuous (1 − (1 + t/T)·e^{−t/T}).
"""

from __future__ import annotations

import math

import pytest

from plc.reference import load_parameters
from plc.reference.measurement import Gyros, LowPass2, PositionReferences, RefCheck, wrap_pi

P = load_parameters()
DT = P.cycle_s
FREEZE_N = round(P.pos_freeze_s / DT)  # 60
RECOVER_N = round(P.pos_recover_s / DT)  # 200


def _check(
    rc: RefCheck, v1: float, v2: float = 0.0, rate1: float = 0.0, jump: float | None = None,
    good: bool = True,
) -> bool:  # fmt: skip
    return rc.update(
        good, v1, v2, rate1, 0.0, False, P.pos_jump_m if jump is None else jump, FREEZE_N,
        RECOVER_N, DT,
    )  # fmt: skip


# --------------------------------------------------------------- RefCheck
def test_refcheck_freezes_freeze_s_after_the_last_change() -> None:
    rc = RefCheck()
    for k in range(10):
        assert _check(rc, 0.01 * k)
    last = 0.09
    # the value stops changing: after k unchanged scans it has been still k·dt seconds
    for k in range(1, FREEZE_N + 5):
        usable = _check(rc, last)
        assert usable is (k < FREEZE_N), k
    assert FREEZE_N == 60


def test_refcheck_recovers_recover_s_after_the_last_bad_scan() -> None:
    rc = RefCheck()
    _check(rc, 1.0)
    for _ in range(FREEZE_N + 20):
        _check(rc, 1.0)
    assert not rc.usable  # frozen
    # moving again: each scan is good, but re-admission waits recover_s after the last bad one
    for k in range(1, RECOVER_N + 10):
        usable = _check(rc, 1.0 + 0.01 * k)
        assert usable is (k >= RECOVER_N), k


def test_refcheck_bad_flag_rejects_and_recovers() -> None:
    rc = RefCheck()
    assert _check(rc, 0.0)
    assert not _check(rc, 0.01, good=False)
    for k in range(1, RECOVER_N + 3):
        assert _check(rc, 0.01 + 0.01 * k) is (k >= RECOVER_N)


def test_refcheck_steady_motion_is_not_a_jump_but_a_10_m_step_is() -> None:
    """A DGNSS at 1 Hz on a vessel moving 2 m/s: 2 m per update, explained by the rate."""
    per_update = round(1.0 / DT)
    rc = RefCheck()
    x = 0.0
    for k in range(40 * per_update):
        if k % per_update == 0:
            x += 2.0
        assert _check(rc, x, rate1=2.0, jump=1.0)  # a 1 m limit, tighter than the 2 m steps
    x += 2.0 + 10.0
    assert not _check(rc, x, rate1=2.0)
    assert rc.jumped


def test_refcheck_motion_without_the_predicted_rate_is_a_jump() -> None:
    per_update = round(1.0 / DT)
    rc = RefCheck()
    x = 0.0
    rejected = False
    for k in range(5 * per_update):
        if k % per_update == 0:
            x += 2.0
        rejected |= not _check(rc, x, rate1=0.0, jump=1.0)
    assert rejected  # 2 m since the last change, 1 m allowed: a jump
    rc2 = RefCheck()
    assert _check(rc2, 0.0)
    assert _check(rc2, 4.9)  # under the 5 m limit of params.yaml
    assert not _check(rc2, 4.9 + 5.1)


def test_refcheck_angular_change_across_north_is_small() -> None:
    rc = RefCheck()
    for v in (358.0, 359.5, 0.5, 2.0):  # 359.5° → 0.5° is 1°, not 359°
        assert rc.update(True, v, 0.0, 0.0, 0.0, True, 5.0, FREEZE_N, RECOVER_N, DT)
    assert not rc.update(True, 10.0, 0.0, 0.0, 0.0, True, 5.0, FREEZE_N, RECOVER_N, DT)


# ------------------------------------------------------ PositionReferences
def test_lever_arm_correction_heading_90() -> None:
    # heading east: body x points east, body y points south. Antenna 1 (10 forward, 2 to
    # port) sits 10 m east and 2 m north of the reference point; antenna 2 (10, +2) 10 m
    # east and 2 m south.
    assert P.antenna_m == ((10.0, -2.0), (10.0, 2.0))
    pr = PositionReferences()
    pr.update(((102.0, 60.0, 2), (98.0, 60.0, 2)), math.pi / 2, 100.0, 50.0, 0.0, 0.0, P)
    assert pr.valid and not pr.disagree
    assert pr.north == pytest.approx(100.0, abs=1e-9)
    assert pr.east == pytest.approx(50.0, abs=1e-9)


def test_lever_arm_correction_heading_180_single_reference() -> None:
    # heading south: antenna 1 (10 forward, 2 to port) is 10 m south and 2 m east
    pr = PositionReferences()
    pr.update(((-10.0, 2.0, 1), (0.0, 0.0, 0)), math.pi, 0.0, 0.0, 0.0, 0.0, P)
    assert pr.valid
    assert pr.north == pytest.approx(0.0, abs=1e-9)
    assert pr.east == pytest.approx(0.0, abs=1e-9)


def test_two_good_references_are_averaged() -> None:
    pr = PositionReferences()
    # corrected positions (100.4, 50.0) and (99.6, 50.2) at heading 0
    pr.update(((110.4, 48.0, 1), (109.6, 52.2, 1)), 0.0, 100.0, 50.0, 0.0, 0.0, P)
    assert pr.north == pytest.approx(100.0, abs=1e-9)
    assert pr.east == pytest.approx(50.1, abs=1e-9)
    assert not pr.disagree


@pytest.mark.parametrize("bad", [0, 1])
def test_a_rejected_reference_leaves_the_other(bad) -> None:
    pr = PositionReferences()
    q = [2, 2]
    q[bad] = P.pos_min_quality - 1
    # corrected positions: ref 1 → (0, 0), ref 2 → (1, 1) (0.4 m apart is no disagreement)
    pr.update(((10.0, -2.0, q[0]), (11.0, 3.0, q[1])), 0.0, 0.5, 0.5, 0.0, 0.0, P)
    assert pr.valid and not pr.disagree
    good = 1 - bad
    assert pr.north == pytest.approx((0.0, 1.0)[good], abs=1e-9)
    assert pr.east == pytest.approx((0.0, 1.0)[good], abs=1e-9)
    assert pr.checks[bad].usable is False


def test_no_usable_reference_is_not_valid() -> None:
    pr = PositionReferences()
    pr.update(((10.0, -2.0, 0), (10.0, 2.0, 0)), 0.0, 0.0, 0.0, 0.0, 0.0, P)
    assert not pr.valid


@pytest.mark.parametrize(("pred_e", "chosen_e"), [(0.5, 0.0), (5.5, 6.0)])
def test_disagreeing_references_take_the_one_nearer_the_prediction(pred_e, chosen_e) -> None:
    pr = PositionReferences()
    # corrected ref 1 at (0, 0), ref 2 at (0, 6): 6 m apart, more than disagree_m = 4 m
    pr.update(((10.0, -2.0, 1), (10.0, 8.0, 1)), 0.0, 0.0, pred_e, 0.0, 0.0, P)
    assert pr.disagree
    assert pr.north == pytest.approx(0.0, abs=1e-9)
    assert pr.east == pytest.approx(chosen_e, abs=1e-9)


# ------------------------------------------------------------------ Gyros
@pytest.mark.parametrize(
    ("h1", "h2", "mean_deg"),
    [(359.0, 1.0, 0.0), (1.0, 359.0, 0.0), (179.0, 181.0, 180.0), (10.0, 12.0, 11.0),
     (358.5, 0.5, 359.5)],
)  # fmt: skip
def test_gyros_average_on_the_circle(h1, h2, mean_deg) -> None:
    g = Gyros()
    g.update(((h1, True), (h2, True)), 0.0, 0.0, P)
    assert g.valid and not g.disagree
    # compare on the circle: the angle between the result and the hand mean
    diff = wrap_pi(g.heading - math.radians(mean_deg))
    assert abs(diff) < 1e-12
    assert -math.pi <= g.heading < math.pi


@pytest.mark.parametrize(("pred_deg", "chosen"), [(11.0, 10.0), (19.0, 20.0), (355.0, 10.0)])
def test_gyros_disagreeing_take_the_one_nearer_the_prediction(pred_deg, chosen) -> None:
    g = Gyros()
    g.update(((10.0, True), (20.0, True)), math.radians(pred_deg), 0.0, P)
    assert g.disagree
    assert g.heading == pytest.approx(math.radians(chosen), abs=1e-12)


def test_gyros_invalid_flag_leaves_the_other() -> None:
    g = Gyros()
    g.update(((10.0, False), (20.0, True)), 0.0, 0.0, P)
    assert g.valid and not g.disagree
    assert g.heading == pytest.approx(math.radians(20.0), abs=1e-12)


# --------------------------------------------------------------- LowPass2
def test_lowpass2_step_matches_the_discrete_closed_form() -> None:
    tc = P.filter_t_s
    a = 1.0 - math.exp(-DT / tc)
    lp = LowPass2()
    lp.reset(0.0)
    for k in range(1, round(60.0 / DT)):
        lp.update(1.0, a)
        q = (1.0 - a) ** k
        assert lp.x1 == pytest.approx(1.0 - q, abs=1e-12)
        assert lp.x2 == pytest.approx(1.0 - (1.0 + k * a) * q, abs=1e-12)


def test_lowpass2_step_and_rate_match_the_continuous_cascade() -> None:
    tc = P.filter_t_s
    a = 1.0 - math.exp(-DT / tc)
    lp = LowPass2()
    lp.reset(2.0)
    step = 3.0
    for k in range(1, round(60.0 / DT)):
        lp.update(2.0 + step, a)
        t = k * DT
        x = t / tc
        assert lp.x2 == pytest.approx(
            2.0 + step * (1.0 - (1.0 + x) * math.exp(-x)), abs=0.01 * step
        )
        # velocity from the stages' difference: d/dt of the output, (step·t/T²)·e^{−t/T}
        peak = step / (math.e * tc)
        assert (lp.x1 - lp.x2) / tc == pytest.approx(
            step * t / tc**2 * math.exp(-x), abs=0.01 * peak
        )
