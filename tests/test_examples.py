"""Every script of examples/ runs (with small settings), and what it prints is what the model
gives, computed here without the example's code."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image
from scipy.integrate import trapezoid

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
NUMBER = r"([-+]?\d+\.?\d*(?:e[-+]?\d+)?)"


def run_example(name: str, *args: str, cwd: Path) -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


def test_every_example_is_tested_and_listed():
    scripts = {p.name for p in EXAMPLES.glob("*.py")}
    tested = set(re.findall(r'run_example\(\s*"(\w+\.py)"', Path(__file__).read_text()))
    assert scripts == tested
    listed = set(re.findall(r"examples/(\w+\.py)", (EXAMPLES / "README.md").read_text()))
    assert scripts == listed


@pytest.mark.slow
def test_reproduce_fig7(model, tmp_path):
    out = run_example("reproduce_fig7.py", "fig7.png", cwd=tmp_path)
    assert Image.open(tmp_path / "fig7.png").format == "PNG"
    printed = float(re.search(rf"at most {NUMBER} m/s", out).group(1))
    corner = float(model.simulate(0.8, 60.0).peak_velocity)  # the map's maximum (Fig. 7A)
    assert printed == pytest.approx(corner, abs=5e-5)


@pytest.mark.slow
def test_thrust_components(model, tmp_path):
    out = run_example("thrust_components.py", "--trans", "0.6", "--rot", "40", cwd=tmp_path)
    assert Image.open(tmp_path / "thrust.png").format == "PNG"
    printed = {k: float(v) for k, v in re.findall(rf"impulse_(\w+) {NUMBER}", out)}
    res = model.simulate(0.6, 40.0, 0.2)
    # The impulse is the thrust's integral over the stroke (trapezoid on the samples).
    assert printed["total"] == pytest.approx(trapezoid(res.thrust, res.t), rel=1e-3)
    for part in printed:
        assert printed[part] == pytest.approx(float(res[f"impulse_{part}"]), rel=1e-5)
    assert printed["drag"] + printed["added_mass"] == pytest.approx(printed["total"], rel=1e-5)
    assert printed["translational"] + printed["rotational"] == pytest.approx(
        printed["total"], rel=1e-5
    )


@pytest.mark.slow
def test_custom_reward(model, tmp_path):
    out = run_example("custom_reward.py", "--weight", "0.5", "--samples", "64", cwd=tmp_path)
    trans, rot, phase = (
        float(x)
        for x in re.search(rf"trans {NUMBER} m/s, rot {NUMBER} rad/s, phase {NUMBER}", out).groups()
    )
    vector, single = (
        float(x)
        for x in re.search(
            rf"reward {NUMBER} \(vector env\), {NUMBER} \(single env\)", out
        ).groups()
    )
    res = model.simulate(trans, rot, phase)
    expected = float(res.peak_velocity) - 0.5 * float(res.peak_thrust)
    assert vector == pytest.approx(expected, abs=1e-5)
    assert single == pytest.approx(expected, abs=1e-5)


@pytest.mark.slow
def test_ppo_on_the_sb3_vec_env(model, tmp_path):
    out = run_example("ppo_vecenv.py", "--timesteps", "1024", cwd=tmp_path)
    trans, rot, phase = (
        float(x)
        for x in re.search(rf"trans {NUMBER} m/s, rot {NUMBER} rad/s, phase {NUMBER}", out).groups()
    )
    learned = float(re.search(rf"return {NUMBER} m/s", out).group(1))
    # One stroke from rest is deterministic: its return is the model's peak velocity.
    assert learned == pytest.approx(
        float(model.simulate(trans, rot, phase).peak_velocity), abs=1e-4
    )
    assert ("not yet" in out) == (learned < 1.078)


@pytest.mark.slow
def test_ray_tune_over_seeds(model, tmp_path):
    out = run_example(
        "ray_tune_seeds.py",
        "--seeds",
        "0",
        "1",
        "--timesteps",
        "512",
        "--out",
        "tune",
        cwd=tmp_path,
    )
    rows = re.findall(
        rf"seed (\d): return {NUMBER} at trans {NUMBER}, rot {NUMBER}, phase {NUMBER}", out
    )
    assert [row[0] for row in rows] == ["0", "1"]
    for _, learned, trans, rot, phase in rows:
        expected = model.simulate(float(trans), float(rot), float(phase)).peak_velocity
        assert float(learned) == pytest.approx(float(expected), abs=1e-4)
    for seed in (0, 1):
        assert (tmp_path / "tune" / "trials" / f"seed_{seed}" / "model.zip").is_file()
    assert rows[0][1:] != rows[1][1:]  # two seeds, two runs
