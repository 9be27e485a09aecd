"""The options of FrogSwim-v0 (the Arguments table of `FrogSwimEnv`'s manual), one record
shared by the single env, the vector env and the SB3 adapter: each option is named and
checked once, here, with a one-line error naming it."""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..objectives import check_parameter
from .rewards import REWARDS
from .rules import PHASE_RANGE, SPEED_BOUND

MAX_GLIDE_BOUND = 10.0  # s: longest `max_glide` (the glide action's scale stays finite)


def _real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _finite(value) -> bool:
    try:
        return _real(value) and math.isfinite(value)
    except OverflowError:  # an int beyond float's range
        return False


def speed_range(start_speed) -> tuple[float, float]:
    """`start_speed` (a speed or a (low, high) range, m/s) as (low, high), validated."""
    values = [start_speed] * 2 if np.ndim(start_speed) == 0 else list(start_speed)
    if not (
        len(values) == 2
        and all(_finite(x) for x in values)
        and 0 <= values[0] <= values[1] <= SPEED_BOUND
    ):
        raise ValueError(
            f"start_speed must be a speed in [0, {SPEED_BOUND:g}] m/s or a range "
            f"(low, high) with 0 <= low <= high <= {SPEED_BOUND:g} "
            f"(got {start_speed!r})"
        )
    return float(values[0]), float(values[1])


@dataclass(frozen=True)
class EnvOptions:
    """FrogSwim-v0's options, checked (units and meanings: `FrogSwimEnv`'s Arguments)."""

    reward: str = "peak_velocity"
    strokes: int = 1
    glide_duration: float = 0.0
    config: Any = None  # str, dict, Config, FrogModel or None, as `frog_env.load_model`
    start_speed: Any = 0.0  # a speed, or a (low, high) range
    fixed_phase: float | None = None
    target_speed: float = 0.5
    cost_weight: float = 1.0
    power_cap: float | None = None
    glide_action: bool = False
    max_glide: float = 0.5

    @classmethod
    def of(cls, options: dict[str, Any]) -> EnvOptions:
        """The record of keyword options, an unknown one refused by name."""
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(options) - known)
        if unknown:
            raise ValueError(
                f"unknown FrogSwim-v0 option {unknown[0]!r} (options: {', '.join(sorted(known))})"
            )
        return cls(**options)

    def __post_init__(self):
        if self.reward not in REWARDS:
            raise ValueError(f"reward must be one of {', '.join(REWARDS)} (got {self.reward!r})")
        strokes = self.strokes
        if isinstance(strokes, bool) or not isinstance(strokes, (int, np.integer)) or strokes < 1:
            raise ValueError(f"strokes must be an integer >= 1 (got {strokes!r})")
        if not (_finite(self.glide_duration) and self.glide_duration >= 0):
            raise ValueError(
                f"glide_duration must be a finite number >= 0 s (got {self.glide_duration!r})"
            )
        if self.fixed_phase is not None and not (
            _real(self.fixed_phase) and abs(self.fixed_phase) <= PHASE_RANGE
        ):
            raise ValueError(
                f"fixed_phase must be None or a number in [-{PHASE_RANGE}, {PHASE_RANGE}] "
                f"(got {self.fixed_phase!r})"
            )
        if not (_finite(self.target_speed) and 0 <= self.target_speed <= SPEED_BOUND):
            raise ValueError(
                f"target_speed must be a speed in [0, {SPEED_BOUND:g}] m/s "
                f"(got {self.target_speed!r})"
            )
        if not isinstance(self.glide_action, (bool, np.bool_)):
            raise ValueError(f"glide_action must be True or False (got {self.glide_action!r})")
        if not (_real(self.max_glide) and 0 < self.max_glide <= MAX_GLIDE_BOUND):
            raise ValueError(
                f"max_glide must be a duration in (0, {MAX_GLIDE_BOUND:g}] s "
                f"(got {self.max_glide!r})"
            )
        if self.glide_action and self.glide_duration != 0:
            raise ValueError(
                f"glide_duration must be 0 with glide_action=True, whose action "
                f"sets each glide (got {self.glide_duration!r})"
            )
        cap = self.power_cap
        normalised = {
            "strokes": int(strokes),
            "glide_duration": float(self.glide_duration),
            "start_speed": speed_range(self.start_speed),
            "fixed_phase": None if self.fixed_phase is None else float(self.fixed_phase),
            "target_speed": float(self.target_speed),
            "cost_weight": check_parameter("cost_weight", self.cost_weight),
            "power_cap": None if cap is None else check_parameter("power_cap", cap, positive=True),
            "glide_action": bool(self.glide_action),
            "max_glide": float(self.max_glide),
        }
        for name, value in normalised.items():
            object.__setattr__(self, name, value)
