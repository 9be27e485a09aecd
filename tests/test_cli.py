"""`frogswim stroke` and the package's promises to its users (CI command, light import)."""

import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from frog_env.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_stroke_json_matches_the_api(model, capsys):
    assert main(["stroke", "--trans", "0.6", "--rot", "40", "--phase", "0.2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    res = model.simulate(0.6, 40.0, 0.2).summary()
    for key in (
        "peak_velocity",
        "glide_velocity",
        "deceleration_pct",
        "distance",
        "peak_thrust",
        "peak_negative_thrust",
        "peak_thrust_time_frac",
    ):
        assert out[key] == res[key]
    assert out["impulse"] == {
        p: res[f"impulse_{p}"]
        for p in ("total", "translational", "rotational", "drag", "added_mass")
    }
    assert out["peak_negative_thrust"] >= 0
    assert out["com_work"] == res["com_work"] and out["efficiency"] == res["efficiency"]
    assert out["joint_work"] == pytest.approx(sum(out["joint_work_by_joint"].values()), rel=1e-12)


def test_stroke_series_csv(model, tmp_path, capsys):
    path = tmp_path / "s.csv"
    assert main(["stroke", "--trans", "0.8", "--rot", "60", "--series", str(path)]) == 0
    assert "peak_velocity" in capsys.readouterr().out
    rows = list(csv.reader(path.open()))
    assert rows[0] == [
        "t",
        "velocity",
        "thrust",
        "thrust_drag",
        "thrust_added_mass",
        "thrust_translational",
        "thrust_rotational",
        "foot_translational_velocity",
        "foot_rotational_velocity",
        "foot_angle",
    ]
    data = np.array(rows[1:], dtype=float)
    res = model.simulate(0.8, 60.0)
    assert data.shape == (model.steps + 1, 10)
    np.testing.assert_allclose(data[:, 1], res.velocity)
    np.testing.assert_allclose(data[:, 3] + data[:, 4], data[:, 2], atol=1e-12)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["stroke", "--trans", "0.4"], "the following arguments are required: --rot"),
        (["stroke", "--trans", "x", "--rot", "1"], "argument --trans: invalid float value: 'x'"),
        (["stroke", "--trans", "nan", "--rot", "1"], "trans must be finite (got nan)"),
        (
            ["stroke", "--trans", "0.4", "--rot", "1", "--phase", "2"],
            "must lie in [-1, 1] (got 2.0)",
        ),
        (
            ["stroke", "--trans", "0.4", "--rot", "1", "--config", "/nonexistent.yaml"],
            "cannot read config file",
        ),
        (["wiggle"], "invalid choice: 'wiggle'"),
    ],
)
def test_bad_arguments_one_line_exit_2(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("frogswim: error: ") and message in err


def test_console_script_exit_code():
    proc = subprocess.run(
        [sys.executable, "-m", "frog_env.cli", "stroke", "--trans", "1"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and "--rot" in proc.stderr


def test_import_does_not_pull_torch_or_sb3():
    code = (
        "import sys, frog_env; "
        "print([m for m in ('torch', 'stable_baselines3') if m in sys.modules])"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"## Quickstart.*?```bash\n(.*?)```", readme, re.S).group(1)
    commands = [line for line in block.splitlines() if line.strip() and not line.startswith("#")]
    assert len(commands) == 2
    assert commands[1] in (ROOT / ".ci" / "run").read_text().splitlines()


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "the calibration spec is empty"),
        ("parameters: [unclosed\n", "spec.yaml:2:1: invalid YAML"),
        ("- foot.length\n", "a calibration spec is a mapping (got a list)"),
        ("readings:\n  decisions: {}\n", "parameters must be a non-empty mapping (got None)"),
        (
            "parameters:\n  foot.lenght: {bounds: [0.02, 0.04]}\nreadings:\n  decisions: {}\n",
            "parameters.foot.lenght: not a config key",
        ),
        (
            "parameters:\n  foot.length: {bounds: [0.04, 0.02]}\nreadings:\n  decisions: {}\n",
            "parameters.foot.length.bounds must be [low, high] with low < high (got [0.04, 0.02])",
        ),
        (
            "parameters:\n  foot.length: {bounds: [0.02, 0.04]}\n"
            "readings:\n  odd: {foot: {size: 1}}\n",
            "readings.odd: unknown config key 'foot.size'",
        ),
    ],
)
def test_calibration_spec_errors_are_one_line(tmp_path, capsys, text, message):
    spec = tmp_path / "spec.yaml"
    spec.write_text(text)
    assert main(["calibrate", "--spec", str(spec), "--out", str(tmp_path / "fits.json")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"frogswim: error: {spec}") and err.count("\n") == 1 and message in err
    assert not (tmp_path / "fits.json").exists()


def test_empty_spec_or_config_argument_is_an_error(capsys):
    for argv in (
        ["calibrate", "--spec", ""],
        ["stroke", "--trans", "1", "--rot", "1", "--config", ""],
    ):
        assert main(argv) == 2
        assert "must name a file or a shipped config (got '')" in capsys.readouterr().err


def test_shipped_calibration_spec_passes_the_checks():
    from frog_env.config import shipped_configs
    from frog_env.research.calibration_spec import read_spec

    spec = read_spec(shipped_configs()["calibration"])
    assert "foot.length" in spec.parameters and "decisions" in spec.readings


@pytest.mark.slow
def test_installed_wheel_ships_and_finds_its_configs(tmp_path):
    """Built and installed as a wheel (no source tree), the shipped configs are found by name
    from any folder."""
    wheels, site = tmp_path / "wheels", tmp_path / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(wheels),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
    )
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "-q",
            "--target",
            str(site),
            *map(str, wheels.glob("*.whl")),
        ],
        check=True,
        capture_output=True,
    )
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    env = {**os.environ, "PYTHONPATH": str(site)}

    def frogswim(*argv):
        return subprocess.run(
            [sys.executable, "-m", "frog_env.cli", *argv],
            cwd=cwd,
            env=env,
            capture_output=True,
            text=True,
            check=True,
        ).stdout

    where = subprocess.run(
        [sys.executable, "-c", "import frog_env; print(frog_env.__file__)"],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert where.startswith(str(site))
    listed = [line.split()[0] for line in frogswim("configs").splitlines()]
    assert listed == sorted(p.stem for p in (ROOT / "frog_env" / "configs").glob("*.yaml"))
    shipped = (ROOT / "frog_env" / "configs" / "ppo_peak_velocity.yaml").read_text()
    assert frogswim("configs", "ppo_peak_velocity") == shipped


def test_a_signal_during_an_extension_import_still_exits_as_the_signal(monkeypatch, capsys):
    """pybind11 modules (matplotlib's contourpy) turn a SIGTERM's or Ctrl-C's exception raised
    during their import into `ImportError('initialization failed')`; frogswim still reports
    the signal, in one line, with its exit code."""
    from frog_env import cli
    from frog_env.cli import commands

    for signal_exc, code, line in (
        (cli.Terminated(), 143, "frogswim: terminated\n"),
        (KeyboardInterrupt(), 130, "frogswim: interrupted\n"),
    ):

        def importing_an_extension(args, signal_exc=signal_exc):
            raise ImportError("initialization failed") from signal_exc

        monkeypatch.setattr(commands, "cmd_configs", importing_an_extension)
        assert main(["configs"]) == code
        assert capsys.readouterr().err == line
    monkeypatch.setattr(commands, "cmd_configs", lambda args: __import__("no_such_module_at_all"))
    assert main(["configs"]) == 2  # a missing module is still reported as one
