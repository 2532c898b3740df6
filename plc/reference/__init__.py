"""The DP regulator in plain Python, for SIL and as the oracle of the ST program."""

from plc.reference.params import RegulatorParameters, load_parameters
from plc.reference.regulator import Regulator

__all__ = ["Regulator", "RegulatorParameters", "load_parameters"]
