"""A grid of training runs as Ray Tune trials, one CPU each (docs/scaling.md).

    frogswim experiment --config seeds --out runs/seeds [--address ADDR] [--num-cpus N]

The experiment file (YAML) gives `base`, a training config (a shipped name or a path);
`timesteps`, each trial's length; `grid`, dotted keys into the training config (as
`load_run_config` reads it: `seed`, `env_kwargs.reward`, `env_kwargs.config.foot.length`),
each with a list of values, every combination a trial; and optionally `samples`, repeats of
each combination with consecutive seeds (when `seed` is not a grid key).

Each trial trains a normal run folder, `OUT/trials/<grid values>` (what `frogswim train`
writes), reports its progress to Tune, and is evaluated by `frog_agents.evaluate`. A trial
that fails is recorded with its error; the others go on. Running the same command again
restores the experiment from `OUT/tune` (Tune's own state): finished trials are kept,
interrupted ones continue from their newest checkpoint, failed ones start again (a folder
holding another experiment, `OUT/experiment.yaml`, is refused). At the
end: `OUT/results.csv`, one row a trial, and `OUT/summary.md` with `OUT/summary.png`, the
mean +- s.d. over seeds of every other grid cell.
"""

from __future__ import annotations

import copy
import csv
import io
import itertools
import math
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from frog_env.config import ConfigError, config_path, read_yaml, shown
from frog_env.io import atomic_path, write_text, write_yaml

from .run_config import config_file, load_run_config

KEYS = {"base", "timesteps", "grid", "samples"}
SEED = "seed"
SAMPLE = "sample"  # the repeat of a grid cell, when `samples` > 1
# results.csv, after the grid's keys; status is finished, failed (with its error) or
# unfinished (interrupted: the next run of the command continues it).
RESULT_COLUMNS = (
    "status",
    "learned_trans",
    "learned_rot",
    "learned_phase",
    "return",
    "optimum_return",
    "optimum_trans",
    "optimum_rot",
    "optimum_phase",
    "ratio",
    "timesteps",
    "wall_time_s",
    "timesteps_per_s",
    "run_dir",
    "error",
)
# Averaged over seeds in summary.md.
SUMMARY_COLUMNS = (
    "return",
    "ratio",
    "learned_trans",
    "learned_rot",
    "learned_phase",
    "timesteps_per_s",
)


class ExperimentError(ConfigError):
    """An experiment file is unreadable, or a key or a value is invalid."""


@dataclass(frozen=True)
class Experiment:
    """An experiment file, checked: the base training config (flat, as `load_run_config`
    returns it) and the grid (dotted key -> values)."""

    source: str
    base: dict[str, Any]
    timesteps: int
    grid: dict[str, list]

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
            f"{path}: unknown key(s) {', '.join(map(str, sorted(unknown)))} "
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


def trial_name(params: Mapping[str, Any]) -> str:
    """A trial's folder name, from its grid values: `env_kwargs.reward=glide_velocity,seed=1`."""
    return ",".join(f"{key}={value}" for key, value in sorted(params.items()))


def _trial(params: dict, experiment: Experiment, trials_dir: str) -> None:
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
    start = time.perf_counter()
    model = train(
        config_file(experiment.trial_config(params)),
        run_dir,
        resume=True,
        progress=False,
        callback=ReportToTune(),
    )
    seconds = time.perf_counter() - start
    result = evaluate(run_dir)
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
    source: str | Path, out_dir: str | Path, address: str | None = None, num_cpus: int | None = None
) -> dict[str, Any]:
    """Run (or resume) the experiment `source` into `out_dir`; returns the rows of
    results.csv and the counts of trials and finished trials."""
    import ray
    from ray import tune

    experiment = load_experiment(source)
    address = address or os.environ.get("RAY_ADDRESS")
    if address and num_cpus is not None:
        raise ExperimentError(
            f"--num-cpus sets the CPUs of a local Ray; a cluster ({address}) has its own"
        )
    if num_cpus is not None and num_cpus < 1:
        raise ExperimentError(f"--num-cpus must be >= 1 (got {num_cpus})")
    if address:
        _check_reachable(address)
    out = Path(out_dir).resolve()
    if out.exists() and not out.is_dir():
        raise ExperimentError(f"--out {out} is a file; give a directory")
    held = _held_experiment(out)
    if held is not None and held != experiment.as_dict():
        differ = next(k for k in held if held[k] != experiment.as_dict().get(k))
        raise ExperimentError(
            f"{out} holds another experiment (its {differ} differs); give another --out"
        )
    write_yaml(out / "experiment.yaml", experiment.as_dict())
    trials_dir = out / "trials"

    # "local": a new Ray of our own, even where another runs (ray.init would join it).
    ray.init(
        address=address or "local",
        num_cpus=num_cpus,
        include_dashboard=False,
        ignore_reinit_error=True,
        log_to_driver=False,
    )
    try:
        trainable = tune.with_resources(
            tune.with_parameters(_trial, experiment=experiment, trials_dir=str(trials_dir)),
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
    finally:
        ray.shutdown()

    rows = [_result_row(experiment, result) for result in grid]
    rows.sort(key=lambda row: trial_name({k: row[k] for k in experiment.grid}))
    write_results_csv(out / "results.csv", experiment, rows)
    write_summary(out, experiment, rows)
    finished = sum(row["status"] == "finished" for row in rows)
    return {"trials": len(rows), "finished": finished, "rows": rows}


def _check_reachable(address: str) -> None:
    """A one-line error if nothing listens at a Ray address HOST:PORT (Ray itself retries
    for minutes); `auto` and `ray://` addresses are left to Ray."""
    import socket

    if address == "auto" or "://" in address:
        return
    host, _, port = address.rpartition(":")
    try:
        socket.create_connection((host, int(port)), timeout=10).close()
    except ValueError:
        raise ExperimentError(f"--address must be HOST:PORT (got {address!r})") from None
    except OSError as exc:
        raise ExperimentError(
            f"cannot reach a Ray cluster at {address} "
            f"({exc.strerror or exc}); start one with `ray start --head`"
        ) from None


def _held_experiment(out: Path) -> dict | None:
    """The experiment an earlier run wrote into `out` (to be resumed), or None."""
    path = out / "experiment.yaml"
    return read_yaml(path, "experiment record") if path.exists() else None


def _result_row(experiment: Experiment, result) -> dict[str, Any]:
    row = {key: result.config[key] for key in experiment.grid}
    metrics = result.metrics or {}
    if result.error is not None:
        lines = str(result.error).strip().splitlines()
        return {**row, "status": "failed", "error": lines[-1] if lines else "error"}
    if "ratio" not in metrics:
        return {**row, "status": "unfinished", "error": ""}
    return {
        **row,
        "status": "finished",
        "error": "",
        **{k: metrics[k] for k in RESULT_COLUMNS if k in metrics},
    }


def write_results_csv(path: Path, experiment: Experiment, rows: list[dict]) -> None:
    columns = [*experiment.grid, *RESULT_COLUMNS]
    text = io.StringIO()
    writer = csv.DictWriter(text, columns, restval="", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_text(path, text.getvalue().rstrip("\n"))


def summary_cells(experiment: Experiment, rows: list[dict]) -> list[dict[str, Any]]:
    """The finished trials grouped by every grid key but the seed (and the sample): per
    cell, its values, the number of seeds and the mean and s.d. of `SUMMARY_COLUMNS`."""
    keys = [k for k in experiment.grid if k not in (SEED, SAMPLE)]
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        if row["status"] == "finished":
            groups.setdefault(tuple(row[k] for k in keys), []).append(row)
    cells = []
    for values, members in groups.items():
        cell = {**dict(zip(keys, values, strict=True)), "n": len(members)}
        for column in SUMMARY_COLUMNS:
            data = [float(m[column]) for m in members]
            mean = sum(data) / len(data)
            sd = (
                math.sqrt(sum((x - mean) ** 2 for x in data) / (len(data) - 1))
                if len(data) > 1
                else math.nan
            )
            cell[column] = (mean, sd)
        cells.append(cell)
    return cells


def write_summary(out: Path, experiment: Experiment, rows: list[dict]) -> None:
    """summary.md (the table of `summary_cells`, and the failed trials) and summary.png."""
    cells = summary_cells(experiment, rows)
    keys = [k for k in experiment.grid if k not in (SEED, SAMPLE)]
    failed = [row for row in rows if row["status"] == "failed"]
    finished = sum(row["status"] == "finished" for row in rows)
    lines = [
        f"# Experiment `{experiment.source}`",
        "",
        f"Produced by `frogswim experiment --config {experiment.source}`: {len(rows)} "
        f"trials of {experiment.timesteps} timesteps, {finished} finished. "
        "Mean +- s.d. over seeds; `ratio` is the learned stroke's return over the best "
        "constant stroke's (`frogswim evaluate`). One row a trial: `results.csv`.",
        "",
        "| " + " | ".join([*keys, "seeds", *SUMMARY_COLUMNS]) + " |",
        "| " + " | ".join(["---"] * (len(keys) + 1 + len(SUMMARY_COLUMNS))) + " |",
    ]
    for cell in cells:
        stats = [
            f"{m:.4g} +- {s:.2g}" if math.isfinite(s) else f"{m:.4g}"
            for m, s in (cell[c] for c in SUMMARY_COLUMNS)
        ]
        lines.append(
            "| " + " | ".join([*(str(cell[k]) for k in keys), str(cell["n"]), *stats]) + " |"
        )
    if failed:
        lines += ["", "Failed trials:", ""]
        lines += [
            f"- `{trial_name({k: row[k] for k in experiment.grid})}`: {row['error']}"
            for row in failed
        ]
    if cells:
        lines += ["", "![ratio to the grid optimum](summary.png)"]
        _summary_figure(cells, keys, out / "summary.png")
    write_text(out / "summary.md", "\n".join(lines))


def _summary_figure(cells: list[dict], keys: list[str], path: Path) -> None:
    """The ratio to the grid optimum of every cell, mean +- s.d. over seeds."""
    from matplotlib.figure import Figure

    labels = [
        "\n".join(f"{k.rsplit('.', 1)[-1]}={cell[k]}" for k in keys) or "all" for cell in cells
    ]
    means = [cell["ratio"][0] for cell in cells]
    errors = [0.0 if math.isnan(cell["ratio"][1]) else cell["ratio"][1] for cell in cells]
    fig = Figure(figsize=(max(4.0, 1.2 * len(cells)), 3.5), dpi=120)
    ax = fig.add_subplot()
    ax.bar(range(len(cells)), means, yerr=errors, capsize=4, color="tab:blue")
    ax.axhline(1.0, color="black", lw=0.8, ls="--")
    ax.set_xticks(range(len(cells)), labels, fontsize=7)
    ax.set_ylabel("return / grid optimum")
    ax.set_title(
        "Learned stroke against the best constant stroke (mean +- s.d. over seeds)", fontsize=8
    )
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp)
