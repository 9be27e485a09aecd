"""Train PPO (stable-baselines3) on FrogSwim-v0 from an RL-Zoo-style YAML config.

    frogswim train --config configs/ppo_peak_velocity.yaml --out runs/peak [--timesteps N]
                   [--seed S] [--resume]

Read top to bottom: config -> env -> PPO -> callbacks -> learn -> save. A run directory
holds `config.yaml` (the exact config used), `meta.json` (versions), `checkpoints/`,
`tensorboard/`, `evaluations.npz` and `model.zip`. Every model file is written to a
temporary name and renamed, so an interrupted run never leaves a corrupt one; `--resume`
continues from the newest checkpoint to the config's full step count.
"""
from __future__ import annotations

import inspect
import json
import os
import platform
import re
from pathlib import Path
from typing import Any

import yaml

ENV_ID = "FrogSwim-v0"
RUN_KEYS = {"env_kwargs", "n_envs", "n_timesteps", "policy", "policy_kwargs", "seed", "eval_freq",
            "n_eval_episodes", "checkpoint_freq", "torch_threads"}
REQUIRED = {"n_envs", "n_timesteps", "policy"}


class RunConfigError(ValueError):
    """A training config key is unknown, missing or invalid."""


def load_run_config(path: str | Path) -> dict[str, Any]:
    """The `FrogSwim-v0` block of an RL-Zoo-style YAML file, validated."""
    from stable_baselines3 import PPO

    try:
        data = yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise RunConfigError(f"cannot read training config {str(path)!r}: {exc.strerror}") from None
    if not isinstance(data, dict) or list(data) != [ENV_ID]:
        raise RunConfigError(f"{path}: a training config holds one block, {ENV_ID!r} (got "
                             f"{list(data) if isinstance(data, dict) else type(data).__name__})")
    config = data[ENV_ID]
    ppo_keys = set(inspect.signature(PPO.__init__).parameters) - {"self", "policy", "env", "seed",
                                                                   "policy_kwargs", "tensorboard_log"}
    unknown = set(config) - RUN_KEYS - ppo_keys
    if unknown:
        raise RunConfigError(f"{path}: unknown key(s) {', '.join(sorted(unknown))} in {ENV_ID} "
                             f"(run keys: {', '.join(sorted(RUN_KEYS))}; or any PPO argument)")
    missing = REQUIRED - set(config)
    if missing:
        raise RunConfigError(f"{path}: missing key(s) {', '.join(sorted(missing))} in {ENV_ID}")
    for key in ("n_envs", "n_timesteps"):
        if not isinstance(config[key], int) or config[key] < 1:
            raise RunConfigError(f"{path}: {key} must be an integer >= 1 (got {config[key]!r})")
    return config


def _atomic_save(model, path: Path) -> None:
    """model.save to `path` via a temporary file and a rename (atomic on one filesystem)."""
    partial = path.with_name(path.stem + ".partial.zip")  # ends in .zip: SB3 keeps the name
    model.save(partial)
    os.replace(partial, path)


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The checkpoint with the most timesteps in `run_dir/checkpoints`, or None."""
    found = [(int(m.group(1)), p) for p in (run_dir / "checkpoints").glob("ppo_*_steps.zip")
             if (m := re.fullmatch(r"ppo_(\d+)_steps\.zip", p.name))]
    return max(found)[1] if found else None


def train(config_path: str | Path, out_dir: str | Path, timesteps: int | None = None,
          seed: int | None = None, resume: bool = False, progress: bool = True):
    import warnings

    import torch
    from stable_baselines3 import PPO
    from tqdm import TqdmExperimentalWarning
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecMonitor

    import frog_env
    from frog_env.sb3 import FrogSwimVecEnv

    # 1. Config: the file's block, with the command line's overrides, saved with the run.
    config = load_run_config(config_path)
    if timesteps is not None:
        config["n_timesteps"] = int(timesteps)
    if seed is not None:
        config["seed"] = int(seed)
    run = Path(out_dir)
    run.mkdir(parents=True, exist_ok=True)
    if resume and (run / "config.yaml").exists():
        config = yaml.safe_load((run / "config.yaml").read_text())[ENV_ID]
    (run / "config.yaml").write_text(yaml.safe_dump({ENV_ID: config}, sort_keys=False))
    (run / "meta.json").write_text(json.dumps({
        "frog_env": frog_env.__version__, "torch": torch.__version__,
        "stable_baselines3": __import__("stable_baselines3").__version__,
        "python": platform.python_version(), "config_source": str(config_path)}, indent=2))
    torch.set_num_threads(int(config.get("torch_threads", 1)))

    # 2. Envs: the batched FrogSwim-v0 behind SB3's VecEnv interface, episode stats by VecMonitor.
    env_kwargs = config.get("env_kwargs", {})
    env = VecMonitor(FrogSwimVecEnv(config["n_envs"], **env_kwargs))
    eval_env = VecMonitor(FrogSwimVecEnv(1, **env_kwargs))

    # 3. PPO: every other key of the config is one of PPO's own arguments.
    ppo_kwargs = {k: v for k, v in config.items() if k not in RUN_KEYS}
    checkpoint = latest_checkpoint(run) if resume else None
    if checkpoint is not None:
        model = PPO.load(checkpoint, env=env, device="cpu", tensorboard_log=str(run / "tensorboard"))
    else:
        model = PPO(config["policy"], env, seed=config.get("seed"), device="cpu",
                    policy_kwargs=config.get("policy_kwargs"), tensorboard_log=str(run / "tensorboard"),
                    verbose=0, **ppo_kwargs)

    # 4. Callbacks: periodic evaluation and checkpoints (SB3's, written atomically).
    class AtomicCheckpointCallback(CheckpointCallback):
        def _on_step(self) -> bool:
            if self.n_calls % self.save_freq == 0:
                _atomic_save(self.model, Path(self._checkpoint_path(extension="zip")))
            return True

    n_envs = config["n_envs"]
    callbacks = CallbackList([
        AtomicCheckpointCallback(max(1, int(config.get("checkpoint_freq", 4096)) // n_envs),
                                 save_path=str(run / "checkpoints"), name_prefix="ppo"),
        EvalCallback(eval_env, eval_freq=max(1, int(config.get("eval_freq", 4096)) // n_envs),
                     n_eval_episodes=int(config.get("n_eval_episodes", 4)), deterministic=True,
                     log_path=str(run), verbose=0),
    ])

    # 5. Learn to the full step count (what is left of it, on --resume), then save.
    warnings.filterwarnings("ignore", category=TqdmExperimentalWarning)  # SB3's rich progress bar
    remaining = config["n_timesteps"] - model.num_timesteps
    if remaining > 0:
        model.learn(total_timesteps=remaining, callback=callbacks, progress_bar=progress,
                    reset_num_timesteps=checkpoint is None, tb_log_name="ppo")
    _atomic_save(model, run / "model.zip")
    env.close()
    eval_env.close()
    return model
