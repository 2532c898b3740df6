"""``regulator`` allocation: what this regulator's own allocation can hold.

The demand goes to the Python reference's force allocation (``plc/reference``, the
twin of ``FB_FAL``) with the case's thrusters ready, scan after scan with the azimuths
at their set angles, until its configuration has settled (past the minimum dwell).
What the allocation sets is not always the demand (an azimuth along x pushes ahead only
until the reverse band, the tunnels share by capacity), so the command is then corrected
by the error between demand and achieved load, as the regulator's integral action would,
up to ``CORRECTIONS`` times. The demand holds when the allocation is not saturated, what
it sets gives the demand back (within ``TOLERANCE``, and never closer than the
allocation's own dead bands: ``reverse_band_kn`` in force, below which a free azimuth
keeps its angle, and ``hysteresis_knm`` in moment), and the set thrusts fit the
vessel's thrust ranges and the islands' available power. Its saturation logic (heading
first) is what decides.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hil_bench.capability.allocation import Allocation
from hil_bench.capability.capacity import Capacity
from plc.reference.allocation import ForceAllocation
from plc.reference.measurement import scans
from plc.reference.params import RegulatorParameters

SETTLE_SCANS = 20
"""Scans after the minimum dwell, for the angles and configuration to settle."""
CORRECTIONS = 30
"""Corrections of the command by the remaining error, each after ``CORRECTION_SCANS``."""
CORRECTION_SCANS = 10
TOLERANCE = 0.01
"""Relative error of the achieved load (and a thrust's excess over its range) allowed."""
SLOT_NAMES = ("az_ps", "az_sb", "bt1", "bt2")
"""The reference allocation's thruster slots, in its order."""
DWELL_CAP = 1_000_000
"""Where the reference allocation stops counting ``dwell_n`` (``FB_FAL``'s cap)."""


def vessel_slots(names_by_kind: dict[str, list[str]]) -> tuple[str, ...]:
    """The vessel's thrusters in the allocation's slot order (2 azimuths, then 2 tunnels).

    Raises
    ------
    ValueError
        When the vessel does not have exactly two azimuths and two tunnels.
    """
    az, bt = names_by_kind.get("azimuth", []), names_by_kind.get("tunnel", [])
    if len(az) != 2 or len(bt) != 2:
        raise ValueError(
            "--allocation regulator needs a vessel with 2 azimuths and 2 tunnels "
            f"(the regulator's layout); this one has {len(az)} and {len(bt)}"
        )
    return (*az, *bt)


def make_regulator_allocator(
    params: RegulatorParameters,
    slots: tuple[str, ...],
    new_fal: Callable[[], ForceAllocation] = ForceAllocation,
):
    """An :data:`~hil_bench.capability.allocation.Allocator` over the reference's FAL.

    ``slots`` names the vessel's thruster in each of the allocation's four slots;
    ``new_fal`` makes a fresh allocation of the reference's interface (another twin of
    ``FB_FAL``: a version's own ST, for ``hil-bench regress``).
    """
    n_scans = scans(params.min_dwell_s, params.cycle_s) + SETTLE_SCANS

    def allocate(cap: Capacity, tau_n: np.ndarray) -> Allocation:
        working = {t.name: t for t in cap.thrusters}
        ready = tuple(name in working for name in slots)
        tau = (tau_n[0] / 1e3, tau_n[1] / 1e3, tau_n[2] / 1e3)
        fal = new_fal()
        angle_fb = [0.0, 0.0]
        allowed = (
            max(params.reverse_band_kn, TOLERANCE * abs(tau[0])),
            max(params.reverse_band_kn, TOLERANCE * abs(tau[1])),
            max(params.hysteresis_knm, TOLERANCE * abs(tau[2])),
        )
        command = tau
        angle_fb = run_scans(fal, command, ready, angle_fb, params, n_scans)
        for _ in range(CORRECTIONS):
            miss = [d - a for a, d in zip(fal.achieved, tau, strict=True)]
            if _within(miss, allowed) or fal.saturated:
                break
            command = tuple(c + m for c, m in zip(command, miss, strict=True))
            angle_fb = run_scans(fal, command, ready, angle_fb, params, CORRECTION_SCANS)
        thrust_n = {}
        for k, name in enumerate(slots):
            if name in working:
                thrust_n[name] = 1e3 * (fal.az_thrust[k] if k < 2 else fal.bt_thrust[k - 2])
        miss = [d - a for a, d in zip(fal.achieved, tau, strict=True)]
        use = {name: working[name].utilisation(f) for name, f in thrust_n.items()}
        watts = [0.0] * len(cap.island_power_w)
        for name, f in thrust_n.items():
            t = working[name]
            watts[t.island] += t.power_at_w(min(max(f, t.min_n), t.max_n))
        holds = (
            not fal.saturated
            and not fal.fault
            and _within(miss, allowed)
            and all(u <= 1.0 + TOLERANCE for u in use.values())
            and all(w <= a for w, a in zip(watts, cap.island_power_w, strict=True))
        )
        return Allocation(holds, use)

    return allocate


def run_scans(
    fal: ForceAllocation,
    command: tuple[float, float, float],
    ready: tuple[bool, ...],
    angle_fb: list[float],
    params: RegulatorParameters,
    n_scans: int,
) -> list[float]:
    """``n_scans`` scans of ``fal`` at a constant command, each azimuth then at its set angle.

    The same as calling ``fal.update`` ``n_scans`` times, feeding its angles back, but a run
    of identical scans is counted instead of repeated: a scan's result depends only on the
    configuration, the set and fed-back angles, the command and whether the minimum dwell
    has passed (``dwell_n`` before the scan against the dwell in scans). When a scan leaves
    the configuration and the angles as it found them, with the angles fed back equal to
    the set ones, every following scan on the same side of the dwell repeats it exactly,
    and only ``dwell_n`` moves, as the skipped scans would move it.

    Returns
    -------
    list of float
        The azimuths' angles (rad) fed back to the next scan.
    """
    dwell_scans = scans(params.min_dwell_s, params.cycle_s)
    done = 0
    while done < n_scans:
        config, angle, before = fal.config, list(fal.angle), fal.dwell_n
        fal.update(command, ready, angle_fb, params)
        done += 1
        if fal.config == config and fal.angle == angle and angle == angle_fb:
            left = n_scans - done
            if before < dwell_scans:  # the next scans must still be inside the dwell
                left = min(left, dwell_scans - fal.dwell_n)
            fal.dwell_n = min(fal.dwell_n + left, DWELL_CAP)
            done += left
        angle_fb = list(fal.angle)
    return angle_fb


def _within(miss: list[float], allowed: tuple[float, float, float]) -> bool:
    return all(abs(m) <= a for m, a in zip(miss, allowed, strict=True))
