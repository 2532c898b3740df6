"""``hil-bench --help`` and ``hil-bench validate`` load only what they use (issue 21): no
protocol stack, no certificates, no asyncio, no plotting, no cluster; ``--help`` not even
NumPy. Each command runs in a process of its own, which then names every module it
loaded.

``validate`` reads the scenario, the vessel's parameters and the task configuration
without the simulator's numba kernels (nor numba's scipy), and checks ST compiled before
from the compile cache without the soft-PLC's compiler (lark) or its compiled backend.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CHILD = """
import sys
from hil_bench.cli import main
try:
    status = main(sys.argv[1:])
except SystemExit as exc:
    status = exc.code
print("MODULES", " ".join(sorted(sys.modules)))
sys.exit(status)
"""
NOWHERE = ("asyncua", "pymodbus", "cryptography", "asyncio", "matplotlib", "dask",
           "distributed")  # fmt: skip
"""Packages neither command needs."""
KERNELS = ("numba", "llvmlite", "scipy", "lark")
"""Packages of the simulator's kernels and the soft-PLC's compiler."""
RUNNING = ("hil_bench.runner", "vessel_model.vessel", "vessel_model.step_kernel",
           "plc.softplc.compiler", "plc.softplc.compiled", "plc.softplc.native")  # fmt: skip
"""Modules that run a scenario or compile ST, which a check of files compiled before does
without."""
VALIDATED = ("scenarios/paper_beam_sea.yaml", "scenarios/paper_beam_sea_opcua.yaml",
             "scenarios/paper_beam_sea_modbus.yaml")  # fmt: skip


def _loaded(*args: str) -> set[str]:
    """The modules a ``hil-bench`` process with ``args`` loaded; it exits 0."""
    done = subprocess.run([sys.executable, "-c", CHILD, *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    line = next(ln for ln in done.stdout.splitlines() if ln.startswith("MODULES "))
    return set(line.split()[1:])


def _packages(modules: set[str]) -> set[str]:
    return {name.split(".")[0] for name in modules}


def test_help_loads_only_what_it_uses():
    loaded = _packages(_loaded("--help"))
    absent = {*NOWHERE, *KERNELS, "numpy"}
    assert not loaded & absent, sorted(loaded & absent)


def test_validate_loads_neither_the_kernels_nor_the_compiler():
    _loaded("validate", *VALIDATED)  # the first check of the ST may compile it
    loaded = _loaded("validate", *VALIDATED)
    found = (_packages(loaded) & {*NOWHERE, *KERNELS}) | (loaded & set(RUNNING))
    assert not found, sorted(found)
