"""The training config, a typed and validated record (as `frog_env.config` is for the model).

A training config is an RL Baselines3 Zoo hyperparameter file as it is (docs/runs.md): its
`FrogSwim-v0` block is RL Zoo's (`env_kwargs`, `n_envs`, `n_timesteps`, `policy`,
`policy_kwargs` and PPO's own arguments), its `frogswim` block the run's settings, which RL
Zoo takes as flags. With `algo: apg` in the `frogswim` block the run is APG's
(`frog_env.agents.apg`): the `FrogSwim-v0` block holds APG's arguments instead of PPO's, and
no `policy`. `read_run_config` gives the `TrainingConfig`; `load_run_config` its flat
dict (both blocks' keys side by side), which the rest of the agents read. Every bad key or
value is one `RunConfigError` line naming the file and the key.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from frog_env.config import ConfigError, read_yaml, shown

ENV_ID = "FrogSwim-v0"
RUN_SECTION = "frogswim"
SCHEDULED = {"learning_rate", "clip_range", "clip_range_vf"}  # RL Zoo's lin_<start> allowed
MAX_INTEGER = 2**63  # numpy's and torch's integers
ALGORITHMS = ("ppo", "apg")  # the run section's `algo`: PPO (SB3) or APG (frog_env.agents.apg)


class RunConfigError(ConfigError):
    """A training config is unreadable, or a key is unknown, missing or invalid."""


def _integer(low: int, doc: str, default: Any = dataclasses.MISSING):
    return field(default=default, metadata={"low": low, "doc": doc})


@dataclass(frozen=True)
class RunSettings:
    """The `frogswim` block: the run's settings (RL Zoo's flags for them in brackets)."""

    seed: int = _integer(0, "seed of PPO, its envs and its evaluations (--seed)", 0)
    eval_freq: int = _integer(1, "timesteps between evaluations (--eval-freq)", 4096)
    n_eval_episodes: int = _integer(1, "episodes per evaluation (--eval-episodes)", 4)
    checkpoint_freq: int = _integer(1, "timesteps between checkpoints (--save-freq)", 4096)
    torch_threads: int = _integer(1, "torch threads (--num-threads)", 1)
    algo: str = field(default="ppo", metadata={"doc": f"one of {', '.join(ALGORITHMS)}"})


RUN_DEFAULTS = {f.name: f.default for f in dataclasses.fields(RunSettings)}
APG_DEFAULTS = {  # the FrogSwim-v0 block's arguments of an APG run (frog_env.agents.apg)
    "learning_rate": 3.0e-3,  # Adam's step; `lin_<start>` falls linearly to 0 over the run
    "max_grad_norm": 1.0,  # the gradient's norm is clipped to this
    "exploration_noise": 0.0,  # s.d. of the noise on the pre-squash action, in training
}


@dataclass(frozen=True)
class TrainingConfig:
    """The `FrogSwim-v0` block: RL Zoo's keys, and PPO's (or APG's) own arguments in `ppo`."""

    n_envs: int = _integer(1, "envs stepped together")
    n_timesteps: int = _integer(1, "timesteps to train")
    policy: str | None = field(
        default=None, metadata={"doc": "SB3 policy name, e.g. MlpPolicy (PPO's runs only)"}
    )
    env_kwargs: dict | None = field(
        default=None, metadata={"doc": "gym.make's FrogSwim-v0 options"}
    )
    policy_kwargs: dict | None = field(default=None, metadata={"doc": "the policy's arguments"})
    ppo: dict = field(
        default_factory=dict,
        metadata={"doc": "PPO's (or APG's) arguments, by their defaults' types"},
    )
    run: RunSettings = field(default_factory=RunSettings, metadata={"doc": "the frogswim block"})

    def flat(self) -> dict[str, Any]:
        """Both blocks' keys in one dict (the keys a file gives, and every run setting)."""
        block = {
            name: getattr(self, name)
            for name in ("env_kwargs", "n_envs", "n_timesteps", "policy", "policy_kwargs")
            if getattr(self, name) is not None
        }
        return {**block, **self.ppo, **dataclasses.asdict(self.run)}


ZOO_KEYS = {f.name for f in dataclasses.fields(TrainingConfig)} - {"ppo", "run"}
REQUIRED = {"policy"} | {
    f.name
    for f in dataclasses.fields(TrainingConfig)
    if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
}  # and APG's runs need no policy


def ppo_defaults() -> dict[str, Any]:
    """PPO's own arguments and their defaults, but those the config sets elsewhere."""
    from stable_baselines3 import PPO

    skip = {"self", "policy", "env", "seed", "policy_kwargs", "tensorboard_log", "device"}
    return {
        k: p.default
        for k, p in inspect.signature(PPO.__init__).parameters.items()
        if k not in skip and not k.startswith("_")
    }


def apg_defaults() -> dict[str, Any]:
    """APG's own arguments and their defaults (frog_env.agents.apg)."""
    return dict(APG_DEFAULTS)


def checked_integer(where: str, value: Any, low: int) -> int:
    """An integer in [low, 2**63); YAML's `1.0e5` is accepted as 100000, as RL Zoo does."""
    ok = isinstance(value, (int, float, np.integer)) and not isinstance(value, bool)
    if not ok or not low <= value < MAX_INTEGER or value != int(value):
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


def _unknown(keys, name: str, where: str, known: str) -> None:
    if keys:
        raise RunConfigError(
            f"{name}: unknown key(s) {', '.join(map(str, sorted(keys, key=str)))} in {where} "
            f"({known})"
        )


def _blocks(data: Any, name: str) -> tuple[Mapping, Mapping]:
    """The file's two blocks, checked for their layout."""
    if not isinstance(data, Mapping) or ENV_ID not in data:
        got = shown(list(data)) if isinstance(data, Mapping) else type(data).__name__
        raise RunConfigError(f"{name}: a training config holds a {ENV_ID!r} block (got {got})")
    unknown = set(data) - {ENV_ID, RUN_SECTION}
    if unknown:
        raise RunConfigError(
            f"{name}: unknown block(s) {', '.join(map(str, sorted(unknown, key=str)))} "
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
    return block, run


def read_run_config(source: str | Path | Mapping) -> TrainingConfig:
    """A training config (a file, or its content as a mapping), checked."""
    name = str(source) if not isinstance(source, Mapping) else "training config"
    data = source if isinstance(source, Mapping) else read_yaml(source, "training config")
    block, run = _blocks(data, name)
    algo = run.get("algo", "ppo")
    if algo not in ALGORITHMS:
        raise RunConfigError(
            f"{name}: {RUN_SECTION}.algo must be one of {', '.join(ALGORITHMS)} (got {shown(algo)})"
        )
    ppo = ppo_defaults() if algo == "ppo" else apg_defaults()
    _unknown(
        set(block) - ZOO_KEYS - set(ppo),
        name,
        ENV_ID,
        f"RL Zoo keys {', '.join(sorted(ZOO_KEYS))}, or a {algo.upper()} argument; run "
        f"settings go in {RUN_SECTION}",
    )
    missing = (REQUIRED if algo == "ppo" else REQUIRED - {"policy"}) - set(block)
    if missing:
        raise RunConfigError(f"{name}: missing key(s) {', '.join(sorted(missing))} in {ENV_ID}")
    _unknown(set(run) - set(RUN_DEFAULTS), name, RUN_SECTION, f"known: {', '.join(RUN_DEFAULTS)}")
    settings = {
        f.name: checked_integer(
            f"{name}: {RUN_SECTION}.{f.name}", run.get(f.name, f.default), f.metadata["low"]
        )
        for f in dataclasses.fields(RunSettings)
        if "low" in f.metadata
    }
    values = {}
    for f in dataclasses.fields(TrainingConfig):
        if f.name not in block:
            continue
        where, value = f"{name}: {ENV_ID}.{f.name}", block[f.name]
        if "low" in f.metadata:
            value = checked_integer(where, value, f.metadata["low"])
        elif f.name == "policy" and not isinstance(value, str):
            raise RunConfigError(
                f"{where} must be a policy name such as MlpPolicy (got {shown(value)})"
            )
        elif f.name in ("env_kwargs", "policy_kwargs") and not isinstance(value, Mapping):
            raise RunConfigError(f"{where} must be a mapping (got {shown(value)})")
        values[f.name] = value
    arguments = {k: v for k, v in block.items() if k in ppo}
    for key, value in arguments.items():
        _check_ppo_value(f"{name}: {ENV_ID}.{key}", value, ppo[key])
    if algo == "apg":  # APG reads all its arguments from the config
        arguments = {**ppo, **arguments}
    return TrainingConfig(**values, ppo=arguments, run=RunSettings(**settings, algo=algo))


def load_run_config(source: str | Path | Mapping) -> dict[str, Any]:
    """`read_run_config(source).flat()`: the checked config as one flat dict."""
    return read_run_config(source).flat()


def config_file(config: Mapping[str, Any]) -> dict[str, Any]:
    """The flat config as a file's two blocks (what `load_run_config` reads back)."""
    return {
        ENV_ID: {k: v for k, v in config.items() if k not in RUN_DEFAULTS},
        RUN_SECTION: {k: config[k] for k in RUN_DEFAULTS},
    }


def ppo_arguments(config: Mapping[str, Any]) -> dict[str, Any]:
    """The keys of the config that are PPO's own arguments, `lin_<start>` as SB3's schedule."""
    from stable_baselines3.common.utils import LinearSchedule

    arguments = {k: v for k, v in config.items() if k not in ZOO_KEYS and k not in RUN_DEFAULTS}
    for key, value in arguments.items():
        start = linear_schedule_start(value) if key in SCHEDULED else None
        if start is not None:  # RL Zoo's linear_schedule: start * progress_remaining
            arguments[key] = LinearSchedule(start, 0.0, 1.0)
    return arguments
