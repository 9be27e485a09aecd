"""APG (frog_env.agents.apg): configs checked as PPO's are, the run folder of a PPO run,
`frogswim evaluate` on it, a reproducible resume, and a return that rises."""

import json

import numpy as np
import pytest
import yaml

torch = pytest.importorskip("torch")

import frog_env  # noqa: E402
from frog_env.agents.apg import checkpoints, load_policy  # noqa: E402
from frog_env.agents.train import RunConfigError, load_run_config  # noqa: E402
from frog_env.cli import main  # noqa: E402

torch.set_num_threads(1)
TINY = {
    "env_kwargs": {"reward": "peak_velocity"},
    "n_envs": 1,
    "n_timesteps": 12,
    "policy_kwargs": {"net_arch": [16]},
    "learning_rate": 1.0e-2,
}
TINY_RUN = {"algo": "apg", "eval_freq": 4, "n_eval_episodes": 1, "checkpoint_freq": 6}


def write_config(path, changes=None, run=None):
    path.write_text(
        yaml.safe_dump(
            {"FrogSwim-v0": {**TINY, **(changes or {})}, "frogswim": {**TINY_RUN, **(run or {})}}
        )
    )
    return path


def test_apg_configs_are_checked(tmp_path):
    config = load_run_config(write_config(tmp_path / "ok.yaml"))
    assert config["algo"] == "apg" and config["max_grad_norm"] == 1.0  # a default filled in
    for changes, run, message in (
        ({"n_steps": 32}, None, r"unknown key\(s\) n_steps .* APG argument"),
        ({"learning_rate": "fast"}, None, "learning_rate must be a finite number"),
        (None, {"algo": "sac"}, "algo must be one of ppo, apg"),
    ):
        with pytest.raises(RunConfigError, match=message):
            load_run_config(write_config(tmp_path / "bad.yaml", changes, run))
    for name in ("apg_peak_velocity", "apg_sprint", "apg_rhythm"):
        assert load_run_config(f"frog_env/configs/{name}.yaml")["algo"] == "apg"


def test_algo_flag_must_match_the_config(tmp_path, capsys):
    config = write_config(tmp_path / "apg.yaml")
    assert main(["train", "--config", str(config), "--algo", "ppo", "--out", str(tmp_path)]) == 2
    assert "the config trains apg" in capsys.readouterr().err


def test_a_run_folder_as_ppo_runs_have_and_a_reproducible_resume(tmp_path, capsys):
    config = write_config(tmp_path / "apg.yaml")
    run, whole = tmp_path / "run", tmp_path / "whole"
    assert main(["train", "--config", str(config), "--out", str(whole), "--quiet"]) == 0
    assert main(["train", "--config", str(config), "--out", str(run), "--timesteps", "6"]) == 0
    resume = ["--resume", "--timesteps", "12"]
    assert main(["train", "--config", str(config), "--out", str(run), *resume]) == 0
    for name in ("config.yaml", "meta.json", "evaluations.npz", "model.pt", "tensorboard"):
        assert (run / name).exists(), name
    assert [p.name for p in checkpoints(run)] == ["apg_12_steps.pt", "apg_6_steps.pt"]
    with np.load(run / "evaluations.npz") as logged:  # EvalCallback's layout
        assert logged["timesteps"].tolist() == [4, 8, 12]
        assert logged["results"].shape == logged["ep_lengths"].shape == (3, 1)
    resumed, whole_policy = load_policy(run / "model.pt")[0], load_policy(whole / "model.pt")[0]
    for a, b in zip(resumed.parameters(), whole_policy.parameters(), strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=0)  # the resume repeats the run
    capsys.readouterr()
    assert main(["evaluate", str(run), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["algo"] == "apg"
    env_return = float(np.load(run / "evaluations.npz")["results"][-1, 0])
    assert result["learned"]["reward"] == pytest.approx(env_return, rel=1e-6)
    assert "learned (APG, deterministic)" in (run / "evaluation.md").read_text()


@pytest.mark.slow
def test_a_finished_run_is_kept_and_overwrite_removes_only_its_files(tmp_path, capsys):
    """The same command again keeps a finished APG run (as a PPO run's); --overwrite
    deletes what the manifest names, APG's checkpoints among them, and nothing else."""
    config = write_config(tmp_path / "apg.yaml", {"n_timesteps": 6})
    run = tmp_path / "run"
    assert main(["train", "--config", str(config), "--out", str(run), "--quiet"]) == 0
    trained = (run / "model.pt").stat().st_mtime_ns
    assert main(["train", "--config", str(config), "--out", str(run), "--quiet"]) == 0
    assert "holds this run, trained to 6 timesteps: kept" in capsys.readouterr().out
    assert (run / "model.pt").stat().st_mtime_ns == trained
    assert json.loads((run / "meta.json").read_text())["trained_timesteps"] == 6
    (run / "checkpoints" / "notes.txt").write_text("mine")
    changed = write_config(tmp_path / "apg2.yaml", {"n_timesteps": 4})
    assert main(["train", "--config", str(changed), "--out", str(run), "--quiet"]) == 2
    assert "--overwrite replaces it" in capsys.readouterr().err
    overwrite = ["--overwrite", "--quiet"]
    assert main(["train", "--config", str(changed), "--out", str(run), *overwrite]) == 0
    assert [p.name for p in checkpoints(run)] == []  # 4 steps: no checkpoint (every 6)
    assert (run / "checkpoints" / "notes.txt").read_text() == "mine"
    assert load_policy(run / "model.pt")[0].num_timesteps == 4


def test_a_damaged_model_is_named(tmp_path):
    (tmp_path / "model.pt").write_bytes(b"not a torch file")
    with pytest.raises(RunConfigError, match=r"model.pt is damaged"):
        load_policy(tmp_path / "model.pt")


@pytest.mark.slow
def test_the_return_rises_to_near_the_best_stroke(tmp_path):
    """Peak velocity, one stroke from rest: 40 updates of one stroke each bring the policy's
    stroke within 2 % of the grid optimum (its variant's reward_threshold, 0.98 of the
    exhaustive grid's best, recomputed from the model in tests/test_first_hour.py)."""
    config = write_config(
        tmp_path / "apg.yaml", {"n_timesteps": 40, "learning_rate": "lin_3.0e-2"}, {"eval_freq": 40}
    )
    assert main(["train", "--config", str(config), "--out", str(tmp_path / "run"), "--quiet"]) == 0
    with np.load(tmp_path / "run" / "evaluations.npz") as logged:
        assert logged["results"][-1, 0] >= frog_env.REWARD_THRESHOLDS["peak_velocity"]
