"""`TensorFrogSwimEnv`: FrogSwim-v0's vector env on the torch twin, tensors in and out.

Every stroke is `frog_env.torch_model`'s, on the env's torch device (CPU or CUDA), and
everything a step returns is a tensor there, differentiable with respect to the actions:
the speed each env hands on and the episode's totals keep their graph from step to step,
so a training loop can backpropagate an episode's return through its strokes (analytic
policy gradients, `frog_env.agents.apg`), as Brax's and Isaac's loops stay on the GPU.
It behaves as `FrogSwimVectorEnv` step for step (tests/test_tensor_env.py): the same
options, autoreset modes, `max_episode_steps`, start speeds and frogs (`randomize`,
`observe_params`, `set_params`) from the same seeds, rewards, observations and `info` keys,
up to the twin's round-off (1e-12).

It is a `FrogSwimVectorEnv` whose state is tensors: what is no tensor arithmetic, the
seeding, the draws of start speeds and frogs and `set_params`' bookkeeping, is the vector
env's own code. The env's formulas keep their one definition: the reward registry, the
objectives and the glide run as their torch builds (`frog_env.env.torch_builds`). What is
control flow of one stroke in the compiled rules, `rules.stroke_of_action`, `after_stroke`
and `observe` (a branch per env), is written below in tensor form (`_strokes`, `_after`,
`_observe`), and tests/test_tensor_env.py holds the two equal. Importing this module
imports torch; `import frog_env` and `frog_env.env` do not.

    envs = TensorFrogSwimEnv(64, device="cuda", reward="target_speed", strokes=5)
    obs, info = envs.reset(seed=0)
    obs, reward, terminated, truncated, info = envs.step(actions)   # tensors
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from gymnasium.error import ResetNeeded
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode

from ..model import Parameters, glide
from ..torch_model import PARAMETERS, load_torch_model
from .rewards import REWARDS, RewardTerms, Step
from .rules import PHASE_RANGE, SPEED_BOUND, ActionRules, StrokeOutcome, Task
from .torch_builds import torch_build
from .vector import FrogSwimVectorEnv


class TensorFrogSwimEnv(FrogSwimVectorEnv):
    """`num_envs` FrogSwim-v0 envs on the torch twin: `FrogSwimVectorEnv`'s options,
    `autoreset_mode` (default NEXT_STEP) and `max_episode_steps`, plus `device` and `dtype`
    (float64: the twin's). Actions are tensors (num_envs, 3 or 4) of any float dtype on any
    device; observations, rewards, terminated, truncated and every `info` value are tensors
    on `device`. `info` holds `FrogSwimVectorEnv`'s keys and masks; `final_obs` and
    `final_info` likewise. Observations are in `dtype` (the spaces say float32 for numpy
    users). `randomize` and `set_params` take the keys the twin takes per stroke
    (`frog_env.torch_model.PARAMETERS`); `params` reads the frogs' values as arrays."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        device: str | torch.device = "cpu",
        dtype: torch.dtype = torch.float64,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        max_episode_steps: int | None = None,
        **options: Any,
    ):
        super().__init__(num_envs, None, autoreset_mode, max_episode_steps, **options)
        for key in self._param_keys:
            _check_twin_key("randomize", key)
        n = self.num_envs
        self.device, self.dtype = torch.device(device), dtype
        self.twin = load_torch_model(self._model.config, device=self.device, dtype=dtype)
        self._rule = ActionRules(*self._rules)
        self._terms = RewardTerms(*Task(*self._task)[2:6])
        self._reward = torch_build(REWARDS[self._options.reward].formula)
        self._glide = torch_build(glide)
        self._glide_params = Parameters(*self._p_values)  # each field a tensor where per frog
        self._twin_params: dict[str, torch.Tensor] = {}
        self._speed = self._zeros()
        self._strokes_done = torch.zeros(n, dtype=torch.int64, device=self.device)
        self._episode = self._zeros(3)  # distance, time, joint work so far, per env
        self._ended = torch.zeros(n, dtype=torch.bool, device=self.device)
        self._everywhere = torch.ones(n, dtype=torch.bool, device=self.device)
        width = self.single_observation_space.shape[0]
        self._obs = torch.zeros(n, width, dtype=dtype, device=self.device)  # until a reset

    def _zeros(self, *rows):
        return torch.zeros(*rows, self.num_envs, dtype=self.dtype, device=self.device)

    def _tensor(self, values):
        """Numpy `values` as a tensor of their own (the vector env updates its arrays in
        place)."""
        return torch.tensor(values, dtype=self.dtype, device=self.device)

    @property
    def speeds(self) -> torch.Tensor:
        """Body speed of each env at the start of its next stroke, m/s."""
        return self._speed

    def reset(self, *, seed=None, options: dict[str, Any] | None = None):
        """Reset every env, or those of `options["reset_mask"]` (a (num_envs,) bool tensor
        or array); `seed` as `FrogSwimVectorEnv.reset`. The new episodes start without a
        graph: nothing of the ones before flows into them."""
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
            mask = torch.as_tensor(options["reset_mask"], device=self.device)
            if not (mask.dtype == torch.bool and mask.shape == (n,) and mask.any()):
                raise ValueError(
                    f"options['reset_mask'] must be a bool array of shape ({n},) "
                    f"with at least one True (got {options['reset_mask']!r})"
                )
        for i in torch.nonzero(mask).flatten().tolist():
            if seeds[i] is not None:
                self._generators[i], _ = seeding.np_random(seeds[i])
                self._drawn[i] = self._DRAW_BLOCK
        obs = self.reset_envs(mask)
        info = {}
        for key, values in self._episode_start():
            info[key], info[f"_{key}"] = torch.where(mask, values, 0.0), mask.clone()
        return obs, info

    def _episode_start(self):
        """(key, values) of what `info` says of a new episode: `v0` and the frogs' values."""
        return (("v0", self._speed), *self._twin_params.items())

    def step(self, actions):
        actions = torch.as_tensor(actions, device=self.device).to(self.dtype)
        if actions.shape != (self.num_envs, self._action_size):
            raise ValueError(
                f"action must have shape {(self.num_envs, self._action_size)} "
                f"(got {tuple(actions.shape)})"
            )
        if not torch.isfinite(actions.detach()).all():
            raise ValueError("action must be finite")
        mode, ended = self.autoreset_mode, self._ended
        if ended.any():
            if mode == AutoresetMode.DISABLED:
                raise ResetNeeded(
                    f"envs {torch.nonzero(ended).flatten().tolist()} ended their episodes; "
                    "reset them with reset(options={'reset_mask': mask})"
                )
            return self._step_with_resets(actions, ended)  # NEXT_STEP
        obs, rewards, terminated, columns = self.step_strokes(actions)
        truncated = self.truncations()
        done = terminated | truncated
        if not done.any():
            return obs, rewards, terminated, truncated, self._info(columns, self._everywhere)
        final = done.clone()
        if mode != AutoresetMode.SAME_STEP:
            self._ended = done.clone()
            return obs, rewards, terminated, truncated, self._info(columns, self._everywhere)
        new_obs = self.reset_envs(done)
        info = self._info(columns, ~done, reset=final)
        info.update(
            final_obs=obs,
            _final_obs=final,
            final_info=self._info(columns, final),
            _final_info=final,
        )
        return new_obs, rewards, terminated, truncated, info

    def truncations(self) -> torch.Tensor:
        """Whether each env's episode has had `max_episode_steps` steps."""
        if self.max_episode_steps is None:
            return torch.zeros_like(self._everywhere)
        return self._strokes_done >= self.max_episode_steps

    def _step_with_resets(self, actions, ended):
        """NEXT_STEP's step after an episode's end: reset the `ended` envs, step the others."""
        ended = ended.clone()  # reset_envs clears self._ended
        stepping = ~ended
        rewards, terminated, columns = self._zeros(), torch.zeros_like(ended), None
        if stepping.any():
            _, rewards, terminated, columns = self.step_strokes(actions, stepping)
        truncated = self.truncations() & stepping
        obs = self.reset_envs(ended)
        self._ended = terminated | truncated
        return obs, rewards, terminated, truncated, self._info(columns, stepping, reset=ended)

    def _info(self, columns, stepped, reset=None):
        """Batched info: `columns` where `stepped` (zero elsewhere), where `reset` the new
        episode's `v0` and frog; each key with its `_key` mask."""
        info = {}
        if columns is not None and stepped.any():
            for key, values in columns.items():
                info[key] = torch.where(stepped, values, torch.zeros_like(values))
                info[f"_{key}"] = stepped
        if reset is not None:
            for key, values in self._episode_start():
                info[key] = torch.where(reset, values, info.get(key, 0.0))
                info[f"_{key}"] = reset | stepped
        return info

    def step_strokes(self, actions, stepping=None):
        """One stroke in each env where `stepping` (a bool tensor; default all), without
        autoreset: (observations, rewards, terminated, info columns) over all envs, the
        others' unchanged (their rewards 0)."""
        stepping = self._everywhere if stepping is None else stepping
        trans, rot, phase, glide_time, clipped = self._strokes(actions)
        o, v0 = self._options, self._speed
        res = self.twin.simulate(
            trans, rot, phase, v0, work=self._with_work, params=self._twin_params or None
        )
        zero = torch.zeros_like(trans)
        outcome = {
            name: zero if field is None else res[field]
            for name, field in zip(StrokeOutcome._fields, self._outcome_fields, strict=True)
        }
        after = self._after(StrokeOutcome(**outcome), glide_time)
        done, terminated, end_speed, glide_distance, glide_time, reward, swum, totals = after
        self._strokes_done = torch.where(stepping, done, self._strokes_done)
        self._episode = torch.where(stepping, totals, self._episode)
        self._speed = torch.where(stepping, end_speed, self._speed)
        rewards = torch.where(stepping, reward, zero)
        terminated = terminated & stepping
        obs = self._observe(self._speed, self._strokes_done, res.peak_velocity, res.glide_velocity)
        if stepping is not self._everywhere:
            obs = torch.where(stepping[:, None], obs, self._obs)
        self._obs = obs
        columns = {"trans": trans, "rot": rot, "phase": phase, "v0": v0}
        columns.update((k, v) for k, v in res.items() if k not in ("t", "velocity"))
        columns.update(self._twin_params)
        columns.update(
            glide_duration=glide_time,
            glide_end_speed=end_speed,
            glide_distance=glide_distance,
            action_clipped=clipped,
            reward_peak_velocity=res.peak_velocity,
            reward_glide_velocity=res.glide_velocity,
            reward_distance=swum,
            reward_target_speed=-torch.abs(end_speed - o.target_speed),
            episode_distance=totals[0],
            episode_time=totals[1],
        )
        if self._with_work:
            columns["episode_joint_work"] = totals[2]
        return obs, rewards, terminated, columns

    def _strokes(self, actions):
        """`rules.stroke_of_action` in tensor form: (trans, rot, phase, glide s, clipped)."""
        r = self._rule
        clipped_actions = actions.clamp(-1.0, 1.0)
        clipped = (clipped_actions != actions).any(-1)
        a = clipped_actions.unbind(-1)
        trans = (a[0] + 1.0) / 2.0 * r.max_trans
        rot = (a[1] + 1.0) / 2.0 * r.max_rot
        if np.isnan(r.fixed_phase):
            phase = a[2] * PHASE_RANGE
        else:
            phase = torch.full_like(trans, r.fixed_phase)
        if np.isnan(r.max_glide):
            glide_time = torch.full_like(trans, r.glide_duration)
        else:
            glide_time = (a[3] + 1.0) / 2.0 * r.max_glide
        return trans, rot, phase, glide_time, clipped

    def _after(self, s: StrokeOutcome, glide_time):
        """`rules.after_stroke` in tensor form: a glide after every stroke but the
        episode's last, the reward of the registry's formula, the episode's totals."""
        t, p = Task(*self._task), self._glide_params
        done = self._strokes_done + 1
        terminated = done >= t.strokes
        glide_time = torch.where(terminated, torch.zeros_like(glide_time), glide_time)
        end_speed, glide_distance = self._glide(s.end_velocity, glide_time, p)
        swum = s.distance + glide_distance
        time = p.duration + glide_time
        e = self._episode
        step = Step(
            s.peak_velocity,
            s.glide_velocity,
            s.efficiency,
            s.joint_work,
            s.peak_joint_power,
            swum,
            end_speed,
            time,
            e[0],
            e[1],
            e[2],
        )
        reward = self._reward(step, self._terms)
        totals = torch.stack((e[0] + swum, e[1] + time, e[2] + s.joint_work))
        return done, terminated, end_speed, glide_distance, glide_time, reward, swum, totals

    def _observe(self, speed, strokes_done, peak_velocity, glide_velocity):
        """`rules.observe` in tensor form: speeds clipped to +-SPEED_BOUND; with
        `observe_params` the frogs' values after them, as the vector env observes them."""
        strokes = self._options.strokes
        left = (strokes - strokes_done).to(self.dtype) / strokes
        obs = torch.stack(
            (
                speed.clamp(-SPEED_BOUND, SPEED_BOUND),
                left,
                peak_velocity.clamp(-SPEED_BOUND, SPEED_BOUND),
                glide_velocity.clamp(-SPEED_BOUND, SPEED_BOUND),
            ),
            -1,
        )
        if not self._options.observe_params:
            return obs
        return torch.cat((obs, self._tensor(self.observed_params(self._params))), -1)

    def reset_envs(self, mask):
        """Start new episodes in the envs of `mask` (a bool tensor), their start speeds and
        frogs drawn as the vector env draws them; the observations of all envs."""
        envs = np.flatnonzero(mask.cpu().numpy())
        speeds, drawn = self._draw_episodes(envs)
        if drawn:
            self._set_params(drawn, envs)
        started = torch.zeros_like(self._speed, requires_grad=False)
        started[torch.as_tensor(envs, device=self.device)] = self._tensor(speeds)
        if len(envs) == self.num_envs:  # no graph of the episodes before is kept
            self._speed, self._episode = started, self._zeros(3)
        else:
            self._speed = torch.where(mask, started, self._speed)
            self._episode = torch.where(mask, 0.0, self._episode)
        self._strokes_done = torch.where(mask, 0, self._strokes_done)
        self._ended = self._ended & ~mask
        zero = torch.zeros_like(self._speed)
        first = self._observe(self._speed, self._strokes_done, zero, zero)
        self._obs = (
            first if len(envs) == self.num_envs else torch.where(mask[:, None], first, self._obs)
        )
        return self._obs

    def set_params(self, values: dict[str, Any] | None, indices=None) -> None:
        """`FrogSwimVectorEnv.set_params`, of the keys the twin takes per stroke."""
        for key in values or {}:
            _check_twin_key("set_params", key)
        super().set_params(values, indices)

    def _set_params(self, values: dict[str, np.ndarray], envs) -> None:
        """The vector env's frogs put in force, and made into the twin's per-stroke params
        and the glide's `Parameters` (a tensor over the envs where the frogs differ)."""
        super()._set_params(values, envs)
        self._twin_params = {key: self._tensor(v) for key, v in self._params.items()}
        frogs = self._frogs
        if frogs.shared:
            self._glide_params = Parameters(*frogs.p_values)
        else:
            rows = [self._tensor(row) for row in frogs.table]
            self._glide_params = Parameters(*rows, *frogs.p_values[len(rows) :])


def _check_twin_key(option: str, key: str) -> None:
    if key not in PARAMETERS:
        raise ValueError(
            f"{option}: {key} is not one the torch twin takes per frog "
            "(frog_env.torch_model.PARAMETERS lists them); the tensor env cannot vary it"
        )
