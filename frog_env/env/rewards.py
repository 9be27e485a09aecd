"""FrogSwim-v0's rewards, one registry: each reward is a formula of the step just taken,
declared with `@reward` (its name is the function's; its unit, for figures, the objective's
of that name or `unit=`). Adding a reward is one decorated function here, and its line in
`FrogSwimEnv`'s Rewards section (tests/test_rewards.py checks both): the env's options, its
compiled step and the work it needs all read `REWARDS`.

A formula takes the `Step` (what the stroke and its glide did, and the episode's totals
before it) and the `RewardTerms` (the env's reward options), and returns one float. It is
compiled (numba), so it uses arithmetic and the compiled rules of `frog_env.objectives`
only. `reward_value(code, step, terms)`, the compiled dispatch on the reward's index in
`REWARDS`, is generated from the registry when this module is imported.
"""

from __future__ import annotations

from typing import NamedTuple

from .. import objectives
from ..compile.jit import njit

_cost_weighted_speed = njit(objectives.cost_weighted_speed)  # formulas of frog_env.objectives
_economy = njit(objectives.economy)
_power_limited_speed = njit(objectives.power_limited_speed)


class Step(NamedTuple):
    """What a reward may read of the step just taken (SI units)."""

    peak_velocity: float
    glide_velocity: float  # at the stroke's end, entering the glide
    efficiency: float  # 0 without the leg's work
    joint_work: float  # of both legs, J; 0 without the leg's work
    peak_joint_power: float  # W; 0 unless the reward needs it
    swum: float  # distance of the stroke and the glide after it
    end_speed: float  # speed handed on to the next stroke (after the glide)
    time: float  # duration of the stroke and the glide after it
    episode_distance: float  # the episode's totals before this step
    episode_time: float
    episode_joint_work: float


class RewardTerms(NamedTuple):
    """The env's reward options, as the formulas take them."""

    target_speed: float  # m/s
    cost_weight: float  # m/s per reference stroke's joint work
    reference_work: float  # J: the reference stroke's joint work (1.0 where unused)
    power_cap: float  # W (1.0 where unused)


class Reward(NamedTuple):
    formula: object  # (Step, RewardTerms) -> float, compiled
    work: bool  # needs the leg's inverse dynamics (joint work, power, efficiency)
    unit: str  # of one step's reward, and so of the return


REWARDS: dict[str, Reward] = {}


def reward(formula=None, *, work: bool = False, unit: str | None = None):
    """Register `formula` as the reward of its name (`work`: it reads the leg's work; `unit`:
    its unit, by default the objective's of the same name, `frog_env.objectives.OBJECTIVES`)."""

    def register(f):
        objective = objectives.OBJECTIVES.get(f.__name__)
        own = unit or (objective.unit if objective else None)
        if own is None:
            raise TypeError(
                f"reward {f.__name__} is no objective: give its unit, @reward(unit=...)"
            )
        REWARDS[f.__name__] = Reward(njit(inline="always")(f), work, own)
        return REWARDS[f.__name__].formula

    return register if formula is None else register(formula)


def reward_label(name: str) -> str:
    """The reward `name` in words with its unit, for a figure: 'peak velocity (m/s)'."""
    if not isinstance(name, str) or name not in REWARDS:
        raise ValueError(f"reward must be one of {', '.join(REWARDS)} (got {name!r})")
    return objectives.quantity_label(name, REWARDS[name].unit)


@njit
def running_ratio_gain(numerator, denominator, added_numerator, added_denominator, per_work):
    """The change of an episode's running ratio (distance per time, or per joint work when
    `per_work`, as `economy`) when a step adds to both totals: the steps' gains sum to the
    ratio of the episode's totals."""
    if per_work:
        before = _economy(numerator, denominator)
        return _economy(numerator + added_numerator, denominator + added_denominator) - before
    before = numerator / denominator if denominator > 0.0 else 0.0
    return (numerator + added_numerator) / (denominator + added_denominator) - before


@reward
def peak_velocity(s, terms):
    """The largest body velocity in the stroke, m/s."""
    return s.peak_velocity


@reward
def glide_velocity(s, terms):
    """The body velocity at the stroke's end, entering the glide, m/s."""
    return s.glide_velocity


@reward(work=True)
def efficiency(s, terms):
    """COM work over the joint work (0 when the joint work is not positive)."""
    return s.efficiency


@reward
def distance(s, terms):
    """The distance of the stroke and the glide after it, m."""
    return s.swum


@reward(unit="m/s")
def target_speed(s, terms):
    """-|v - target_speed|, v the speed handed on to the next stroke, m/s."""
    return -abs(s.end_speed - terms.target_speed)


@reward(work=True)
def cost_peak_velocity(s, terms):
    """The peak velocity less cost_weight per reference stroke's joint work, m/s."""
    return _cost_weighted_speed(
        s.peak_velocity, s.joint_work, terms.cost_weight, terms.reference_work
    )


@reward(work=True)
def cost_glide_velocity(s, terms):
    """The glide velocity less cost_weight per reference stroke's joint work, m/s."""
    return _cost_weighted_speed(
        s.glide_velocity, s.joint_work, terms.cost_weight, terms.reference_work
    )


@reward(work=True)
def economy(s, terms):
    """Distance per joint work, m/J (0 when the joint work is not positive)."""
    return _economy(s.swum, s.joint_work)


@reward(work=True)
def power_limited_peak_velocity(s, terms):
    """The peak velocity, scaled by (power_cap / peak joint power)^8 above the cap, m/s."""
    return _power_limited_speed(s.peak_velocity, s.peak_joint_power, terms.power_cap)


@reward(unit="m/s")
def distance_per_time(s, terms):
    """The step's gain in the episode's distance per time, m/s (the return is D / T)."""
    return running_ratio_gain(s.episode_distance, s.episode_time, s.swum, s.time, False)


@reward(work=True, unit="m/J")
def distance_per_work(s, terms):
    """The step's gain in the episode's distance per joint work, m/J (the return is D / W)."""
    return running_ratio_gain(s.episode_distance, s.episode_joint_work, s.swum, s.joint_work, True)


REWARD_NAMES = tuple(REWARDS)
WORK_REWARDS = tuple(name for name, r in REWARDS.items() if r.work)


def _dispatch_source(names) -> str:
    """`reward_value`: the formula of reward `code` (its index in `REWARDS`; the env admits
    no other), as the chain of tests numba compiles to a jump (it has no table of
    functions)."""
    lines = ["def reward_value(code, step, terms):"]
    for code, name in enumerate(names[:-1]):
        lines += [f"    if code == {code}:", f"        return {name}(step, terms)"]
    return "\n".join([*lines, f"    return {names[-1]}(step, terms)", ""])


_made: dict = {}
exec(compile(_dispatch_source(REWARD_NAMES), __file__, "exec"), globals(), _made)
reward_value = njit(_made["reward_value"])
