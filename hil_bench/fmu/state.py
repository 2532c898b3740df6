"""The vessel's true state, loads, thrusters and power as FMU outputs, named and scaled as
their ``log.csv`` columns (:func:`hil_bench.recorder.log_columns`, docs/run-folder.md)."""

from __future__ import annotations

import math
from collections.abc import Callable

from hil_bench.recorder import LOADS, THRUSTER_FIELDS, VESSEL_FIELDS, log_columns
from vessel_model import Vessel

Reader = Callable[[Vessel], float]
STATE_PREFIXES = ("vessel.", "load.", "thr.", "power.")
"""The log's column groups that the vessel FMU gives as outputs."""
_TO_KILO = 1e-3


def _pose(k: int, total: bool) -> Reader:
    """Reader of η (or η plus wave motion) component ``k``, the heading in degrees."""
    if total:
        return (lambda v: math.degrees(v.eta_total[2])) if k == 2 else (lambda v: v.eta_total[k])
    return (lambda v: math.degrees(v.eta[2])) if k == 2 else (lambda v: v.eta[k])


def _vessel_readers() -> dict[str, Reader]:
    pose = {f"{'total_' if total else ''}{axis}": _pose(k, total)
            for total in (False, True)
            for k, axis in enumerate(("north_m", "east_m", "heading_deg"))}  # fmt: skip
    pose["u_m_s"] = lambda v: v.nu[0]
    pose["v_m_s"] = lambda v: v.nu[1]
    pose["r_deg_s"] = lambda v: math.degrees(v.nu[2])
    return {f"vessel.{name}": pose[name] for name in VESSEL_FIELDS}


def _load_readers() -> dict[str, Reader]:
    out: dict[str, Reader] = {}
    for source in LOADS:
        for k, axis in enumerate(("x_kn", "y_kn", "n_knm")):
            if source == "thrust":  # the thrusters' own force vector, as the recorder takes it
                out[f"load.{source}_{axis}"] = lambda v, k=k: v.thrusters.force[k] * _TO_KILO
            else:
                out[f"load.{source}_{axis}"] = lambda v, s=source, k=k: v.loads[s][k] * _TO_KILO
    return out


_THRUSTER_UNITS: dict[str, Callable[[float], float]] = {
    "rpm": lambda rps: rps * 60.0,
    "angle_deg": math.degrees,
    "pitch_pct": lambda fraction: fraction * 100.0,
    "thrust_kn": lambda n: n * _TO_KILO,
    "power_kw": lambda w: w * _TO_KILO,
}
"""From the thruster state's columns (rev/s, rad, pitch fraction, N, W) to the log's units,
in the order of :data:`THRUSTER_FIELDS`."""


def _thruster_readers(vessel: Vessel) -> dict[str, Reader]:
    out: dict[str, Reader] = {}
    for i, name in enumerate(vessel.thrusters.names):
        for j, field in enumerate(THRUSTER_FIELDS):
            unit = _THRUSTER_UNITS[field]
            out[f"thr.{name}.{field}"] = lambda v, i=i, j=j, unit=unit: unit(v.thrusters.s[i, j])
    return out


def _power_readers(vessel: Vessel) -> dict[str, Reader]:
    plant = vessel.plant
    out: dict[str, Reader] = {}
    for b, bus in enumerate(plant.params.buses):
        out[f"power.bus_{bus}_load_kw"] = lambda v, b=b: v.plant.bus_load_w[b] * _TO_KILO
        out[f"power.bus_{bus}_available_kw"] = lambda v, b=b: v.plant.bus_available_w[b] * _TO_KILO
    for g, gen in enumerate(plant.gen_names):
        out[f"power.{gen}_load_kw"] = lambda v, g=g: v.plant.gen_load_w[g] * _TO_KILO
    return out


def state_outputs(vessel: Vessel) -> list[tuple[str, Reader]]:
    """Each log column of :data:`STATE_PREFIXES` for ``vessel``, in log order, with its
    reader (a vessel of the same file to the value, in the log's unit).

    Raises
    ------
    RuntimeError
        If the log's columns are not the ones read here (the recorder changed them).
    """
    readers = {**_vessel_readers(), **_load_readers(), **_thruster_readers(vessel),
               **_power_readers(vessel)}  # fmt: skip
    columns = [c for c in log_columns(vessel, []) if c.startswith(STATE_PREFIXES)]
    if set(columns) != set(readers):
        differ = sorted(set(columns) ^ set(readers))
        raise RuntimeError(f"the log's state columns are not the FMU's: {', '.join(differ)}")
    return [(c, readers[c]) for c in columns]
