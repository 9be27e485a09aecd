"""Scripted baseline policies for FrogSwim-v0, with the interface of an SB3 policy:
`predict(obs, deterministic=True) -> (actions, None)`.

- `StrokePolicy`: one fixed stroke, every step (the paper's Fig. 5/6 strokes, a live frog's
  mean stroke, or the optimum of a search).
- `grid_search` / `random_search`: the best constant stroke for an env's reward, searched
  with the env's batched `episode_returns` (exhaustive grid over trans x rot x phase, or
  random draws), over whole episodes, so that they also serve multi-stroke envs.
"""

from __future__ import annotations

import numpy as np

from frog_env.research.sweeps import PAPER_STROKES


class StrokePolicy:
    """Always the same stroke, given in physical units (trans m/s, rot rad/s, phase)."""

    def __init__(self, env, trans: float, rot: float, phase: float = 0.0):
        task = env.unwrapped if hasattr(env, "unwrapped") else env
        self.stroke = (float(trans), float(rot), float(phase))
        self.action = task.stroke_to_action(*self.stroke)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(obs)
        batch = obs.shape[:-1]
        return np.broadcast_to(self.action, batch + (3,)).copy(), None


def paper_policies(env) -> dict[str, StrokePolicy]:
    """The Fig. 5/6 strokes of the paper (phase 0), by name."""
    stroke = env.unwrapped.model.config.stroke
    return {
        name: StrokePolicy(
            env, ft * stroke.max_translational_velocity, fr * stroke.max_rotational_velocity, 0.0
        )
        for name, (ft, fr) in PAPER_STROKES.items()
    }


def _best(task, trans, rot, phase):
    returns = task.episode_returns(trans, rot, phase)
    i = int(np.argmax(returns))
    return {
        "trans": float(trans.flat[i]),
        "rot": float(rot.flat[i]),
        "phase": float(task.fixed_phase if task.fixed_phase is not None else phase.flat[i]),
        "reward": float(returns.flat[i]),
    }


def grid_search(env, n_trans: int = 33, n_rot: int = 33, n_phase: int = 21) -> dict[str, float]:
    """The exhaustive-grid optimum constant stroke of `env`'s reward (phase in [-0.5, 0.5],
    collapsed to the env's fixed phase if it has one)."""
    task = env.unwrapped
    stroke = task.model.config.stroke
    phases = [task.fixed_phase] if task.fixed_phase is not None else np.linspace(-0.5, 0.5, n_phase)
    trans, rot, phase = np.meshgrid(
        np.linspace(0, stroke.max_translational_velocity, n_trans),
        np.linspace(0, stroke.max_rotational_velocity, n_rot),
        np.asarray(phases, dtype=float),
        indexing="ij",
    )
    return _best(task, trans.ravel(), rot.ravel(), phase.ravel())


def random_search(env, samples: int = 2000, seed: int = 0) -> dict[str, float]:
    """The best of `samples` uniformly random constant strokes for `env`'s reward."""
    task = env.unwrapped
    stroke = task.model.config.stroke
    rng = np.random.default_rng(seed)
    return _best(
        task,
        rng.uniform(0, stroke.max_translational_velocity, samples),
        rng.uniform(0, stroke.max_rotational_velocity, samples),
        rng.uniform(-0.5, 0.5, samples),
    )


def rollout_return(env, policy, seed: int = 0) -> tuple[float, list[tuple[float, float, float]]]:
    """One deterministic episode of `policy` in `env`: its return and the strokes it swam."""
    obs, _ = env.reset(seed=seed)
    total, strokes, done = 0.0, [], False
    while not done:
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        strokes.append((info["trans"], info["rot"], info["phase"]))
        done = terminated or truncated
    return total, strokes
