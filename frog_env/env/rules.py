"""The rules of FrogSwim-v0, each written once: actions to strokes, and after a stroke the
reward (`frog_env.env.rewards`), the observation and the episode's bookkeeping.

The rules are scalar compiled functions (`stroke_of_action`, `after_stroke`, `observe`),
called per stroke by `FrogSwimEnv` and from the batched compiled loops below
(`strokes_of_actions`, `after_strokes`, `first_observations`) by `FrogSwimVectorEnv`: the
shape of Brax's `VmapWrapper`, by hand. Batched shapes: n envs on the first axis (on the
last for the (4, n) strokes of `FrogModel.simulate_batch`).

What they take and give are the named records below. From Python they travel as plain
tuples in the records' field order, which numba's dispatcher types several times faster
than NamedTuples and the ahead-of-time builds return several times faster; compiled code
names them again (`Task(*task)`), and Python reads results as records
(`AfterStroke._make(after_stroke(...))`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..compile.jit import njit
from ..model import Parameters, glide, stroke_parameters
from .rewards import RewardTerms, Step, reward_value

PHASE_RANGE = 0.5  # the action's phase spans [-0.5, 0.5] of the stroke
SPEED_BOUND = 10.0  # m/s: observation bound, ~8x the fastest published Xenopus stroke
N_OBSERVATIONS = 4


class ActionRules(NamedTuple):
    """How an action maps to a stroke (docstring's Action Space)."""

    max_trans: float  # m/s, V_t,max: action 0 = 1
    max_rot: float  # rad/s, W_r,max: action 1 = 1
    fixed_phase: float  # the phase of every stroke; NaN: action 2's
    max_glide: float  # s, the glide of action 3 = 1; NaN: no glide action
    glide_duration: float  # s, the glide after each stroke without a glide action


class Task(NamedTuple):
    """The episode's and the reward's settings."""

    strokes: int  # per episode
    reward: int  # the reward's index in `rewards.REWARDS`
    target_speed: float
    cost_weight: float
    reference_work: float  # J (1.0 where unused)
    power_cap: float  # W (1.0 where unused)


class StrokeOutcome(NamedTuple):
    """What `model.simulate` gave of a stroke that the rules read (0 for work fields the
    reward does not need)."""

    peak_velocity: float
    glide_velocity: float
    distance: float
    efficiency: float
    joint_work: float
    peak_joint_power: float


class Episode(NamedTuple):
    """The episode's totals so far."""

    distance: float  # m, strokes and glides
    time: float  # s, strokes and glides
    joint_work: float  # J


class AfterStroke(NamedTuple):
    """The episode after a stroke: `after_stroke`'s result."""

    strokes_done: int
    terminated: bool
    end_speed: float  # handed on to the next stroke, after the glide
    glide_distance: float
    glide_time: float  # 0 after the episode's last stroke
    reward: float
    swum: float  # the stroke's distance and its glide's (info's reward_distance)
    target_error: float  # -|end_speed - target_speed| (info's reward_target_speed)
    episode_distance: float  # the episode's totals after the stroke
    episode_time: float
    episode_joint_work: float


N_AFTER_FLOATS = len(AfterStroke._fields) - 2  # all but strokes_done and terminated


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
    """One action's (trans m/s, rot rad/s, phase, glide s) and whether it was clipped, by
    the `ActionRules` `rules`: each component is clipped to [-1, 1] and mapped linearly,
    trans to [0, max_trans], rot to [0, max_rot], phase to [-PHASE_RANGE, PHASE_RANGE] (or
    `fixed_phase`, unless NaN), and a3 to a glide of [0, max_glide] s (if max_glide is NaN,
    a3 is ignored and the glide is glide_duration)."""
    r = ActionRules(*rules)
    c0, c1, c2 = min(max(a0, -1.0), 1.0), min(max(a1, -1.0), 1.0), min(max(a2, -1.0), 1.0)
    clipped = c0 != a0 or c1 != a1 or c2 != a2
    glide_time = r.glide_duration
    if not np.isnan(r.max_glide):
        c3 = min(max(a3, -1.0), 1.0)
        clipped = clipped or c3 != a3
        glide_time = (c3 + 1.0) / 2.0 * r.max_glide
    phase = c2 * PHASE_RANGE if np.isnan(r.fixed_phase) else r.fixed_phase
    return (c0 + 1.0) / 2.0 * r.max_trans, (c1 + 1.0) / 2.0 * r.max_rot, phase, glide_time, clipped


@njit
def observe(speed, strokes_left, peak_velocity, glide_velocity, out, row):
    """The observation (docstring's table) into row `row` of `out` (n, 4): speeds clipped
    to +-SPEED_BOUND. (A row index, not a row view: views cost more than the rule.)"""
    out[row, 0] = min(max(speed, -SPEED_BOUND), SPEED_BOUND)
    out[row, 1] = strokes_left
    out[row, 2] = min(max(peak_velocity, -SPEED_BOUND), SPEED_BOUND)
    out[row, 3] = min(max(glide_velocity, -SPEED_BOUND), SPEED_BOUND)


@njit(inline="always")  # into the batched loop: the call costs as much as the rule
def after_stroke(strokes_done, glide_time, stroke, episode, task, p_values, obs, row):
    """The `AfterStroke` of a stroke (the fields of the record, as a plain tuple), and the
    observation into row `row` of `obs`. `stroke` is a `StrokeOutcome`, `episode` the
    `Episode` before it, `task` the `Task`, `p_values` the frog's `Parameters` (a plain tuple,
    or the record). A glide of `glide_time` s (`frog_env.model.glide`) follows every stroke
    but the episode's last."""
    s, e, t, p = StrokeOutcome(*stroke), Episode(*episode), Task(*task), Parameters(*p_values)
    done = strokes_done + 1
    terminated = done >= t.strokes
    speed, glide_distance = s.glide_velocity, 0.0
    if terminated:
        glide_time = 0.0
    elif glide_time > 0.0:
        speed, glide_distance = glide(s.glide_velocity, glide_time, p)
    swum = s.distance + glide_distance
    time = p.duration + glide_time
    step = Step(
        s.peak_velocity,
        s.glide_velocity,
        s.efficiency,
        s.joint_work,
        s.peak_joint_power,
        swum,
        speed,
        time,
        e.distance,
        e.time,
        e.joint_work,
    )
    terms = RewardTerms(t.target_speed, t.cost_weight, t.reference_work, t.power_cap)
    reward = reward_value(t.reward, step, terms)
    observe(speed, (t.strokes - done) / t.strokes, s.peak_velocity, s.glide_velocity, obs, row)
    return (
        done,
        terminated,
        speed,
        glide_distance,
        glide_time,
        reward,
        swum,
        -abs(speed - t.target_speed),
        e.distance + swum,
        e.time + time,
        e.joint_work + s.joint_work,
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
def after_strokes(strokes_done, glides, outcomes, episodes, task, p_values, table):
    """`after_stroke` over n envs: `outcomes` (6, n) and `episodes` (3, n) hold the rows of
    `StrokeOutcome` and `Episode`; env i's `Parameters` are `stroke_parameters(p_values,
    table, i)` (`table`: None where the envs share `p_values`, else the frogs' own,
    `StrokeParameters.table`). Returns the `AfterStroke` fields as arrays (n,), in its order,
    and the observations (n, 4)."""
    p = Parameters(*p_values)
    n = glides.shape[0]
    done, terminated = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.bool_)
    floats = np.empty((N_AFTER_FLOATS, n))  # AfterStroke's float fields, in its order
    obs = np.empty((n, N_OBSERVATIONS), dtype=np.float32)
    for i in range(n):
        a = AfterStroke(
            *after_stroke(
                strokes_done[i],
                glides[i],
                (
                    outcomes[0, i],
                    outcomes[1, i],
                    outcomes[2, i],
                    outcomes[3, i],
                    outcomes[4, i],
                    outcomes[5, i],
                ),
                (episodes[0, i], episodes[1, i], episodes[2, i]),
                task,
                stroke_parameters(p, table, i),
                obs,
                i,
            )
        )
        done[i], terminated[i] = a.strokes_done, a.terminated
        floats[0, i], floats[1, i], floats[2, i] = a.end_speed, a.glide_distance, a.glide_time
        floats[3, i], floats[4, i], floats[5, i] = a.reward, a.swum, a.target_error
        floats[6, i], floats[7, i] = a.episode_distance, a.episode_time
        floats[8, i] = a.episode_joint_work
    return done, terminated, floats, obs


@njit
def first_observations(speed):
    """`observe` of new episodes (n,): start speeds, all strokes to come."""
    obs = np.empty((speed.shape[0], N_OBSERVATIONS), dtype=np.float32)
    for i in range(speed.shape[0]):
        observe(speed[i], 1.0, 0.0, 0.0, obs, i)
    return obs


def ahead_of_time() -> dict:
    """The rules `frog_env.compile.precompiled` builds at install, which a single env's step
    calls from Python, with their signatures as the env passes its arguments."""
    from numba import types

    from ..compile.precompiled import tuple_type

    observations = types.Array(types.float32, 2, "C")
    i8, f8 = types.int64, types.float64
    return {
        "stroke_of_action": (
            stroke_of_action,
            types.Tuple((f8, f8, f8, f8, types.boolean))(f8, f8, f8, f8, tuple_type(ActionRules)),
        ),
        "after_stroke": (
            after_stroke,
            tuple_type(AfterStroke)(
                i8,
                f8,
                tuple_type(StrokeOutcome),
                tuple_type(Episode),
                tuple_type(Task),
                tuple_type(Parameters),
                observations,
                i8,
            ),
        ),
        "first_observations": (first_observations, observations(types.Array(f8, 1, "C"))),
    }
