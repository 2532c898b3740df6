"""What the vessel can push with, per failure case: thrust ranges, power curves and islands.

Thrust and electrical power are those of the vessel file's K_T/K_Q curves at zero
inflow (bollard): an azimuth's thrust is ρK_T(0)n²D⁴ at speed n, a tunnel's is
ρK_T(p)n²D⁴ at its constant speed and pitch p; power is 2πρK_Q n³D⁵ over the drive
efficiency. A thruster's range ends where either full speed (pitch) or its rated power
is reached. Power comes from the generators of each island (bus sections joined by
closed ties), less a reserve fraction of their rating and the consumers' loads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vessel_model.params import RedundancyGroup, VesselParameters
from vessel_model.thruster_params import ThrusterParameters

POWER_POINTS = 41
"""Samples of each thruster's power curve over its thrust range."""


@dataclass(frozen=True)
class ThrusterCapacity:
    """One working thruster.

    Attributes
    ----------
    name, kind : str
    x_m, y_m : float
        Thrust centre, body axes.
    min_n, max_n : float
        Thrust range (N): azimuth 0..max (any direction), tunnel −reverse..forward (along y).
    thrust_n, power_w : ndarray
        Electrical power (W) against thrust (N) over the range, thrust ascending.
    island : int
        Index of the island that feeds it.
    """

    name: str
    kind: str
    x_m: float
    y_m: float
    min_n: float
    max_n: float
    thrust_n: np.ndarray
    power_w: np.ndarray
    island: int

    def power_at_w(self, thrust_n: float) -> float:
        """Electrical power (W) at a thrust (N) inside the range (magnitude for an azimuth)."""
        t = abs(thrust_n) if self.kind == "azimuth" else thrust_n
        return float(np.interp(t, self.thrust_n, self.power_w))

    def utilisation(self, thrust_n: float) -> float:
        """Thrust over the range's end on its side (0..1 inside the range)."""
        if self.kind == "azimuth" or thrust_n >= 0.0:
            return float(abs(thrust_n) / self.max_n)
        return float(thrust_n / self.min_n)


@dataclass(frozen=True)
class Capacity:
    """The working thrusters of one case and the power of its islands (W)."""

    case: str
    thrusters: tuple[ThrusterCapacity, ...]
    island_power_w: tuple[float, ...]


def _curve(t: ThrusterParameters, rho: float) -> tuple[np.ndarray, np.ndarray]:
    """Power (W) against thrust (N) over the thruster's range at zero inflow."""
    n_d4 = rho * t.diameter_m**4
    if t.kind == "azimuth":
        speed = np.linspace(0.0, t.max_speed_rps, 4 * POWER_POINTS)
        thrust = t.curve_kt[0] * n_d4 * speed**2
        power = 2.0 * math.pi * rho * t.curve_kq[0] * speed**3 * t.diameter_m**5
    else:
        pitch = np.linspace(t.curve_x[0], t.curve_x[-1], 4 * POWER_POINTS)
        speed = t.max_speed_rps
        thrust = np.interp(pitch, t.curve_x, t.curve_kt) * n_d4 * speed**2
        kq = np.interp(pitch, t.curve_x, t.curve_kq)
        power = 2.0 * math.pi * rho * kq * speed**3 * t.diameter_m**5
    power = power / t.efficiency
    ok = power <= t.rated_power_w
    lo, hi = thrust[ok].min(), thrust[ok].max()
    grid = np.linspace(lo, hi, POWER_POINTS)
    order = np.argsort(thrust)
    return grid, np.interp(grid, thrust[order], power[order])


def _islands(vessel: VesselParameters, lost_buses: set[str]) -> dict[str, int]:
    """Island index of each live bus section (closed ties between live sections join)."""
    plant = vessel.power_plant
    label = {b: i for i, b in enumerate(plant.buses) if b not in lost_buses}
    changed = True
    while changed:
        changed = False
        for tie in plant.ties:
            a, b = tie.between
            if tie.closed and a in label and b in label and label[a] != label[b]:
                label[a] = label[b] = min(label[a], label[b])
                changed = True
    ids = {v: k for k, v in enumerate(sorted(set(label.values())))}
    return {b: ids[v] for b, v in label.items()}


def capacity(
    vessel: VesselParameters, group: RedundancyGroup | None, reserve: float = 0.10
) -> Capacity:
    """The capacity left after ``group`` fails (None: intact), with a power ``reserve``.

    Parameters
    ----------
    reserve : float
        Fraction of each island's online generator rating held back (0.10: 10 %).
    """
    lost_t = set(group.thrusters) if group else set()
    lost_g = set(group.generators) if group else set()
    lost_b = set(group.buses) if group else set()
    island = _islands(vessel, lost_b)
    plant = vessel.power_plant
    power = [0.0] * (max(island.values(), default=-1) + 1)
    for g in plant.generators:
        if g.name not in lost_g and g.bus in island:
            power[island[g.bus]] += (1.0 - reserve) * g.rated_kw * 1e3
    for c in plant.consumers:
        if c.bus in island:
            power[island[c.bus]] -= c.load_kw * 1e3
    rho = vessel.tables.rho_kg_m3
    working = []
    for t in vessel.thrusters:
        if t.name in lost_t or t.bus not in island:
            continue
        thrust, watts = _curve(t, rho)
        working.append(
            ThrusterCapacity(
                t.name, t.kind, t.x_m, t.y_m, float(thrust[0]), float(thrust[-1]),
                thrust, watts, island[t.bus],
            )
        )  # fmt: skip
    name = group.name if group else "intact"
    return Capacity(name, tuple(working), tuple(max(0.0, p) for p in power))
