"""Links between the bench and a PLC: one interface, chosen by URL."""

from hil_bench.links.base import PlcLink
from hil_bench.links.sil import SilLink
from hil_bench.links.softplc import SoftPlcLink

__all__ = ["PlcLink", "SilLink", "SoftPlcLink"]
