"""Train PPO (stable-baselines3) on FrogSwim-v0 from an RL Baselines3 Zoo hyperparameter file.

    frogswim train --config ppo_peak_velocity --out runs/peak [--timesteps N] [--seed S]
                   [--resume | --overwrite]

A training config is an RL Zoo hyperparameter file as it is: the `FrogSwim-v0` block holds
`env_kwargs`, `n_envs`, `n_timesteps`, `policy`, `policy_kwargs` and PPO's own arguments, so
`python -m rl_zoo3.train --algo ppo --env FrogSwim-v0 --gym-packages frog_env --conf-file
configs/ppo_peak_velocity.yaml` trains it too. The `frogswim` block, which RL Zoo does not
read, holds the run's settings; RL Zoo takes them as flags (in brackets): `seed` (--seed),
`eval_freq` (--eval-freq), `n_eval_episodes` (--eval-episodes), `checkpoint_freq`
(--save-freq), `torch_threads` (--num-threads).

Read top to bottom: config -> run folder -> env -> PPO -> callbacks -> learn -> save. A run
folder holds `config.yaml` (the exact config used), `meta.json` (versions), `checkpoints/`,
`evaluations.npz` and `model.zip`, each written whole or not at all (`frog_env.io`), and
`tensorboard/`, the event logs TensorBoard appends to as training runs. Nothing is written
before the config, the env and PPO's arguments are checked. A folder holding a run is only
continued (`--resume`: same config but for `n_timesteps`, same seed and versions) or
replaced (`--overwrite`).
"""

from __future__ import annotations

import contextlib
import inspect
import json
import math
import os
import platform
import re
import shutil
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from frog_env.config import ConfigError, read_yaml, shown
from frog_env.io import atomic_path, write_json, write_yaml

ENV_ID = "FrogSwim-v0"
RUN_SECTION = "frogswim"
RUN_DEFAULTS = {
    "seed": 0,
    "eval_freq": 4096,
    "n_eval_episodes": 4,
    "checkpoint_freq": 4096,
    "torch_threads": 1,
}
ZOO_KEYS = {"env_kwargs", "n_envs", "n_timesteps", "policy", "policy_kwargs"}
REQUIRED = {"n_envs", "n_timesteps", "policy"}
ALGORITHMS = ("ppo", "apg")  # the run section's `algo`: PPO (SB3) or APG (frog_env.agents.apg)
RUN_KEYS = (*RUN_DEFAULTS, "algo")  # the run section's keys
SCHEDULED = {"learning_rate", "clip_range", "clip_range_vf"}  # RL Zoo's lin_<start> allowed
# What a run folder holds; a folder with any of these holds a run.
RUN_FILES = (
    "config.yaml",
    "meta.json",
    "checkpoints",
    "tensorboard",
    "evaluations.npz",
    "model.zip",
    "model.pt",
    "evaluation.json",
    "evaluation.md",
    "strokes_map.png",
)
VERSIONED = ("frog_env", "stable_baselines3", "torch")


class RunConfigError(ConfigError):
    """A training config is unreadable, or a key is unknown, missing or invalid."""


def _ppo_defaults() -> dict[str, Any]:
    """PPO's own arguments and their defaults, but those the config sets elsewhere."""
    from stable_baselines3 import PPO

    skip = {
        "self",
        "policy",
        "env",
        "seed",
        "policy_kwargs",
        "tensorboard_log",
        "device",
        "_init_setup_model",
    }
    return {
        k: p.default for k, p in inspect.signature(PPO.__init__).parameters.items() if k not in skip
    }


def _integer(where: str, value: Any, low: int) -> int:
    """An integer in [low, 2**63) (numpy's and torch's range); YAML's `1.0e5` is accepted as
    100000, as RL Zoo does."""
    ok = isinstance(value, (int, float, np.integer)) and not isinstance(value, bool)
    if not ok or not low <= value < 2**63 or value != int(value):
        raise RunConfigError(f"{where} must be an integer >= {low} (got {shown(value)})")
    return int(value)


def linear_schedule_start(value: Any) -> float | None:
    """The start of an RL Zoo linear schedule, `lin_<start>` (falling to 0 over training),
    or None if `value` is not one."""
    if isinstance(value, str) and value.startswith("lin_"):
        try:
            start = float(value[4:])
        except ValueError:
            return None
        return start if math.isfinite(start) and start >= 0 else None
    return None


def _check_ppo_value(where: str, value: Any, default: Any) -> None:
    """PPO's arguments by the type of their default: bool, integer or number (or, for the
    keys RL Zoo schedules, `lin_<start>`)."""
    if where.rsplit(".", 1)[-1] in SCHEDULED and linear_schedule_start(value) is not None:
        return
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise RunConfigError(f"{where} must be true or false (got {shown(value)})")
    elif isinstance(default, (int, float)) or (default is None and isinstance(value, (int, float))):
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if not number or not abs(value) < 1e300:  # also refuses NaN, and ints beyond floats
            raise RunConfigError(f"{where} must be a finite number (got {shown(value)})")
        if isinstance(default, int) and value != int(value):
            raise RunConfigError(f"{where} must be an integer (got {shown(value)})")


def load_run_config(source: str | Path | Mapping) -> dict[str, Any]:
    """A training config (a file, or its content as a mapping), checked, as one flat dict:
    the `FrogSwim-v0` block's keys and the `frogswim` block's (defaults filled in)."""
    name = str(source) if not isinstance(source, Mapping) else "training config"
    data = source if isinstance(source, Mapping) else read_yaml(source, "training config")
    if not isinstance(data, Mapping) or ENV_ID not in data:
        raise RunConfigError(
            f"{name}: a training config holds a {ENV_ID!r} block (got "
            f"{list(data) if isinstance(data, Mapping) else type(data).__name__})"
        )
    unknown = set(data) - {ENV_ID, RUN_SECTION}
    if unknown:
        raise RunConfigError(
            f"{name}: unknown block(s) {', '.join(map(str, sorted(unknown)))} "
            f"(a training config holds {ENV_ID} and {RUN_SECTION})"
        )
    block, run = data[ENV_ID], data.get(RUN_SECTION) or {}
    if not isinstance(block, Mapping) or not block:
        raise RunConfigError(
            f"{name}: {ENV_ID} must be a mapping with "
            f"{', '.join(sorted(REQUIRED))} (got {shown(block)})"
        )
    if not isinstance(run, Mapping):
        raise RunConfigError(f"{name}: {RUN_SECTION} must be a mapping (got {shown(run)})")
    algo = run.get("algo", "ppo")
    if algo not in ALGORITHMS:
        raise RunConfigError(
            f"{name}: {RUN_SECTION}.algo must be one of {', '.join(ALGORITHMS)} (got {shown(algo)})"
        )
    ppo = _ppo_defaults() if algo == "ppo" else _apg_defaults()
    unknown = set(block) - ZOO_KEYS - set(ppo)
    if unknown:
        raise RunConfigError(
            f"{name}: unknown key(s) {', '.join(map(str, sorted(unknown)))} "
            f"in {ENV_ID} (RL Zoo keys {', '.join(sorted(ZOO_KEYS))}, or a {algo.upper()} "
            f"argument; run settings go in {RUN_SECTION})"
        )
    missing = (REQUIRED if algo == "ppo" else REQUIRED - {"policy"}) - set(block)
    if missing:
        raise RunConfigError(f"{name}: missing key(s) {', '.join(sorted(missing))} in {ENV_ID}")
    unknown = set(run) - set(RUN_DEFAULTS) - {"algo"}
    if unknown:
        raise RunConfigError(
            f"{name}: unknown key(s) {', '.join(map(str, sorted(unknown)))} in "
            f"{RUN_SECTION} (known: {', '.join(RUN_DEFAULTS)}, algo)"
        )
    config = {**(ppo if algo == "apg" else {}), **block, **RUN_DEFAULTS, **run, "algo": algo}
    for key in ("n_envs", "n_timesteps"):
        config[key] = _integer(f"{name}: {ENV_ID}.{key}", config[key], 1)
    for key in RUN_DEFAULTS:
        config[key] = _integer(f"{name}: {RUN_SECTION}.{key}", config[key], int(key != "seed"))
    if not isinstance(config.get("policy", ""), str):
        raise RunConfigError(
            f"{name}: {ENV_ID}.policy must be a policy name such as MlpPolicy "
            f"(got {shown(config['policy'])})"
        )
    for key in ("env_kwargs", "policy_kwargs"):
        if key in config and not isinstance(config[key], Mapping):
            raise RunConfigError(
                f"{name}: {ENV_ID}.{key} must be a mapping (got {shown(config[key])})"
            )
    for key in set(block) & set(ppo):
        _check_ppo_value(f"{name}: {ENV_ID}.{key}", config[key], ppo[key])
    return config


def config_file(config: Mapping[str, Any]) -> dict[str, Any]:
    """The flat config as a file's two blocks (what `load_run_config` reads back)."""
    return {
        ENV_ID: {k: v for k, v in config.items() if k not in RUN_KEYS},
        RUN_SECTION: {k: config[k] for k in RUN_KEYS if k in config},
    }


def _apg_defaults() -> dict[str, Any]:
    from .apg import DEFAULTS

    return DEFAULTS


def ppo_arguments(config: Mapping[str, Any]) -> dict[str, Any]:
    """The keys of the config that are PPO's own arguments, `lin_<start>` as SB3's schedule."""
    from stable_baselines3.common.utils import LinearSchedule

    arguments = {k: v for k, v in config.items() if k not in ZOO_KEYS and k not in RUN_KEYS}
    for key, value in arguments.items():
        start = linear_schedule_start(value) if key in SCHEDULED else None
        if start is not None:  # RL Zoo's linear_schedule: start * progress_remaining
            arguments[key] = LinearSchedule(start, 0.0, 1.0)
    return arguments


def checkpoints(run_dir: Path) -> list[Path]:
    """The run's checkpoints, most timesteps first."""
    found = [
        (int(m.group(1)), p)
        for p in (Path(run_dir) / "checkpoints").glob("ppo_*_steps.zip")
        if (m := re.fullmatch(r"ppo_(\d+)_steps\.zip", p.name))
    ]
    return [p for _, p in sorted(found, reverse=True)]


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The checkpoint with the most timesteps in `run_dir/checkpoints`, or None."""
    return next(iter(checkpoints(run_dir)), None)


def versions() -> dict[str, str]:
    import stable_baselines3
    import torch

    import frog_env

    return {
        "frog_env": frog_env.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "torch": torch.__version__,
        "python": platform.python_version(),
    }


def check_same_run(run: Path, config: dict[str, Any]) -> dict[str, Any]:
    """`--resume` continues only the run in `run`: same config (but `n_timesteps`, the
    target), same seed, same versions; else a RunConfigError saying what differs. Returns
    the run's saved config."""
    saved = load_run_config(run / "config.yaml")
    differ = sorted(
        k for k in set(saved) | set(config) if k != "n_timesteps" and saved.get(k) != config.get(k)
    )
    if differ:
        key = differ[0]
        raise RunConfigError(
            f"{run} holds another run: {key} is {shown(saved.get(key))} there, "
            f"{shown(config.get(key))} here; --overwrite replaces it"
        )
    try:
        meta = json.loads((run / "meta.json").read_text())
    except (OSError, ValueError):
        meta = {}
    now = versions()
    for package in VERSIONED:
        if meta.get(package) != now[package]:
            raise RunConfigError(
                f"{run} was trained with {package} {meta.get(package)}, this is "
                f"{now[package]}: --resume needs the same versions"
            )
    return saved


def load_newest(run: Path, env, tensorboard_log: str):
    """The newest readable model of the run (model.zip, then checkpoints), or None if it has
    none. Skipping unreadable newer ones is said in one line on stderr."""
    from stable_baselines3 import PPO

    candidates = [run / "model.zip"] * (run / "model.zip").exists() + checkpoints(run)
    unreadable = []
    for path in candidates:
        try:
            model = PPO.load(path, env=env, device="cpu", tensorboard_log=tensorboard_log)
        except Exception as exc:  # noqa: BLE001 - whatever the reason, the file is unusable
            reason = " ".join(str(exc).replace(str(path), path.name).split())
            unreadable.append(f"{path.name}: {reason[:160] or type(exc).__name__}")
            continue
        if unreadable:
            print(
                f"frogswim: warning: {len(unreadable)} newer file(s) unreadable "
                f"({unreadable[0]}); resuming from {path}",
                file=sys.stderr,
            )
        return model
    if unreadable:
        raise RunConfigError(
            f"{run}: no readable checkpoint ({unreadable[0]}); --overwrite starts the run again"
        )
    return None


@contextlib.contextmanager
def run_lock(run: Path):
    """An exclusive lock on the run folder while the block runs: a second `frogswim train`
    into the same folder is refused instead of mixing the two runs."""
    import fcntl

    run.mkdir(parents=True, exist_ok=True)
    fd = os.open(run, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RunConfigError(f"{run}: another frogswim train is running in it") from None
        yield
    finally:
        os.close(fd)


def previous_evaluations(run: Path, upto: int) -> tuple[list, list, list]:
    """The run's logged evaluations (timesteps, results, episode lengths) up to step `upto`."""
    path = run / "evaluations.npz"
    if not path.exists():
        return [], [], []
    try:
        with np.load(path) as logged:
            keep = logged["timesteps"] <= upto
            return tuple(logged[k][keep].tolist() for k in ("timesteps", "results", "ep_lengths"))
    except (OSError, ValueError, KeyError) as exc:
        raise RunConfigError(
            f"{path} is unreadable ({exc}); --overwrite starts the run again"
        ) from None


def train(
    config_source: str | Path | Mapping,
    out_dir: str | Path,
    timesteps: int | None = None,
    seed: int | None = None,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    callback=None,
    algo: str | None = None,
):
    import warnings

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecMonitor
    from tqdm import TqdmExperimentalWarning

    from frog_env.env.sb3 import FrogSwimVecEnv

    # 1. Config: the file's blocks, with the command line's overrides.
    config = load_run_config(config_source)
    if timesteps is not None:
        config["n_timesteps"] = _integer("timesteps", timesteps, 1)
    if seed is not None:
        config["seed"] = _integer("seed", seed, 0)
    if algo is not None and algo != config["algo"]:
        raise RunConfigError(
            f"--algo {algo}: the config trains {config['algo']} (its {RUN_SECTION}.algo)"
        )

    # 2. Run folder: a new one, the same run continued, or an old one replaced.
    run = Path(out_dir)
    if run.exists() and not run.is_dir():
        raise RunConfigError(f"--out {run} is a file; give a directory")
    held = [name for name in RUN_FILES if (run / name).exists()]
    if held and not (resume or overwrite):
        raise RunConfigError(
            f"{run} holds a run ({', '.join(held)}): --resume continues it, --overwrite replaces it"
        )
    continuing = resume and bool(held)
    if continuing:
        if not (run / "config.yaml").exists():
            raise RunConfigError(
                f"{run} holds run files ({', '.join(held)}) but no config.yaml: "
                f"--overwrite replaces them"
            )
        saved = check_same_run(run, config)
        if timesteps is None:  # the run's own target, which an earlier --timesteps may have set
            config["n_timesteps"] = saved["n_timesteps"]

    if config["algo"] == "apg":  # the same run folder, trained by frog_env.agents.apg
        from .apg import train as train_apg

        return train_apg(
            config, run, held, continuing, overwrite, config_source, progress, callback
        )

    # 3. Envs: the batched FrogSwim-v0 behind SB3's VecEnv interface, episode stats by VecMonitor.
    env_kwargs = config.get("env_kwargs", {})
    try:
        env = VecMonitor(FrogSwimVecEnv(config["n_envs"], **env_kwargs))
        eval_env = VecMonitor(FrogSwimVecEnv(1, **env_kwargs))
    except (TypeError, ValueError) as exc:
        raise RunConfigError(f"{ENV_ID}.env_kwargs: {exc}") from None

    # 4. PPO: a new one from the config, or the run's newest readable model.
    torch.set_num_threads(config["torch_threads"])
    tensorboard_log = str(run / "tensorboard")
    model = load_newest(run, env, tensorboard_log) if continuing else None
    if model is None:
        try:
            model = PPO(
                config["policy"],
                env,
                seed=config["seed"],
                device="cpu",
                policy_kwargs=config.get("policy_kwargs"),
                tensorboard_log=tensorboard_log,
                **ppo_arguments(config),
            )
        except (TypeError, ValueError, AssertionError) as exc:
            raise RunConfigError(f"{ENV_ID}: PPO refuses the config: {exc}") from None
    elif model.num_timesteps > config["n_timesteps"]:
        raise RunConfigError(
            f"{run} is at {model.num_timesteps} timesteps already, past the "
            f"target {config['n_timesteps']}"
        )
    else:
        model.set_random_seed(config["seed"] + model.num_timesteps)  # a resume is reproducible

    logged = previous_evaluations(run, model.num_timesteps) if continuing else ([], [], [])

    # Everything is checked: now the folder changes.
    with run_lock(run):
        if overwrite:
            for name in held:
                shutil.rmtree(run / name) if (run / name).is_dir() else (run / name).unlink()
        write_yaml(run / "config.yaml", config_file(config))
        write_json(run / "meta.json", {**versions(), "config_source": str(config_source)})

        # 5. Callbacks: periodic evaluation and checkpoints (SB3's, written atomically).
        class AtomicCheckpointCallback(CheckpointCallback):
            def _on_step(self) -> bool:
                if self.n_calls % self.save_freq == 0:
                    with atomic_path(self._checkpoint_path(extension="zip")) as tmp:
                        self.model.save(tmp)
                return True

        class AtomicEvalCallback(EvalCallback):
            """Keeps the evaluations logged before a resume, up to the step it resumes from."""

            def __init__(self, *args, **kwargs):
                super().__init__(*args, **kwargs)
                self.evaluations_file = run / "evaluations.npz"
                self.evaluations_timesteps, self.evaluations_results, self.evaluations_length = (
                    logged
                )

            def _on_step(self) -> bool:
                if not (self.eval_freq > 0 and self.n_calls % self.eval_freq == 0):
                    return super()._on_step()
                with atomic_path(self.evaluations_file) as tmp:
                    self.log_path = str(tmp)
                    return super()._on_step()

        n_envs = config["n_envs"]
        callbacks = CallbackList(
            [
                AtomicCheckpointCallback(
                    max(1, config["checkpoint_freq"] // n_envs),
                    save_path=str(run / "checkpoints"),
                    name_prefix="ppo",
                ),
                AtomicEvalCallback(
                    eval_env,
                    eval_freq=max(1, config["eval_freq"] // n_envs),
                    n_eval_episodes=config["n_eval_episodes"],
                    deterministic=True,
                    log_path=str(run),
                    verbose=0,
                ),
                *([callback] if callback is not None else []),  # e.g. progress to Ray Tune
            ]
        )

        # 6. Learn to the full step count (what is left of it, on --resume), then save.
        warnings.filterwarnings(
            "ignore", category=TqdmExperimentalWarning
        )  # SB3's rich progress bar
        remaining = config["n_timesteps"] - model.num_timesteps
        if remaining > 0:
            model.learn(
                total_timesteps=remaining,
                callback=callbacks,
                progress_bar=progress,
                reset_num_timesteps=model.num_timesteps == 0,
                tb_log_name="ppo",
            )
        with atomic_path(run / "model.zip") as tmp:
            model.save(tmp)
    env.close()
    eval_env.close()
    return model
