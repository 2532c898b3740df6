"""The environment as a scenario describes it: wind, current and waves, each optional."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from dpkit.yamlfile import ParameterError, Section

DEFAULT_WAVE_COMPONENTS = 100
MAX_WAVE_COMPONENTS = 1000  # each costs work every step, and memory by the wave direction
DEFAULT_GUST_COMPONENTS = 40
MAX_WAVE_STEEPNESS = 1.0 / 7.0  # Hs over deep-water peak wavelength: waves break beyond this


@dataclass(frozen=True)
class Wind:
    """1-h mean wind at 10 m, coming from ``from_deg`` true; gusts from the NORSOK spectrum."""

    speed_kn: float
    from_deg: float
    gusts: bool = True


@dataclass(frozen=True)
class Current:
    """Uniform current coming from ``from_deg`` true, with an optional slow variation."""

    speed_kn: float
    from_deg: float
    speed_std_kn: float = 0.0
    from_std_deg: float = 0.0
    time_constant_s: float = 600.0


@dataclass(frozen=True)
class Waves:
    """Long-crested JONSWAP sea coming from ``from_deg`` true; ``gamma`` None means DNV's rule.

    ``slow_drift`` adds Newman's slow drift to the mean drift (on by default).
    """

    hs_m: float
    tp_s: float
    from_deg: float
    gamma: float | None = None
    components: int = DEFAULT_WAVE_COMPONENTS
    slow_drift: bool = True


@dataclass(frozen=True)
class Environment:
    """Wind, current and waves; an absent part is calm. ``seed`` drives every random part."""

    wind: Wind | None = None
    current: Current | None = None
    waves: Waves | None = None
    seed: int = 0

    @classmethod
    def from_dict(
        cls, d: dict[str, Any] | None, where: str = "environment", path: str = ""
    ) -> Environment:
        """Build from a scenario's ``environment`` mapping.

        ``where`` and ``path`` name the file and the key path in messages.

        Raises
        ------
        ValueError
            (:class:`ParameterError`) naming the key, for unknown keys and
            impossible values.
        """
        root = Section({} if d is None else d, where, path)
        env = cls(
            wind=_wind(root.section("wind")) if root.has("wind") else None,
            current=_current(root.section("current")) if root.has("current") else None,
            waves=_waves(root.section("waves")) if root.has("waves") else None,
            seed=root.integer("seed", 0),
        )
        root.done()
        return env

    def to_dict(self) -> dict[str, Any]:
        """The mapping :meth:`from_dict` reads back to an equal object."""
        out: dict[str, Any] = {"seed": self.seed}
        for key in ("wind", "current", "waves"):
            part = getattr(self, key)
            if part is not None:
                out[key] = asdict(part)
        return out


def _direction(s: Section) -> float:
    return s.number("from_deg", min_value=0.0, max_value=360.0) % 360.0


def _wind(s: Section) -> Wind:
    w = Wind(
        speed_kn=s.number("speed_kn", min_value=0.0, max_value=150.0),
        from_deg=_direction(s),
        gusts=s.flag("gusts", True),
    )
    s.done()
    return w


def _current(s: Section) -> Current:
    c = Current(
        speed_kn=s.number("speed_kn", min_value=0.0, max_value=10.0),
        from_deg=_direction(s),
        speed_std_kn=s.number("speed_std_kn", 0.0, min_value=0.0, max_value=5.0),
        from_std_deg=s.number("from_std_deg", 0.0, min_value=0.0, max_value=180.0),
        time_constant_s=s.number("time_constant_s", 600.0, positive=True),
    )
    s.done()
    return c


def _waves(s: Section) -> Waves:
    hs = s.number("hs_m", min_value=0.0, max_value=30.0)
    tp = s.number("tp_s", min_value=2.0, max_value=30.0)
    steepness = 2.0 * math.pi * hs / (9.81 * tp**2)
    if steepness > MAX_WAVE_STEEPNESS:
        raise s.error("hs_m", f"Hs {hs:g} m with Tp {tp:g} s is steeper than breaking (1/7)")
    gamma = s.raw("gamma", None)
    if gamma is not None:
        gamma = s.number("gamma", min_value=1.0, max_value=10.0)
    w = Waves(
        hs_m=hs,
        tp_s=tp,
        from_deg=_direction(s),
        gamma=gamma,
        components=s.integer(
            "components", DEFAULT_WAVE_COMPONENTS, min_value=10, max_value=MAX_WAVE_COMPONENTS
        ),
        slow_drift=s.flag("slow_drift", True),
    )
    s.done()
    return w


__all__ = ["Current", "Environment", "ParameterError", "Waves", "Wind"]
