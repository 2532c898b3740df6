"""A version's own ``FB_FAL``, run on the soft-PLC engine, in the place of the reference's.

The quasi-static capability of ``--allocation regulator`` asks the Python reference's
force allocation (:class:`plc.reference.allocation.ForceAllocation`) what it sets. A
version's capability must come from that version's ST, so that a change to its allocation
shows: :class:`StForceAllocation` has the reference's interface and runs ``FB_FAL`` of the
version, one scan of a probe PROGRAM per update, on the Python ST backend (a new version
compiles in a second or two, none of the compiled backend's half minute).
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

from plc.softplc import compile_st

PROBE = "RG_FAL_PROBE"
PROBE_ST = f"""PROGRAM {PROBE}
(* Written by hil-bench regress: one call of FB_FAL per scan, its inputs set from outside. *)
VAR
    fal : FB_FAL;
    arTau : T_Real3;
    axReady : T_Bool4;
    arAngleFb : T_Real2;
END_VAR
fal(arTau := arTau, axReady := axReady, arAngleFb := arAngleFb, xReset := FALSE);
END_PROGRAM
"""
OUTPUTS = ("eConfig", "arAngle[1]", "arAngle[2]", "arAzThrust[1]", "arAzThrust[2]",
           "arBtThrust[1]", "arBtThrust[2]", "arAchieved[1]", "arAchieved[2]",
           "arAchieved[3]", "xSaturated", "xFault", "diDwellN")  # fmt: skip


class StForceAllocation:
    """``FB_FAL`` of one compiled probe project, fresh, with the reference's attributes.

    Attributes (as :class:`~plc.reference.allocation.ForceAllocation`): ``config``,
    ``angle`` (rad), ``az_thrust``, ``bt_thrust`` (kN), ``achieved`` (kN, kN, kN·m),
    ``saturated``, ``fault`` and ``dwell_n`` (settable: the scans since the last switch).
    """

    def __init__(self, project, cycle_ms: int) -> None:
        inst = project.instance(PROBE, cycle_ms=cycle_ms)
        self._scan = inst.scan
        self._put_reals = inst.scatter_reals(
            ["arTau[1]", "arTau[2]", "arTau[3]", "arAngleFb[1]", "arAngleFb[2]"]
        )
        self._put_ready = inst.scatter_bools([f"axReady[{k}]" for k in range(1, 5)])
        wanted = [f"fal.{name}" for name in OUTPUTS]
        order, self._gather = inst.gather(wanted)  # a backend may read them in its own order
        self._at = [order.index(path) for path in wanted]
        self._dwell = inst.slot("fal.diDwellN")[:2]
        self._read()

    def _read(self) -> None:
        got = self._gather()
        v = [got[k] for k in self._at]
        self.config = v[0]
        self.angle = [v[1], v[2]]
        self.az_thrust, self.bt_thrust = [v[3], v[4]], [v[5], v[6]]
        self.achieved = (v[7], v[8], v[9])
        self.saturated, self.fault = bool(v[10]), bool(v[11])

    @property
    def dwell_n(self) -> int:
        holder, item = self._dwell
        return int(holder[item])

    @dwell_n.setter
    def dwell_n(self, n: int) -> None:
        holder, item = self._dwell
        holder[item] = int(n)

    def update(self, tau, ready, angle_fb, p) -> None:
        """One scan of ``FB_FAL`` with demand ``tau`` (kN, kN, kN·m), ``ready`` (az_ps,
        az_sb, bt1, bt2) and the azimuths' angles ``angle_fb`` (rad); ``p`` is unused (the
        ST reads its own GVL_PAR)."""
        self._put_reals([tau[0], tau[1], tau[2], angle_fb[0], angle_fb[1]])
        self._put_ready(list(ready))
        self._scan()
        self._read()


def st_allocation_factory(st_dir: Path, scratch: Path, cycle_ms: int) -> Callable[[], object]:
    """A maker of fresh :class:`StForceAllocation` of the ST in ``st_dir``; the probe project
    (the ST and the probe PROGRAM) is written to ``scratch`` and compiled once.

    Raises
    ------
    StError
        If the version's ST has no ``FB_FAL`` of the reference's interface.
    """
    scratch.mkdir(parents=True, exist_ok=True)
    for f in Path(st_dir).glob("*.st"):
        shutil.copyfile(f, scratch / f.name)
    (scratch / f"{PROBE}.st").write_text(PROBE_ST, encoding="utf-8")
    project = compile_st(scratch, backend="python")
    return lambda: StForceAllocation(project, cycle_ms)
