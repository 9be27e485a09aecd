"""`frogswim experiment`: a grid of training runs on a local Ray (needs .[experiments])."""

import contextlib
import csv
import json
import os
import statistics

import pytest
import yaml

from frog_env.cli import build_parser, main

experiment = pytest.importorskip("frog_env.agents.experiment")
pytest.importorskip("ray")
from frog_env.agents.experiment_results import SUMMARY_COLUMNS, summary_cells  # noqa: E402

TINY = {
    "base": "ppo_peak_velocity",
    "timesteps": 512,
    "grid": {"env_kwargs.reward": ["peak_velocity", "glide_velocity"]},
}


def _write(path, data):
    path.write_text(yaml.safe_dump(data))
    return path


def _rows(out):
    with open(out / "results.csv") as fh:
        return {row["env_kwargs.reward"]: row for row in csv.DictReader(fh)}


@pytest.mark.slow
def test_a_failed_trial_is_recorded_the_others_go_on_and_a_rerun_resumes(tmp_path):
    spec = _write(tmp_path / "tiny.yaml", TINY)
    out = tmp_path / "out"
    # The glide trial's run folder is taken by a file: `frogswim train` refuses it.
    blocked = out / "trials" / "env_kwargs.reward=glide_velocity"
    blocked.parent.mkdir(parents=True)
    blocked.write_text("not a run folder")

    assert main(["experiment", "--config", str(spec), "--out", str(out), "--num-cpus", "2"]) == 0
    rows = _rows(out)
    assert rows["glide_velocity"]["status"] == "failed"
    assert "is a file" in rows["glide_velocity"]["error"]
    done = rows["peak_velocity"]
    assert done["status"] == "finished" and done["error"] == ""
    run = out / "trials" / "env_kwargs.reward=peak_velocity"
    saved = yaml.safe_load((run / "config.yaml").read_text())  # what `frogswim train` writes
    assert saved["FrogSwim-v0"]["n_timesteps"] == 512
    assert saved["FrogSwim-v0"]["env_kwargs"]["reward"] == "peak_velocity"
    assert saved["frogswim"]["torch_threads"] == 1
    evaluation = json.loads((run / "evaluation.json").read_text())
    assert float(done["return"]) == evaluation["learned"]["reward"]
    ratio = float(done["return"]) / float(done["optimum_return"])
    assert float(done["ratio"]) == pytest.approx(ratio)
    assert float(done["timesteps_per_s"]) == pytest.approx(512 / float(done["wall_time_s"]))
    assert "is a file" in (out / "summary.md").read_text()
    # Progress reached Tune during training (one report a rollout), before the final one.
    reports = [
        json.loads(line)
        for path in (out / "tune").glob("*/result.json")
        for line in path.read_text().splitlines()
    ]
    assert any("episode_return" in r and "ratio" not in r for r in reports)
    finished_at = (run / "model.zip").stat().st_mtime_ns

    blocked.unlink()
    assert main(["experiment", "--config", str(spec), "--out", str(out), "--num-cpus", "2"]) == 0
    rows = _rows(out)
    assert rows["glide_velocity"]["status"] == "finished"
    assert (blocked / "model.zip").exists()
    assert (run / "model.zip").stat().st_mtime_ns == finished_at  # not trained again
    assert rows["peak_velocity"]["return"] == done["return"]
    summary = (out / "summary.md").read_text()
    assert "| glide_velocity | 1 |" in summary and "| peak_velocity | 1 |" in summary
    optima = json.loads((out / "optima.json").read_text())  # one per reward, kept for reruns
    assert len(optima) == 2
    assert {v["optimum"]["reward"] for v in optima.values()} == {
        float(rows[r]["optimum_return"]) for r in ("peak_velocity", "glide_velocity")
    }

    other = _write(tmp_path / "other.yaml", {**TINY, "timesteps": 1024})
    assert main(["experiment", "--config", str(other), "--out", str(out)]) == 2  # not resumed


@pytest.mark.parametrize(
    "change, message",
    [
        ({"grid": {"env_kwargs.reward": ["fastest"]}}, "fastest"),
        ({"grid": {"env_kwargs.config.foot.length": [-0.03]}}, "foot.length"),
        ({"grid": {"n_envs": [0]}}, "n_envs"),
        ({"grid": {"seed": 3}}, "grid.seed must be a non-empty list"),
        ({"timesteps": 0}, "timesteps must be an integer >= 1"),
        ({"samples": 2, "grid": {"seed": [0, 1]}}, "samples"),
        ({"trials": 3}, "unknown key(s) trials"),
        ({"base": "no_such_config"}, "no_such_config"),
        ({"grid": {"seed": [0, 0]}}, "grid.seed gives 0 twice; each value is one trial"),
        ({"grid": {"env_kwargs.reward": ["distance", "distance"]}}, "gives distance twice"),
    ],
)
def test_a_bad_experiment_file_is_one_line_naming_the_value(tmp_path, capsys, change, message):
    spec = _write(tmp_path / "bad.yaml", {**TINY, **change})
    assert main(["experiment", "--config", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("frogswim: error: ") and err.count("\n") == 1 and message in err
    assert not (tmp_path / "out").exists()  # checked before anything starts


def test_an_unreachable_cluster_is_one_line(tmp_path, capsys):
    spec = _write(tmp_path / "tiny.yaml", TINY)
    assert (
        main(
            [
                "experiment",
                "--config",
                str(spec),
                "--out",
                str(tmp_path / "out"),
                "--address",
                "127.0.0.1:1",
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert err.startswith("frogswim: error: cannot reach a Ray cluster at 127.0.0.1:1")
    assert not (tmp_path / "out").exists()


def test_samples_repeat_a_cell_with_consecutive_seeds():
    spec = experiment.load_experiment("morphology")
    cells = spec.cells()
    lengths = {c["env_kwargs.config.foot.length"] for c in cells}
    assert len(cells) == 3 * len(lengths)
    seeds = sorted(
        spec.trial_config(c)["seed"] for c in cells if c["env_kwargs.config.foot.length"] == 0.04
    )
    assert seeds == [spec.base["seed"] + k for k in range(3)]
    config = spec.trial_config(cells[0])
    assert config["env_kwargs"]["config"]["foot"]["length"] == 0.025
    assert config["env_kwargs"]["reward"] == spec.base["env_kwargs"]["reward"]  # base kept


def test_the_shipped_seed_experiment_is_three_rewards_by_five_seeds():
    spec = experiment.load_experiment("seeds")
    assert len(spec.cells()) == 15
    assert {c["env_kwargs.reward"] for c in spec.cells()} == {
        "peak_velocity",
        "glide_velocity",
        "efficiency",
    }


def test_summary_is_mean_and_sd_over_seeds_of_each_other_cell():
    spec = experiment.Experiment(
        "x", {"seed": 0}, 1, {"env_kwargs.reward": ["a", "b"], "seed": [0, 1, 2]}
    )
    ratios = {("a", 0): 0.5, ("a", 1): 0.7, ("a", 2): 0.9, ("b", 0): 0.2, ("b", 1): 0.4}
    rows = [
        {
            "env_kwargs.reward": r,
            "seed": s,
            "status": "finished",
            "ratio": v,
            **{c: 1.0 for c in SUMMARY_COLUMNS if c != "ratio"},
        }
        for (r, s), v in ratios.items()
    ]
    rows.append({"env_kwargs.reward": "b", "seed": 2, "status": "failed"})
    cells = {c["env_kwargs.reward"]: c for c in summary_cells(spec, rows)}
    assert cells["a"]["n"] == 3 and cells["b"]["n"] == 2  # the failed trial is left out
    assert cells["a"]["ratio"] == pytest.approx(
        (statistics.mean([0.5, 0.7, 0.9]), statistics.stdev([0.5, 0.7, 0.9]))
    )
    assert cells["b"]["ratio"] == pytest.approx((0.3, statistics.stdev([0.2, 0.4])))


def test_results_csv_and_summary_are_tunes_results_as_rows(tmp_path):
    """result_row reads a Tune result (finished, failed with its last error line, or cut
    short), results.csv holds the rows, and summary.md the mean +- s.d. of each cell."""
    from types import SimpleNamespace

    from frog_env.agents.experiment_results import result_row, write_results_csv, write_summary

    spec = experiment.Experiment(
        "x.yaml", {"seed": 0}, 64, {"env_kwargs.reward": ["a", "b"], "seed": [0, 1]}
    )
    metrics = {c: 1.0 for c in SUMMARY_COLUMNS}

    def result(reward, seed, ratio=None, error=None):
        done = None if ratio is None else {**metrics, "ratio": ratio, "timesteps": 64}
        config = {"env_kwargs.reward": reward, "seed": seed}
        return SimpleNamespace(config=config, metrics=done, error=error)

    rows = [
        result_row(spec, r)
        for r in (
            result("a", 0, 0.5),
            result("a", 1, 0.9),
            result("b", 0, error=RuntimeError("Traceback ...\nValueError: bad stroke")),
            result("b", 1),
        )
    ]
    assert [r["status"] for r in rows] == ["finished", "finished", "failed", "unfinished"]
    assert rows[2]["error"] == "ValueError: bad stroke"
    write_results_csv(tmp_path / "results.csv", spec, rows)
    with open(tmp_path / "results.csv") as fh:
        read = list(csv.DictReader(fh))
    assert [(r["env_kwargs.reward"], r["seed"], r["status"]) for r in read] == [
        ("a", "0", "finished"),
        ("a", "1", "finished"),
        ("b", "0", "failed"),
        ("b", "1", "unfinished"),
    ]
    assert [float(r["ratio"]) for r in read[:2]] == [0.5, 0.9]
    write_summary(tmp_path, spec, rows)
    md = (tmp_path / "summary.md").read_text()
    sd = statistics.stdev([0.5, 0.9])
    assert f"| a | 2 | 1 +- 0 | {0.7:.4g} +- {sd:.2g} |" in md  # b has no finished trial
    assert "| b |" not in md
    assert "- `env_kwargs.reward=b,seed=0`: ValueError: bad stroke" in md
    assert (tmp_path / "summary.png").stat().st_size > 5_000


def test_ray_failing_to_start_is_one_line(tmp_path, capsys, monkeypatch):
    """What Ray raises when it cannot start (under an address-space cap, say), injected."""
    import ray

    def no_memory(**kwargs):
        raise RuntimeError("Failed to start the raylet.\n...\nstd::bad_alloc")

    monkeypatch.setattr(ray, "init", no_memory)
    spec = _write(tmp_path / "tiny.yaml", TINY)
    assert main(["experiment", "--config", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Ray did not start ('std::bad_alloc')" in err


def test_a_training_run_folder_is_refused(tmp_path, capsys):
    spec = _write(tmp_path / "tiny.yaml", TINY)
    out = tmp_path / "out"
    out.mkdir()
    (out / "meta.json").write_text("{}")
    assert main(["experiment", "--config", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds a training run; give another --out" in err
    assert sorted(p.name for p in out.iterdir()) == ["meta.json"]


def test_trials_sharing_a_reward_and_config_share_their_optima():
    """The seeds experiment (3 rewards x 5 seeds): 3 optima to compute, not 15."""
    spec = experiment.load_experiment("seeds")
    keys = {
        experiment.optima_key(spec.trial_config(cell).get("env_kwargs", {}))
        for cell in spec.cells()
    }
    assert len(spec.cells()) == 15 and len(keys) == 3
    morphology = experiment.load_experiment("morphology")  # one reward, 4 foot lengths
    keys = {
        experiment.optima_key(morphology.trial_config(cell).get("env_kwargs", {}))
        for cell in morphology.cells()
    }
    assert len(keys) == len(morphology.grid["env_kwargs.config.foot.length"])


def _started_then_stopped(command, out, sig):
    """Run `command` until a trial has written a new checkpoint, then send `sig`: its exit
    code, its stderr, the processes it had started that are still alive 60 s later, and the
    addresses its processes listened on just before."""
    import os
    import subprocess
    import time

    import psutil

    def under_8_gb():  # Ray's default object store is mapped into every worker: over 8 GB here
        import resource

        resource.setrlimit(resource.RLIMIT_AS, (8 * 10**9, 8 * 10**9))

    proc = subprocess.Popen(
        command,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=under_8_gb,
    )
    started, descendants = time.time(), {}
    before = set(out.glob("trials/*/checkpoints/*.zip"))

    def new_checkpoints():
        return set(out.glob("trials/*/checkpoints/*.zip")) - before

    while time.time() - started < 300 and not new_checkpoints():
        for p in psutil.Process(proc.pid).children(recursive=True):
            descendants[p.pid] = p
        time.sleep(0.2)
    assert new_checkpoints(), "no trial went on"
    assert len(descendants) >= 3  # Ray's daemons and the trials' workers
    listening = set()
    for p in [psutil.Process(proc.pid), *descendants.values()]:
        with contextlib.suppress(psutil.Error):
            for c in p.net_connections(kind="inet"):
                if c.status == psutil.CONN_LISTEN:
                    listening.add(c.laddr.ip)
    os.kill(proc.pid, sig)
    _, err = proc.communicate(timeout=120)
    _, alive = psutil.wait_procs([p for p in descendants.values() if p.is_running()], 60)
    return proc.returncode, err, [p.name() for p in alive], listening


@pytest.mark.slow
def test_a_stopped_experiment_leaves_no_process_behind_and_resumes(tmp_path):
    """SIGTERM of `frogswim experiment` mid-trial is one line and 143, SIGKILL is SIGKILL;
    after either, no process it started (Ray's daemons, agents, trial workers) lives on, and
    the same command then resumes the experiment to its end. Both runs are under an 8 GB
    address-space cap (`ulimit -v`), where Ray's defaults hang, and Ray listens on the
    loopback address alone."""
    import signal
    import sys

    # Checkpoints every 4096 timesteps: each stop comes after a new one, mid-trial.
    spec = _write(tmp_path / "tiny.yaml", {**TINY, "timesteps": 12288})
    out = tmp_path / "out"
    command = [sys.executable, "-m", "frog_env.cli", "experiment", "--config", str(spec)]
    command += ["--out", str(out), "--num-cpus", "2"]
    code, err, alive, listening = _started_then_stopped(command, out, signal.SIGTERM)
    assert (code, err, alive) == (143, "frogswim: terminated\n", [])
    # Ray's servers (GCS, raylet, workers) listen on the loopback address alone.
    assert listening and listening <= {"127.0.0.1", "::ffff:127.0.0.1", "::1"}, listening
    code, err, alive, _ = _started_then_stopped(command, out, signal.SIGKILL)
    assert (code, alive) == (-signal.SIGKILL, [])
    assert main(command[3:]) == 0
    assert {row["status"] for row in _rows(out).values()} == {"finished"}


@pytest.mark.parametrize("dashboard", [False, True])
def test_a_local_ray_is_on_loopback_with_a_small_store_and_no_default_dashboard(
    monkeypatch, dashboard
):
    import ray

    from frog_env.agents import ray_session

    seen = {}
    monkeypatch.delenv(ray_session.LOCAL_ONLY[0], raising=False)
    monkeypatch.setattr(ray, "init", lambda **kwargs: seen.update(kwargs))
    monkeypatch.setattr(ray, "shutdown", lambda: None)
    monkeypatch.setattr(ray_session, "_watch_session", lambda: None)
    with ray_session.ray_session(None, 1, dashboard):
        pass
    assert seen["address"] == "local" and seen["include_dashboard"] is dashboard
    assert seen["object_store_memory"] <= 2**30  # mapped whole into every worker
    assert os.environ[ray_session.LOCAL_ONLY[0]] == "0"  # Ray's servers on 127.0.0.1 alone
    assert seen.get("dashboard_host") == ("127.0.0.1" if dashboard else None)
    assert (
        build_parser().parse_args(["experiment", "--config", "seeds", "--out", "x"]).dashboard
        is False
    )


@pytest.mark.slow
def test_an_address_space_cap_too_small_for_ray_is_one_line_before_it_starts(tmp_path):
    """Under `ulimit -v` 3 GB Ray's processes crash in C++ (SIGABRT), out of Python's reach."""
    import resource
    import subprocess
    import sys

    def under_3_gb():
        resource.setrlimit(resource.RLIMIT_AS, (3 * 10**9, 3 * 10**9))

    spec = _write(tmp_path / "tiny.yaml", TINY)
    command = [sys.executable, "-m", "frog_env.cli", "experiment", "--config", str(spec)]
    done = subprocess.run(
        [*command, "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=under_3_gb,
    )
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr.count("\n") == 1
    assert "at least 4 GB, and ulimit -v allows 3.00 GB" in done.stderr


def test_an_apg_base_is_refused(tmp_path):
    from frog_env.agents.experiment import ExperimentError, load_experiment

    spec = _write(tmp_path / "apg.yaml", {**TINY, "base": "apg_peak_velocity"})
    with pytest.raises(ExperimentError, match="trains apg; an experiment's trials are PPO runs"):
        load_experiment(spec)
