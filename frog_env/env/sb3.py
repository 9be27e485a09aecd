"""Stable-Baselines3 adapter: `FrogSwimVecEnv`, an SB3 `VecEnv` over the native batched env.

It behaves like ``DummyVecEnv([lambda: gym.make("FrogSwim-v0", **env_kwargs)] * num_envs)``
(finished episodes reset within the step, `terminal_observation` and `TimeLimit.truncated`
in their infos, `reset_infos`, env i seeded by `seed(...)`'s i-th seed, `max_episode_steps`
as `gym.make`'s TimeLimit), but steps all envs in one batched `simulate`. It uses SB3's
public `VecEnv` interface only: the seeds of the next reset are its own list.

This module imports stable-baselines3 (and so torch); `import frog_env` does not.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from .vector import FrogSwimVectorEnv


class FrogSwimVecEnv(VecEnv):
    """`num_envs` FrogSwim-v0 envs for SB3; `env_kwargs` as `gym.make("FrogSwim-v0", ...)`."""

    def __init__(self, num_envs: int = 1, **env_kwargs: Any):
        self.vector_env = FrogSwimVectorEnv(num_envs=num_envs, **env_kwargs)
        super().__init__(
            num_envs, self.vector_env.single_observation_space, self.vector_env.single_action_space
        )
        self.render_mode = self.vector_env.render_mode
        self.metadata = self.vector_env.metadata
        self._actions: np.ndarray | None = None
        self._next_seeds: list[int | None] = [None] * num_envs

    def seed(self, seed: int | None = None) -> list[int | None]:
        """Seeds for the next reset, env i's `seed + i` (a random `seed` if None), as SB3's."""
        if seed is None:
            seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
        self._next_seeds = [seed + i for i in range(self.num_envs)]
        return list(self._next_seeds)

    def set_options(self, options: list[dict] | dict | None = None) -> None:
        """FrogSwim-v0's reset takes no options but `reset_mask`, which this adapter sets."""
        if options and any(options if isinstance(options, list) else [options]):
            raise ValueError(f"FrogSwim-v0's reset takes no options (got {options!r})")

    def reset(self) -> np.ndarray:
        obs, info = self.vector_env.reset(seed=self._next_seeds)
        keys = [k for k in info if not k.startswith("_")]  # v0 and the frogs' parameters
        self.reset_infos = [dict(zip(keys, row, strict=True)) for row in _rows(info, keys)]
        self._next_seeds = [None] * self.num_envs
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(self.num_envs, -1)

    def step_wait(self):
        last_obs, rewards, terminated, info = self.vector_env.step_strokes(self._actions)
        truncated = self.vector_env.truncations() & ~terminated  # SB3's TimeLimit.truncated
        dones = terminated | truncated
        obs = self.vector_env.reset_envs(dones) if dones.any() else last_obs
        clipped = info.pop("action_clipped").tolist()
        keys = list(info)
        rows = np.array([info[k] for k in keys]).T.tolist()  # one conversion for all
        infos = [dict(zip(keys, row, strict=True)) for row in rows]
        speeds = self.vector_env.speeds
        frogs = self.vector_env.params
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = last_obs[i]
            self.reset_infos[i] = {"v0": float(speeds[i])}
            self.reset_infos[i].update((key, float(values[i])) for key, values in frogs.items())
        for env_info, was_clipped, cut in zip(infos, clipped, truncated.tolist(), strict=True):
            env_info["action_clipped"] = was_clipped
            env_info["TimeLimit.truncated"] = cut
        return obs, rewards.astype(np.float32), dones, infos

    def set_params(self, values: dict[str, Any] | None, indices: VecEnvIndices = None) -> None:
        """`FrogSwimVectorEnv.set_params` of the envs of `indices` (None: all)."""
        self.vector_env.set_params(values, None if indices is None else self._target(indices))

    def close(self) -> None:
        self.vector_env.close()

    def get_images(self):
        frames = self.vector_env.render()
        return list(frames) if frames is not None else [None] * self.num_envs

    def _target(self, indices: VecEnvIndices) -> list[int]:
        """The env indices of `indices` (None: all), checked as DummyVecEnv's list lookup."""
        targets = (
            list(range(self.num_envs))
            if indices is None
            else [indices]
            if isinstance(indices, int)
            else list(indices)
        )
        for i in targets:
            if not -self.num_envs <= i < self.num_envs:
                raise IndexError(f"env index {i} out of range for {self.num_envs} envs")
        return targets

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The attribute of each env of `indices`: the envs share the native env's
        attributes, so each gets the same value."""
        return [getattr(self.vector_env, attr_name)] * len(self._target(indices))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set an attribute of the envs of `indices`. The envs share one native env, so only
        all of them at once; a subset is a ValueError rather than a silent change of all."""
        targets = self._target(indices)
        if sorted(i % self.num_envs for i in targets) != list(range(self.num_envs)):
            raise ValueError(
                f"set_attr({attr_name!r}, indices={indices!r}): the {self.num_envs} "
                "envs share their attributes; set them for all (indices=None)"
            )
        setattr(self.vector_env, attr_name, value)

    def env_method(
        self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs
    ) -> list[Any]:
        result = getattr(self.vector_env, method_name)(*method_args, **method_kwargs)
        return [result] * len(self._target(indices))

    def env_is_wrapped(self, wrapper_class, indices: VecEnvIndices = None) -> list[bool]:
        return [False] * len(self._target(indices))


def _rows(info: dict, keys: list[str]) -> list[list[float]]:
    """Per env, the values of `keys` of a batched info, as floats."""
    return np.array([info[k] for k in keys], dtype=float).T.tolist()
