"""The vessel: hull, environment, thrusters, power plant and sensors, stepped together.

One step of ``dt`` (default 0.05 s):

1. thruster set-points are read from :attr:`Vessel.commands` (rpm, deg, %);
2. drives and steering move, limited by what the power plant can give;
3. the hull integrates over ``dt`` (RK4) under thrust, wind and wave-drift loads
   held constant over the step; the current enters as relative velocity;
4. at the new time, waves, wind and sensors are evaluated, so that the
   sensor frame always belongs to :attr:`Vessel.t`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vessel_model.current import CurrentField
from vessel_model.directions import KNOT_M_S, flow_velocity_ned, wave_beta_rad
from vessel_model.environment import DEFAULT_GUST_COMPONENTS, Environment
from vessel_model.hull import Hull, derivative
from vessel_model.params import VesselParameters, read_vessel_file
from vessel_model.power import PowerPlant
from vessel_model.sensors import SensorSuite
from vessel_model.signals import SignalFrame
from vessel_model.step_kernel import bind, step_bound
from vessel_model.thrusters import AZIMUTH, THRUSTER_FAULTS, ThrusterSet
from vessel_model.waves import WaveField, dnv_gamma, mean_drift_force
from vessel_model.wind import GustField, wind_load_kernel

DEFAULT_DT_S = 0.05
_NONE = np.zeros(0)
_NO_RAO = np.zeros((1, 3, 0), complex)
_NO_QTF = np.zeros((1, 3, 0))
"""What the vessel's kernel gets for a sea without waves or a wind without gusts."""


class Vessel:
    """A simulated vessel in an environment.

    Parameters
    ----------
    params : VesselParameters
        From :func:`load_vessel`.
    seed : int
        Seed of the sensor noise.

    Attributes
    ----------
    t : float
        Simulation time (s).
    commands : SignalFrame
        Thruster set-points: ``{thruster}_rpm_sp`` and ``{thruster}_angle_sp_deg`` for
        azimuths, ``{thruster}_pitch_sp_pct`` for tunnels.
    sensors : SensorSuite
        Its ``frame`` is the sensor feedback at :attr:`t`.
    thrusters : ThrusterSet
    plant : PowerPlant
    wave_motion : ndarray, shape (3,)
        Wave-frequency motion in body axes (m, m, rad) at :attr:`t`.
    eta_total : ndarray, shape (3,)
        Low-frequency position plus wave-frequency motion (m, m, rad), as sensed.
    loads : dict of ndarray
        Body-frame loads (N, N, N·m) acting over the next step: ``thrust``, ``wind``, ``waves``.
    """

    def __init__(self, params: VesselParameters, seed: int = 0) -> None:
        self.params = params
        self.t = 0.0
        self.plant = PowerPlant(params.power_plant)
        self.thrusters = ThrusterSet(params.thrusters, params.tables.rho_kg_m3, self.plant)
        self.hull = Hull(params.hull)
        self.sensors = SensorSuite(params.sensors, np.random.default_rng([seed, 0x5E45]))
        names: list[str] = []
        kind = self.thrusters.p[:, 0].astype(np.int64)
        for t in params.thrusters:
            if t.kind == "azimuth":
                names += [f"{t.name}_rpm_sp", f"{t.name}_angle_sp_deg"]
            else:
                names.append(f"{t.name}_pitch_sp_pct")
        self.commands = SignalFrame(names)
        self._cmd_kind = kind
        self._cmd_rpm = np.array(
            [self.commands.index.get(f"{t.name}_rpm_sp", 0) for t in params.thrusters], np.int64
        )
        self._cmd_steer = np.array(
            [
                self.commands.index[
                    f"{t.name}_angle_sp_deg" if k == AZIMUTH else f"{t.name}_pitch_sp_pct"
                ]
                for t, k in zip(params.thrusters, kind, strict=True)
            ],
            np.int64,
        )
        self._windage = params.windage.as_array()
        self.wave_motion = np.zeros(3)
        self.eta_total = np.zeros(3)
        self.loads = {"thrust": self.thrusters.force, "wind": np.zeros(3), "waves": np.zeros(3)}
        self._tau = np.zeros(3)
        self.wind_relative = (0.0, 0.0)
        self.finite = True
        """Whether the pose and velocities are finite, as of the last step or state set."""
        self.set_environment(Environment())

    # ----------------------------------------------------------------- set-up
    @property
    def name(self) -> str:
        """Vessel name from its file."""
        return self.params.name

    @property
    def eta(self) -> np.ndarray:
        """Low-frequency position and heading [north (m), east (m), ψ (rad)] (view)."""
        return self.hull.eta

    @property
    def nu(self) -> np.ndarray:
        """Body velocities [u (m/s), v (m/s), r (rad/s)] (view)."""
        return self.hull.nu

    def set_state(self, eta: np.ndarray | list[float], nu: np.ndarray | list[float] = (0, 0, 0)):
        """Place the vessel at ``eta`` (m, m, rad) with velocity ``nu``."""
        self.hull.state[:3] = eta
        self.hull.state[3:] = nu
        self._update_outputs(resample=True)

    def set_environment(self, env: Environment) -> None:
        """Use ``env`` from now on; its seed fixes every random part of it."""
        self.environment = env
        seq = np.random.SeedSequence(env.seed)
        rng_waves, rng_gusts, rng_current = (np.random.default_rng(s) for s in seq.spawn(3))
        self._waves = None
        if env.waves is not None and env.waves.hs_m > 0.0:
            w = env.waves
            gamma = w.gamma if w.gamma is not None else dnv_gamma(w.hs_m, w.tp_s)
            self._waves = WaveField(
                self.params.tables, w.hs_m, w.tp_s, gamma, math.radians(w.from_deg),
                w.components, rng_waves, w.slow_drift,
            )  # fmt: skip
        self._gusts = None
        self._wind_mean = 0.0
        self._wind_to = (1.0, 0.0)
        if env.wind is not None:
            self._wind_mean = env.wind.speed_kn * KNOT_M_S
            self._wind_to = flow_velocity_ned(1.0, math.radians(env.wind.from_deg))
            if env.wind.gusts and self._wind_mean > 0.0:
                self._gusts = GustField(self._wind_mean, DEFAULT_GUST_COMPONENTS, rng_gusts)
        c = env.current
        self.current = CurrentField(
            c.speed_kn * KNOT_M_S if c else 0.0,
            math.radians(c.from_deg) if c else 0.0,
            rng_current,
            speed_std_m_s=c.speed_std_kn * KNOT_M_S if c else 0.0,
            from_std_rad=math.radians(c.from_std_deg) if c else 0.0,
            time_constant_s=c.time_constant_s if c else 600.0,
        )
        self._bind_kernel()
        self._update_outputs(resample=True)

    # ---------------------------------------------------------------- faults
    def set_thruster_fault(self, thruster: str, fault: str, active: bool = True) -> None:
        """Start or clear a thruster failure.

        Parameters
        ----------
        thruster : str
            Thruster name.
        fault : str
            ``trip`` (drive off, thrust runs down to zero), ``stuck_angle`` or ``stuck_pitch``.
        """
        if thruster not in self.thrusters.names:
            raise ValueError(
                f"unknown thruster {thruster!r}; have {', '.join(self.thrusters.names)}"
            )
        if fault not in THRUSTER_FAULTS:
            raise ValueError(f"unknown thruster fault {fault!r}; use {', '.join(THRUSTER_FAULTS)}")
        self.thrusters.fault[self.thrusters.index(thruster), THRUSTER_FAULTS.index(fault)] = active

    def fail_sensor(
        self, sensor: str, mode: str, amount: dict[str, float] | None = None,
        duration_s: float = math.inf,
    ) -> None:  # fmt: skip
        """Fail a sensor now: ``freeze``, ``drift``, ``jump``, ``dropout``, ``nan``; ``none``
        clears.

        ``amount`` gives, per channel, the drift rate (unit/s) or jump size (unit),
        e.g. ``{"north_m": 10.0}``, or for ``nan`` the value read (NaN or an infinity)
        for ``duration_s`` (s).
        """
        self.sensors.inject(sensor, mode, self.t, amount, duration_s)
        self._update_outputs()

    def set_command_loss(self, lost: bool) -> None:
        """Commands stopped arriving (or resumed); each thruster acts as its file says."""
        self.thrusters.command_lost = lost

    # ------------------------------------------------------------------ step
    def step(self, dt_s: float = DEFAULT_DT_S) -> None:
        """Advance the vessel by ``dt_s`` seconds under :attr:`commands`."""
        self._run_kernel(True, dt_s, False)
        self.current.advance(dt_s)  # what it moves is read from the next step on

    def _update_outputs(self, resample: bool = False) -> None:
        """Waves, wind, sensed pose and sensors at :attr:`t`, the state as it stands."""
        self._run_kernel(False, 0.0, resample)

    def _run_kernel(self, advance: bool, dt_s: float, resample: bool) -> None:
        self.t, speed, from_rad, self.finite = step_bound(
            advance, self.thrusters.command_lost, resample, dt_s, self.t,
            self.sensors.noise_row(), self._bound,
        )  # fmt: skip
        self.wind_relative = (speed, from_rad)

    def _bind_kernel(self) -> None:
        """Bind the arguments of the vessel's kernel after the per-call ones
        (:func:`~vessel_model.step_kernel.vessel_kernel`), again when the environment, and
        so its fields, change."""
        sensors = self.sensors
        waves, gusts = self._waves, self._gusts
        wave_args = (
            (True, waves.travel_rad, waves.beta_step, waves.omega, waves.amp, waves.phase,
             waves.rao, waves.qtf, waves.slow_drift)
            if waves is not None
            else (False, 0.0, 1.0, _NONE, _NONE, _NONE, _NO_RAO, _NO_QTF, False)
        )  # fmt: skip
        gust_args = (
            (True, gusts.omega, gusts.amp, gusts.phase)
            if gusts is not None
            else (False, _NONE, _NONE, _NONE)
        )
        self._bound = bind((
            self.commands.values, self._cmd_rpm, self._cmd_steer, self._cmd_kind,
            *self.thrusters.kernel_args,
            self.hull.state, self._tau, self.current.velocity_ned, *self.hull.kernel_args,
            *wave_args, self.wave_motion, self.loads["waves"],
            *gust_args, self._wind_mean, *self._wind_to, self._windage, self.loads["wind"],
            self.eta_total, *sensors.kernel_args, sensors.noise, sensors.frame.values,
        ))  # fmt: skip

    # ------------------------------------------------------------- analysis
    def mean_environment_loads(self, env: Environment, heading_rad: float) -> np.ndarray:
        """Mean body-frame loads [X (N), Y (N), N (N·m)] of ``env`` on the vessel at rest.

        Wind at its 1-h mean through Blendermann's coefficients, current
        through the hull's damping and Munk moment, and the waves' mean drift
        from the QTF integrated over the spectrum. Gusts, slow drift and the
        current's variation average out and are left out.
        """
        out = np.zeros(3)
        if env.wind is not None:
            u = env.wind.speed_kn * KNOT_M_S
            wn, we = flow_velocity_ned(u, math.radians(env.wind.from_deg))
            wind = np.zeros(3)
            wind_load_kernel(0.0, 0.0, heading_rad, wn, we, self._windage, wind)
            out += wind
        if env.current is not None:
            cn, ce = flow_velocity_ned(
                env.current.speed_kn * KNOT_M_S, math.radians(env.current.from_deg)
            )
            hp = self.params.hull
            state = np.array([0.0, 0.0, heading_rad, 0.0, 0.0, 0.0])
            acc = np.zeros(6)
            derivative(
                state, np.zeros(3), cn, ce, hp.mass_kg, hp.x_g_m, hp.added_mass,
                np.linalg.inv(hp.mass_matrix), hp.linear_damping, hp.surge_quadratic_n_s2_m2,
                hp.strip_x_m, hp.strip_weight, acc,
            )  # fmt: skip
            out += hp.mass_matrix @ acc[3:]
        if env.waves is not None and env.waves.hs_m > 0.0:
            w = env.waves
            gamma = w.gamma if w.gamma is not None else dnv_gamma(w.hs_m, w.tp_s)
            beta = wave_beta_rad(math.radians(w.from_deg), heading_rad)
            out += mean_drift_force(self.params.tables, w.hs_m, w.tp_s, gamma, beta)
        return out

    def snapshot(self) -> dict[str, float]:
        """The true state as flat ``{name: value}`` in SI units, for logging (allocates)."""
        out = {"t_s": self.t}
        for k, name in enumerate(("north_m", "east_m", "heading_rad")):
            out[name] = float(self.eta[k])
            out[f"total_{name}"] = float(self.eta_total[k])
        for k, name in enumerate(("u_m_s", "v_m_s", "r_rad_s")):
            out[name] = float(self.nu[k])
        for load, vec in self.loads.items():
            for k, axis in enumerate(("x_n", "y_n", "n_nm")):
                out[f"{load}_{axis}"] = float(vec[k])
        s = self.thrusters.s
        for i, name in enumerate(self.thrusters.names):
            out[f"{name}_speed_rps"] = float(s[i, 0])
            out[f"{name}_angle_rad"] = float(s[i, 1])
            out[f"{name}_pitch"] = float(s[i, 2])
            out[f"{name}_thrust_n"] = float(s[i, 3])
            out[f"{name}_power_w"] = float(s[i, 4])
        pl = self.plant
        for b, name in enumerate(pl.params.buses):
            out[f"bus_{name}_load_w"] = float(pl.bus_load_w[b])
            out[f"bus_{name}_available_w"] = float(pl.bus_available_w[b])
        for g, name in enumerate(pl.gen_names):
            out[f"{name}_load_w"] = float(pl.gen_load_w[g])
        return out

    def max_thrust_n(self) -> dict[str, float]:
        """Bollard thrust of each thruster at full speed (and pitch) (N)."""
        rho = self.params.tables.rho_kg_m3
        return {t.name: t.bollard_thrust_n(rho) for t in self.params.thrusters}


def load_vessel(name_or_path: str | Path = "psv", seed: int = 0) -> Vessel:
    """Load a bundled vessel by name (``"psv"``) or a vessel YAML file by path.

    Raises
    ------
    ParameterError
        (a ``ValueError``) naming the file, line and key of a bad parameter.
    """
    return Vessel(read_vessel_file(name_or_path), seed=seed)
