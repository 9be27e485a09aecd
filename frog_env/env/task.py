"""What the single and the vector FrogSwim-v0 env share (`FrogSwimTask`): their options,
checked once (`EnvOptions`), the spaces, the conversions between actions and strokes, the
bookkeeping after strokes, the post-stroke `info`, and scripted episode returns."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..config import shown
from ..model import FrogModel, load_model
from ..objectives import reference_stroke, reference_work
from .options import EnvOptions
from .rewards import REWARD_NAMES, REWARDS
from .rules import (
    SPEED_BOUND,
    ActionRules,
    AfterStroke,
    StrokeOutcome,
    Task,
    after_strokes,
    stroke_to_action,
    strokes_of_actions,
)

POWER_CAP_FRACTION = 0.5  # default power_cap: this fraction of the reference stroke's peak power

_STRONGEST_STROKES_CHECKED: set[tuple] = set()


MAX_CORNERS = 1024  # parameter sets of `randomize` checked when the env is made


def range_corners(ranges) -> dict[str, np.ndarray]:
    """Parameter sets at the corners of the `randomize` box ((key, low, high), ...), by key:
    every corner for up to 10 keys; else each key at its bounds with the others at theirs
    both ways, and seeded random corners, `MAX_CORNERS` in all."""
    k = len(ranges)
    if k <= 10:
        corners = np.array(np.meshgrid(*[[0, 1]] * k, indexing="ij")).reshape(k, -1).T
    else:
        lows, highs = np.zeros((1, k)), np.ones((1, k))
        alone = np.vstack([lows, highs, 1 - np.eye(k), np.eye(k)])
        drawn = np.random.default_rng(0).integers(0, 2, (MAX_CORNERS - len(alone), k))
        corners = np.vstack([alone, drawn])
    return {
        key: np.where(corners[:, j] == 1, high, low) for j, (key, low, high) in enumerate(ranges)
    }


def check_strongest_strokes(
    model: FrogModel, fixed_phase: float | None, start_speed: float, work: bool, ranges=()
) -> None:
    """Refuse a config whose action box reaches strokes beyond the model now, rather than
    mid-training, for every frog of `ranges` (`EnvOptions.randomize`; at its corners). Each
    case is simulated once a process: every env of a vector env or of AsyncVectorEnv's
    forked workers would check the same strokes."""
    case = (type(model), model.config, fixed_phase, start_speed, work, ranges)
    if case in _STRONGEST_STROKES_CHECKED:
        return
    phases = np.array([-0.5, 0.5] if fixed_phase is None else [fixed_phase])
    stroke = model.config.stroke
    params = None
    if ranges:
        params = {key: values[:, None] for key, values in range_corners(ranges).items()}
    try:
        model.simulate(
            stroke.max_translational_velocity,
            stroke.max_rotational_velocity,
            phases,
            start_speed,
            series=False,
            work=work,
            params=params,
        )
    except ValueError as exc:
        where = " for a frog of randomize's range" if ranges else ""
        raise ValueError(
            f"the config's strongest stroke is beyond the model{where}: {exc}"
        ) from None
    _STRONGEST_STROKES_CHECKED.add(case)


def stroke_info(info: dict, after: AfterStroke, clipped, with_work: bool) -> dict:
    """`info` (the stroke's summaries, floats or arrays over envs) with what every step adds
    (the manual's Rewards section): the glide, the clipping, the reward terms and the
    episode's totals."""
    info.update(
        glide_duration=after.glide_time,
        glide_end_speed=after.end_speed,
        glide_distance=after.glide_distance,
        action_clipped=clipped,
        reward_peak_velocity=info["peak_velocity"],
        reward_glide_velocity=info["glide_velocity"],
        reward_distance=after.swum,
        reward_target_speed=after.target_error,
        episode_distance=after.episode_distance,
        episode_time=after.episode_time,
    )
    if with_work:
        info["episode_joint_work"] = after.episode_joint_work
    return info


class FrogSwimTask:
    """What the single and the vector env share: options, spaces, strokes -> rewards."""

    def _setup(self, options: dict, render_mode) -> None:
        o = self._options = EnvOptions.of(options)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None "
                f"(got {shown(render_mode)})"
            )
        self.render_mode = render_mode
        self._model = o.config if isinstance(o.config, FrogModel) else load_model(o.config)
        self._with_work = REWARDS[o.reward].work
        stroke = self._model.config.stroke
        check_strongest_strokes(
            self._model, o.fixed_phase, o.start_speed[1], self._with_work, o.randomize
        )
        needs_cap = o.reward == "power_limited_peak_velocity" and o.power_cap is None
        reference = (
            reference_stroke(self._model) if o.reward.startswith("cost_") or needs_cap else None
        )
        work_unit = reference_work(self._model, reference) if o.reward.startswith("cost_") else 1.0
        power_cap = o.power_cap
        if needs_cap:
            power_cap = POWER_CAP_FRACTION * float(reference.peak_joint_power)
        self._power_cap = power_cap if o.reward == "power_limited_peak_velocity" else None
        self._task = tuple(  # plain tuples: numba types them fast (frog_env.env.rules)
            Task(
                strokes=o.strokes,
                reward=REWARD_NAMES.index(o.reward),
                target_speed=o.target_speed,
                cost_weight=o.cost_weight,
                reference_work=work_unit,
                power_cap=self._power_cap or 1.0,
            )
        )
        self._rules = tuple(
            ActionRules(
                max_trans=float(stroke.max_translational_velocity),
                max_rot=float(stroke.max_rotational_velocity),
                fixed_phase=np.nan if o.fixed_phase is None else o.fixed_phase,
                max_glide=o.max_glide if o.glide_action else np.nan,
                glide_duration=o.glide_duration,
            )
        )
        self._p_values = tuple(self._model.params)
        # The summary each StrokeOutcome field is read from; None: 0, unread by the reward.
        self._outcome_fields = tuple(
            None
            if (name in ("efficiency", "joint_work") and not self._with_work)
            or (name == "peak_joint_power" and self._power_cap is None)
            else name
            for name in StrokeOutcome._fields
        )
        self._action_size = 4 if o.glide_action else 3
        self._single_action_space = spaces.Box(-1.0, 1.0, (self._action_size,), np.float32)
        bound = SPEED_BOUND
        observed = len(o.randomize) if o.observe_params else 0  # normalised to [-1, 1]
        self._single_observation_space = spaces.Box(
            np.array([-bound, 0.0, -bound, -bound] + [-1.0] * observed, np.float32),
            np.array([bound, 1.0, bound, bound] + [1.0] * observed, np.float32),
            dtype=np.float32,
        )
        self._param_keys = tuple(key for key, _, _ in o.randomize)
        self._param_low = np.array([low for _, low, _ in o.randomize])
        self._param_high = np.array([high for _, _, high in o.randomize])

    @property
    def model(self) -> FrogModel:
        return self._model

    @property
    def options(self) -> EnvOptions:
        """The env's options, checked (`EnvOptions`)."""
        return self._options

    @property
    def fixed_phase(self) -> float | None:
        return self._options.fixed_phase

    @property
    def strokes_per_episode(self) -> int:
        return self._options.strokes

    def outcome(self, summary: dict) -> tuple:
        """The `rules.StrokeOutcome` of one simulated stroke's summary, as a plain tuple (0
        for the fields this env's reward does not read)."""
        return tuple(0.0 if name is None else summary[name] for name in self._outcome_fields)

    def outcomes(self, columns) -> np.ndarray:
        """The rows (6, n) of `rules.StrokeOutcome` of simulated strokes' columns."""
        rows = np.zeros((len(self._outcome_fields), len(columns["peak_velocity"])))
        for k, name in enumerate(self._outcome_fields):
            if name is not None:
                rows[k] = columns[name]
        return rows

    def bookkeep(self, strokes_done, glides, columns, episodes, frogs=None):
        """`rules.after_strokes` of simulated strokes' columns, of frogs with the parameters
        `frogs` (a `StrokeParameters` over them; default: the model's): (`AfterStroke` of
        arrays, observations)."""
        p_values, table = self._p_values, None
        if frogs is not None:
            p_values, table = frogs.p_values, frogs.table
        done, terminated, floats, obs = after_strokes(
            strokes_done, glides, self.outcomes(columns), episodes, self._task, p_values, table
        )
        return AfterStroke(done, terminated, *floats), obs

    def observed_params(self, values: dict) -> np.ndarray:
        """The observation's extra columns (n, k): `randomize`'s keys of `values` (key ->
        (n,)), each mapped from its (low, high) to [-1, 1] (0 where low = high)."""
        span = self._param_high - self._param_low
        rows = np.array([values[key] for key in self._param_keys], dtype=float).reshape(
            len(self._param_keys), -1
        )
        unit = np.divide(
            rows - self._param_low[:, None],
            span[:, None],
            out=np.full_like(rows, 0.5),
            where=span[:, None] > 0,
        )
        return (2.0 * unit - 1.0).T.astype(np.float32)

    def with_params(self, obs: np.ndarray, values: dict | None) -> np.ndarray:
        """`obs` (n, 4) with the observed parameters appended, where `observe_params`."""
        if not self._options.observe_params:
            return obs
        return np.concatenate([obs, self.observed_params(values)], axis=1)

    def draw_params(self, generator: np.random.Generator, fixed: dict) -> dict[str, float]:
        """One frog's `randomize` values, drawn uniformly from `generator` in the ranges'
        order (every key drawn, so that the sequence does not depend on `fixed`), `fixed`'s
        (from `set_params`) in force instead where it holds them."""
        drawn = {
            key: float(generator.uniform(low, high)) for key, low, high in self._options.randomize
        }
        return {**drawn, **fixed}

    def checked_params(self, values) -> dict[str, np.ndarray]:
        """`set_params`' values (physical key -> number or array), checked as `simulate`
        checks them; an observed key's value within its `randomize` range."""
        if not isinstance(values, dict):
            raise ValueError(f"set_params takes a dict of physical keys to values (got {values!r})")
        arrays = self._model.stroke_parameters(values).given
        if self._options.observe_params:
            for key, low, high in self._options.randomize:
                if key in arrays and not np.all((arrays[key] >= low) & (arrays[key] <= high)):
                    raise ValueError(
                        f"set_params: {key} is observed (observe_params=True) and must lie in "
                        f"its randomize range [{low:g}, {high:g}] (got {arrays[key].tolist()})"
                    )
        return arrays

    def episode_returns(self, trans, rot, phase, glide=None) -> np.ndarray:
        """Returns of whole episodes that repeat one constant stroke each (trans m/s, rot
        rad/s, phase, and with `glide_action` the glide s, default `max_glide`; broadcast
        arrays), batched: this env's glides and rewards, from the middle of its
        `start_speed` range. What a scripted constant-stroke policy earns."""
        o = self._options
        if glide is None:
            glide = o.max_glide if o.glide_action else o.glide_duration
        elif not o.glide_action:
            raise ValueError(
                "glide is set by the action only with glide_action=True; this env "
                f"glides glide_duration={o.glide_duration:g} s"
            )
        trans, rot, phase, glide = np.broadcast_arrays(
            *(np.asarray(x, dtype=float) for x in (trans, rot, phase, glide))
        )
        if o.fixed_phase is not None:
            phase = np.full_like(trans, o.fixed_phase)
        shape, n = trans.shape, trans.size
        speed = np.full(n, 0.5 * sum(o.start_speed))
        total, done, episodes = np.zeros(n), np.zeros(n, dtype=np.int64), np.zeros((3, n))
        for _ in range(o.strokes):
            columns = self._model.simulate_batch(
                trans.ravel(), rot.ravel(), phase.ravel(), speed, work=self._with_work
            ).columns()
            after, _ = self.bookkeep(done, glide.ravel(), columns, episodes)  # the env's rules
            done, speed = after.strokes_done, after.end_speed
            episodes = np.stack(
                [after.episode_distance, after.episode_time, after.episode_joint_work]
            )
            total += after.reward
        return total.reshape(shape)

    def action_to_stroke(self, action):
        """(trans m/s, rot rad/s, phase) of actions (last axis), with this env's maxima and
        `fixed_phase`, if set; with `glide_action`, also the glide s after the stroke."""
        action = np.asarray(action, dtype=float)
        flat = np.ascontiguousarray(action.reshape(-1, self._action_size))
        strokes, glides, _, _ = strokes_of_actions(flat, np.zeros(len(flat)), self._rules)
        out = tuple(row.reshape(action.shape[:-1]) for row in strokes[:3])
        return (*out, glides.reshape(action.shape[:-1])) if self._options.glide_action else out

    def stroke_to_action(self, trans, rot, phase, glide=None):
        """The action of a stroke given in physical units, with this env's maxima (and with
        `glide_action`, of the `glide` s after it)."""
        rules = ActionRules(*self._rules)
        action = stroke_to_action(trans, rot, phase, rules.max_trans, rules.max_rot)
        if not self._options.glide_action:
            return action
        glide = np.broadcast_to(
            2.0 * np.asarray(glide, dtype=float) / rules.max_glide - 1.0, action.shape[:-1]
        )
        return np.concatenate([action, glide[..., None].astype(np.float32)], axis=-1)

    def _frames(self, strokes):
        """Top views at the end of each (trans, rot, phase) stroke, or None without a
        render_mode."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        from .rendering import FrogRenderer  # matplotlib only when rendering

        if self._renderer is None:
            self._renderer = FrogRenderer(self._model)
        duration = self._model.config.stroke.duration
        return tuple(self._renderer.frame(*stroke, duration) for stroke in strokes)

    def _close_renderer(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
