"""Analytic policy gradients (APG) on FrogSwim-v0: a policy trained by backpropagating each
episode's return through the differentiable strokes of the torch twin.

    frogswim train --config apg_sprint --out runs/apg_sprint [--timesteps N] [--seed S]

A config is a training config as `frog_env.agents.train` reads it, with `algo: apg` in its
`frogswim` block; its `FrogSwim-v0` block holds `env_kwargs`, `n_envs`, `n_timesteps`,
`policy_kwargs` (`net_arch`) and the arguments of `run_config.APG_DEFAULTS`. Read top to
bottom, as CleanRL's scripts: envs -> policy -> (the run folder) -> loop: roll out whole episodes on
the tensor env (`frog_env.env.tensor`), the loss is minus their mean return, backpropagate
through every stroke, clip the gradient, step Adam; evaluate in the compiled env; checkpoint.
The run folder is a PPO run's: `config.yaml`, `meta.json`, `checkpoints/`
(`apg_<steps>_steps.pt`), `evaluations.npz` (SB3's EvalCallback layout), `tensorboard/` and
`model.pt`, so `frogswim evaluate` and `--resume` work alike.

The policy is deterministic: obs -> MLP (tanh) -> tanh, an action inside the box (the env's
clipping, whose gradient is 0 outside it, is never reached). `exploration_noise` adds
Gaussian noise before the squashing in training only (a reparameterised, smoothed
objective). docs/torch_model.md measures the gradient's bias where the return is not smooth.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

# APG's own arguments in a config's FrogSwim-v0 block, with their defaults.
DEFAULT_NET_ARCH = [64, 64]


def make_policy(observation_size: int, action_size: int, net_arch=DEFAULT_NET_ARCH):
    """The deterministic policy: an MLP with tanh hidden layers and a tanh-squashed output,
    float64 (the twin's), with SB3's `predict` for `frog_env.agents.policies.rollout_return`."""
    import torch
    from torch import nn

    class Policy(nn.Module):
        def __init__(self):
            super().__init__()
            sizes = [observation_size, *net_arch]
            layers = []
            for n_in, n_out in zip(sizes[:-1], sizes[1:], strict=True):
                layers += [nn.Linear(n_in, n_out), nn.Tanh()]
            self.body = nn.Sequential(*layers, nn.Linear(sizes[-1], action_size)).double()
            self.sizes, self.net_arch = (observation_size, action_size), list(net_arch)
            self.num_timesteps = 0

        def forward(self, obs, noise=0.0):
            pre = self.body(obs)
            if noise:
                pre = pre + noise * torch.randn_like(pre)
            return torch.tanh(pre)

        def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
            with torch.no_grad():
                action = self(torch.as_tensor(np.asarray(obs), dtype=torch.float64))
            return action.numpy().astype(np.float32), None

    return Policy()


def checkpoints(run: Path) -> list[Path]:
    """The run's APG checkpoints, most timesteps first."""
    from .run_folder import APG_CHECKPOINT

    found = [
        (int(m.group(1)), p)
        for p in (Path(run) / "checkpoints").glob("apg_*_steps.pt")
        if (m := APG_CHECKPOINT.fullmatch(p.name)) and not m.group(2)
    ]
    return [p for _, p in sorted(found, reverse=True)]


def save(path: Path, policy, optimizer) -> None:
    import torch

    from frog_env.io import atomic_path

    state = {
        "policy": policy.state_dict(),
        "optimizer": optimizer.state_dict(),
        "num_timesteps": policy.num_timesteps,
        "sizes": policy.sizes,
        "net_arch": policy.net_arch,
    }
    with atomic_path(path) as tmp:
        torch.save(state, tmp)


def load_policy(path: Path):
    """The policy saved at `path` (model.pt or a checkpoint), and its whole saved state; a
    file it cannot read is a RunConfigError naming it."""
    import torch

    from frog_env.config import shown

    from .run_config import RunConfigError

    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
        policy = make_policy(*state["sizes"], state["net_arch"])
        policy.load_state_dict(state["policy"])
        policy.num_timesteps = int(state["num_timesteps"])
    except Exception as exc:  # noqa: BLE001 - whatever the reason, the file is unusable
        reason = " ".join(str(exc).replace(str(path), path.name).split())
        raise RunConfigError(
            f"{path} is damaged ({shown(reason)[:160] or type(exc).__name__})"
        ) from None
    return policy, state


def evaluate_policy(policy, env_kwargs: dict, episodes: int, seed: int) -> np.ndarray:
    """Returns of `episodes` deterministic episodes of `policy` in the compiled vector env
    (each env one episode), as EvalCallback evaluates a PPO run."""
    from gymnasium.vector import AutoresetMode

    from frog_env.env import FrogSwimVectorEnv

    envs = FrogSwimVectorEnv(episodes, autoreset_mode=AutoresetMode.DISABLED, **env_kwargs)
    obs, _ = envs.reset(seed=seed)
    total = np.zeros(episodes)
    for _ in range(envs.strokes_per_episode):
        action, _ = policy.predict(obs)
        obs, reward, *_ = envs.step(action)
        total += reward
    return total


def train(
    config: dict,
    run: Path,
    replaced: dict | None,
    target: int | None,
    config_source,
    progress=True,
    callback=None,
):
    """An APG run of the checked `config` in the locked run folder `run`, as
    frog_env.agents.train has checked it: `replaced` the manifest of a run to replace
    (--overwrite), `target` the run's step target where it continues (--resume).
    `callback(policy)` is called after every update; the run stops early where it returns
    False."""
    import torch
    from torch.utils.tensorboard import SummaryWriter
    from tqdm import tqdm

    from frog_env.config.yaml_files import yaml_text
    from frog_env.env.tensor import TensorFrogSwimEnv
    from frog_env.io import write_text
    from frog_env.progress import enabled as progress_shown

    from .run_config import ENV_ID, RunConfigError, config_file, linear_schedule_start
    from .run_folder import CONFIG, previous_evaluations, remove_run, write_manifest

    # 1. Envs: the tensor env on the twin for training, the compiled env for evaluation.
    env_kwargs = config.get("env_kwargs", {})
    try:
        envs = TensorFrogSwimEnv(config["n_envs"], **env_kwargs)
    except (TypeError, ValueError) as exc:
        raise RunConfigError(f"{ENV_ID}.env_kwargs: {exc}") from None
    strokes = envs.strokes_per_episode
    sizes = (envs.single_observation_space.shape[0], envs.single_action_space.shape[0])
    steps_per_iteration = config["n_envs"] * strokes

    # 2. Policy and optimiser: new, or the run's newest model of this run on --resume.
    torch.set_num_threads(config["torch_threads"])
    torch.manual_seed(config["seed"])
    net_arch = (config.get("policy_kwargs") or {}).get("net_arch", DEFAULT_NET_ARCH)
    policy = make_policy(*sizes, net_arch)
    start = linear_schedule_start(config["learning_rate"])
    rate = float(config["learning_rate"]) if start is None else start

    def learning_rate(timesteps):  # RL Zoo's lin_<start>: start x the fraction of steps left
        return rate if start is None else rate * (1.0 - timesteps / config["n_timesteps"])

    optimizer = torch.optim.Adam(policy.parameters(), lr=rate)
    continuing = target is not None
    if continuing:
        policy, state = _newest(run, target)
        optimizer = torch.optim.Adam(policy.parameters(), lr=rate)
        optimizer.load_state_dict(state["optimizer"])
        if policy.num_timesteps > config["n_timesteps"]:
            raise RunConfigError(
                f"{run} is at {policy.num_timesteps} timesteps already, past the "
                f"target {config['n_timesteps']}"
            )
    logged = previous_evaluations(run, policy.num_timesteps) if continuing else ([], [], [])
    evaluations = {
        k: list(v) for k, v in zip(("timesteps", "results", "ep_lengths"), logged, strict=True)
    }

    # Everything is checked: now the folder changes (the manifest first, naming the files).
    if replaced is not None:
        remove_run(run, replaced)
    config_text = yaml_text(config_file(config))
    write_manifest(run, config_text, str(config_source), trained=None)
    write_text(run / CONFIG, config_text)
    writer = SummaryWriter(str(run / "tensorboard" / "apg_1"))
    bar = tqdm(
        total=config["n_timesteps"],
        initial=policy.num_timesteps,
        unit="step",
        desc="apg",
        disable=not (progress and progress_shown()),
        file=sys.stderr,
    )

    # 3. Learn: whole episodes, their mean return ascended through the twin's strokes.
    while policy.num_timesteps < config["n_timesteps"]:
        iteration = policy.num_timesteps // steps_per_iteration  # seeds: a resume repeats
        torch.manual_seed(config["seed"] * 1_000_003 + iteration)
        obs, _ = envs.reset(seed=config["seed"] * 1_000_003 + iteration)
        episode_return = 0.0
        for _ in range(strokes):
            action = policy(obs, noise=config["exploration_noise"])
            obs, reward, *_ = envs.step(action)
            episode_return = episode_return + reward
        loss = -episode_return.mean()
        for group in optimizer.param_groups:
            group["lr"] = learning_rate(policy.num_timesteps)
        optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(policy.parameters(), config["max_grad_norm"])
        optimizer.step()
        before = policy.num_timesteps
        policy.num_timesteps += steps_per_iteration
        bar.update(steps_per_iteration)
        writer.add_scalar("rollout/ep_rew_mean", -loss.item(), policy.num_timesteps)

        # 4. Evaluate (deterministic, in the compiled env) and checkpoint, as PPO runs do.
        now = policy.num_timesteps
        if now // config["eval_freq"] > before // config["eval_freq"]:
            returns = evaluate_policy(policy, env_kwargs, config["n_eval_episodes"], config["seed"])
            evaluations["timesteps"].append(now)
            evaluations["results"].append(returns.tolist())
            evaluations["ep_lengths"].append([strokes] * len(returns))
            write_evaluations(run / "evaluations.npz", evaluations)
            writer.add_scalar("eval/mean_reward", float(returns.mean()), now)
        if now // config["checkpoint_freq"] > before // config["checkpoint_freq"]:
            save(run / "checkpoints" / f"apg_{now}_steps.pt", policy, optimizer)
        if callback is not None and callback(policy) is False:
            break
    bar.close()
    writer.close()
    save(run / "model.pt", policy, optimizer)
    write_manifest(run, config_text, str(config_source), trained=policy.num_timesteps)
    return policy


def _newest(run: Path, target: int):
    """The newest readable policy of the run (model.pt, then checkpoints) at most `target`
    timesteps in, and its saved state; skipping newer ones is said in one line on stderr."""
    from .run_config import RunConfigError

    candidates = [run / "model.pt"] * (run / "model.pt").exists() + checkpoints(run)
    skipped, found = [], []
    for path in candidates:
        try:
            policy, state = load_policy(path)
        except RunConfigError as exc:
            skipped.append(f"{path.name}: {str(exc).split(' is damaged ', 1)[-1]}")
            continue
        if policy.num_timesteps > target:
            skipped.append(f"{path.name}: {policy.num_timesteps} timesteps, past {target}")
            continue
        found.append((policy.num_timesteps, path, policy, state))
    if not found:
        reason = f" ({skipped[0]})" if skipped else ""
        raise RunConfigError(
            f"{run}: no readable checkpoint of this run{reason}; --overwrite starts it again"
        )
    steps, path, policy, state = max(found, key=lambda item: item[0])
    if skipped:
        print(
            f"frogswim: warning: {len(skipped)} file(s) skipped ({skipped[0]}); "
            f"resuming from {path}",
            file=sys.stderr,
        )
    return policy, state


def write_evaluations(path: Path, evaluations: dict[str, Any]) -> None:
    """EvalCallback's `evaluations.npz`: timesteps (k,), results and ep_lengths (k, episodes)."""
    from frog_env.io import atomic_path

    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **{k: np.array(v) for k, v in evaluations.items()})
