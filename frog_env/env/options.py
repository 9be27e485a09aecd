"""The options of FrogSwim-v0 (the Arguments table of `FrogSwimEnv`'s manual), one record
shared by the single env, the vector env and the SB3 adapter: each option is named and
checked once, here, with a one-line error naming it."""

from __future__ import annotations

import dataclasses
import math
import numbers
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import Config, ConfigError, checked_values, physical_keys, shown
from ..model import FrogModel
from ..objectives import check_parameter
from .rewards import REWARDS
from .rules import PHASE_RANGE, SPEED_BOUND

MAX_GLIDE_BOUND = 10.0  # s: longest `max_glide` and `glide_duration` (glides stay finite)
# Strokes of an episode: far beyond any training, and within the int64 counters and float32
# observations ("strokes still to come") of the env's rules.
MAX_STROKES = 10**9


class UnknownOption(TypeError, ValueError):
    """An option FrogSwim-v0 does not have: a TypeError, as Python's own for an unexpected
    keyword (TorchRL's `GymEnv` drops its `frameskip` on reading one), and a ValueError, as
    every other bad option."""


def _real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _finite(value) -> bool:
    """A real number that is finite and not subnormal (the model refuses subnormal inputs)."""
    try:
        return _real(value) and math.isfinite(value) and (value == 0 or abs(value) >= _NORMAL)
    except OverflowError:  # an int beyond float's range
        return False


# The action box is the env's: the largest foot velocities are not drawn per frog.
NOT_RANDOMIZED = ("stroke.max_translational_velocity", "stroke.max_rotational_velocity")


def parameter_ranges(randomize) -> tuple[tuple[str, float, float], ...]:
    """`randomize` (physical key -> (low, high), as `config.physical_keys()` names them) as
    ((key, low, high), ...) in its order, each bound a valid value of its key."""
    if randomize is None:
        return ()
    if not isinstance(randomize, Mapping):
        raise ValueError(
            f"randomize must be a mapping of physical keys to (low, high) ranges "
            f"(got {randomize!r})"
        )
    ranges = []
    for key, bounds in randomize.items():
        if key in NOT_RANDOMIZED:
            raise ValueError(f"randomize: {key} sets the action box, which is not drawn per frog")
        if key not in physical_keys():
            checked_values(str(key), 0.0)  # the config's own error for a key it does not know
        values = None if isinstance(bounds, (str, bytes, Mapping)) else np.asarray(bounds)
        if values is None or values.shape != (2,):
            raise ValueError(f"randomize[{key!r}] must be a (low, high) pair (got {bounds!r})")
        try:
            low, high = (float(x) for x in checked_values(key, values))
        except ConfigError as exc:
            raise ValueError(f"randomize: {exc}") from None
        if not low <= high:
            raise ValueError(f"randomize[{key!r}] must have low <= high (got {bounds!r})")
        ranges.append((key, low, high))
    return tuple(ranges)


_NORMAL = sys.float_info.min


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
            f"(low, high) with 0 <= low <= high <= {SPEED_BOUND:g}, no subnormal number "
            f"(got {shown(start_speed)})"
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
    randomize: Any = None  # physical key -> (low, high): drawn per episode (and per env)
    observe_params: bool = False

    @classmethod
    def of(cls, options: dict[str, Any]) -> EnvOptions:
        """The record of keyword options, an unknown one refused by name."""
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(options) - known)
        if unknown:
            raise UnknownOption(
                f"FrogSwim-v0 got an unexpected keyword argument {shown(unknown[0])} "
                f"(options: {', '.join(sorted(known))})"
            )
        return cls(**options)

    def __post_init__(self):
        if not isinstance(self.reward, str) or self.reward not in REWARDS:
            raise ValueError(
                f"reward must be one of {', '.join(REWARDS)} (got {shown(self.reward)})"
            )
        strokes = self.strokes
        if (
            isinstance(strokes, bool)
            or not isinstance(strokes, (int, np.integer))
            or not 1 <= strokes <= MAX_STROKES
        ):
            raise ValueError(
                f"strokes must be an integer in [1, {MAX_STROKES:.0e}] (got {shown(strokes)})"
            )
        if not (_finite(self.glide_duration) and 0 <= self.glide_duration <= MAX_GLIDE_BOUND):
            raise ValueError(
                f"glide_duration must be a duration in [0, {MAX_GLIDE_BOUND:g}] s "
                f"(got {shown(self.glide_duration)})"
            )
        if not (
            self.config is None
            or isinstance(self.config, (str, os.PathLike, Mapping, Config, FrogModel))
        ):
            raise ValueError(
                "config must be None, a YAML path, a mapping, a Config or a FrogModel, one for "
                f"all envs (got a {type(self.config).__name__})"
            )
        if self.fixed_phase is not None and not (
            _finite(self.fixed_phase) and abs(self.fixed_phase) <= PHASE_RANGE
        ):
            raise ValueError(
                f"fixed_phase must be None or a number in [-{PHASE_RANGE}, {PHASE_RANGE}] "
                f"(got {shown(self.fixed_phase)})"
            )
        if not (_finite(self.target_speed) and 0 <= self.target_speed <= SPEED_BOUND):
            raise ValueError(
                f"target_speed must be a speed in [0, {SPEED_BOUND:g}] m/s "
                f"(got {shown(self.target_speed)})"
            )
        if not isinstance(self.glide_action, (bool, np.bool_)):
            raise ValueError(f"glide_action must be True or False (got {shown(self.glide_action)})")
        if not (_finite(self.max_glide) and 0 < self.max_glide <= MAX_GLIDE_BOUND):
            raise ValueError(
                f"max_glide must be a duration in (0, {MAX_GLIDE_BOUND:g}] s "
                f"(got {shown(self.max_glide)})"
            )
        if self.glide_action and self.glide_duration != 0:
            raise ValueError(
                f"glide_duration must be 0 with glide_action=True, whose action "
                f"sets each glide (got {shown(self.glide_duration)})"
            )
        if not isinstance(self.observe_params, (bool, np.bool_)):
            raise ValueError(f"observe_params must be True or False (got {self.observe_params!r})")
        ranges = parameter_ranges(self.randomize)
        if self.observe_params and not ranges:
            raise ValueError("observe_params=True needs parameters to observe: set randomize")
        cap = self.power_cap
        for name, rule in (("cost_weight", "finite"), ("power_cap", "positive and finite")):
            value = getattr(self, name)  # an int beyond float's range, too, in one line
            if value is not None and _real(value) and not _finite(value):
                raise ValueError(f"{name} must be {rule} (got {shown(value)})")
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
            "randomize": ranges,
            "observe_params": bool(self.observe_params),
        }
        for name, value in normalised.items():
            object.__setattr__(self, name, value)
