"""The FMUs against the bench's own SIL-ST run of the paper's case (issue 24).

- fmpy steps the vessel FMU under the commands the bench's run applied, step by step: the
  same steps in the same order, so the same states to the bit, and its state outputs read
  as the run's log.csv columns (written at 6 significant digits).
- libcosimpy runs both FMUs on the OSP system structure. Its fixed-step master steps both
  from t to t + h and then hands the outputs over; the PLC FMU's outputs at t + h are the
  scans' that started before t + h, which is what the bench reads at t + h whenever a
  scan's outputs come after its start (the paper's modelled execution time: they do). So
  the vessel, the PLC's outputs and the position and heading errors are the bench's to the
  bit; the runtime's scan count, stamped on reading, lags the bench's by the one scan that
  starts at t + h (docs/fmu.md).
"""

from __future__ import annotations

import gc
import math

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from hil_bench.fmu.build import VESSEL_FMU
from hil_bench.fmu.osp import OSP_FILE
from hil_bench.runlog import iter_log

POSE = ("vessel.north_m", "vessel.east_m", "vessel.heading_deg")


def _heading_deg(eta: np.ndarray) -> np.ndarray:
    """The log's heading (deg) of each row's ψ (rad)."""
    return np.array([math.degrees(psi) for psi in eta[:, 2]])


def _errors(pose: np.ndarray, setpoint: tuple[float, float, float]) -> np.ndarray:
    """Position (m) and heading (deg, in [-180, 180)) error of each (north, east, heading
    in deg) row, written out here from their definition in docs/run-folder.md."""
    n, e, h = setpoint
    return np.array([(math.hypot(r[0] - n, r[1] - e), (r[2] - h + 180.0) % 360.0 - 180.0)
                     for r in pose])  # fmt: skip


def test_fmpy_replays_the_bench_commands_to_the_same_states(fmu_system, bench_run):
    path = str(fmu_system / VESSEL_FMU)
    md = read_model_description(path)
    ref = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(path),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="vessel",
    )
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        inputs = [ref[n] for n in _command_names(bench_run)]
        header, blocks = iter_log(bench_run.folder)
        logged = np.vstack(list(blocks))
        columns = [c for c in header if c.split(".")[0] in ("vessel", "load", "thr", "power")]
        states = [ref[c] for c in columns]
        dt = bench_run.scenario.dt_s
        pose, rows = [], []
        for k, commands in enumerate(bench_run.commands):
            fmu.setReal(inputs, list(commands))
            fmu.doStep(k * dt, dt)
            values = fmu.getReal(states)
            pose.append(values[:3])
            rows.append(values)
        with pytest.raises(Exception, match="status 2"):  # not a whole number of dt: refused
            fmu.doStep(len(bench_run.commands) * dt, 1.5 * dt)
    finally:
        fmu.terminate()
        fmu.freeInstance()
    pose = np.array(pose)
    expected = np.column_stack([bench_run.eta[:, 0], bench_run.eta[:, 1],
                                _heading_deg(bench_run.eta)])  # fmt: skip
    assert np.array_equal(pose, expected)  # to the bit, every step
    at = [header.index(c) for c in columns]
    np.testing.assert_allclose(np.array(rows), logged[:, at], rtol=5e-6, atol=1e-9)


def _command_names(bench_run) -> list[str]:
    """The vessel's command names, in its command frame's order (the bench names them)."""
    from vessel_model import load_vessel

    return load_vessel(bench_run.scenario.vessel).commands.names


def test_libcosim_runs_both_fmus_in_the_bench_order_to_the_bit(fmu_system, bench_run):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_osp_config_file(str(fmu_system / OSP_FILE))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    try:
        vessel = execution.slave_index_from_instance_name("vessel")
        plc = execution.slave_index_from_instance_name("plc")
        vref = {v.name.decode(): v.reference for v in execution.slave_variables(vessel)}
        pref = {v.name.decode(): v.reference for v in execution.slave_variables(plc)}
        layout = bench_run.layout
        reals = [t.tag for t in bench_run.tags if t.tag in layout.output_slot
                 and t.iec_type == "REAL" and not t.runtime]  # fmt: skip
        real_names = [t.bench or t.tag for t in bench_run.tags if t.tag in reals]
        pose_refs = [vref[n] for n in POSE]
        plc_refs = [pref[n] for n in real_names]
        scans_ref = [pref["SYS.udiScans"]]
        pose, outputs, scans = [], [], []
        for _ in bench_run.t_s:
            assert execution.step(1)
            pose.append(observer.last_real_values(vessel, pose_refs))
            outputs.append(observer.last_real_values(plc, plc_refs))
            scans.append(observer.last_integer_values(plc, scans_ref)[0])
    finally:
        del observer, execution
        gc.collect()  # the FMUs are freed while Python runs, not at its exit
    pose = np.array(pose)
    expected = np.column_stack([bench_run.eta[:, 0], bench_run.eta[:, 1],
                                _heading_deg(bench_run.eta)])  # fmt: skip
    assert np.array_equal(pose, expected)
    setpoint = bench_run.scenario.setpoint
    assert np.array_equal(_errors(pose, setpoint), bench_run.errors)
    assert bench_run.errors[-1, 0] > 5.0  # the weather moved the vessel: a real comparison
    # after step k the PLC FMU shows the outputs the vessel takes for step k + 1: the bench
    # records those with step k + 1
    slots = [layout.output_slot[t] for t in reals]
    assert np.array_equal(np.array(outputs)[:-1], bench_run.outputs[1:, slots])
    bench_scans = bench_run.outputs[1:, layout.output_slot["SYS.udiScans"]]
    lag = bench_scans - np.array(scans)[:-1]
    assert set(lag.tolist()) <= {0.0, 1.0} and lag.max() == 1.0
