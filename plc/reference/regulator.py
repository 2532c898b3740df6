"""The DP regulator in plain Python: the same algorithm as ``plc/st/DP_MAIN.st``.

It takes the PLC's inputs and gives its outputs by the same tag names (the ST
paths in ``plc/tags.yaml``), one call per PLC scan. It runs SIL in fast time and
is the oracle the ST program is tested against.

No NaN or infinity reaches a set-point: a sensor or thruster feedback value that is
not a finite REAL is rejected like a failed one (its alarm rises); an operator
set-point that is not leaves the last one in force; and an internal state or
demand found beyond the REAL range is reset to a safe value, with ``xAlmNumeric``
for that scan.
"""

from __future__ import annotations

import math

from plc.reference.allocation import ForceAllocation, thrust_to_setpoints
from plc.reference.control import MovingAverage, ReferenceFilter, wind_feedforward_checked
from plc.reference.measurement import (
    Gyros,
    LowPass2,
    PositionReferences,
    WindSensor,
    real_finite,
    scans,
    wrap_pi,
)
from plc.reference.observer import PassiveObserver
from plc.reference.params import RegulatorParameters, load_parameters

AUTO = 1
STANDBY = 0
SAFE = 2
OBSERVER = 1
"""``estimator`` of the parameters: the passive observer (0 is the low-pass filter)."""
THRUSTERS = ("AzPs", "AzSb", "Bt1", "Bt2")

INPUTS = (
    "rPosRef1North", "rPosRef1East", "iPosRef1Quality", "rPosRef2North", "rPosRef2East",
    "iPosRef2Quality", "rGyro1Heading", "xGyro1Valid", "rGyro2Heading", "xGyro2Valid",
    "rWindSpeed", "rWindDirRel", "xWindValid",
    *(f"{kind}{t}{sig}" for t in THRUSTERS for kind, sig in (
        ("r", "Rpm"), ("r", "Angle" if t.startswith("Az") else "Pitch"), ("r", "Power"),
        ("x", "Ready"), ("x", "Running"), ("x", "Valid"),
    )),
    "iModeCmd", "rSpNorth", "rSpEast", "rSpHeading", "udiBenchHeartbeat",
)  # fmt: skip
OUTPUTS = (
    "rAzPsRpmSp", "rAzPsAngleSp", "rAzSbRpmSp", "rAzSbAngleSp", "rBt1PitchSp", "rBt2PitchSp",
    "rAzPsThrustSp", "rAzSbThrustSp", "rBt1ThrustSp", "rBt2ThrustSp",
    "udiPlcHeartbeat", "iModeActive", "iFalConfig",
    "xAlmPosition", "xAlmHeading", "xAlmPosRef1", "xAlmPosRef2", "xAlmPosRefLost",
    "xAlmPosRefDisagree", "xAlmGyro1", "xAlmGyro2", "xAlmGyroLost", "xAlmGyroDisagree",
    "xAlmWind", "xAlmThruster", "xAlmSaturation", "xAlmWatchdog", "xAlmNumeric",
    "rTauX", "rTauY", "rTauN", "rTauAvgX", "rTauAvgY", "rTauAvgN",
    "rTauWindX", "rTauWindY", "rTauWindN", "rEstNorth", "rEstEast", "rEstHeading",
    "rRefNorth", "rRefEast", "rRefHeading", "rPosError", "rHeadingError",
    "rBiasX", "rBiasY", "rBiasN",
)  # fmt: skip
GVL = "GVL_IO."
SAFE_ZERO = (
    "rAzPsRpmSp", "rAzSbRpmSp", "rBt1PitchSp", "rBt2PitchSp",
    "rAzPsThrustSp", "rAzSbThrustSp", "rBt1ThrustSp", "rBt2ThrustSp",
)  # fmt: skip
"""Set-points that go to zero in standby and after the watchdog's hold time."""


def _compass_deg(angle_rad: float) -> float:
    """An angle in [−π, π) as degrees in [0, 360)."""
    deg = math.degrees(angle_rad)
    return deg + 360.0 if deg < 0.0 else deg


def _thruster_usable(i: dict[str, float], t: str) -> bool:
    """Ready, flagged valid, and every REAL of its feedback finite (``FC_ThrusterUsable``)."""
    steer = "Angle" if t.startswith("Az") else "Pitch"
    return (
        bool(i[f"x{t}Ready"]) and bool(i[f"x{t}Valid"])
        and all(real_finite(i[f"r{t}{sig}"]) for sig in ("Rpm", steer, "Power"))
    )  # fmt: skip


class Regulator:
    """One DP controller; :meth:`step` is one PLC scan.

    Parameters
    ----------
    params : RegulatorParameters, optional
        Defaults to ``plc/params.yaml``.
    """

    def __init__(self, params: RegulatorParameters | None = None) -> None:
        self.p = params or load_parameters()
        self.gyros = Gyros()
        self.posrefs = PositionReferences()
        self.wind = WindSensor()
        self.lp = (LowPass2(), LowPass2(), LowPass2())
        self.obs = PassiveObserver()
        self.obs_on = False
        self.est_pos = [0.0, 0.0, 0.0]
        """The estimate the controller acts on: north, east (m), heading (rad)."""
        self.est_vel = [0.0, 0.0, 0.0]
        """Its earth-frame rates (m/s, m/s, rad/s)."""
        self.tau_obs = (0.0, 0.0, 0.0)
        """Last scan's commanded forces less τ_W: the observer's τ."""
        self.ref = ReferenceFilter()
        self.avg = MovingAverage()
        self.fal = ForceAllocation()
        self.have_est = False
        self.u_hold = [0.0, 0.0, 0.0]
        self.heartbeat = 0
        self.last_bench_hb = 0
        self.hb_started = False
        self.wd_n = 0
        self.hold_n = 0
        self.mode = STANDBY
        self.sp = (0.0, 0.0, 0.0)
        """The operator's set-point in force (m, m, rad)."""
        self.num_fault = False
        """A state or demand was not finite this scan."""
        self.out = dict.fromkeys(OUTPUTS, 0.0)

    @staticmethod
    def tags() -> tuple[tuple[str, ...], tuple[str, ...]]:
        """Input and output tag names (ST paths)."""
        return tuple(GVL + n for n in INPUTS), tuple(GVL + n for n in OUTPUTS)

    def step(self, inputs: dict[str, float]) -> dict[str, float]:
        """One scan: PLC inputs by tag name in, PLC outputs by tag name out."""
        i = {k[len(GVL) :] if k.startswith(GVL) else k: v for k, v in inputs.items()}
        self._scan(i)
        return {GVL + k: v for k, v in self.out.items()}

    # ------------------------------------------------------------------ scan
    def _scan(self, i: dict[str, float]) -> None:
        p = self.p
        o = self.out
        self.heartbeat = (self.heartbeat + 1) % 4294967296
        o["udiPlcHeartbeat"] = self.heartbeat
        hb = int(i["udiBenchHeartbeat"])
        if not self.hb_started or hb != self.last_bench_hb:
            self.wd_n = 0
        else:
            self.wd_n = min(self.wd_n + 1, 1_000_000)
        self.last_bench_hb = hb
        self.hb_started = True
        stale = self.wd_n >= scans(p.watchdog_s, p.cycle_s)
        o["xAlmWatchdog"] = stale
        if stale:
            self.hold_n = min(self.hold_n + 1, 1_000_000)
            o["iModeActive"] = SAFE
            if self.hold_n >= scans(p.watchdog_hold_s, p.cycle_s):
                for k in SAFE_ZERO:
                    o[k] = 0.0
            return
        self.hold_n = 0
        self.num_fault = False
        self._measure(i)
        was_auto = o["iModeActive"] == AUTO
        o["iModeActive"] = AUTO if (i["iModeCmd"] == AUTO and self.have_est) else STANDBY
        start = tuple(self.est_pos)  # the vessel: where the reference starts
        if o["iModeActive"] == AUTO:
            if not was_auto:  # entering auto: the reference starts at the vessel
                self.ref.reset(*start)
                self.sp = start
            self._control(i, start)
        else:
            self._standby()
        self._diagnostics()

    def _measure(self, i: dict[str, float]) -> None:
        p = self.p
        o = self.out
        # the voting predicts from the low-pass filter, whichever estimator the controller
        # uses: from the measurements alone, so that a model error never rejects them
        est_psi = wrap_pi(self.lp[2].x2)
        gyro = (
            (i["rGyro1Heading"], bool(i["xGyro1Valid"])),
            (i["rGyro2Heading"], bool(i["xGyro2Valid"])),
        )
        self.gyros.update(
            gyro,
            est_psi, (self.lp[2].x1 - self.lp[2].x2) / p.filter_t_s, p,
        )  # fmt: skip
        psi = self.gyros.heading if self.gyros.valid else est_psi
        self.posrefs.update(
            (
                (i["rPosRef1North"], i["rPosRef1East"], i["iPosRef1Quality"]),
                (i["rPosRef2North"], i["rPosRef2East"], i["iPosRef2Quality"]),
            ),
            psi, self.lp[0].x2, self.lp[1].x2, (self.lp[0].x1 - self.lp[0].x2) / p.filter_t_s,
            (self.lp[1].x1 - self.lp[1].x2) / p.filter_t_s, p,
        )  # fmt: skip
        self.wind.update(i["rWindSpeed"], i["rWindDirRel"], bool(i["xWindValid"]), p)
        self.num_fault |= self.wind.fault
        o["xAlmPosRef1"] = not self.posrefs.checks[0].usable
        o["xAlmPosRef2"] = not self.posrefs.checks[1].usable
        o["xAlmPosRefLost"] = not self.posrefs.valid
        o["xAlmPosRefDisagree"] = self.posrefs.disagree
        o["xAlmGyro1"] = not self.gyros.checks[0].usable
        o["xAlmGyro2"] = not self.gyros.checks[1].usable
        o["xAlmGyroLost"] = not self.gyros.valid
        o["xAlmGyroDisagree"] = self.gyros.disagree
        o["xAlmWind"] = not self.wind.valid
        if not self.have_est:
            if self.posrefs.valid and self.gyros.valid:
                self.u_hold = [self.posrefs.north, self.posrefs.east, self.gyros.heading]
                for k in range(3):
                    self.lp[k].reset(self.u_hold[k])
                self.have_est = True
            self._estimate()
            return
        if self.posrefs.valid:
            self.u_hold[0] = self.posrefs.north
            self.u_hold[1] = self.posrefs.east
        if self.gyros.valid:
            self.u_hold[2] = self.lp[2].x1 + wrap_pi(self.gyros.heading - self.lp[2].x1)
        a = 1.0 - math.exp(-p.cycle_s / p.filter_t_s)
        self.lp[0].update(self.u_hold[0], a)
        self.lp[1].update(self.u_hold[1], a)
        self.u_hold[2] -= self.lp[2].update(self.u_hold[2], a, wrap=True)
        self.num_fault |= any(lp.fault for lp in self.lp)
        self._estimate()

    def _estimate(self) -> None:
        """The estimate the controller acts on: the observer's, or the low-pass filter's."""
        p = self.p
        if p.estimator == OBSERVER and self.have_est:
            y = (self.posrefs.north, self.posrefs.east, self.gyros.heading)
            if self.obs_on:
                self.obs.update(y, self.posrefs.valid, self.gyros.valid, self.tau_obs, p)
            else:
                self.obs.reset(*y)
                self.obs_on = True
            self.num_fault |= self.obs.fault
            self.est_pos = list(self.obs.pos)
            self.est_vel = list(self.obs.vel)
            return
        x = self.lp
        tf = p.filter_t_s
        self.est_pos = [x[0].x2, x[1].x2, wrap_pi(x[2].x2)]
        self.est_vel = [(lp.x1 - lp.x2) / tf for lp in x]

    def _standby(self) -> None:
        o = self.out
        self.ref.reset(*self.est_pos)
        self.avg.reset()
        self.tau_obs = (0.0, 0.0, 0.0)
        self.fal.config = 3
        self.fal.dwell_n = 0
        for k in (*SAFE_ZERO, "rTauX", "rTauY", "rTauN", "rTauWindX", "rTauWindY", "rTauWindN",
                  "rBiasX", "rBiasY", "rBiasN"):  # fmt: skip
            o[k] = 0.0
        o["iFalConfig"] = 0
        o["xAlmThruster"] = False
        o["xAlmSaturation"] = False

    def _control(self, i: dict[str, float], start: tuple[float, float, float]) -> None:
        p = self.p
        o = self.out
        sp = (i["rSpNorth"], i["rSpEast"], i["rSpHeading"])
        if all(real_finite(v) for v in sp):
            self.sp = (sp[0], sp[1], math.radians(sp[2]))
        else:  # a set-point that is not a number: the last one holds
            self.num_fault = True
        self.ref.update(*self.sp, p, start=start)
        self.num_fault |= self.ref.fault
        est = self.est_pos
        psi = est[2]
        e = (est[0] - self.ref.pos[0], est[1] - self.ref.pos[1], wrap_pi(psi - self.ref.pos[2]))
        de = [self.est_vel[k] - self.ref.vel[k] for k in range(3)]
        pd = [-(p.kp[k] * e[k] + p.kd[k] * de[k]) for k in range(3)]
        c = math.cos(psi)
        s = math.sin(psi)
        pd_body = (c * pd[0] + s * pd[1], -s * pd[0] + c * pd[1], pd[2])
        tw, tw_fault = wind_feedforward_checked(self.wind.u, self.wind.v, p)
        self.num_fault |= tw_fault
        # the environmental feed-forward: the moving average, or the observer's bias
        avg = self.obs.feedforward(psi, p) if p.estimator == OBSERVER else tuple(self.avg.out)
        tau = (
            pd_body[0] + avg[0] + tw[0],
            pd_body[1] + avg[1] + tw[1],
            pd_body[2] + avg[2] + tw[2],
        )
        if not all(real_finite(v) for v in tau):  # a demand beyond the REAL range: none
            self.num_fault = True
            tau = (0.0, 0.0, 0.0)
        ready = tuple(_thruster_usable(i, t) for t in THRUSTERS)
        angle_fb = (math.radians(i["rAzPsAngle"]), math.radians(i["rAzSbAngle"]))
        self.fal.update(tau, ready, angle_fb, p)
        ach = self.fal.achieved  # what the thrusters were set to give: no wind-up
        self.tau_obs = (ach[0] - tw[0], ach[1] - tw[1], ach[2] - tw[2])
        self.avg.update(self.tau_obs, p)
        self.num_fault |= self.fal.fault or self.avg.fault
        sp = thrust_to_setpoints(self.fal, p)
        for k, name in enumerate(
            (
                "rAzPsRpmSp",
                "rAzPsAngleSp",
                "rAzSbRpmSp",
                "rAzSbAngleSp",
                "rBt1PitchSp",
                "rBt2PitchSp",
            )
        ):
            o[name] = sp[k]
        o["rAzPsThrustSp"], o["rAzSbThrustSp"] = self.fal.az_thrust
        o["rBt1ThrustSp"], o["rBt2ThrustSp"] = self.fal.bt_thrust
        o["iFalConfig"] = self.fal.config
        o["xAlmThruster"] = self.fal.degraded or not all(ready)  # any thruster not ready
        o["xAlmSaturation"] = self.fal.saturated
        o["rTauX"], o["rTauY"], o["rTauN"] = tau
        o["rTauWindX"], o["rTauWindY"], o["rTauWindN"] = tw
        o["rBiasX"], o["rBiasY"], o["rBiasN"] = avg  # the bias estimate as the feed-forward

    def _diagnostics(self) -> None:
        p = self.p
        o = self.out
        est = self.est_pos
        o["rTauAvgX"], o["rTauAvgY"], o["rTauAvgN"] = self.avg.out
        o["rEstNorth"] = est[0]
        o["rEstEast"] = est[1]
        o["rEstHeading"] = _compass_deg(est[2])
        o["rRefNorth"] = self.ref.pos[0]
        o["rRefEast"] = self.ref.pos[1]
        o["rRefHeading"] = _compass_deg(self.ref.pos[2])
        o["rPosError"] = math.hypot(est[0] - self.ref.pos[0], est[1] - self.ref.pos[1])
        o["rHeadingError"] = math.degrees(wrap_pi(est[2] - self.ref.pos[2]))
        o["xAlmPosition"] = o["rPosError"] > p.position_alarm_m
        o["xAlmHeading"] = abs(o["rHeadingError"]) > p.heading_alarm_deg
        o["xAlmNumeric"] = self.num_fault
