"""The regression's ``FB_FAL`` probe (:mod:`hil_bench.regress.st_allocation`) against the
Python reference's force allocation, on both ST backends.

The compiled backend's ``gather`` reads REALs, then BOOLs, then integers; the probe must
take each value by the order ``gather`` returns, not the order it asked in.
"""

from __future__ import annotations

import shutil

import pytest

from hil_bench.regress.st_allocation import PROBE, PROBE_ST, StForceAllocation
from plc import ST_DIR
from plc.reference.allocation import ForceAllocation
from plc.reference.params import load_parameters
from plc.softplc import compile_st

P = load_parameters()
# demands (kN, kN, kN·m) that take the allocation through its configurations: surge and
# sway with a yaw that tunnels take, a yaw beyond them, and a pure surge
DEMANDS = [(50.0, 80.0, 300.0), (0.0, 20.0, -1500.0), (200.0, 0.0, 0.0), (-80.0, -60.0, 900.0)]
READY = [(True, True, True, True), (True, True, False, True), (True, False, True, True)]


@pytest.fixture(scope="module")
def probe_st(tmp_path_factory):
    folder = tmp_path_factory.mktemp("probe")
    for f in ST_DIR.glob("*.st"):
        shutil.copyfile(f, folder / f.name)
    (folder / f"{PROBE}.st").write_text(PROBE_ST, encoding="utf-8")
    return folder


@pytest.mark.parametrize("backend", ["python", "compiled"])
def test_the_probe_allocates_as_the_reference_on_each_backend(probe_st, backend):
    st = StForceAllocation(compile_st(probe_st, backend=backend), cycle_ms=100)
    ref = ForceAllocation()
    for ready in READY:
        for tau in DEMANDS:
            for _ in range(3):  # past the dwell: a switch may wait for it
                st.update(tau, ready, (0.0, 0.0), P)
                ref.update(tau, ready, (0.0, 0.0), P)
            assert st.config == ref.config, (ready, tau)
            assert (st.saturated, st.fault) == (ref.saturated, ref.fault)
            # REAL (float32) in the ST against float64 in the reference
            assert st.angle == pytest.approx(ref.angle, abs=1e-5)
            assert st.az_thrust == pytest.approx(ref.az_thrust, rel=1e-5, abs=1e-3)
            assert st.bt_thrust == pytest.approx(ref.bt_thrust, rel=1e-5, abs=1e-3)
            assert st.achieved == pytest.approx(ref.achieved, rel=1e-5, abs=1e-2)
            assert st.dwell_n == ref.dwell_n
