"""What the single and the vector FrogSwim-v0 env share: their arguments, checked once, the
spaces, the action and stroke conversions and scripted episode returns (`FrogSwimTask`)."""

from __future__ import annotations

import math
import numbers

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..model import FrogModel, load_model
from ..objectives import check_parameter, reference_stroke
from ..objectives import reference_work as objectives_reference_work
from .rules import (
    MAX_GLIDE_BOUND,
    PHASE_RANGE,
    POWER_CAP_FRACTION,
    REWARDS,
    SPEED_BOUND,
    WORK_REWARDS,
    after_strokes,
    stroke_to_action,
    strokes_of_actions,
)


def speed_range(start_speed) -> tuple[float, float]:
    """`start_speed` (a speed or a (low, high) range, m/s) as (low, high), validated."""
    values = [start_speed] * 2 if np.ndim(start_speed) == 0 else list(start_speed)
    if not (
        len(values) == 2
        and all(isinstance(x, numbers.Real) and not isinstance(x, bool) for x in values)
        and all(math.isfinite(x) for x in values)
        and 0 <= values[0] <= values[1] <= SPEED_BOUND
    ):
        raise ValueError(
            f"start_speed must be a speed in [0, {SPEED_BOUND:g}] m/s or a range "
            f"(low, high) with 0 <= low <= high <= {SPEED_BOUND:g} "
            f"(got {start_speed!r})"
        )
    return float(values[0]), float(values[1])


_STRONGEST_STROKES_CHECKED: set[tuple] = set()


def check_strongest_strokes(
    model: FrogModel, fixed_phase: float | None, start_speed: float, work: bool
) -> None:
    """Refuse a config whose action box reaches strokes beyond the model now, rather than
    mid-training. Each case is simulated once a process: every env of a vector env or of
    AsyncVectorEnv's forked workers would check the same strokes."""
    case = (type(model), model.config, fixed_phase, start_speed, work)
    if case in _STRONGEST_STROKES_CHECKED:
        return
    phases = [-PHASE_RANGE, PHASE_RANGE] if fixed_phase is None else [fixed_phase]
    stroke = model.config.stroke
    try:
        model.simulate(
            stroke.max_translational_velocity,
            stroke.max_rotational_velocity,
            np.array(phases),
            start_speed,
            series=False,
            work=work,
        )
    except ValueError as exc:
        raise ValueError(f"the config's strongest stroke is beyond the model: {exc}") from None
    _STRONGEST_STROKES_CHECKED.add(case)


class FrogSwimTask:
    """What the single and the vector env share: arguments, spaces, stroke -> reward."""

    def _setup(
        self,
        reward,
        strokes,
        glide_duration,
        config,
        start_speed,
        render_mode,
        fixed_phase,
        target_speed,
        cost_weight,
        power_cap,
        glide_action,
        max_glide,
    ):
        if reward not in REWARDS:
            raise ValueError(f"reward must be one of {', '.join(REWARDS)} (got {reward!r})")
        if isinstance(strokes, bool) or not isinstance(strokes, (int, np.integer)) or strokes < 1:
            raise ValueError(f"strokes must be an integer >= 1 (got {strokes!r})")
        if not (
            isinstance(glide_duration, (int, float))
            and math.isfinite(glide_duration)
            and glide_duration >= 0
        ):
            raise ValueError(
                f"glide_duration must be a finite number >= 0 s (got {glide_duration!r})"
            )
        low, high = speed_range(start_speed)
        if fixed_phase is not None and not (
            isinstance(fixed_phase, (int, float)) and abs(fixed_phase) <= PHASE_RANGE
        ):
            raise ValueError(
                f"fixed_phase must be None or a number in [-{PHASE_RANGE}, {PHASE_RANGE}] "
                f"(got {fixed_phase!r})"
            )
        if not (
            isinstance(target_speed, (int, float))
            and math.isfinite(target_speed)
            and 0 <= target_speed <= SPEED_BOUND
        ):
            raise ValueError(
                f"target_speed must be a speed in [0, {SPEED_BOUND:g}] m/s (got {target_speed!r})"
            )
        if not isinstance(glide_action, (bool, np.bool_)):
            raise ValueError(f"glide_action must be True or False (got {glide_action!r})")
        if not (
            isinstance(max_glide, (int, float))
            and not isinstance(max_glide, bool)
            and 0 < max_glide <= MAX_GLIDE_BOUND
        ):
            raise ValueError(
                f"max_glide must be a duration in (0, {MAX_GLIDE_BOUND:g}] s (got {max_glide!r})"
            )
        if glide_action and glide_duration != 0:
            raise ValueError(
                f"glide_duration must be 0 with glide_action=True, whose action "
                f"sets each glide (got {glide_duration!r})"
            )
        cost_weight = check_parameter("cost_weight", cost_weight)
        if power_cap is not None:
            power_cap = check_parameter("power_cap", power_cap, positive=True)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None "
                f"(got {render_mode!r})"
            )
        self._reward = reward
        self._strokes = int(strokes)
        self._glide_duration = float(glide_duration)
        self._start_speed = (float(low), float(high))
        self._fixed_phase = None if fixed_phase is None else float(fixed_phase)
        self._target_speed = float(target_speed)
        self._cost_weight = cost_weight
        self._glide_action = bool(glide_action)
        self._max_glide = float(max_glide)
        self._model = config if isinstance(config, FrogModel) else load_model(config)
        self._with_work = reward in WORK_REWARDS
        stroke = self._model.config.stroke
        self._max_trans, self._max_rot = (
            stroke.max_translational_velocity,
            stroke.max_rotational_velocity,
        )
        check_strongest_strokes(self._model, self._fixed_phase, high, self._with_work)
        needs_cap = reward == "power_limited_peak_velocity" and power_cap is None
        reference = (
            reference_stroke(self._model) if reward.startswith("cost_") or needs_cap else None
        )
        self._reference_work = (
            objectives_reference_work(self._model, reference)
            if reward.startswith("cost_")
            else None
        )
        if needs_cap:
            power_cap = POWER_CAP_FRACTION * float(reference.peak_joint_power)
        self._power_cap = power_cap if reward == "power_limited_peak_velocity" else None
        self._task = (
            self._strokes,
            REWARDS.index(reward),
            self._target_speed,
            cost_weight,
            self._reference_work or 1.0,
            power_cap or 1.0,  # 1.0: unused
            float(stroke.duration),
        )
        self._p_values = tuple(self._model.params)  # numba types a plain tuple fast
        self._rules = (
            float(self._max_trans),
            float(self._max_rot),
            np.nan if fixed_phase is None else self._fixed_phase,  # NaN: the action's
            self._max_glide if glide_action else np.nan,
            self._glide_duration,
        )
        self.render_mode = render_mode
        self._action_size = 4 if glide_action else 3
        self._single_action_space = spaces.Box(-1.0, 1.0, (self._action_size,), np.float32)
        bound = SPEED_BOUND
        self._single_observation_space = spaces.Box(
            np.array([-bound, 0.0, -bound, -bound], np.float32),
            np.array([bound, 1.0, bound, bound], np.float32),
            dtype=np.float32,
        )

    @property
    def model(self) -> FrogModel:
        return self._model

    @property
    def fixed_phase(self) -> float | None:
        return self._fixed_phase

    @property
    def strokes_per_episode(self) -> int:
        return self._strokes

    def episode_returns(self, trans, rot, phase, glide=None) -> np.ndarray:
        """Returns of whole episodes that repeat one constant stroke each (trans m/s, rot
        rad/s, phase, and with `glide_action` the glide s, default `max_glide`; broadcast
        arrays), batched: this env's glides and rewards, from the middle of its
        `start_speed` range. What a scripted constant-stroke policy earns."""
        if glide is None:
            glide = self._max_glide if self._glide_action else self._glide_duration
        elif not self._glide_action:
            raise ValueError(
                "glide is set by the action only with glide_action=True; this env "
                f"glides glide_duration={self._glide_duration:g} s"
            )
        trans, rot, phase, glide = np.broadcast_arrays(
            *(np.asarray(x, dtype=float) for x in (trans, rot, phase, glide))
        )
        if self._fixed_phase is not None:
            phase = np.full_like(trans, self._fixed_phase)
        shape, n = trans.shape, trans.size
        speed = np.full(n, 0.5 * sum(self._start_speed))
        total, done, episode = np.zeros(n), np.zeros(n, dtype=np.int64), np.zeros((3, n))
        for _ in range(self._strokes):
            cols = self._model.simulate_batch(
                trans.ravel(), rot.ravel(), phase.ravel(), speed, work=self._with_work
            ).columns()
            done, _, speed, _, _, rewards, _, _, episode, _ = self._bookkeep(
                done, glide.ravel(), cols, episode
            )  # the vector env's own rules
            total += rewards
        return total.reshape(shape)

    def _bookkeep(self, strokes_done, glides, cols, episode):
        """`after_strokes` of simulated strokes' columns."""
        zeros = np.zeros(len(glides))
        work = self._with_work
        return after_strokes(
            strokes_done,
            glides,
            cols["peak_velocity"],
            cols["glide_velocity"],
            cols["distance"],
            cols["efficiency"] if work else zeros,
            cols["joint_work"] if work else zeros,
            cols["peak_joint_power"] if self._power_cap is not None else zeros,
            episode,
            self._task,
            self._p_values,
        )

    def action_to_stroke(self, action):
        """(trans m/s, rot rad/s, phase) of actions (last axis), with this env's maxima and
        `fixed_phase`, if set; with `glide_action`, also the glide s after the stroke."""
        action = np.asarray(action, dtype=float)
        flat = np.ascontiguousarray(action.reshape(-1, self._action_size))
        strokes, glides, _, _ = strokes_of_actions(flat, np.zeros(len(flat)), self._rules)
        out = tuple(row.reshape(action.shape[:-1]) for row in strokes[:3])
        return (*out, glides.reshape(action.shape[:-1])) if self._glide_action else out

    def stroke_to_action(self, trans, rot, phase, glide=None):
        """The action of a stroke given in physical units, with this env's maxima (and with
        `glide_action`, of the `glide` s after it)."""
        action = stroke_to_action(trans, rot, phase, self._max_trans, self._max_rot)
        if not self._glide_action:
            return action
        glide = np.broadcast_to(
            2.0 * np.asarray(glide, dtype=float) / self._max_glide - 1.0, action.shape[:-1]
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
