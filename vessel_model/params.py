"""Vessel parameter files (YAML): reading and validation into parameter objects."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dpkit.yamlfile import ParameterError, Section, load_yaml
from vessel_model.hull_params import HullParameters, crossflow_strips
from vessel_model.hydro import HydroTables, load_hydro
from vessel_model.power_params import BusTie, Consumer, Generator, PowerPlantParameters
from vessel_model.sensor_params import SensorParameters
from vessel_model.thruster_params import ThrusterParameters
from vessel_model.wind_params import Windage

DATA_DIR = Path(__file__).parent / "data"


@dataclass(frozen=True)
class RedundancyGroup:
    """What one single failure takes out: thrusters, generators and bus sections (names)."""

    name: str
    thrusters: tuple[str, ...]
    generators: tuple[str, ...]
    buses: tuple[str, ...]


@dataclass(frozen=True)
class VesselParameters:
    """Everything that describes one vessel."""

    name: str
    description: str
    source: str
    tables: HydroTables
    hull: HullParameters
    windage: Windage
    thrusters: list[ThrusterParameters]
    power_plant: PowerPlantParameters
    sensors: list[SensorParameters]
    redundancy_groups: tuple[RedundancyGroup, ...] = ()


def resolve_vessel_path(name_or_path: str | Path) -> Path:
    """A bundled vessel name (``"psv"``) or a path to a vessel YAML file."""
    candidate = Path(name_or_path)
    if candidate.suffix in (".yaml", ".yml") or candidate.exists():
        return candidate
    bundled = DATA_DIR / f"{name_or_path}.yaml"
    if not bundled.exists():
        names = sorted(p.stem for p in DATA_DIR.glob("*.yaml"))
        raise ParameterError(f"unknown vessel {name_or_path!r}; bundled: {', '.join(names)}")
    return bundled


def read_vessel_file(name_or_path: str | Path) -> VesselParameters:
    """Read and validate a vessel file.

    Raises
    ------
    ParameterError
        Naming the file, line and key of the first problem.
    """
    path = resolve_vessel_path(name_or_path)
    where = str(path)
    root = Section(load_yaml(path), where)
    try:
        tables = load_hydro(path.parent / root.text("hydro_tables"))
    except ParameterError as exc:
        raise root.error("hydro_tables", str(exc)) from None
    hull = _hull(root.section("hull"), tables)
    windage = _windage(root.section("windage"))
    curves = root.section("curves")
    plant = _power_plant(root.section("power_plant"))
    thrusters = [_thruster(s, curves, plant) for s in root.sections("thrusters")]
    _unique(root, "thrusters", [t.name for t in thrusters])
    sensors = [_sensor(s) for s in root.sections("sensors")]
    sensors += _thruster_feedback(root.section("thruster_feedback"), thrusters)
    _unique(root, "sensors", [s.name for s in sensors])
    groups = (
        tuple(_group(g, thrusters, plant) for g in root.sections("redundancy_groups"))
        if root.has("redundancy_groups")
        else ()
    )
    _unique(root, "redundancy_groups", [g.name for g in groups])
    params = VesselParameters(
        name=root.text("name"),
        description=root.text("description", ""),
        source=where,
        tables=tables,
        hull=hull,
        windage=windage,
        thrusters=thrusters,
        power_plant=plant,
        sensors=sensors,
        redundancy_groups=groups,
    )
    root.done()
    return params


def _unique(root: Section, key: str, names: list[str]) -> None:
    seen = set()
    for n in names:
        if n in seen:
            raise root.error(key, f"duplicate name {n!r}")
        seen.add(n)


def _group(
    s: Section, thrusters: list[ThrusterParameters], plant: PowerPlantParameters
) -> RedundancyGroup:
    known = {
        "thrusters": [t.name for t in thrusters],
        "generators": [g.name for g in plant.generators],
        "buses": list(plant.buses),
    }
    names = {}
    for key, choices in known.items():
        value = s.raw(key, [])
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise s.error(key, "expected a list of names")
        for v in value:
            if v not in choices:
                raise s.error(key, f"unknown {key[:-1]} {v!r}; known: {', '.join(choices)}")
        names[key] = tuple(value)
    g = RedundancyGroup(s.text("name"), names["thrusters"], names["generators"], names["buses"])
    s.done()
    return g


def _hull(s: Section, tables: HydroTables) -> HullParameters:
    x, w = crossflow_strips(
        tables.lpp_m,
        tables.draught_m,
        s.number("crossflow_cd", min_value=0.0, max_value=3.0),
        tables.rho_kg_m3,
        s.integer("crossflow_strips", 20, min_value=1, max_value=1000),
    )
    hull = HullParameters(
        rigid_body_mass=tables.rigid_body_mass,
        added_mass=tables.added_mass_low_frequency(),
        linear_damping=tables.damping_low_frequency(),
        surge_quadratic_n_s2_m2=s.number("surge_quadratic_n_s2_m2", min_value=0.0),
        strip_x_m=x,
        strip_weight=w,
    )
    s.done()
    if np.any(np.linalg.eigvalsh(hull.mass_matrix) <= 0.0):
        raise s.error("crossflow_cd", "mass matrix from the tables is not positive definite")
    return hull


def _windage(s: Section) -> Windage:
    w = Windage(
        frontal_area_m2=s.number("frontal_area_m2", positive=True),
        lateral_area_m2=s.number("lateral_area_m2", positive=True),
        lateral_centroid_m=s.number("lateral_centroid_m"),
        length_overall_m=s.number("length_overall_m", positive=True),
        cd_t=s.number("cd_t", positive=True),
        cd_l_af_bow=s.number("cd_l_af_bow", positive=True),
        cd_l_af_stern=s.number("cd_l_af_stern", positive=True),
        delta=s.number("delta", min_value=0.0, max_value=1.0),
        rho_air_kg_m3=s.number("rho_air_kg_m3", 1.224, positive=True),
    )
    s.done()
    return w


def _curve(curves: Section, name: str, kind: str, at: Section) -> tuple[np.ndarray, ...]:
    if not curves.has(name):
        raise at.error("curve", f"no curve {name!r} under curves")
    c = curves.section(name)
    xkey = "advance_ratio" if kind == "azimuth" else "pitch"
    other = "pitch" if kind == "azimuth" else "advance_ratio"
    if c.has(other):
        raise c.error(other, f"a {kind} curve is tabulated against {xkey}")
    x = np.array(c.vector(xkey))
    kt = np.array(c.vector("kt", len(x)))
    kq = np.array(c.vector("kq", len(x)))
    c.done()
    if len(x) < 2 or np.any(np.diff(x) <= 0):
        raise c.error(xkey, "needs at least 2 strictly increasing values")
    if np.any(kq <= 0):
        raise c.error("kq", "K_Q must be positive")
    if kind == "tunnel" and (x[0] > -1.0 or x[-1] < 1.0):
        raise c.error(xkey, "tunnel pitch must span -1 to 1 (fractions of full pitch)")
    if kind == "azimuth" and x[0] != 0.0:
        raise c.error(xkey, "azimuth curve must start at J = 0")
    return x, kt, kq


def _thruster(s: Section, curves: Section, plant: PowerPlantParameters) -> ThrusterParameters:
    kind = s.text("type", choices=("azimuth", "tunnel"))
    pos = s.vector("position_m", 2)
    bus = s.text("bus")
    if bus not in plant.buses:
        raise s.error("bus", f"unknown bus {bus!r}; buses are {', '.join(plant.buses)}")
    x, kt, kq = _curve(curves, s.text("curve"), kind, s)
    azimuth = kind == "azimuth"
    rpm = s.number("max_rpm" if azimuth else "constant_rpm", positive=True)
    t = ThrusterParameters(
        name=s.text("name"),
        kind=kind,
        x_m=pos[0],
        y_m=pos[1],
        bus=bus,
        diameter_m=s.number("diameter_m", positive=True),
        max_speed_rps=rpm / 60.0,
        speed_time_constant_s=s.number("rpm_time_constant_s", positive=True),
        speed_rate_rps_s=s.number("rpm_rate_max_rpm_s", positive=True) / 60.0 if azimuth else 0.0,
        slew_rate_rad_s=math.radians(s.number("slew_rate_deg_s", positive=True))
        if azimuth
        else 0.0,
        pitch_time_constant_s=0.0 if azimuth else s.number("pitch_time_constant_s", min_value=0.0),
        pitch_rate_per_s=0.0 if azimuth else s.number("pitch_rate_pct_s", positive=True) / 100.0,
        rated_power_w=s.number("rated_power_kw", positive=True) * 1e3,
        efficiency=s.number("efficiency", min_value=0.05, max_value=1.0),
        wake_fraction=s.number("wake_fraction", min_value=0.0, max_value=0.9) if azimuth else 0.0,
        curve_x=x,
        curve_kt=kt,
        curve_kq=kq,
        gear_ratio=s.number("gear_ratio", 1.0, positive=True),
        on_command_loss=s.text("on_command_loss", "hold", choices=("hold", "zero")),
    )
    s.done()
    return t


def _power_plant(s: Section) -> PowerPlantParameters:
    buses = s.raw("buses")
    if not isinstance(buses, list) or not buses or not all(isinstance(b, str) for b in buses):
        raise s.error("buses", "expected a non-empty list of section names")
    if len(set(buses)) != len(buses):
        raise s.error("buses", "section names must be unique")

    def on_bus(item: Section) -> str:
        bus = item.text("bus")
        if bus not in buses:
            raise item.error("bus", f"unknown bus {bus!r}; buses are {', '.join(buses)}")
        return bus

    gens = []
    for g in s.sections("generators"):
        gens.append(Generator(g.text("name"), on_bus(g), g.number("rated_kw", positive=True)))
        g.done()
    consumers = []
    for c in s.sections("consumers") if s.has("consumers") else []:
        consumers.append(Consumer(c.text("name"), on_bus(c), c.number("load_kw", min_value=0.0)))
        c.done()
    ties = []
    for t in s.sections("bus_ties") if s.has("bus_ties") else []:
        between = t.raw("between")
        if (
            not isinstance(between, list)
            or len(between) != 2
            or any(b not in buses for b in between)
            or between[0] == between[1]
        ):
            raise t.error("between", f"expected two different buses of {', '.join(buses)}")
        ties.append(BusTie(t.text("name"), (between[0], between[1]), t.flag("closed")))
        t.done()
    s.done()
    return PowerPlantParameters(tuple(buses), tuple(gens), tuple(consumers), tuple(ties))


def _sensor(s: Section) -> SensorParameters:
    kind = s.text("type", choices=("dgnss", "gyro", "wind"))
    name = s.text("name")
    rate = s.number("rate_hz", positive=True, max_value=1000.0)
    if kind == "dgnss":
        noise = {"north_m": s.number("noise_std_m", 0.0, min_value=0.0)}
        bias = {"north_m": s.number("bias_std_m", 0.0, min_value=0.0)}
        noise["east_m"], bias["east_m"] = noise["north_m"], bias["north_m"]
        p = SensorParameters(
            name, kind, rate, noise, bias,
            bias_time_constant_s=s.number("bias_time_constant_s", 300.0, positive=True),
            antenna_m=tuple(s.vector("antenna_m", 2, [0.0, 0.0])),
        )  # fmt: skip
    elif kind == "gyro":
        p = SensorParameters(
            name, kind, rate, {"heading_deg": s.number("noise_std_deg", 0.0, min_value=0.0)}
        )
    else:
        p = SensorParameters(
            name,
            kind,
            rate,
            {
                "speed_m_s": s.number("speed_noise_std_m_s", 0.0, min_value=0.0),
                "from_rel_deg": s.number("direction_noise_std_deg", 0.0, min_value=0.0),
            },
        )
    s.done()
    return p


def _thruster_feedback(s: Section, thrusters: list[ThrusterParameters]) -> list[SensorParameters]:
    rate = s.number("rate_hz", positive=True, max_value=1000.0)
    noise = {
        "rpm": s.number("rpm_noise_std", 0.0, min_value=0.0),
        "power_kw": s.number("power_noise_std_kw", 0.0, min_value=0.0),
    }
    s.done()
    return [
        SensorParameters(t.name, "thruster", rate, noise, thruster=i, thruster_kind=t.kind)
        for i, t in enumerate(thrusters)
    ]
