"""The vessel and the soft-PLC running the ST as FMI 2.0 co-simulation FMUs (pythonfmu), and
an Open Simulation Platform system structure joining them on the tag file's connections.

Each FMU wraps what the bench already runs: the vessel FMU steps :class:`vessel_model.Vessel`
through :class:`hil_bench.bench_io.BenchIO` as :func:`hil_bench.runner.run` does; the PLC
FMU drives the SIL-ST link's :class:`plc.softplc.task.PlcTask`. Variables are named as the
bench names them (:mod:`hil_bench.fmu.names`). See docs/fmu.md.
"""
