"""PPO training, resume, evaluation and the scripted baselines (frog_env.agents)."""

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

from frog_env.agents.policies import (
    StrokePolicy,
    grid_search,
    paper_policies,
    random_search,
    rollout_return,
)
from frog_env.agents.run_config import RunConfigError, load_run_config
from frog_env.agents.run_folder import checkpoints, latest_checkpoint
from frog_env.cli import main

TINY = {
    "env_kwargs": {"reward": "peak_velocity"},
    "n_envs": 4,
    "n_timesteps": 256,
    "policy": "MlpPolicy",
    "policy_kwargs": {"net_arch": [16]},
    "n_steps": 32,
    "batch_size": 64,
    "n_epochs": 2,
}
TINY_RUN = {
    "seed": 0,
    "eval_freq": 128,
    "n_eval_episodes": 2,
    "checkpoint_freq": 128,
    "torch_threads": 1,
}


def _write_config(path, run=None, **changes):
    path.write_text(
        yaml.safe_dump(
            {"FrogSwim-v0": {**TINY, **changes}, "frogswim": {**TINY_RUN, **(run or {})}}
        )
    )
    return path


def test_shipped_configs_are_valid():
    from pathlib import Path

    configs = Path(__file__).resolve().parents[1] / "configs"
    for name in ("ppo_peak_velocity", "ppo_glide_velocity", "ppo_efficiency", "ppo_sprint"):
        config = load_run_config(configs / f"{name}.yaml")
        gym.make("FrogSwim-v0", **config["env_kwargs"])  # the env accepts its kwargs
        assert config["n_timesteps"] % (config["n_envs"] * config["n_steps"]) == 0


@pytest.mark.slow
def test_tiny_training_run_is_evaluated(tmp_path, capsys):
    config = _write_config(tmp_path / "tiny.yaml")
    run = tmp_path / "run"
    assert main(["train", "--config", str(config), "--out", str(run)]) == 0
    for name in ("model.zip", "config.yaml", "meta.json", "evaluations.npz"):
        assert (run / name).exists(), name
    assert latest_checkpoint(run) is not None and any((run / "tensorboard").iterdir())
    capsys.readouterr()
    assert main(["evaluate", str(run), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    for key in ("learned", "optimum"):
        assert set(result[key]) >= {"trans", "rot", "phase", "reward"}
        assert 0 <= result[key]["trans"] <= 0.8 and 0 <= result[key]["rot"] <= 60
    assert result["ratio"] == pytest.approx(
        result["learned"]["reward"] / result["optimum"]["reward"]
    )
    # Gradient ascent on the torch twin is not confined to the grid: it reaches the optimum.
    assert result["gradient_optimum"]["reward"] >= 0.999 * result["optimum"]["reward"]
    # The learned stroke's reward is the env's for that stroke (physical units round-trip).
    env = gym.make("FrogSwim-v0")
    env.reset(seed=0)
    action = env.unwrapped.stroke_to_action(
        result["learned"]["trans"], result["learned"]["rot"], result["learned"]["phase"]
    )
    assert env.step(action)[1] == pytest.approx(result["learned"]["reward"], rel=1e-5)
    assert (
        len(result["frogs"]) == 4
        and (run / "evaluation.md").exists()
        and (run / "strokes_map.png").exists()
    )


def test_grid_optimum_matches_a_direct_simulate_search(model):
    env = gym.make("FrogSwim-v0", reward="glide_velocity")
    best = grid_search(env, 9, 9, 5)
    trans, rot, phase = np.meshgrid(
        np.linspace(0, 0.8, 9), np.linspace(0, 60, 9), np.linspace(-0.5, 0.5, 5), indexing="ij"
    )
    res = model.simulate(trans, rot, phase, series=False, work=False)
    i = np.unravel_index(np.argmax(res.glide_velocity), trans.shape)
    assert best["reward"] == res.glide_velocity[i]
    assert (best["trans"], best["rot"], best["phase"]) == (trans[i], rot[i], phase[i])
    # Random search cannot beat the grid by much, nor the fixed optimum's rollout differ from it.
    assert random_search(env, samples=300)["reward"] <= best["reward"] * 1.01
    ret, _ = rollout_return(env, StrokePolicy(env, best["trans"], best["rot"], best["phase"]))
    assert ret == pytest.approx(best["reward"], rel=1e-6)


def test_paper_policies_have_the_sb3_interface(model):
    env = gym.make("FrogSwim-v0")
    policies = paper_policies(env)
    assert set(policies) == {"pure_rotation", "half_both", "pure_translation", "both_maximal"}
    obs, _ = env.reset(seed=0)
    action, state = policies["both_maximal"].predict(obs)
    np.testing.assert_allclose(action, [1, 1, 0]) and state is None
    _, reward, *_ = env.step(action)
    assert reward == model.simulate(0.8, 60.0).peak_velocity


def test_sprint_returns_of_constant_strokes(model):
    """episode_returns repeats the env's own bookkeeping: equal to stepping the env."""
    env = gym.make("FrogSwim-v0", reward="target_speed", strokes=4, glide_duration=0.1)
    batched = env.unwrapped.episode_returns(np.array([0.3, 0.8]), np.array([20.0, 60.0]), 0.1)
    for j, (t, r) in enumerate([(0.3, 20.0), (0.8, 60.0)]):
        ret, strokes = rollout_return(env, StrokePolicy(env, t, r, 0.1))
        assert len(strokes) == 4 and ret == pytest.approx(batched[j], rel=1e-6)


@pytest.mark.slow
def test_resume_after_a_killed_run_reaches_the_full_step_count(tmp_path):
    from stable_baselines3 import PPO

    config = _write_config(tmp_path / "tiny.yaml", n_timesteps=4096, run={"checkpoint_freq": 256})
    run = tmp_path / "run"
    cmd = [
        sys.executable,
        "-m",
        "frog_env.cli",
        "train",
        "--config",
        str(config),
        "--out",
        str(run),
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and (latest_checkpoint(run) is None or proc.poll() is not None):
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (run / "model.zip").exists(), "the run finished before it could be killed"
    checkpoint = latest_checkpoint(run)
    assert checkpoint is not None
    for path in checkpoints(run):  # every model file under its name is whole
        PPO.load(path, device="cpu")
    assert main(["train", "--config", str(config), "--out", str(run), "--resume"]) == 0
    assert PPO.load(run / "model.zip", device="cpu").num_timesteps == 4096


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(learning_rat=1e-3), "unknown key(s) learning_rat"),
        (dict(n_envs=0), "n_envs must be an integer >= 1 (got 0)"),
        (dict(n_timesteps="many"), "n_timesteps must be an integer >= 1 (got 'many')"),
    ],
)
def test_bad_training_configs(tmp_path, changes, message):
    with pytest.raises(RunConfigError) as err:
        load_run_config(_write_config(tmp_path / "bad.yaml", **changes))
    assert message in str(err.value)


def test_bad_config_layout_and_missing_run(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"Swimmer-v5": TINY}))
    with pytest.raises(RunConfigError, match="holds a 'FrogSwim-v0' block"):
        load_run_config(path)
    path.write_text(
        yaml.safe_dump({"FrogSwim-v0": {k: v for k, v in TINY.items() if k != "policy"}})
    )
    with pytest.raises(RunConfigError, match="missing key"):
        load_run_config(path)
    assert main(["evaluate", str(tmp_path / "nothing")]) == 2
    assert "nothing: no such folder" in capsys.readouterr().err


def _snapshot(folder):
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """A tiny run of 256 timesteps: checkpoints and evaluations at 128 and 256."""
    from frog_env.agents.train import train

    root = tmp_path_factory.mktemp("finished")
    config = _write_config(root / "tiny.yaml")
    train(config, root / "run", progress=False)
    return config, root / "run"


@pytest.fixture
def run_copy(finished_run, tmp_path):
    config, run = finished_run
    shutil.copytree(run, tmp_path / "run")
    return config, tmp_path / "run"


def _one_line_error(capsys, *parts):
    err = capsys.readouterr().err
    assert err.startswith("frogswim: error: ") and err.count("\n") == 1, err
    for part in parts:
        assert part in err, err
    return err


def test_a_folder_holding_another_run_is_not_reused(run_copy, capsys):
    config, run = run_copy
    before = _snapshot(run)
    assert main(["train", "--config", str(config), "--seed", "5", "--out", str(run)]) == 2
    _one_line_error(capsys, f"{run} holds another run: seed is 0 there, 5 here", "--overwrite")
    assert _snapshot(run) == before
    argv = ["--seed", "5", "--timesteps", "128", "--overwrite", "--out", str(run)]
    assert main(["train", "--config", str(config), *argv]) == 0
    assert load_run_config(run / "config.yaml")["seed"] == 5
    assert [p.name for p in (run / "checkpoints").iterdir()] == ["ppo_128_steps.zip"]
    assert np.load(run / "evaluations.npz")["timesteps"].tolist() == [128]
    assert not (run / "evaluation.md").exists()  # nothing of the old run is mixed in


def test_the_same_command_again_keeps_the_finished_run(run_copy, capsys):
    """Running the same `frogswim train` twice (the Quickstart): the second finds this run
    finished and keeps it, untouched; one still short of its target is left to --resume."""
    config, run = run_copy
    before = _snapshot(run)
    assert main(["train", "--config", str(config), "--out", str(run)]) == 0
    out = capsys.readouterr().out
    assert f"{run} holds this run, trained to 256 timesteps: kept" in out
    assert "trained 256 timesteps" in out
    after = _snapshot(run)
    assert after.pop(Path("learning_curve.png"))  # the command's plot of the evaluations
    assert after == before
    assert main(["train", "--config", str(config), "--timesteps", "384", "--out", str(run)]) == 2
    _one_line_error(capsys, "holds this run, at 256 timesteps of 384: --resume continues it")


def test_overwrite_deletes_only_what_the_run_recorded(run_copy):
    """Other tools' files in a run folder survive --overwrite; only the run's are replaced."""
    config, run = run_copy
    (run / "checkpoints" / "weights.ckpt").write_text("another tool's")
    (run / "tensorboard" / "notes.txt").write_text("mine")
    (run / "evaluation.md").write_text("the old run's evaluation")
    (run / "notes.md").write_text("mine")
    argv = ["--timesteps", "128", "--overwrite", "--out", str(run)]
    assert main(["train", "--config", str(config), *argv]) == 0
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == [
        "ppo_128_steps.zip",
        "weights.ckpt",
    ]
    assert sorted(p.name for p in (run / "tensorboard").iterdir()) == ["notes.txt", "ppo_1"]
    assert (run / "notes.md").read_text() == "mine" and not (run / "evaluation.md").exists()


def test_a_folder_of_another_tools_files_is_refused_even_with_overwrite(tmp_path, capsys):
    config = _write_config(tmp_path / "tiny.yaml")
    project = tmp_path / "project"
    (project / "checkpoints").mkdir(parents=True)
    (project / "checkpoints" / "weights.pt").write_text("not ours")
    (project / "model.zip").write_text("not ours")
    before = _snapshot(project)
    for flag in ([], ["--overwrite"], ["--resume"]):
        assert main(["train", "--config", str(config), "--out", str(project), *flag]) == 2
        _one_line_error(capsys, "holds checkpoints, model.zip but no meta.json of a frogswim run")
    (project / "experiment.yaml").write_text("base: ppo_sprint\n")
    assert main(["train", "--config", str(config), "--out", str(project), "--overwrite"]) == 2
    _one_line_error(capsys, "holds an experiment (experiment.yaml)")
    assert _snapshot(project) == {**before, Path("experiment.yaml"): b"base: ppo_sprint\n"}


@pytest.mark.parametrize("out", ["", "/", "HOME"])
def test_out_must_be_a_folder_of_its_own(tmp_path, capsys, out):
    config = _write_config(tmp_path / "tiny.yaml")
    out = str(Path.home()) if out == "HOME" else out
    listing = sorted(Path(out or ".").iterdir())
    assert main(["train", "--config", str(config), "--out", out, "--overwrite"]) == 2
    _one_line_error(capsys, "--out")
    assert sorted(Path(out or ".").iterdir()) == listing


def _edit_data(path, **changes):
    """Rewrite keys of the `data` entry of an SB3 model file."""
    import io
    import zipfile

    with zipfile.ZipFile(path) as zf:
        entries = {info.filename: zf.read(info) for info in zf.infolist()}
    data = json.loads(entries["data"])
    data.update(changes)
    entries["data"] = json.dumps(data).encode()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as zf:
        for name, content in entries.items():
            zf.writestr(name, content)
    path.write_bytes(buffer.getvalue())


def test_evaluate_refuses_damaged_run_files_naming_them(run_copy, capsys):
    import io
    import zipfile

    _, run = run_copy
    model, config_text = (run / "model.zip").read_bytes(), (run / "config.yaml").read_text()
    (run / "model.zip").write_bytes(model[: len(model) // 2])
    assert main(["evaluate", str(run)]) == 2
    _one_line_error(capsys, f"{run / 'model.zip'} is damaged")
    buffer = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(model)) as src, zipfile.ZipFile(buffer, "w") as dst:
        for item in src.infolist():
            dst.writestr(item, b"junk" if item.filename == "policy.pth" else src.read(item))
    (run / "model.zip").write_bytes(buffer.getvalue())
    assert main(["evaluate", str(run)]) == 2
    _one_line_error(capsys, f"{run / 'model.zip'} is damaged")
    (run / "model.zip").write_bytes(model)
    # Truncated, config.yaml still reads as YAML, and would evaluate under defaults.
    (run / "config.yaml").write_text(config_text[: config_text.index("frogswim:")])
    assert main(["evaluate", str(run)]) == 2
    err = _one_line_error(capsys, f"{run / 'config.yaml'} is damaged", "restore it")
    assert "--overwrite" not in err  # it does not advise deleting the user's run
    assert main(["train", "--config", str(run / "tiny.yaml"), "--resume", "--out", str(run)]) == 2


def test_resume_skips_a_model_of_another_run(run_copy, capsys):
    """model.zip holding an impossible step count, or a checkpoint whose step count is past
    the run's target or whose PPO arguments differ, is not this run's."""
    from stable_baselines3 import PPO

    config, run = run_copy
    _edit_data(run / "model.zip", num_timesteps=-5)
    _edit_data(run / "checkpoints" / "ppo_256_steps.zip", n_steps=64)
    argv = ["--resume", "--timesteps", "384", "--out", str(run)]
    assert main(["train", "--config", str(config), *argv]) == 0
    err = capsys.readouterr().err
    assert err.startswith("frogswim: warning: 2 newer file(s) skipped (model.zip: not this run's")
    assert "holds -5 timesteps" in err and err.endswith("ppo_128_steps.zip\n")
    assert PPO.load(run / "model.zip", device="cpu").num_timesteps == 384
    (run / "model.zip").rename(run / "checkpoints" / "ppo_99999999_steps.zip")
    for path in (run / "checkpoints").glob("ppo_*[0-9]_steps.zip"):
        if path.name != "ppo_99999999_steps.zip":
            path.unlink()
    assert main(["train", "--config", str(config), *argv]) == 2
    _one_line_error(capsys, "no readable checkpoint of this run", "99999999 timesteps, past")


@pytest.mark.parametrize("flag", ["--resume", "--overwrite"])
def test_a_failed_train_leaves_the_folder_as_it_was(run_copy, tmp_path, capsys, flag):
    config, run = run_copy
    before = _snapshot(run)
    bad = _write_config(tmp_path / "bad.yaml", env_kwargs={"reward": "no_such_reward"})
    assert main(["train", "--config", str(bad), flag, "--out", str(run)]) == 2
    _one_line_error(capsys, "no_such_reward")
    assert _snapshot(run) == before


@pytest.mark.parametrize(
    "argv, changes, message",
    [
        (["--seed", "5"], {}, "seed is 0 there, 5 here"),
        ([], {"n_steps": 64}, "n_steps is 32 there, 64 here"),
        ([], {"env_kwargs": {"reward": "glide_velocity"}}, "env_kwargs is"),
    ],
)
def test_resume_continues_only_the_same_run(run_copy, tmp_path, capsys, argv, changes, message):
    config, run = run_copy
    before = _snapshot(run)
    other = _write_config(tmp_path / "other.yaml", **changes)
    assert main(["train", "--config", str(other), "--resume", "--out", str(run), *argv]) == 2
    _one_line_error(capsys, f"{run} holds another run", message)
    assert _snapshot(run) == before


def test_resume_needs_the_same_versions(run_copy, capsys):
    config, run = run_copy
    meta = json.loads((run / "meta.json").read_text())
    (run / "meta.json").write_text(json.dumps({**meta, "stable_baselines3": "1.0.0"}))
    assert main(["train", "--config", str(config), "--resume", "--out", str(run)]) == 2
    _one_line_error(capsys, "trained with stable_baselines3 1.0.0", "needs the same versions")


def test_resume_falls_back_past_a_corrupt_checkpoint_and_keeps_evaluations(run_copy, capsys):
    from stable_baselines3 import PPO

    config, run = run_copy
    (run / "model.zip").unlink()  # as if killed after the last checkpoint
    newest = run / "checkpoints" / "ppo_256_steps.zip"
    newest.write_bytes(newest.read_bytes()[:1000])
    assert (
        main(
            ["train", "--config", str(config), "--resume", "--timesteps", "384", "--out", str(run)]
        )
        == 0
    )
    err = capsys.readouterr().err
    assert err.startswith("frogswim: warning: 1 newer file(s) skipped (ppo_256_steps.zip: ")
    assert err.endswith(f"resuming from {run / 'checkpoints' / 'ppo_128_steps.zip'}\n")
    assert err.count("\n") == 1
    assert PPO.load(run / "model.zip", device="cpu").num_timesteps == 384
    # The evaluation at 128 is kept; those after the checkpoint resumed from are redone.
    assert np.load(run / "evaluations.npz")["timesteps"].tolist() == [128, 256, 384]
    assert load_run_config(run / "config.yaml")["n_timesteps"] == 384


def test_resume_of_a_finished_run_trains_on_to_the_new_target(run_copy):
    from frog_env.agents.train import train

    config, run = run_copy
    assert train(config, run, timesteps=384, resume=True, progress=False).num_timesteps == 384
    assert np.load(run / "evaluations.npz")["timesteps"].tolist() == [128, 256, 384]


def test_resume_without_a_readable_checkpoint_is_one_line(run_copy, capsys):
    config, run = run_copy
    (run / "model.zip").unlink()
    for path in (run / "checkpoints").iterdir():
        path.write_bytes(b"PK\x03\x04 truncated")
    assert main(["train", "--config", str(config), "--resume", "--out", str(run)]) == 2
    _one_line_error(capsys, "no readable checkpoint", "--overwrite starts the run again")


@pytest.mark.parametrize(
    "text, message",
    [
        ("FrogSwim-v0: [unclosed\n", "bad.yaml:2:1: invalid YAML"),
        ("FrogSwim-v0:\n", "FrogSwim-v0 must be a mapping with n_envs, n_timesteps, policy"),
        (
            "FrogSwim-v0:\n  n_envs: 2\n  n_envs: 4\n",
            "bad.yaml:3:3: invalid YAML: duplicate key 'n_envs'",
        ),
        (
            "FrogSwim-v0:\n  env_kwargs: 3\n  n_envs: 2\n  n_timesteps: 64\n  policy: MlpPolicy\n",
            "FrogSwim-v0.env_kwargs must be a mapping (got 3)",
        ),
        (
            "FrogSwim-v0:\n  n_envs: 2\n  n_timesteps: 64\n  policy: MlpPolicy\n  gamma: high\n",
            "FrogSwim-v0.gamma must be a finite number (got 'high')",
        ),
        (
            "FrogSwim-v0:\n  n_envs: 2\n  n_timesteps: 64\n  policy: MlpPolicy\n  n_steps: 8.5\n",
            "FrogSwim-v0.n_steps must be an integer (got 8.5)",
        ),
        (
            "FrogSwim-v0:\n  n_envs: 2\n  n_timesteps: 64\n  policy: MlpPolicy\n"
            "frogswim:\n  seed: x\n",
            "frogswim.seed must be an integer >= 0 (got 'x')",
        ),
        (
            "FrogSwim-v0:\n  n_envs: 2\n  n_timesteps: 64\n  policy: MlpPolicy\n  seed: 3\n",
            "unknown key(s) seed in FrogSwim-v0",
        ),
        ("- FrogSwim-v0\n", "holds a 'FrogSwim-v0' block (got list)"),
    ],
)
def test_training_config_errors_are_one_line_naming_file_and_key(tmp_path, capsys, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert main(["train", "--config", str(path), "--out", str(tmp_path / "run")]) == 2
    _one_line_error(capsys, str(path), message)
    assert not (tmp_path / "run").exists()


def test_numbers_and_defaults_of_a_training_config(tmp_path):
    from frog_env.agents.train import RUN_DEFAULTS, ppo_arguments

    path = tmp_path / "zoo.yaml"
    path.write_text(
        "FrogSwim-v0:\n  n_envs: 2\n  n_timesteps: !!float 1e3\n  policy: MlpPolicy\n"
        "  learning_rate: 3e-4\n  clip_range: 2e-1\n"
    )
    config = load_run_config(path)
    assert config["learning_rate"] == 3e-4 and config["clip_range"] == 0.2  # YAML 1.1 strings
    assert config["n_timesteps"] == 1000 and type(config["n_timesteps"]) is int
    assert {k: config[k] for k in RUN_DEFAULTS} == RUN_DEFAULTS and config["seed"] == 0
    assert ppo_arguments(config) == {"learning_rate": 3e-4, "clip_range": 0.2}


def test_shipped_config_by_name_from_any_folder_and_the_same_command_twice(
    tmp_path, monkeypatch, capsys
):
    """The Quickstart's `frogswim train --config ppo_peak_velocity --out ...` (shorter), from
    any folder, run twice: the second run keeps the first's finished run, untouched."""
    from frog_env.config import shipped_configs

    monkeypatch.chdir(tmp_path)
    assert main(["configs"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == list(shipped_configs())
    assert all(len(line.split()) > 3 for line in lines)  # each with what it is
    command = ["train", "--config", "ppo_peak_velocity", "--timesteps", "512", "--out", "run"]
    assert main(command) == 0
    assert load_run_config(tmp_path / "run" / "config.yaml") == {
        **load_run_config(shipped_configs()["ppo_peak_velocity"]),
        "n_timesteps": 512,
    }
    before = _snapshot(tmp_path / "run")
    capsys.readouterr()
    assert main(command) == 0
    assert "holds this run, trained to 512 timesteps: kept" in capsys.readouterr().out
    assert _snapshot(tmp_path / "run") == before  # the learning curve drawn again, alike


def test_resume_of_a_folder_without_a_run_starts_it(tmp_path):
    from frog_env.agents.train import train

    config = _write_config(tmp_path / "tiny.yaml", n_timesteps=128)
    assert train(config, tmp_path / "new", resume=True, progress=False).num_timesteps == 128
    assert load_run_config(tmp_path / "new" / "config.yaml") == load_run_config(config)


@pytest.mark.parametrize("damage", ["junk", "truncated"])
def test_resume_with_unreadable_evaluations_is_one_line_and_changes_nothing(
    run_copy, capsys, damage
):
    config, run = run_copy
    path = run / "evaluations.npz"
    path.write_bytes(b"not an npz" if damage == "junk" else path.read_bytes()[:300])
    before = _snapshot(run)
    assert (
        main(
            ["train", "--config", str(config), "--resume", "--timesteps", "384", "--out", str(run)]
        )
        == 2
    )
    _one_line_error(capsys, "evaluations.npz is unreadable")
    assert _snapshot(run) == before


def test_resume_to_fewer_timesteps_than_trained_is_refused(run_copy, capsys):
    config, run = run_copy
    before = _snapshot(run)
    assert (
        main(
            ["train", "--config", str(config), "--resume", "--timesteps", "128", "--out", str(run)]
        )
        == 2
    )
    _one_line_error(capsys, "is at 256 timesteps already, past the target 128")
    assert _snapshot(run) == before


def test_a_second_train_into_a_running_run_is_refused(run_copy, capsys):
    from frog_env.agents.train import run_lock

    config, run = run_copy
    before = _snapshot(run)
    with run_lock(run):  # as a running `frogswim train` holds it
        assert (
            main(
                [
                    "train",
                    "--config",
                    str(config),
                    "--resume",
                    "--timesteps",
                    "384",
                    "--out",
                    str(run),
                ]
            )
            == 2
        )
    _one_line_error(capsys, "another frogswim train is running in it")
    assert _snapshot(run) == before


def test_rl_zoo_linear_schedules(tmp_path):
    """RL Zoo's `lin_<start>`: start * progress_remaining (rl_zoo3.utils.SimpleLinearSchedule)."""
    from frog_env.agents.train import ppo_arguments

    path = tmp_path / "zoo.yaml"
    path.write_text(
        "FrogSwim-v0:\n  n_envs: 2\n  n_timesteps: 64\n  policy: MlpPolicy\n"
        "  learning_rate: lin_1e-3\n  clip_range: lin_0.2\n"
    )
    arguments = ppo_arguments(load_run_config(path))
    assert arguments["learning_rate"](1.0) == 1e-3 and arguments["learning_rate"](0.25) == 2.5e-4
    assert arguments["clip_range"](0.5) == pytest.approx(0.1)
    path.write_text(
        "FrogSwim-v0:\n  n_envs: 2\n  n_timesteps: 64\n  policy: MlpPolicy\n  gamma: lin_0.99\n"
    )
    with pytest.raises(RunConfigError, match=r"gamma must be a finite number \(got 'lin_0.99'\)"):
        load_run_config(path)


def test_a_train_started_while_another_is_slow_to_start_is_refused(tmp_path, monkeypatch, capsys):
    """B takes the folder's lock, then is slow to start (a stall injected where it builds its
    envs: a cold compile, a loaded machine); A, the same command without --seed, is refused
    meanwhile, and B's run is the folder's alone."""
    import threading

    from frog_env.agents import train as train_module

    config = _write_config(tmp_path / "tiny.yaml", n_timesteps=128)
    run = tmp_path / "D"
    stalled, go_on, real = threading.Event(), threading.Event(), train_module._envs

    def slow_envs(cfg):
        stalled.set()
        assert go_on.wait(60)
        return real(cfg)

    monkeypatch.setattr(train_module, "_envs", slow_envs)
    b = threading.Thread(
        target=train_module.train, args=(config, run), kwargs=dict(seed=7, progress=False)
    )
    b.start()
    try:
        assert stalled.wait(60)
        monkeypatch.setattr(train_module, "_envs", real)
        assert main(["train", "--config", str(config), "--out", str(run)]) == 2
        _one_line_error(capsys, f"{run}: another frogswim train is running in it")
    finally:
        go_on.set()
        b.join(120)
    assert load_run_config(run / "config.yaml")["seed"] == 7
    assert [p.name for p in (run / "tensorboard").iterdir()] == ["ppo_1"]


def test_resume_takes_the_seed_the_command_does_not_give_from_the_run(tmp_path):
    """`--seed 3`, then `--resume` without it: the run's seed 3, not the file's 0."""
    from stable_baselines3 import PPO

    config = _write_config(tmp_path / "tiny.yaml", n_timesteps=128)
    run = tmp_path / "run"
    assert main(["train", "--config", str(config), "--seed", "3", "--out", str(run)]) == 0
    argv = ["--resume", "--timesteps", "256", "--out", str(run)]
    assert main(["train", "--config", str(config), *argv]) == 0
    assert load_run_config(run / "config.yaml")["seed"] == 3
    assert PPO.load(run / "model.zip", device="cpu").num_timesteps == 256
    assert main(["train", "--config", str(config), "--seed", "4", *argv]) == 2  # given: compared
