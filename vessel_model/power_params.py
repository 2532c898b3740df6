"""The power plant's parameters (:mod:`vessel_model.power` runs them), apart from its
kernels so that reading a vessel file loads no numba."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Generator:
    """A diesel generator set: ``rated_kw`` electrical, on section ``bus``."""

    name: str
    bus: str
    rated_kw: float


@dataclass(frozen=True)
class Consumer:
    """A fixed electrical load (hotel, auxiliaries) on section ``bus``."""

    name: str
    bus: str
    load_kw: float


@dataclass(frozen=True)
class BusTie:
    """A breaker between two sections, closed or open at start."""

    name: str
    between: tuple[str, str]
    closed: bool


@dataclass(frozen=True)
class PowerPlantParameters:
    """Sections, generators, consumers and ties of one vessel."""

    buses: tuple[str, ...]
    generators: tuple[Generator, ...]
    consumers: tuple[Consumer, ...]
    ties: tuple[BusTie, ...]
