"""The regulator's parameters, read from ``plc/params.yaml`` by the schema
``plc/params_schema.yaml`` (:mod:`plc.param_schema`), which also makes their dataclass."""

from __future__ import annotations

from pathlib import Path

from plc.param_schema import PARAMS_FILE, SCHEMA

__all__ = ["PARAMS_FILE", "RegulatorParameters", "load_parameters"]

RegulatorParameters = SCHEMA.dataclass(
    "RegulatorParameters",
    __name__,
    "Every number of the regulator, SI inside except where a name says otherwise.",
)


def load_parameters(path: str | Path = PARAMS_FILE) -> RegulatorParameters:
    """Read and validate the regulator parameter file.

    Raises
    ------
    ParameterError
        Naming the file, line and key of the first bad value.
    """
    return RegulatorParameters(**SCHEMA.read(path))
