"""`FrogSwimVectorEnv`: n FrogSwim-v0 envs stepped in one batched `simulate`."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..compile import precompiled
from ..config import physical_values, shown
from . import rules
from .rules import checked_actions, strokes_of_actions
from .task import FrogSwimTask, stroke_info

first_observations = precompiled.entry("first_observations", rules.first_observations)


class FrogSwimVectorEnv(FrogSwimTask, VectorEnv):
    """`num_envs` independent FrogSwim-v0 envs, all strokes of a step in one batched
    `simulate`: the options of `FrogSwimEnv`, plus `num_envs`, `autoreset_mode` and
    `max_episode_steps`. `gym.make_vec("FrogSwim-v0", num_envs,
    vectorization_mode="vector_entry_point", ...)` passes every keyword to it (and a
    registered variant's `max_episode_steps`).

    It behaves as `gymnasium.vector.SyncVectorEnv` over `FrogSwimEnv`s with the same
    `autoreset_mode` (`AutoresetMode` or its value; https://farama.org/Vector-Autoreset-Mode)
    and the same `max_episode_steps` (Gymnasium's `TimeLimit`: `truncated` once an episode
    has had that many steps; None or -1, none):
    - `NEXT_STEP` (default, as Gymnasium's own vector envs): the step after an episode's end
      resets it (its action is ignored, its reward 0). Gymnasium's vector wrappers
      (`NormalizeObservation`, ...) and CleanRL-style loops over `gym.make_vec` need it. With
      one-stroke episodes every other step of an env is such a reset step: half the samples.
    - `SAME_STEP`: an episode is reset within the step that ends it, so that every step is a
      stroke. The returned observation and `info` are the new episode's (`info["v0"]` its
      start speed); `info["final_obs"]` and `info["final_info"]` hold the finished one's
      last, where `info["_final_obs"]` / `info["_final_info"]` are True. TorchRL's
      `GymWrapper` requires it (or DISABLED); the cheaper mode for one-stroke episodes.
    - `DISABLED`: finished envs are reset by `reset(options={"reset_mask": mask})`; a step of
      a finished env raises `gymnasium.error.ResetNeeded`.
    `info` is Gymnasium's batched info: every key of the single env's `info` as an array
    over the envs, with a boolean mask `info["_<key>"]` of the envs that hold it (masks are
    read-only). One difference: `final_obs` is a (num_envs, 4) array, not an object array
    of rows; `final_obs[i]` reads alike, and building the object array would cost more than
    the strokes. `reset(seed=s)` seeds env i with s + i (or a list, one seed per env), as
    `SyncVectorEnv`: each env draws its `start_speed` (and its frog, with `randomize`) from
    its own generator; `set_params(values, indices=None)` sets the frogs of `indices`, and
    `params` reads the frogs' values in force (`FrogSwimEnv`'s Starting State). All strokes
    of a step, each with its frog's parameters, still go to one batched `simulate`.
    `config` is one for all envs (a path, mapping, Config or FrogModel, as the single env's).
    """

    metadata = {
        "render_modes": ["rgb_array"],
        "render_fps": 4,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }
    _DRAW_BLOCK = 64  # start speeds drawn per env at a time (one generator call per block)

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        **options: Any,
    ):
        if (
            isinstance(num_envs, bool)
            or not isinstance(num_envs, (int, np.integer))
            or num_envs < 1
        ):
            raise ValueError(f"num_envs must be an integer >= 1 (got {shown(num_envs)})")
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(
                f"autoreset_mode must be an AutoresetMode or one of "
                f"{[mode.value for mode in AutoresetMode]} (got {shown(autoreset_mode)})"
            ) from None
        self.max_episode_steps = _episode_limit(max_episode_steps)
        self._setup(options, render_mode)
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        n = self.num_envs = int(num_envs)
        self.single_action_space = self._single_action_space
        self.single_observation_space = self._single_observation_space
        self.action_space = batch_space(self.single_action_space, n)
        self.observation_space = batch_space(self.single_observation_space, n)
        self._speed = np.zeros(n)
        self._strokes_done = np.zeros(n, dtype=np.int64)
        self._episode = np.zeros((3, n))  # distance, time, joint work so far, per env
        self._ended = np.zeros(n, dtype=bool)  # episode over, not yet reset (NEXT_STEP, DISABLED)
        self._obs = first_observations(np.zeros(n))  # replaced, never written in place
        self._last_stroke = np.zeros((3, n))  # (trans, rot, phase) of each env, for render
        self._generators: list[np.random.Generator | None] = [None] * n
        low, high = self._options.start_speed
        # Each episode's draws: its start speed (if a range) and its `randomize` values.
        self._draw_width = int(high > low) + len(self._options.randomize)
        self._draws = np.empty((n, self._DRAW_BLOCK, self._draw_width))
        self._drawn = np.full(n, self._DRAW_BLOCK)  # next unused draw of each env's block
        self._everywhere = _read_only(np.ones(n, dtype=bool))
        self._renderer = None
        # The frogs' parameters that are not the model's: key -> (n,); set_params' values
        # (NaN where an env has none), held across resets; their `StrokeParameters`.
        self._params: dict[str, np.ndarray] = {}
        self._fixed: dict[str, np.ndarray] = {}
        self._frogs = None

    @property
    def speeds(self) -> np.ndarray:
        """Body speed of each env at the start of its next stroke, m/s (a copy)."""
        return self._speed.copy()

    @property
    def params(self) -> dict[str, np.ndarray]:
        """The physical parameters in force that are not the model's (drawn by `randomize`
        or set by `set_params`), key -> one per env (copies)."""
        return {key: values.copy() for key, values in self._params.items()}

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ):
        """Reset every env, or those of `options["reset_mask"]` (a (num_envs,) bool array)."""
        n = self.num_envs
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds = [None if seed is None else int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(
                    f"seed must be None, an int or {n} seeds, one per env (got {len(seeds)} seeds)"
                )
        mask = self._everywhere
        if options is not None and "reset_mask" in options:
            mask = options["reset_mask"]
            if not (
                isinstance(mask, np.ndarray)
                and mask.dtype == np.bool_
                and mask.shape == (n,)
                and mask.any()
            ):
                raise ValueError(
                    f"options['reset_mask'] must be a bool array of shape ({n},) "
                    f"with at least one True (got {shown(mask)})"
                )
        for i in np.flatnonzero(mask):
            if seeds[i] is not None:
                self._generators[i], _ = seeding.np_random(seeds[i])
                self._drawn[i] = self._DRAW_BLOCK
        obs = self.reset_envs(mask)
        info = {}
        for key, values in (("v0", self._speed), *self._params.items()):
            info[key], info[f"_{key}"] = np.where(mask, values, 0.0), _read_only(mask.copy())
        return obs, info

    def step(self, actions):
        actions = checked_actions(actions, (self.num_envs, self._action_size))
        mode, ended = self.autoreset_mode, self._ended
        if ended.any():
            if mode == AutoresetMode.DISABLED:
                raise ResetNeeded(
                    f"envs {np.flatnonzero(ended).tolist()} ended their episodes; "
                    "reset them with reset(options={'reset_mask': mask})"
                )
            return self._step_with_resets(actions, ended)  # NEXT_STEP
        obs, rewards, terminated, columns = self.step_strokes(actions)
        truncated = self.truncations()
        done = terminated | truncated
        if not done.any():
            return obs, rewards, terminated, truncated, self._info(columns, self._everywhere)
        final = _read_only(done.copy())
        if mode != AutoresetMode.SAME_STEP:
            self._ended = done.copy()
            return obs, rewards, terminated, truncated, self._info(columns, self._everywhere)
        new_obs = self.reset_envs(done)
        info = self._info(columns, _read_only(~done), reset=final)
        info.update(
            final_obs=obs,
            _final_obs=final,
            final_info=self._info(columns, final),
            _final_info=final,
        )
        return new_obs, rewards, terminated, truncated, info

    def truncations(self) -> np.ndarray:
        """Whether each env's episode has had `max_episode_steps` steps (Gymnasium's
        `TimeLimit`; all False without a limit)."""
        if self.max_episode_steps is None:
            return np.zeros(self.num_envs, dtype=bool)
        return self._strokes_done >= self.max_episode_steps

    def _step_with_resets(self, actions, ended):
        """NEXT_STEP's step after an episode's end: reset the `ended` envs, step the others."""
        n = self.num_envs
        ended = reset = _read_only(ended.copy())  # reset_envs clears self._ended
        rewards, terminated = np.zeros(n), np.zeros(n, dtype=bool)
        stepping = np.flatnonzero(~ended)
        columns = None
        if stepping.size:
            obs, rewards[stepping], terminated[stepping], part = self.step_strokes(
                actions, stepping
            )
            columns = {}
            for key, values in part.items():
                columns[key] = np.zeros(n, dtype=values.dtype)
                columns[key][stepping] = values
        truncated = self.truncations() & ~ended
        obs = self.reset_envs(ended)
        self._ended = terminated | truncated
        info = self._info(columns, _read_only(~ended), reset=reset)
        return obs, rewards, terminated, truncated, info

    def _info(self, columns, stepped, reset=None):
        """Gymnasium's batched info: the step's `columns` where `stepped` (zero elsewhere),
        and where `reset`, the new episode's `v0`; each key with its `_key` mask."""
        info = {}
        if columns is not None and stepped.any():
            everywhere = stepped is self._everywhere or stepped.all()
            for key, values in columns.items():
                info[key] = (
                    values if everywhere else np.where(stepped, values, values.dtype.type(0))
                )
                info[f"_{key}"] = stepped
        if reset is not None:
            for key, values in (("v0", self._speed), *self._params.items()):
                info[key] = np.where(reset, values, info.get(key, 0.0))
                info[f"_{key}"] = _read_only(reset | stepped)
        return info

    def step_strokes(self, actions, envs=None):
        """One stroke in each env of `envs` (indices; default all), without autoreset:
        their (observations, rewards, terminated, info columns), all arrays over those envs.
        `step` and the SB3 adapter build on it."""
        sel = slice(None) if envs is None else envs
        actions = checked_actions(actions, (self.num_envs, self._action_size))[sel]
        if actions.dtype != np.float32 and actions.dtype != np.float64:
            actions = actions.astype(np.float64)  # one compiled pass per float width
        speed = self._speed[sel]
        strokes, glides, clipped, finite = strokes_of_actions(actions, speed, self._rules)
        if not finite:
            raise ValueError(f"action must be finite (got {actions.tolist()})")
        frogs = None if self._frogs is None else self._frogs[sel]
        info = self._model.simulate_batch(*strokes, work=self._with_work, params=frogs).columns()
        after, obs = self.bookkeep(
            self._strokes_done[sel], glides, info, self._episode[:, sel], frogs
        )
        obs = self.with_params(obs, {key: values[sel] for key, values in self._params.items()})
        self._strokes_done[sel] = after.strokes_done
        self._episode[0, sel] = after.episode_distance
        self._episode[1, sel] = after.episode_time
        self._episode[2, sel] = after.episode_joint_work
        info = stroke_info(info, after, clipped, self._with_work)
        self._last_stroke[:, sel] = strokes[:3]
        self._speed[sel] = after.end_speed  # a copy: a reset leaves info["glide_end_speed"]
        if envs is None:
            self._obs = obs
        else:
            self._obs = self._obs.copy()
            self._obs[sel] = obs
        return obs, after.reward, after.terminated, info

    def reset_envs(self, mask):
        """Start new episodes in the envs of `mask` (bool, num_envs); the observations of all
        envs, theirs the new episodes' first."""
        everywhere = mask is self._everywhere or mask.all()
        envs = np.arange(self.num_envs) if everywhere else np.flatnonzero(mask)
        speeds, drawn = self._draw_episodes(envs)
        if drawn:
            self._set_params(drawn, envs)
        if everywhere:
            self._speed = speeds
            self._strokes_done[:] = 0
            self._episode[:] = 0.0
            self._ended[:] = False
            self._obs = self.with_params(first_observations(self._speed), self._params)
            return self._obs
        self._speed[envs] = speeds
        self._strokes_done[envs] = 0
        self._episode[:, envs] = 0.0
        self._ended[envs] = False
        obs = self._obs.copy()
        params = {key: values[envs] for key, values in self._params.items()}
        obs[envs] = self.with_params(first_observations(self._speed[envs]), params)
        self._obs = obs
        return obs

    def _draw_episodes(self, envs):
        """Start speeds of `envs` (indices) and their `randomize` values (key -> array): the
        fixed `start_speed`, or the next uniform draws of each env's own generator, as a
        single env draws them (in blocks: a block's draws equal as many single draws; each
        episode's speed, then its values in `randomize`'s order)."""
        low, high = self._options.start_speed
        if self._draw_width == 0:
            return np.full(len(envs), low), {}
        block = self._DRAW_BLOCK
        for i in envs[self._drawn[envs] == block]:
            if self._generators[i] is None:
                self._generators[i], _ = seeding.np_random()
            self._draws[i] = self._generators[i].random((block, self._draw_width))
            self._drawn[i] = 0
        unit = self._draws[envs, self._drawn[envs]]
        self._drawn[envs] += 1
        first = int(high > low)
        speeds = low + (high - low) * unit[:, 0] if first else np.full(len(envs), low)
        drawn = {
            key: lo + (hi - lo) * unit[:, first + j]
            for j, (key, lo, hi) in enumerate(self._options.randomize)
        }
        return speeds, drawn

    def set_params(self, values: dict[str, Any] | None, indices=None) -> None:
        """Set the physical parameters of the envs `indices` (default all; physical config
        key -> a number or one value per env, as `simulate(..., params=...)` takes them)
        from now on, across resets, instead of their `randomize` draws (IsaacGymEnvs #46);
        None: back to the draws (and the model's values) from their next reset."""
        envs = np.arange(self.num_envs)[slice(None) if indices is None else indices]
        envs = np.atleast_1d(envs)
        if values is None:
            for fixed in self._fixed.values():
                fixed[envs] = np.nan
            return
        arrays = self.checked_params(values)
        for key, value in arrays.items():
            if value.size not in (1, len(envs)):
                raise ValueError(
                    f"set_params: {key} needs one value or one per env of indices "
                    f"({len(envs)}; got {value.size})"
                )
            self._fixed.setdefault(key, np.full(self.num_envs, np.nan))[envs] = value.ravel()
        self._set_params(
            {key: np.broadcast_to(v.ravel(), envs.shape) for key, v in arrays.items()}, envs
        )

    def _set_params(self, values: dict[str, np.ndarray], envs) -> None:
        """Put `values` (key -> one per env of `envs`) in force, `set_params`' where it holds
        them, and make the frogs' `StrokeParameters`."""
        model_values = physical_values(self._model.config)
        for key, column in values.items():
            current = self._params.setdefault(key, np.full(self.num_envs, model_values[key]))
            fixed = self._fixed.get(key)
            current[envs] = (
                column if fixed is None else np.where(np.isnan(fixed[envs]), column, fixed[envs])
            )
        # Drawn within the checked ranges, or set_params' checked values: valid as they are.
        self._frogs = self._model.stroke_parameters(self._params, (self.num_envs,), checked=False)

    def render(self):
        return self._frames(zip(*self._last_stroke, strict=True))

    def close_extras(self, **kwargs):
        self._close_renderer()


def _episode_limit(max_episode_steps) -> int | None:
    """`max_episode_steps` checked: None (or -1, as `gym.make`'s "no TimeLimit") or an
    integer >= 1."""
    if max_episode_steps is None or (
        isinstance(max_episode_steps, (int, np.integer)) and max_episode_steps == -1
    ):
        return None
    if (
        isinstance(max_episode_steps, (bool, np.bool_))
        or not isinstance(max_episode_steps, (int, np.integer))
        or max_episode_steps < 1
    ):
        raise ValueError(
            f"max_episode_steps must be None or an integer >= 1 (got {shown(max_episode_steps)})"
        )
    return int(max_episode_steps)


def _read_only(mask: np.ndarray) -> np.ndarray:
    mask.flags.writeable = False
    return mask
