"""``hil-bench --help`` and ``hil-bench validate`` load only what they use (issue 21): no
protocol stack, no certificates, no asyncio, no plotting, no cluster; ``--help`` not even
NumPy. Each command runs in a process of its own, which then names every module it
loaded.

``validate`` still loads numba, scipy (through numba) and lark: the vessel's parameter
classes live beside their kernels, the soft-PLC's task configuration beside its engine,
and the ST check parses through the engine. That is what stands in the way of the
0.5 s asked (``benchmarks/cli_start.py`` measures it).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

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


def _loaded(*args: str) -> set[str]:
    """The top-level packages a ``hil-bench`` process with ``args`` loaded; it exits 0."""
    done = subprocess.run([sys.executable, "-c", CHILD, *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    line = next(ln for ln in done.stdout.splitlines() if ln.startswith("MODULES "))
    return {name.split(".")[0] for name in line.split()[1:]}


@pytest.mark.parametrize(
    ("args", "absent"),
    [
        (("--help",), (*NOWHERE, "numpy", "numba", "scipy", "lark")),
        (("validate", "scenarios/paper_beam_sea.yaml", "scenarios/paper_beam_sea_opcua.yaml",
          "scenarios/paper_beam_sea_modbus.yaml"), NOWHERE),
    ],
    ids=["help", "validate"],
)  # fmt: skip
def test_a_command_loads_only_what_it_uses(args, absent):
    loaded = _loaded(*args)
    assert not loaded & set(absent), sorted(loaded & set(absent))
