"""`FrogSwim-v0`: choose the power strokes of a swimming *Xenopus laevis*.

The physics is `frog_env.model` (docs/model.md); the task's rules are `frog_env.env.rules`
and its rewards `frog_env.env.rewards`, its options `frog_env.env.options`. This module holds
the single env, `FrogSwimEnv`; `frog_env.env.vector` the vector env.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded

from ..compile import precompiled
from . import rules
from .rules import N_OBSERVATIONS, AfterStroke, checked_actions
from .task import FrogSwimTask, stroke_info

# The rules a step calls from Python, ahead-of-time builds where they can be used.
after_stroke = precompiled.entry("after_stroke", rules.after_stroke)
first_observations = precompiled.entry("first_observations", rules.first_observations)
stroke_of_action = precompiled.entry("stroke_of_action", rules.stroke_of_action)

__all__ = ["FrogSwimEnv"]


class FrogSwimEnv(FrogSwimTask, gym.Env):
    r"""
    ## Description
    A frog (*Xenopus laevis*) swims by kicking both webbed feet back in a power stroke.
    Each step is one whole power stroke of prescribed foot kinematics (Richards 2008,
    J. Exp. Biol. 211:3181; the model is docs/model.md): the agent chooses how fast the feet
    translate aft, how fast they rotate, and how far the rotation lags the translation.
    A blade-element model of the feet gives the thrust, a forward-dynamics model the
    body's velocity over the stroke, inverse dynamics of the legs the joint work. The
    default episode is the paper's protocol: one stroke from rest.

    ## Notes
    Physical parameters come from `config` (default `configs/xenopus.yaml`): peak foot
    velocities are bounded by `stroke.max_translational_velocity` ($V_{t,max}$ = 0.8 m/s)
    and `stroke.max_rotational_velocity` ($W_{r,max}$ = 60 rad/s); the stroke lasts
    `stroke.duration` s whatever the action. A config whose strongest strokes (V_t,max,
    W_r,max, from the highest start speed) leave the model's validated range
    (docs/numerics.md §8) is a `ValueError` when the env is made, not in mid-training.

    ## Action Space
    `Box(-1, 1, (3,), float32)`, or `(4,)` with `glide_action=True`, mapped linearly;
    actions outside the box are clipped (`info["action_clipped"]` says so). Any real dtype
    is accepted (float16/32/64, ints); NaN, inf, bool, str or object elements are a
    `ValueError`.

    | Num | Action                                  | Min | Max | Maps to                  | Unit  |
    |-----|-----------------------------------------|-----|-----|--------------------------|-------|
    | 0   | peak aft foot translational velocity    | -1  | 1   | [0, V_t,max]             | m/s   |
    | 1   | peak foot rotational velocity           | -1  | 1   | [0, W_r,max]             | rad/s |
    | 2   | rotation lag behind translation (phase) | -1  | 1   | [-0.5, 0.5] of stroke*   | 1     |
    | 3   | glide before the next stroke**          | -1  | 1   | [0, `max_glide`]         | s     |

    \* or `fixed_phase`, if set; \*\* with `glide_action=True` only.

    `env.unwrapped.action_to_stroke(action)` and `stroke_to_action(trans, rot, phase[, glide])`
    convert between the two.

    ## Observation Space
    `Box(float32, (4,))`:

    | Num | Observation                                       | Min  | Max | Unit |
    |-----|---------------------------------------------------|------|-----|------|
    | 0   | speed (COM) at the start of the next stroke       | -10  | 10  | m/s  |
    | 1   | fraction of the episode's strokes still to come   | 0    | 1   | 1    |
    | 2   | peak velocity of the last stroke (0 before any)   | -10  | 10  | m/s  |
    | 3   | glide velocity of the last stroke (0 before any)  | -10  | 10  | m/s  |

    Speeds are clipped to +-10 m/s, far beyond any stroke of the model (`info` keeps the
    unclipped values).
    With `observe_params=True`, one more entry per key of `randomize`, in its order: the
    frog's value mapped from its (low, high) range to [-1, 1] (0 where low = high).

    ## Rewards
    One term, chosen by `reward`, of the stroke just swum (all from `model.simulate`;
    d = the distance of the stroke plus the glide after it, W = the stroke's joint work of
    both legs under the config's `readings.work`, docs/model.md §5). The formulas of the
    stroke-cost rewards are those of `frog_env.objectives` (docs/biology.md):
    - `"peak_velocity"`: the largest body velocity in the stroke, m/s;
    - `"glide_velocity"`: the reported velocity at the stroke's end, entering the glide, m/s;
    - `"efficiency"`: COM work / W (0 when W is not positive);
    - `"distance"`: d, m;
    - `"target_speed"`: -|v - target_speed|, v the speed the stroke (and its glide) hands
      on to the next stroke, m/s: reach a cruising speed quickly and hold it;
    - `"cost_peak_velocity"` / `"cost_glide_velocity"`: the peak (glide) velocity -
      `cost_weight` * W / W_ref, m/s, where W_ref is the joint work of the reference stroke
      (V_t,max, W_r,max, phase 0, from rest; `objectives.reference_work`): one reference
      stroke's work costs `cost_weight` m/s;
    - `"economy"`: d / W, m/J (0 when W is not positive);
    - `"power_limited_peak_velocity"`: the peak velocity while the stroke's peak joint power
      P (the largest over the stroke of the summed |M omega| of all joints, W) is at most
      `power_cap`; above it, peak * (power_cap / P)^8 (`objectives.power_limited_speed`): a
      steep penalty that keeps the best stroke within the cap and still shows the way back;
    - `"distance_per_time"` / `"distance_per_work"`: objectives of the whole episode, D / T
      (m/s) or D / W_total (m/J, 0 while W_total is not positive), with D, T and W_total
      the episode's distance, time (strokes' `stroke.duration` plus glides) and joint work.
      Each step's reward is the change its stroke (and glide) makes to the ratio of the
      totals so far (the first step's, the ratio itself), so an episode's undiscounted
      return is exactly its D / T or D / W_total.
    `"efficiency"` follows the config's `readings.work` (docs/model.md §5): under the default
    `absolute` reading it is finite and below 1 over the whole action box, phase included
    (negative for a stroke that ends behind its start); under
    `net` the signed joint work can cross zero and the ratio is unbounded there.
    `info` holds every summary of the stroke (`model.simulate(...).summary()`, e.g.
    `info["peak_velocity"]`, `info["impulse_rotational"]`; the work summaries only with the
    rewards that need the legs' inverse dynamics: efficiency, the cost rewards, economy,
    power-limited and distance_per_work), the stroke in physical units (`trans`, `rot`,
    `phase`, `v0`), `glide_duration` (the glide after it, s; 0 after the last stroke),
    `glide_end_speed`, `glide_distance`, `action_clipped`, `reward_peak_velocity`,
    `reward_glide_velocity`, `reward_distance` and `reward_target_speed`, and the episode's
    totals so far `episode_distance`, `episode_time` (and `episode_joint_work` with work),
    so that rewards can be recombined offline.

    What a good return is: the best constant stroke of the exhaustive 33 x 33 x 21 grid over
    the action box, one stroke from rest, the other arguments at their defaults, at the
    shipped config (`python benchmarks/grid_optima.py`). Each one-stroke reward with a
    trustworthy optimum has a registered variant, `FrogSwim<Reward>-v0`
    (`frog_env.variant_id(reward)`: FrogSwim-v0 with that reward), whose
    `spec.reward_threshold` is 0.98 of it, the level the shipped PPO configs are held to
    (`frog_env.REWARD_THRESHOLDS`). FrogSwim-v0 itself has none: its reward is an argument.

    | reward                        | grid optimum | at trans, rot, phase | reward_threshold |
    |-------------------------------|--------------|----------------------|------------------|
    | `peak_velocity`               | 1.029 m/s    | 0.80, 60, -0.05      | 1.008            |
    | `glide_velocity`              | 0.7096 m/s   | 0.80, 60, +0.30      | 0.6954           |
    | `efficiency`                  | 0.2888       | 0.45, 60, -0.15      | 0.283            |
    | `distance`                    | 0.03054 m    | 0.80, 60, -0.15      | 0.02993          |
    | `target_speed`                | 0 (met)      | a surface of strokes | -0.01 (2 % of it)|
    | `cost_peak_velocity`          | 0.2836 m/s   | 0.15, 60, +0.40      | 0.278            |
    | `cost_glide_velocity`         | 0.2836 m/s   | 0.15, 60, +0.40      | 0.278            |
    | `power_limited_peak_velocity` | 0.7829 m/s   | 0.80, 60, +0.30      | 0.7672           |

    `economy` has no variant: its optimum is the grid's smallest stroke (economy grows
    without bound as the stroke vanishes); nor have the episode rewards, whose optimum
    depends on the episode's strokes and glides.

    ## Starting State
    The body's speed is `start_speed` (default 0: from rest, as in all the paper's
    sweeps), or uniform in a `(low, high)` range drawn from the env's seeded generator.
    With `randomize` (domain randomisation), each episode is a new frog: every key drawn
    uniformly in its range from the same generator, after the speed, in `randomize`'s order
    (a vector env's sub-env i draws as a single env seeded alike). The frog's parameters
    are those of `model.simulate(..., params=...)` (any number of the fluid, body, foot,
    stroke and leg sections but the action box's `stroke.max_*`: docs/numerics.md §10); the
    other keys, the readings, the rewards' reference stroke and the power cap stay the
    model's, and the top view draws the model's frog. `info` holds the frog's values at reset
    and after each stroke (`info["foot.length"]`). `env.unwrapped.set_params(values,
    indices=None)` sets them directly (IsaacGymEnvs #46): from now on and across resets,
    instead of the draws, until `set_params(None)`; with `observe_params`, an observed key
    only within its range. Nothing else is random: the dynamics are deterministic.

    ## Episode End
    ### Termination
    After `strokes` strokes. Each stroke but the last is followed by a passive glide under
    body drag (`glide_duration` s, or with `glide_action=True` the action's own glide),
    whose end speed starts the next stroke. Strokes hand on the centre of mass's velocity
    (`end_velocity`): under `readings.velocity_reference: body` the reported peak and glide
    velocities are a point on the body's, which leads the COM while the legs swing aft, and
    the frog glides, legs still, at the COM's. A `step` after the last stroke without a
    `reset` raises `gymnasium.error.ResetNeeded`.
    ### Truncation
    None (an episode is `strokes` steps long), unless `gym.make(..., max_episode_steps=N)`
    (or a registered variant) adds Gymnasium's `TimeLimit`; the vector env takes it too.

    ## Arguments
    `gym.make("FrogSwim-v0", ...)` (or `"frog_env:FrogSwim-v0"`, which imports the package);
    each is checked once, with a one-line error naming it (`frog_env.env.options.EnvOptions`,
    also `env.unwrapped.options`):

    | Parameter        | Type            | Default           | Description                       |
    |------------------|-----------------|-------------------|-----------------------------------|
    | `reward`         | str             | `"peak_velocity"` | one of the Rewards above          |
    | `strokes`        | int             | `1`               | power strokes per episode         |
    | `glide_duration` | float           | `0.0`             | s of glide after each stroke (1)  |
    | `config`         | str, dict, Config, FrogModel, None | `None` | as `frog_env.load_model` |
    | `start_speed`    | float or pair   | `0.0`             | m/s at reset, or a uniform range  |
    | `render_mode`    | str or None     | `None`            | `"rgb_array"`: top view (2)       |
    | `fixed_phase`    | float or None   | `None`            | lag of every stroke (3)           |
    | `target_speed`   | float           | `0.5`             | m/s, for `"target_speed"`         |
    | `cost_weight`    | float           | `1.0`             | m/s per W_ref, `cost_*` rewards   |
    | `power_cap`      | float or None   | `None`            | W, power-limited reward (4)       |
    | `glide_action`   | bool            | `False`           | action 3 sets each glide (5)      |
    | `max_glide`      | float           | `0.5`             | s, longest glide of action 3 (6)  |
    | `randomize`      | dict or None    | `None`            | key -> (low, high), a frog each (7) |
    | `observe_params` | bool            | `False`           | observe the frog's values         |

    `gym.make` reads `render_mode` itself before it builds the env: a non-string there fails
    inside Gymnasium (`AttributeError`); `FrogSwimEnv(render_mode=...)` is checked here.
    (1) in [0, 10]; 0 with `glide_action`. (2) of the frog at the stroke's end. (3) in
    [-0.5, 0.5]; action 2 then ignored. (4) in watts, a peak joint power; None: half the
    reference stroke's peak joint power P_ref (4.46 W at the shipped config, so 2.23 W;
    `objectives.reference_stroke(model).peak_joint_power`). docs/biology.md gives caps as
    fractions f of P_ref: pass `power_cap=f * P_ref`. (5) a
    stroke-and-glide rhythm. (6) in (0, 10]. (7) physical config keys (Starting State), each
    range within the key's allowed values; the strongest strokes are checked at the ranges'
    corners when the env is made. `config=None` is the shipped defaults;
    `strokes` is at most 1e9; `start_speed` and `target_speed` lie in [0, 10] m/s;
    `cost_weight` is any finite number.

    ## Vector env and autoreset
    `gym.make_vec("FrogSwim-v0", n, vectorization_mode="vector_entry_point", ...)` steps n
    envs in one batched call (`frog_env.env.vector.FrogSwimVectorEnv`), with Gymnasium's
    default autoreset mode, `NEXT_STEP`, as a drop-in for `SyncVectorEnv`. Which to use:
    | tool                                             | `autoreset_mode`                   |
    |--------------------------------------------------|------------------------------------|
    | Gymnasium's vector wrappers, CleanRL-style loops | `NEXT_STEP` (default)              |
    | TorchRL (`GymWrapper(gym.make_vec(...))`)        | `SAME_STEP` (or `DISABLED`)        |
    | your own loop over one-stroke episodes           | `SAME_STEP`: no reset steps        |
    | SB3, RL Zoo: `frog_env.env.sb3.FrogSwimVecEnv`   | none: it resets within the step    |
    Under `NEXT_STEP`, one-stroke episodes spend every other step of an env on its reset
    (reward 0): half the samples. docs/scaling.md says more.

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None, **options: Any):
        self._setup(options, render_mode)
        self.action_space = self._single_action_space
        self.observation_space = self._single_observation_space
        self._speed, self._strokes_done, self._last_stroke = 0.0, 0, None
        self._episode = (0.0, 0.0, 0.0)  # an `rules.Episode`: distance, time, joint work
        self._renderer = None
        self._fixed: dict[str, float] = {}  # set_params' values, held across resets
        self._params: dict[str, float] = {}  # the parameters in force that are not the model's
        self._frog = None  # their `StrokeParameters`, None for the model's own

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        low, high = self._options.start_speed
        self._speed = float(self.np_random.uniform(low, high)) if high > low else low
        self._strokes_done, self._last_stroke, self._episode = 0, None, (0.0, 0.0, 0.0)
        if self._options.randomize:
            self._use_params(self.draw_params(self.np_random, self._fixed))
        elif (self._params or self._fixed) and self._params != self._fixed:
            self._use_params(dict(self._fixed))
        obs = first_observations(np.array([self._speed]))
        return self.with_params(obs, self._params)[0], {"v0": self._speed, **self._params}

    def set_params(self, values: dict[str, Any] | None, indices=None) -> None:
        """Set the frog's physical parameters (physical config key -> number, as
        `simulate(..., params=...)` takes) from now on, across resets, instead of their
        `randomize` draws; None: back to the draws (and the model's values) at the next reset.
        `indices` (None or 0) is for the vector env's signature."""
        if indices not in (None, 0, [0]):
            raise ValueError(
                f"a single env has one frog: indices must be None or 0 (got {indices!r})"
            )
        if values is None:
            self._fixed = {}
            return
        arrays = self.checked_params(values)
        if any(a.size != 1 for a in arrays.values()):
            raise ValueError(f"set_params: one value per key for a single env (got {values!r})")
        self._fixed.update((key, float(a.ravel()[0])) for key, a in arrays.items())
        self._use_params({**self._params, **self._fixed})

    def _use_params(self, values: dict[str, float]) -> None:
        self._params = values
        self._frog = self._model.stroke_parameters(values) if values else None

    def step(self, action):
        if self._strokes_done >= self._options.strokes:
            raise ResetNeeded(
                f"the episode ended after its {self._options.strokes} stroke(s); "
                "call reset() before step()"
            )
        values = checked_actions(action, (self._action_size,)).tolist()
        if not all(math.isfinite(x) for x in values):
            raise ValueError(f"action must be finite (got {values})")
        a3 = float(values[3]) if self._action_size == 4 else 0.0
        trans, rot, phase, glide_time, clipped = stroke_of_action(
            float(values[0]), float(values[1]), float(values[2]), a3, self._rules
        )
        frog = self._frog
        info = self._model.simulate(
            trans, rot, phase, self._speed, series=False, work=self._with_work, params=frog
        ).summary()
        obs = np.empty((1, N_OBSERVATIONS), dtype=np.float32)
        after = AfterStroke._make(
            after_stroke(
                self._strokes_done,
                glide_time,
                self.outcome(info),
                self._episode,
                self._task,
                self._p_values if frog is None else frog.p_values,
                obs,
                0,
            )
        )
        if frog is not None:
            obs = self.with_params(obs, self._params)
        self._strokes_done, self._speed = after.strokes_done, after.end_speed
        self._episode = (after.episode_distance, after.episode_time, after.episode_joint_work)
        self._last_stroke = (trans, rot, phase)
        info = stroke_info(info, after, clipped, self._with_work)
        return obs[0], after.reward, after.terminated, False, info

    def render(self):
        frames = self._frames([self._last_stroke or (0.0, 0.0, 0.0)])
        return None if frames is None else frames[0]

    def close(self):
        self._close_renderer()
