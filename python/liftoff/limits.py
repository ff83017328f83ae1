"""Actuator limits (MODEL.md, "Actuator limits"): what an actuator can do, and the check of a
waveform against it.

Limits are checks and optimisation constraints, never clipping inside the dynamics. Stroke,
speed and acceleration are properties of the waveform alone; force and power need the
simulated motion, so ``check_limits`` simulates the case when a robot is given (or when a force
or power limit is set). A waveform with impulses (a jump of x_a') has unbounded force and power.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional, Tuple

import pandas as pd

from . import _core

__all__ = ["ActuatorLimits", "LimitReport", "check_limits"]


def _optional_number(name: str, value: Any) -> Optional[float]:
    if value is None:
        return None
    if isinstance(value, (str, bytes)) or not hasattr(value, "__float__"):
        raise TypeError(f"{name} = {value!r}: expected a number or None")
    return float(value)


@dataclass(frozen=True)
class ActuatorLimits:
    """An actuator's limits, each optional: stroke ``(x_min, x_max)`` for x_a [m], and the largest
    |x_a'| [m/s], |x_a''| [m/s^2], |F_m| [N] and |P_m| [W]."""

    stroke: Optional[Tuple[float, float]] = None
    """(x_min, x_max) of x_a [m], or None."""
    max_speed: Optional[float] = None
    """The largest |x_a'| [m/s], or None."""
    max_acceleration: Optional[float] = None
    """The largest |x_a''| [m/s^2], or None."""
    max_force: Optional[float] = None
    """The largest motor force |F_m| [N], or None."""
    max_power: Optional[float] = None
    """The largest motor power |P_m| [W], or None."""

    def __post_init__(self) -> None:
        if self.stroke is not None:
            try:
                lo, hi = self.stroke
            except (TypeError, ValueError):
                raise TypeError(f"stroke = {self.stroke!r}: expected a pair (x_min, x_max)") from None
            object.__setattr__(self, "stroke", (_optional_number("stroke.min", lo), _optional_number("stroke.max", hi)))
        for name in ("max_speed", "max_acceleration", "max_force", "max_power"):
            object.__setattr__(self, name, _optional_number(name, getattr(self, name)))
        _core._validate_limits(**self._arguments())  # ValueError naming the first bad limit

    def _arguments(self) -> dict:
        return dict(stroke=self.stroke, max_speed=self.max_speed, max_acceleration=self.max_acceleration,
                    max_force=self.max_force, max_power=self.max_power)

    @property
    def needs_simulation(self) -> bool:
        """Whether a limit needs the simulated motion (force or power)."""
        return self.max_force is not None or self.max_power is not None

    def to_dict(self) -> dict:
        """The limits as a JSON-ready dict (None for the unset ones)."""
        d = self._arguments()
        if d["stroke"] is not None:
            d["stroke"] = list(d["stroke"])
        return d


@dataclass(frozen=True)
class LimitReport:
    """Each quantity's extreme over (0, T) against its limit: ``checks`` has one row per quantity
    (stroke_min, stroke_max, speed, acceleration, and force and power when simulated) with its
    peak, when it is reached, the limit, whether it is broken and the first time it breaks."""

    checks: pd.DataFrame
    """One row per quantity, indexed by name: peak, t_peak, limit, broken, t_first."""

    @property
    def ok(self) -> bool:
        """True when no limit is broken."""
        return not bool(self.checks["broken"].any())

    @property
    def broken(self) -> list:
        """The names of the broken limits, in order."""
        return list(self.checks.index[self.checks["broken"]])

    def __getitem__(self, name: str) -> pd.Series:
        """The row of one quantity, e.g. ``report["force"]["peak"]``."""
        return self.checks.loc[name]

    def __repr__(self) -> str:
        return f"LimitReport(ok={self.ok}, broken={self.broken})"


def check_limits(waveform: Any, limits: ActuatorLimits, robot: Any = None, method: str = "auto") -> LimitReport:
    """Checks a waveform against an actuator's limits. Stroke, speed and acceleration come from the
    waveform alone; with a ``robot`` (the paper's when a force or power limit is set and none is
    given) the case is simulated for the motor's force and power too."""
    if not isinstance(limits, ActuatorLimits):
        raise TypeError(f"limits: expected liftoff.ActuatorLimits, got {type(limits).__name__}")
    if not isinstance(waveform, _core.Waveform):
        raise TypeError(f"waveform: expected liftoff.Waveform, got {type(waveform).__name__}")
    if robot is None and limits.needs_simulation:
        robot = _core.Robot()
    if robot is not None and not isinstance(robot, _core.Robot):
        raise TypeError(f"robot: expected liftoff.Robot, got {type(robot).__name__}")
    rows = _core._check_limits(waveform, robot, method, **limits._arguments())
    return LimitReport(pd.DataFrame(rows).set_index("name"))
