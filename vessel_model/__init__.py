"""Vessel simulator: physics only (hull, environment, thrusters, power plant, sensors)."""

from dpkit.yamlfile import ParameterError
from vessel_model.environment import Current, Environment, Waves, Wind
from vessel_model.vessel import DEFAULT_DT_S, Vessel, load_vessel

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
