"""A grid of training runs as Ray Tune trials, one CPU each (docs/scaling.md).

    frogswim experiment --config seeds --out runs/seeds [--address ADDR] [--num-cpus N]
                        [--dashboard]

The experiment file (YAML, the record `Experiment`) gives `base`, a training config (a
shipped name or a path); `timesteps`, each trial's length; `grid`, dotted keys into the
training config (as `load_run_config` reads it: `seed`, `env_kwargs.reward`,
`env_kwargs.config.foot.length`), each with a list of distinct values, every combination a
trial; and optionally `samples`, repeats of each combination with consecutive seeds (when
`seed` is not a grid key).

Each trial trains a normal run folder, `OUT/trials/<grid values>` (what `frogswim train`
writes), reports its progress to Tune, and is evaluated by `frog_env.agents.evaluate`
against the optima of its reward and config, computed once for all trials that share them
(`OUT/optima.json`). A trial that fails is recorded with its error; the others go on.
Running the same command again restores the experiment from `OUT/tune` (Tune's own state):
finished trials are kept, interrupted ones continue from their newest checkpoint, failed
ones start again (a folder holding another experiment, or a training run, is refused). At
the end, `experiment_results` writes `OUT/results.csv` and `OUT/summary.md`.

A local Ray is the command's own: its dashboard is off unless `--dashboard` (then on
127.0.0.1), and a watchdog process ends every process of its Ray session if the command is
killed, even by SIGKILL.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import itertools
import json
import math
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from frog_env.config import ConfigError, config_path, read_yaml, shown
from frog_env.io import write_json, write_yaml

from .experiment_results import (
    SAMPLE,
    SEED,
    result_row,
    trial_name,
    write_results_csv,
    write_summary,
)
from .ray_session import check_reachable, ray_session
from .run_config import config_file, load_run_config
from .run_folder import MANIFEST

OPTIMA = "optima.json"


class ExperimentError(ConfigError):
    """An experiment file is unreadable, or a key or a value is invalid."""


@dataclass(frozen=True)
class Experiment:
    """An experiment file, checked (`load_experiment`); each field's rule is in its doc."""

    source: str = field(metadata={"doc": "the experiment file"})
    base: dict[str, Any] = field(
        metadata={"doc": "base: a training config (shipped name or path), read flat"}
    )
    timesteps: int = field(metadata={"doc": "timesteps: each trial's length, an integer >= 1"})
    grid: dict[str, list] = field(
        metadata={
            "doc": "grid: dotted keys of the training config, each with a non-empty list of "
            "distinct values (every combination a trial); `samples` (an integer >= 1) adds "
            "the key `sample`: repeats of each cell with consecutive seeds"
        }
    )

    def as_dict(self) -> dict[str, Any]:
        """What identifies the experiment (OUT/experiment.yaml): its trials' settings."""
        return {"base": self.base, "timesteps": self.timesteps, "grid": self.grid}

    def cells(self) -> list[dict[str, Any]]:
        """Every combination of the grid's values."""
        return [
            dict(zip(self.grid, values, strict=True))
            for values in itertools.product(*self.grid.values())
        ]

    def trial_config(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """The flat training config of one grid cell: the base with the cell's values, the
        experiment's timesteps and one torch thread."""
        config = copy.deepcopy(self.base)
        for key, value in params.items():
            if key == SAMPLE:
                config[SEED] = self.base[SEED] + value
            else:
                set_dotted(config, key, value)
        config["n_timesteps"], config["torch_threads"] = self.timesteps, 1
        return config


KEYS = {f.name for f in dataclasses.fields(Experiment)} - {"source"} | {"samples"}


def set_dotted(config: dict, key: str, value: Any) -> None:
    """config[a][b][c] = value for key "a.b.c", creating the mappings on the way."""
    *parents, leaf = key.split(".")
    node = config
    for i, part in enumerate(parents):
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise ExperimentError(
                f"grid key {key!r}: {'.'.join(parents[: i + 1])} is {shown(node)}, not a mapping"
            )
    node[leaf] = value


def experiment_path(name: str | Path) -> Path:
    """`name` as a path if that file exists, else the shipped experiment of that name."""
    path = Path(name)
    if path.exists():
        return path
    shipped = Path(str(resources.files("frog_env") / "configs" / "experiments"))
    return shipped / f"{path.name.removesuffix('.yaml')}.yaml"


def load_experiment(source: str | Path) -> Experiment:
    """The experiment file `source`, every trial's training config checked."""
    path = experiment_path(source)
    data = read_yaml(path, "experiment file")
    if not isinstance(data, Mapping):
        raise ExperimentError(
            f"{path}: an experiment file is a mapping with "
            f"{', '.join(sorted(KEYS))} (got {shown(data)})"
        )
    unknown, missing = set(data) - KEYS, {"base", "timesteps", "grid"} - set(data)
    if unknown:
        raise ExperimentError(
            f"{path}: unknown key(s) {', '.join(map(str, sorted(unknown, key=str)))} "
            f"(known: {', '.join(sorted(KEYS))})"
        )
    if missing:
        raise ExperimentError(f"{path}: missing key(s) {', '.join(sorted(missing))}")
    for key in ("timesteps", "samples"):
        value = data.get(key, 1)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ExperimentError(f"{path}: {key} must be an integer >= 1 (got {shown(value)})")
    grid = data["grid"]
    if not isinstance(grid, Mapping) or not grid:
        raise ExperimentError(f"{path}: grid must map dotted keys to lists (got {shown(grid)})")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ExperimentError(
                f"{path}: grid.{key} must be a non-empty list (got {shown(values)})"
            )
        names = [str(value) for value in values]
        twice = next((name for name in names if names.count(name) > 1), None)
        if twice is not None:  # one trial folder (and one row) per value
            raise ExperimentError(
                f"{path}: grid.{key} gives {twice} twice; each value is one trial "
                f"(repeats of a cell: samples)"
            )
    grid = {str(k): list(v) for k, v in grid.items()}
    samples = data.get("samples", 1)
    if samples > 1:
        if SEED in grid:
            raise ExperimentError(
                f"{path}: samples repeats each cell with consecutive seeds; "
                f"give either samples or grid.seed, not both"
            )
        grid[SAMPLE] = list(range(samples))
    base_path = config_path(str(data["base"]))
    experiment = Experiment(str(path), load_run_config(base_path), data["timesteps"], grid)
    if experiment.base["algo"] != "ppo":  # trials report to Tune through SB3's callbacks
        raise ExperimentError(
            f"{path}: base {base_path} trains {experiment.base['algo']}; an experiment's "
            "trials are PPO runs"
        )
    for params in experiment.cells():  # a bad value fails here, before Ray starts
        try:
            config = load_run_config(config_file(experiment.trial_config(params)))
            _check_env_kwargs(config.get("env_kwargs", {}))
        except (ConfigError, TypeError, ValueError) as exc:
            raise ExperimentError(f"{path}: grid cell {trial_name(params)}: {exc}") from None
    return experiment


def _check_env_kwargs(env_kwargs: Mapping[str, Any]) -> None:
    """The env's arguments as the env itself checks them (its model config too)."""
    import gymnasium as gym

    import frog_env  # noqa: F401 - registers FrogSwim-v0

    gym.make("FrogSwim-v0", **env_kwargs).close()


def optima_key(env_kwargs: Mapping[str, Any]) -> str:
    """What the optima of a trial depend on, its reward and config: its env's arguments."""
    text = json.dumps(env_kwargs, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _optima(env_kwargs: dict) -> dict:
    """The optima of one reward and config (in a Ray worker, on one CPU)."""
    import numba

    from .evaluate import reward_optima

    numba.set_num_threads(1)
    return reward_optima(env_kwargs)


def shared_optima(experiment: Experiment, out: Path) -> dict[str, dict]:
    """The optima of each distinct reward and config of the grid, computed once (as Ray
    tasks, in parallel) and kept in OUT/optima.json for the reruns."""
    import ray

    path = out / OPTIMA
    known = json.loads(path.read_text()) if path.exists() else {}
    wanted = {}
    for params in experiment.cells():
        env_kwargs = experiment.trial_config(params).get("env_kwargs", {})
        wanted.setdefault(optima_key(env_kwargs), env_kwargs)
    missing = {key: kwargs for key, kwargs in wanted.items() if key not in known}
    task = ray.remote(num_cpus=1)(_optima)
    found = ray.get([task.remote(kwargs) for kwargs in missing.values()])
    known.update(zip(missing, found, strict=True))
    write_json(path, known)
    return known


def _trial(params: dict, experiment: Experiment, trials_dir: str, optima: dict) -> None:
    """One Tune trial: train, evaluate, report (in a Ray worker, on one CPU)."""
    import numba
    from ray import tune
    from stable_baselines3.common.callbacks import BaseCallback

    from .evaluate import evaluate
    from .train import train

    class ReportToTune(BaseCallback):
        def _on_step(self) -> bool:
            return True

        def _on_rollout_end(self) -> None:
            episodes = [info["r"] for info in self.model.ep_info_buffer]
            tune.report(
                {
                    "timesteps": self.num_timesteps,
                    "episode_return": sum(episodes) / len(episodes) if episodes else math.nan,
                }
            )

    numba.set_num_threads(1)  # the grid search of the evaluation: one CPU per trial
    run_dir = Path(trials_dir) / trial_name(params)
    config = experiment.trial_config(params)
    start = time.perf_counter()
    model = train(
        config_file(config), run_dir, resume=True, progress=False, callback=ReportToTune()
    )
    seconds = time.perf_counter() - start
    result = evaluate(run_dir, optima=optima[optima_key(config.get("env_kwargs", {}))])
    learned, optimum = result["learned"], result["optimum"]
    tune.report(
        {
            "timesteps": model.num_timesteps,
            "learned_trans": learned["trans"],
            "learned_rot": learned["rot"],
            "learned_phase": learned["phase"],
            "return": learned["reward"],
            "optimum_return": optimum["reward"],
            "optimum_trans": optimum["trans"],
            "optimum_rot": optimum["rot"],
            "optimum_phase": optimum["phase"],
            "ratio": result["ratio"],
            "wall_time_s": seconds,
            "timesteps_per_s": model.num_timesteps / seconds,
            "run_dir": str(run_dir),
        }
    )


def run_experiment(
    source: str | Path,
    out_dir: str | Path,
    address: str | None = None,
    num_cpus: int | None = None,
    dashboard: bool = False,
) -> dict[str, Any]:
    """Run (or resume) the experiment `source` into `out_dir`; returns the rows of
    results.csv and the counts of trials and finished trials."""
    experiment = load_experiment(source)
    address = address or os.environ.get("RAY_ADDRESS")
    if address and (num_cpus is not None or dashboard):
        raise ExperimentError(
            f"--num-cpus and --dashboard set up a local Ray; a cluster ({address}) has its own"
        )
    if num_cpus is not None and num_cpus < 1:
        raise ExperimentError(f"--num-cpus must be >= 1 (got {num_cpus})")
    if address:
        check_reachable(address)
    out = Path(out_dir).resolve()
    if out.exists() and not out.is_dir():
        raise ExperimentError(f"--out {out} is a file; give a directory")
    if (out / MANIFEST).exists() or (out / "config.yaml").exists():
        raise ExperimentError(f"{out} holds a training run; give another --out")
    held = _held_experiment(out)
    if held is not None and held != experiment.as_dict():
        differ = next(k for k in held if held[k] != experiment.as_dict().get(k))
        raise ExperimentError(
            f"{out} holds another experiment (its {differ} differs); give another --out"
        )
    write_yaml(out / "experiment.yaml", experiment.as_dict())
    trials_dir = out / "trials"

    with ray_session(address, num_cpus, dashboard):
        from ray import tune  # after the session: a local one binds loopback if Ray is new

        optima = shared_optima(experiment, out)
        trainable = tune.with_resources(
            tune.with_parameters(
                _trial, experiment=experiment, trials_dir=str(trials_dir), optima=optima
            ),
            {"cpu": 1},
        )
        state = out / "tune"
        if tune.Tuner.can_restore(state):
            tuner = tune.Tuner.restore(
                str(state), trainable, resume_unfinished=True, restart_errored=True
            )
        else:
            tuner = tune.Tuner(
                trainable,
                param_space={
                    key: tune.grid_search(values) for key, values in experiment.grid.items()
                },
                tune_config=tune.TuneConfig(trial_dirname_creator=lambda t: t.trial_id),
                run_config=tune.RunConfig(
                    name="tune",
                    storage_path=str(out),
                    verbose=0,
                    failure_config=tune.FailureConfig(max_failures=0),
                ),
            )
        grid = tuner.fit()

    rows = [result_row(experiment, result) for result in grid]
    rows.sort(key=lambda row: trial_name({k: row[k] for k in experiment.grid}))
    write_results_csv(out / "results.csv", experiment, rows)
    write_summary(out, experiment, rows)
    finished = sum(row["status"] == "finished" for row in rows)
    return {"trials": len(rows), "finished": finished, "rows": rows}


def _held_experiment(out: Path) -> dict | None:
    """The experiment an earlier run wrote into `out` (to be resumed), or None."""
    path = out / "experiment.yaml"
    return read_yaml(path, "experiment record") if path.exists() else None
