"""The callbacks of `frogswim train`, on SB3's public `BaseCallback` and `evaluate_policy`:
checkpoints under SB3's names and evaluations in `EvalCallback`'s file layout, each file
written whole (`frog_env.io`). Imports stable-baselines3."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.evaluation import evaluate_policy

from frog_env.io import atomic_path


class AtomicCheckpoints(BaseCallback):
    """`checkpoints/ppo_<timesteps>_steps.zip` every `every` calls (SB3's names), each
    written whole."""

    def __init__(self, every: int, folder: Path):
        super().__init__()
        self.every, self.folder = every, folder

    def _on_step(self) -> bool:
        if self.n_calls % self.every == 0:
            with atomic_path(self.folder / f"ppo_{self.num_timesteps}_steps.zip") as tmp:
                self.model.save(tmp)
        return True


class Evaluations(BaseCallback):
    """SB3's `evaluate_policy` every `every` calls: `evaluations.npz` in EvalCallback's
    layout (timesteps, results, ep_lengths), written whole, starting from `logged`, and
    `eval/mean_reward` in the logs."""

    def __init__(self, eval_env, every: int, episodes: int, path: Path, logged: tuple):
        super().__init__()
        self.eval_env, self.every, self.episodes, self.path = eval_env, every, episodes, path
        self.timesteps, self.results, self.lengths = (list(x) for x in logged)

    def _on_step(self) -> bool:
        if self.n_calls % self.every == 0:
            returns, lengths = evaluate_policy(
                self.model,
                self.eval_env,
                n_eval_episodes=self.episodes,
                deterministic=True,
                return_episode_rewards=True,
            )
            self.timesteps.append(self.num_timesteps)
            self.results.append(returns)
            self.lengths.append(lengths)
            with atomic_path(self.path) as tmp, open(tmp, "wb") as fh:
                np.savez(
                    fh, timesteps=self.timesteps, results=self.results, ep_lengths=self.lengths
                )
            self.logger.record("eval/mean_reward", float(np.mean(returns)))
            self.logger.record("eval/mean_ep_length", float(np.mean(lengths)))
            self.logger.dump(self.num_timesteps)
        return True
