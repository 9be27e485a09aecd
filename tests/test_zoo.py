"""The shipped training configs are RL Baselines3 Zoo hyperparameter files as they are:
`rl_zoo3.train` (dummy and subprocess vec envs), `rl_zoo3.enjoy` and `-optimize` run them."""

import argparse
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("rl_zoo3")
from frog_env.agents.train import load_run_config  # noqa: E402
from frog_env.config import shipped_configs  # noqa: E402

CONFIG = shipped_configs()["ppo_peak_velocity"]
ZOO = ["--algo", "ppo", "--env", "FrogSwim-v0", "--gym-packages", "frog_env", "--num-threads", "1"]


def _zoo(module, *args, cwd):
    proc = subprocess.run(
        [sys.executable, "-m", f"rl_zoo3.{module}", *ZOO, *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


def _documented_shim() -> str:
    """The record_video shim as docs/runs.md gives it."""
    docs = (Path(__file__).resolve().parents[1] / "docs" / "runs.md").read_text()
    shim = docs.split("**Videos.**", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    assert "import frog_env" in shim and "rl_zoo3.record_video" in shim
    return shim


def test_the_documented_optimize_command_is_the_one_tested():
    """docs/runs.md's -optimize command keeps one env, as the test below runs it."""
    docs = (Path(__file__).resolve().parents[1] / "docs" / "runs.md").read_text()
    command = docs.split("**Hyperparameter search", 1)[1].split("**Videos.**", 1)[0]
    assert "--hyperparams n_envs:1" in command and "-optimize" in command


@pytest.mark.parametrize("name", [n for n in shipped_configs() if n.startswith("ppo_")])
def test_rl_zoo_builds_each_shipped_config(name, tmp_path, monkeypatch):
    """RL Zoo's own reading of the file: the env, PPO with every key, and the values ours."""
    from rl_zoo3.exp_manager import ExperimentManager

    monkeypatch.chdir(tmp_path)
    path = shipped_configs()[name]
    manager = ExperimentManager(
        argparse.Namespace(), "ppo", "FrogSwim-v0", "logs", config=str(path), seed=0, verbose=0
    )
    model, _ = manager.setup_experiment()
    ours = load_run_config(path)
    assert model.env.num_envs == ours["n_envs"] and model.n_steps == ours["n_steps"]
    assert model.batch_size == ours["batch_size"] and manager.n_timesteps == ours["n_timesteps"]
    assert manager.env_kwargs == ours["env_kwargs"]


@pytest.mark.slow
def test_rl_zoo_train_then_enjoy(tmp_path):
    _zoo(
        "train",
        "--conf-file",
        str(CONFIG),
        "-n",
        "2048",
        "--eval-freq",
        "1024",
        "--eval-episodes",
        "2",
        "--seed",
        "0",
        "-f",
        "logs",
        cwd=tmp_path,
    )
    run = tmp_path / "logs" / "ppo" / "FrogSwim-v0_1"
    from stable_baselines3 import PPO

    model = PPO.load(run / "FrogSwim-v0.zip", device="cpu")
    assert model.num_timesteps == 2048
    logged = np.load(run / "evaluations.npz")
    assert logged["timesteps"].tolist() == [1024, 2048]
    # One-stroke episodes from rest: each return is a peak velocity, below the map's 1.2 m/s.
    assert np.all((logged["results"] > 0) & (logged["results"] < 1.5))
    # enjoy rolls out the saved policy: its deterministic stroke, stepped in the env here.
    env = gym.make("FrogSwim-v0", reward="peak_velocity")
    obs, _ = env.reset(seed=0)
    reward = env.step(model.predict(obs, deterministic=True)[0])[1]
    out = _zoo("enjoy", "-f", "logs", "--exp-id", "1", "--no-render", "-n", "5", cwd=tmp_path)
    assert out.count(f"Episode Reward: {reward:.2f}") == 5
    # record_video through the shim of docs/runs.md (it has no --gym-packages).
    (tmp_path / "record_video.py").write_text(_documented_shim())
    proc = subprocess.run(
        [sys.executable, "record_video.py", *ZOO[:4], "-f", "logs", "--exp-id", "1", "-n", "4"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    videos = list((run / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


@pytest.mark.slow
def test_rl_zoo_subprocess_vec_env(tmp_path):
    _zoo(
        "train",
        "--conf-file",
        str(CONFIG),
        "-n",
        "128",
        "--vec-env",
        "subproc",
        "--hyperparams",
        "n_envs:2",
        "--eval-freq",
        "-1",
        "--seed",
        "0",
        "-f",
        "logs",
        cwd=tmp_path,
    )
    from stable_baselines3 import PPO

    model = PPO.load(tmp_path / "logs" / "ppo" / "FrogSwim-v0_1" / "FrogSwim-v0.zip")
    assert model.num_timesteps == 128 and model.n_envs == 2


@pytest.mark.slow
def test_rl_zoo_optimize_with_optuna_storage(tmp_path):
    import optuna

    storage = f"sqlite:///{tmp_path / 'optuna.db'}"
    _zoo(
        "train",
        "--conf-file",
        str(CONFIG),
        "-n",
        "256",
        "--hyperparams",
        "n_envs:1",
        "-optimize",
        "--n-trials",
        "1",
        "--n-jobs",
        "1",
        "--sampler",
        "random",
        "--pruner",
        "none",
        "--n-evaluations",
        "1",
        "--eval-episodes",
        "2",
        "--storage",
        storage,
        "--study-name",
        "frog",
        "--seed",
        "0",
        "-f",
        "logs",
        cwd=tmp_path,
    )
    trials = optuna.load_study(study_name="frog", storage=storage).trials
    assert len(trials) == 1 and trials[0].state == optuna.trial.TrialState.COMPLETE
    # One-stroke episodes from rest: the return is a peak velocity, below the map maximum.
    assert 0 < trials[0].value < 1.5
    assert Path(tmp_path / "logs").exists()
