"""Train PPO (stable-baselines3) on FrogSwim-v0 from an RL Baselines3 Zoo hyperparameter file.

    frogswim train --config ppo_peak_velocity --out runs/peak [--timesteps N] [--seed S]
                   [--resume | --overwrite]

A training config is an RL Zoo hyperparameter file as it is (`run_config`): the `FrogSwim-v0`
block holds `env_kwargs`, `n_envs`, `n_timesteps`, `policy`, `policy_kwargs` and PPO's own
arguments, so `python -m rl_zoo3.train --algo ppo --env FrogSwim-v0 --gym-packages frog_env
--conf-file configs/ppo_peak_velocity.yaml` trains it too; the `frogswim` block holds the
run's settings.

Read top to bottom: config -> run folder (locked from the first look at it to the end) ->
envs -> PPO -> callbacks -> learn -> save. A run folder (`run_folder`) holds `config.yaml`
(the exact config used), `meta.json` (the manifest: versions, what the run wrote),
`checkpoints/`, `evaluations.npz` and `model.zip`, each written whole or not at all
(`frog_env.io`), and `tensorboard/`, the event logs TensorBoard appends to. Nothing is
written before the config, the env and PPO's arguments are checked. A folder holding a run
is kept if it is this run, finished (the same command again does nothing), continued
(`--resume`: the same run, to its target or `--timesteps`), or replaced (`--overwrite`).
A config with `algo: apg` trains by analytic policy gradients (`frog_env.agents.apg`) from
the same config and folder checks, into the same kind of folder (`model.pt` for `model.zip`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from frog_env.config.yaml_files import yaml_text
from frog_env.io import atomic_path, write_text

from .run_config import (
    ENV_ID,
    RUN_DEFAULTS,
    RunConfigError,
    checked_integer,
    config_file,
    load_run_config,
    ppo_arguments,
)
from .run_folder import (
    CONFIG,
    check_same_run,
    checked_out_dir,
    checkpoints,
    held_run,
    latest_checkpoint,
    load_newest,
    load_saved_model,
    previous_evaluations,
    remove_run,
    run_lock,
    write_manifest,
)

__all__ = [
    "ENV_ID",
    "RUN_DEFAULTS",
    "RunConfigError",
    "checkpoints",
    "config_file",
    "latest_checkpoint",
    "load_run_config",
    "ppo_arguments",
    "run_lock",
    "train",
]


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
    # 1. Config: the file's blocks, with the command line's overrides (`given`).
    config, given = load_run_config(config_source), set()
    if timesteps is not None:
        config["n_timesteps"] = checked_integer("timesteps", timesteps, 1)
        given.add("n_timesteps")
    if seed is not None:
        config["seed"] = checked_integer("seed", seed, 0)
        given.add("seed")
    if algo is not None and algo != config["algo"]:
        raise RunConfigError(f"--algo {algo}: the config trains {config['algo']} (its algo)")
    run = checked_out_dir(out_dir)

    # 2. Run folder, locked before it is looked at: a new run, this run kept or continued,
    # or an old one replaced.
    with run_lock(run):
        held = held_run(run)
        if held is not None and not (resume or overwrite):
            return _finished_run(run, held, config, given)
        continuing = resume and held is not None
        if continuing:
            saved = check_same_run(run, config, given)
        if config["algo"] == "apg":  # the same folder, trained by frog_env.agents.apg
            from .apg import train as train_apg

            target = max(saved["n_timesteps"], config["n_timesteps"]) if continuing else None
            return train_apg(
                config, run, held if overwrite else None, target, config_source, progress, callback
            )

        # 3. Envs: the batched FrogSwim-v0 behind SB3's VecEnv interface.
        env, eval_env = _envs(config)

        # 4. PPO: a new one from the config, or the run's newest model of this run.
        import torch
        from stable_baselines3 import PPO

        torch.set_num_threads(config["torch_threads"])
        tensorboard_log = str(run / "tensorboard")
        model = None
        if continuing:
            target = max(saved["n_timesteps"], config["n_timesteps"])  # the run's, or more
            model = load_newest(run, config, target, env, tensorboard_log)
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
            model.set_random_seed(config["seed"] + model.num_timesteps)  # reproducible
        logged = previous_evaluations(run, model.num_timesteps) if continuing else ([], [], [])

        # Everything is checked: now the folder changes (the manifest first, naming the files).
        if overwrite and held is not None:
            remove_run(run, held)
        config_text = yaml_text(config_file(config))
        write_manifest(run, config_text, str(config_source), trained=None)
        write_text(run / CONFIG, config_text)

        # 5. Callbacks: periodic checkpoints and evaluations, each file written whole.
        from .callbacks import AtomicCheckpoints, Evaluations

        n_envs = config["n_envs"]
        callbacks = [
            AtomicCheckpoints(max(1, config["checkpoint_freq"] // n_envs), run / "checkpoints"),
            Evaluations(
                eval_env,
                max(1, config["eval_freq"] // n_envs),
                config["n_eval_episodes"],
                run / "evaluations.npz",
                logged,
            ),
            *([callback] if callback is not None else []),  # e.g. progress to Ray Tune
        ]

        # 6. Learn to the full step count (what is left of it, on --resume), then save.
        _learn(model, config["n_timesteps"] - model.num_timesteps, callbacks, progress)
        with atomic_path(run / "model.zip") as tmp:
            model.save(tmp)
        write_manifest(run, config_text, str(config_source), trained=model.num_timesteps)
    env.close()
    eval_env.close()
    return model


def _finished_run(run: Path, held: dict, config: dict, given: set):
    """The run in `run`, if it is this one and finished (the same command run again keeps
    it); else the one line that says what `--resume` and `--overwrite` would do."""
    wanted = dict(config)
    check_same_run(run, wanted, given | {"n_timesteps"})  # the target is this command's
    trained, target = held.get("trained_timesteps"), wanted["n_timesteps"]
    model_file = run / ("model.pt" if config["algo"] == "apg" else "model.zip")
    if trained != target or not model_file.exists():
        at = "unfinished" if trained is None else f"at {trained} timesteps"
        raise RunConfigError(
            f"{run} holds this run, {at} of {target}: --resume continues it, "
            "--overwrite replaces it"
        )
    if config["algo"] == "apg":
        from .apg import load_policy

        model = load_policy(model_file)[0]
    else:
        model = load_saved_model(model_file)
    if model.num_timesteps != target:
        raise RunConfigError(
            f"{model_file} holds {model.num_timesteps} timesteps, its manifest "
            f"{trained}: --overwrite trains the run again"
        )
    print(
        f"{run} holds this run, trained to {target} timesteps: kept (--overwrite trains it again)"
    )
    return model


def _envs(config: dict):
    """The training envs and the evaluation env, with VecMonitor's episode statistics."""
    from stable_baselines3.common.vec_env import VecMonitor

    from frog_env.env.sb3 import FrogSwimVecEnv

    env_kwargs = config.get("env_kwargs", {})
    try:
        return (
            VecMonitor(FrogSwimVecEnv(config["n_envs"], **env_kwargs)),
            VecMonitor(FrogSwimVecEnv(1, **env_kwargs)),
        )
    except (TypeError, ValueError) as exc:
        raise RunConfigError(f"{ENV_ID}.env_kwargs: {exc}") from None


def _learn(model, remaining: int, callbacks: list, progress: bool) -> None:
    import warnings

    from stable_baselines3.common.callbacks import CallbackList
    from tqdm import TqdmExperimentalWarning

    warnings.filterwarnings("ignore", category=TqdmExperimentalWarning)  # SB3's rich bar
    if remaining > 0:
        model.learn(
            total_timesteps=remaining,
            callback=CallbackList(callbacks),
            progress_bar=progress,
            reset_num_timesteps=model.num_timesteps == 0,
            tb_log_name="ppo",
        )
