"""The rules of FrogSwim-v0, each written once: actions to strokes, and after a stroke the
reward, the observation and the episode's bookkeeping.

The rules are scalar compiled functions (`stroke_of_action`, `after_stroke`, `observe`),
called per stroke by `FrogSwimEnv` and from the batched compiled loops below
(`strokes_of_actions`, `after_strokes`, `first_observations`) by `FrogSwimVectorEnv`: the
shape of Brax's `VmapWrapper`, by hand. Batched shapes: n envs on the first axis (on the
last for the (4, n) strokes of `FrogModel.simulate_batch`).
"""

from __future__ import annotations

import numpy as np

from ..compile.jit import njit
from ..model import Parameters, glide
from ..objectives import cost_weighted_speed, economy, power_limited_speed

_cost_weighted_speed = njit(cost_weighted_speed)  # the formulas live in frog_env.objectives
_economy = njit(economy)
_power_limited_speed = njit(power_limited_speed)

# Rewards (the docstring's Rewards section); a reward's code is its index.
REWARDS = (
    "peak_velocity",
    "glide_velocity",
    "efficiency",
    "distance",
    "target_speed",
    "cost_peak_velocity",
    "cost_glide_velocity",
    "economy",
    "power_limited_peak_velocity",
    "distance_per_time",
    "distance_per_work",
)
WORK_REWARDS = (
    "efficiency",
    "cost_peak_velocity",
    "cost_glide_velocity",
    "economy",
    "power_limited_peak_velocity",
    "distance_per_work",
)  # need the legs' work
PHASE_RANGE = 0.5  # the action's phase spans [-0.5, 0.5] of the stroke
SPEED_BOUND = 10.0  # m/s: observation bound, ~8x the fastest published Xenopus stroke
MAX_GLIDE_BOUND = 10.0  # s: longest `max_glide` (the glide action's scale stays finite)
POWER_CAP_FRACTION = 0.5  # default power_cap: this fraction of the reference stroke's peak power


def stroke_to_action(trans, rot, phase, max_trans: float, max_rot: float) -> np.ndarray:
    """Physical stroke values to an action (float32): the inverse of `stroke_of_action`."""
    return np.stack(
        np.broadcast_arrays(
            2.0 * np.asarray(trans) / max_trans - 1.0,
            2.0 * np.asarray(rot) / max_rot - 1.0,
            np.asarray(phase) / PHASE_RANGE,
        ),
        axis=-1,
    ).astype(np.float32)


def checked_actions(actions, shape: tuple) -> np.ndarray:
    """`actions` as an array of real numbers (any int or float dtype) of `shape`, or a
    one-line ValueError naming what is wrong."""
    try:
        array = np.asarray(actions)
    except ValueError:  # ragged nesting
        raise ValueError(f"action must have shape {shape} (got {actions!r})") from None
    if array.dtype.kind not in "fiu":
        raise ValueError(f"action must be real numbers, not {array.dtype} (got {actions!r})")
    if array.shape != shape:
        raise ValueError(f"action must have shape {shape} (got {array.shape})")
    return array


@njit
def stroke_of_action(a0, a1, a2, a3, rules):
    """One action's (trans m/s, rot rad/s, phase, glide s) and whether it was clipped.
    `rules` is (max_trans, max_rot, fixed_phase, max_glide, glide_duration). Each component
    is clipped to [-1, 1] and mapped linearly: trans to [0, max_trans], rot to [0, max_rot],
    phase to [-PHASE_RANGE, PHASE_RANGE] (or `fixed_phase`, unless NaN), and a3 to a glide of
    [0, max_glide] s (if max_glide is NaN, a3 is ignored and the glide is glide_duration)."""
    max_trans, max_rot, fixed_phase, max_glide, glide_duration = rules
    c0, c1, c2 = min(max(a0, -1.0), 1.0), min(max(a1, -1.0), 1.0), min(max(a2, -1.0), 1.0)
    clipped = c0 != a0 or c1 != a1 or c2 != a2
    glide_time = glide_duration
    if not np.isnan(max_glide):
        c3 = min(max(a3, -1.0), 1.0)
        clipped = clipped or c3 != a3
        glide_time = (c3 + 1.0) / 2.0 * max_glide
    phase = c2 * PHASE_RANGE if np.isnan(fixed_phase) else fixed_phase
    return (c0 + 1.0) / 2.0 * max_trans, (c1 + 1.0) / 2.0 * max_rot, phase, glide_time, clipped


@njit
def observe(speed, strokes_left, peak_velocity, glide_velocity, out, row):
    """The observation (docstring's table) into row `row` of `out` (n, 4): speeds clipped
    to +-SPEED_BOUND. (A row index, not a row view: views cost more than the rule.)"""
    out[row, 0] = min(max(speed, -SPEED_BOUND), SPEED_BOUND)
    out[row, 1] = strokes_left
    out[row, 2] = min(max(peak_velocity, -SPEED_BOUND), SPEED_BOUND)
    out[row, 3] = min(max(glide_velocity, -SPEED_BOUND), SPEED_BOUND)


@njit
def running_ratio_gain(numerator, denominator, added_numerator, added_denominator, per_work):
    """The change of an episode's running ratio (distance per time, or per joint work when
    `per_work`, as `economy`) when a stroke adds to both totals: the steps' gains sum to
    the ratio of the episode's totals."""
    if per_work:
        before = _economy(numerator, denominator)
        return _economy(numerator + added_numerator, denominator + added_denominator) - before
    before = numerator / denominator if denominator > 0.0 else 0.0
    return (numerator + added_numerator) / (denominator + added_denominator) - before


@njit(inline="always")  # into the batched loop: the call costs as much as the rule
def after_stroke(strokes_done, glide_time, stroke, episode, task, p_values, obs, row):
    """The episode after a stroke: (strokes done, terminated, speed handed on, glide
    distance, glide time, reward, distance reward, target-speed reward, and the episode's
    distance, time and joint work so far), and the observation into row `row` of `obs`.

    `stroke` is the stroke's (peak_velocity, glide_velocity, distance, efficiency,
    joint_work, peak_joint_power) (the last three 0 without work); `episode` the episode's
    (distance, time, joint work) before it; `task` is (strokes, reward code = index in
    REWARDS, target_speed, cost_weight, reference_work, power_cap, stroke duration). A glide
    of `glide_time` s (`frog_env.model.glide`) follows every stroke but the episode's last.
    The model's parameters come as a plain tuple, which numba dispatches fast."""
    peak, glide_velocity, distance, efficiency, joint_work, peak_power = stroke
    strokes, code, target_speed, cost_weight, ref_work, power_cap, duration = task
    done = strokes_done + 1
    terminated = done >= strokes
    speed, glide_distance = glide_velocity, 0.0
    if terminated:
        glide_time = 0.0
    elif glide_time > 0.0:
        speed, glide_distance = glide(glide_velocity, glide_time, Parameters(*p_values))
    swum = distance + glide_distance
    target = -abs(speed - target_speed)
    if code == 0:
        reward = peak
    elif code == 1:
        reward = glide_velocity
    elif code == 2:
        reward = efficiency
    elif code == 3:
        reward = swum
    elif code == 4:
        reward = target
    elif code == 5:
        reward = _cost_weighted_speed(peak, joint_work, cost_weight, ref_work)
    elif code == 6:
        reward = _cost_weighted_speed(glide_velocity, joint_work, cost_weight, ref_work)
    elif code == 7:
        reward = _economy(swum, joint_work)
    elif code == 8:
        reward = _power_limited_speed(peak, peak_power, power_cap)
    elif code == 9:
        reward = running_ratio_gain(episode[0], episode[1], swum, duration + glide_time, False)
    else:
        reward = running_ratio_gain(episode[0], episode[2], swum, joint_work, True)
    observe(speed, (strokes - done) / strokes, peak, glide_velocity, obs, row)
    return (
        done,
        terminated,
        speed,
        glide_distance,
        glide_time,
        reward,
        swum,
        target,
        episode[0] + swum,
        episode[1] + duration + glide_time,
        episode[2] + joint_work,
    )


@njit
def strokes_of_actions(actions, speed, rules):
    """`stroke_of_action` over actions (n, 3 or 4): strokes (4, n) of (trans, rot, phase,
    v0 = `speed`), glides (n,), whether each action was clipped, and whether all were
    finite."""
    n, width = actions.shape
    strokes, glides = np.empty((4, n)), np.empty(n)
    clipped, finite = np.zeros(n, dtype=np.bool_), True
    for i in range(n):
        a0, a1, a2 = float(actions[i, 0]), float(actions[i, 1]), float(actions[i, 2])
        a3 = float(actions[i, 3]) if width == 4 else 0.0
        finite = (
            finite and np.isfinite(a0) and np.isfinite(a1) and np.isfinite(a2) and np.isfinite(a3)
        )
        strokes[0, i], strokes[1, i], strokes[2, i], glides[i], clipped[i] = stroke_of_action(
            a0, a1, a2, a3, rules
        )
        strokes[3, i] = speed[i]
    return strokes, glides, clipped, finite


@njit
def after_strokes(
    strokes_done,
    glides,
    peak_velocity,
    glide_velocity,
    distance,
    efficiency,
    joint_work,
    peak_joint_power,
    episode,
    task,
    p_values,
):
    """`after_stroke` over n envs: its results as arrays (n,), the episode totals as (3, n)
    (`episode` likewise before), observations (n, 4)."""
    n = glide_velocity.shape[0]
    done, terminated = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.bool_)
    speed, glide_distance, glide_time, rewards = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    swum, target, totals = np.empty(n), np.empty(n), np.empty((3, n))
    obs = np.empty((n, 4), dtype=np.float32)
    for i in range(n):
        stroke = (
            peak_velocity[i],
            glide_velocity[i],
            distance[i],
            efficiency[i],
            joint_work[i],
            peak_joint_power[i],
        )
        (
            done[i],
            terminated[i],
            speed[i],
            glide_distance[i],
            glide_time[i],
            rewards[i],
            swum[i],
            target[i],
            totals[0, i],
            totals[1, i],
            totals[2, i],
        ) = after_stroke(
            strokes_done[i],
            glides[i],
            stroke,
            (episode[0, i], episode[1, i], episode[2, i]),
            task,
            p_values,
            obs,
            i,
        )
    return done, terminated, speed, glide_distance, glide_time, rewards, swum, target, totals, obs


@njit
def first_observations(speed):
    """`observe` of new episodes (n,): start speeds, all strokes to come."""
    obs = np.empty((speed.shape[0], 4), dtype=np.float32)
    for i in range(speed.shape[0]):
        observe(speed[i], 1.0, 0.0, 0.0, obs, i)
    return obs


def ahead_of_time() -> dict:
    """The rules `frog_env.compile.precompiled` builds at install, which a single env's step
    calls from Python, with their signatures as the env passes its arguments."""
    from numba import types

    from ..compile.precompiled import tuple_type

    f8, b1, i8 = types.float64, types.boolean, types.int64
    observations = types.Array(types.float32, 2, "C")
    task = types.Tuple((i8, i8, f8, f8, f8, f8, f8))
    return {
        "stroke_of_action": (
            stroke_of_action,
            types.Tuple((f8, f8, f8, f8, b1))(f8, f8, f8, f8, types.UniTuple(f8, 5)),
        ),
        "after_stroke": (
            after_stroke,
            types.Tuple((i8, b1) + (f8,) * 9)(
                i8,
                f8,
                types.UniTuple(f8, 6),
                types.UniTuple(f8, 3),
                task,
                tuple_type(Parameters),
                observations,
                i8,
            ),
        ),
        "first_observations": (first_observations, observations(types.Array(f8, 1, "C"))),
    }
