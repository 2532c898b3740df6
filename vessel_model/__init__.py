"""Vessel simulator: physics only (hull, environment, thrusters, power plant, sensors)."""

import importlib

from dpkit.yamlfile import ParameterError

_LAZY = {
    "Current": "vessel_model.environment",
    "Environment": "vessel_model.environment",
    "Waves": "vessel_model.environment",
    "Wind": "vessel_model.environment",
    "DEFAULT_DT_S": "vessel_model.vessel",
    "Vessel": "vessel_model.vessel",
    "load_vessel": "vessel_model.vessel",
}
"""Names imported from their module on first use: the numba kernels are compiled or
loaded only by a command that simulates, not by one that reads a file's parameters."""


def __getattr__(name: str) -> object:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)


__all__ = [
    "DEFAULT_DT_S",
    "Current",
    "Environment",
    "ParameterError",
    "Vessel",
    "Waves",
    "Wind",
    "load_vessel",
]
