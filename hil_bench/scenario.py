"""Scenario files: loading and validation into a :class:`Scenario`."""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

from plc.softplc.task import TaskConfig, read_task_config
from vessel_model import Environment
from vessel_model.params import resolve_vessel_path
from vessel_model.yamlfile import ParameterError, Section, load_yaml

TARGETS = ("sil", "softplc")
"""In-process targets; a network PLC is named by URL: modbus://HOST:PORT or opc.tcp://HOST:PORT/PATH."""
URL_SCHEMES = ("modbus://", "opc.tcp://")


def _plc_timing(s: Section) -> TaskConfig:
    """The ``plc`` section: task cycle, execution-time model and delays."""
    config = read_task_config(s)
    s.done()
    return config


def _link_options(s: Section) -> dict:
    """The ``link`` section; paths are resolved against the scenario's folder."""
    base = Path(s.where).parent
    out: dict = {"speed": s.number("speed", 1.0, positive=True, max_value=100.0)}
    if s.has("tags"):
        out["tags"] = base / s.text("tags")
    if s.has("word_order"):
        out["word_order"] = s.text("word_order", choices=("big", "little"))
    if s.has("timeout_s"):
        out["timeout_s"] = s.number("timeout_s", positive=True, max_value=60.0)
    if s.has("security"):
        out["security"] = s.text("security")
    for key in ("certificate", "private_key", "server_certificate"):
        if s.has(key):
            out[key] = base / s.text(key)
    for key in ("username", "password"):
        if s.has(key):
            out[key] = s.text(key)
    s.done()
    return out


@dataclass(frozen=True)
class Scenario:
    """One run, as its file describes it.

    Attributes
    ----------
    name, description : str
    vessel : str
        Bundled vessel name or path to a vessel file (resolved against the scenario's folder).
    duration_s, dt_s : float
        Simulated duration and fixed step.
    environment : Environment
    initial_eta : tuple of float
        Start position and heading (m, m, rad).
    setpoint : tuple of float
        Operator set-point north (m), east (m), heading (deg); auto-position from the start.
    target : str
        ``sil`` (Python reference) or ``softplc`` (the ST on the soft-PLC, in-process).
    plc : TaskConfig
        Task timing of the emulated PLC (``softplc``).
    link : dict
        Options of a network link: ``tags`` (file), ``speed`` (wall-clock factor agreed with
        a soft-PLC; 1 for a real PLC), ``word_order``, ``timeout_s``, ``security``,
        ``certificate``, ``private_key``, ``server_certificate``, ``username``, ``password``.
    source, sha256 : str
        File the scenario came from, and the hash of its text.
    """

    name: str
    description: str
    vessel: str
    duration_s: float
    dt_s: float
    environment: Environment
    initial_eta: tuple[float, float, float]
    setpoint: tuple[float, float, float]
    target: str
    plc: TaskConfig
    link: dict
    source: str
    sha256: str


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file.

    Raises
    ------
    ParameterError
        Naming the file, line and key of the first problem.
    """
    path = Path(path)
    where = str(path)
    root = Section(load_yaml(path), where)
    vessel = root.text("vessel", "psv")
    local = path.parent / vessel
    if local.suffix in (".yaml", ".yml") and local.exists():
        vessel = str(local)
    try:
        resolve_vessel_path(vessel)
    except ParameterError as exc:
        raise root.error("vessel", str(exc)) from None
    dt = root.number("dt_s", 0.05, positive=True, max_value=1.0)
    duration = root.number("duration_s", positive=True)
    if duration < dt:
        raise root.error("duration_s", f"shorter than one step ({dt:g} s)")
    env_section = root.section("environment", {})
    environment = Environment.from_dict(env_section.data, where=where, path="environment")
    init = root.section("initial", {})
    eta = (
        init.number("north_m", 0.0),
        init.number("east_m", 0.0),
        math.radians(init.number("heading_deg", 0.0, min_value=0.0, max_value=360.0)),
    )
    init.done()
    sp = root.section("setpoint", {})
    setpoint = (
        sp.number("north_m", eta[0]),
        sp.number("east_m", eta[1]),
        sp.number("heading_deg", math.degrees(eta[2]), min_value=0.0, max_value=360.0),
    )
    sp.done()
    target = root.text("target", "softplc")
    if target not in TARGETS and not target.startswith(URL_SCHEMES):
        raise root.error("target", "expected sil, softplc, modbus://HOST:PORT or "
                         f"opc.tcp://HOST:PORT/PATH; got {target!r}")  # fmt: skip
    scenario = Scenario(
        name=root.text("name"),
        description=str(root.raw("description", "")).strip(),
        vessel=vessel,
        duration_s=duration,
        dt_s=dt,
        environment=environment,
        initial_eta=eta,
        setpoint=setpoint,
        target=target,
        plc=_plc_timing(root.section("plc", {})),
        link=_link_options(root.section("link", {})),
        source=where,
        sha256=hashlib.sha256(path.read_bytes()).hexdigest(),
    )
    root.done()
    return scenario
