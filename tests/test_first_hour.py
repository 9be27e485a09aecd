"""What a new user meets first: names reachable after `import frog_env`, readable results,
errors that say why, a fast refusal of a missing run, an animation that shows the frog swim,
a learning curve."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import frog_env
from frog_env.cli import main

CONFIGS = Path(frog_env.__file__).parent / "configs"


def _python(code: str) -> str:
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()


def test_submodules_are_attributes_after_import_frog_env():
    out = _python(
        "import sys, frog_env\n"
        "n = len(frog_env.model.SUMMARY_FIELDS)\n"
        "env = frog_env.env.FrogSwimEnv\n"
        "print(n, sorted({'torch', 'stable_baselines3', 'ray'} & set(sys.modules)))"
    )
    assert out == f"{len(frog_env.model.SUMMARY_FIELDS)} []"
    with pytest.raises(AttributeError, match="no attribute 'modle'"):
        frog_env.modle  # noqa: B018


def test_stroke_result_repr_says_what_it_holds(model):
    one = model.simulate(0.8, 60.0, 0.1)
    text = repr(one)
    assert text.startswith("StrokeResult(1 stroke, shape ();")
    assert "trans=0.8, rot=60, phase=0.1, v0=0" in text
    assert f"peak_velocity={float(one.peak_velocity):.4g} m/s" in text
    assert f"efficiency={float(one.efficiency):.4g};" in text
    assert f"series of {len(model.t)} samples" in text
    batch = model.simulate(np.linspace(0.2, 0.8, 4), 30.0, series=False, work=False)
    text = repr(batch)
    low, high = batch.peak_velocity.min(), batch.peak_velocity.max()
    assert text.startswith("StrokeResult(4 strokes, shape (4,); trans=0.2..0.8, rot=30,")
    assert f"peak_velocity={low:.4g}..{high:.4g} m/s" in text
    assert "no work fields" in text and "no series" in text and "efficiency" not in text


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--trans", "-0.1", "--rot", "30"], "trans must be >= 0 (the foot moves aft; got -0.1)"),
        (["--trans", "0.4", "--rot", "-5"], "rot must be >= 0 (the foot turns one way"),
    ],
)
def test_negative_stroke_inputs_say_why(argv, message, capsys):
    for command in ("stroke", "animate"):
        out = ["--out", "never.gif"] if command == "animate" else []
        assert main([command, *argv, *out]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err


def test_evaluate_refuses_a_missing_folder_before_importing_torch(tmp_path):
    code = (
        "import sys\n"
        "from frog_env.cli import main\n"
        f"code = main(['evaluate', {str(tmp_path / 'nowhere')!r}])\n"
        f"code2 = main(['evaluate', {str(tmp_path)!r}])\n"
        "print(code, code2, 'torch' in sys.modules)"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.stdout.strip() == "2 2 False", proc.stderr
    lines = proc.stderr.splitlines()
    assert "nowhere: no such folder" in lines[0]
    assert "holds no model.zip" in lines[1]


def _columns(frame, colour):
    rgb = tuple(int(colour[i : i + 2], 16) for i in (1, 3, 5))
    return np.flatnonzero((frame == rgb).all(axis=-1).any(axis=0))


def test_the_camera_is_fixed_in_the_water(model):
    """The body's snout moves across the frames by the body's displacement (from simulate's
    series), and the scale bar is as long as it says, both in pixels."""
    from frog_env.env.rendering import FrogRenderer, stroke_frames

    trans, rot = 0.8, 60.0
    frames = stroke_frames(model, trans, rot, 0.0, n_frames=4)
    travel = float(model.simulate(trans, rot).displacement[-1])
    renderer = FrogRenderer(model, travel=travel)
    (x0, x1), width = renderer.xlim, frames[0].shape[1]
    pixels_per_m = width / (x1 - x0)
    snout = [_columns(f, "#7a8b5a").max() for f in frames]  # the body's fill colour
    assert snout[-1] - snout[0] == pytest.approx(travel * pixels_per_m, abs=2)
    assert travel * pixels_per_m > 20  # it visibly moves
    black = (frames[0] == 0).all(axis=-1)
    bottom = black[frames[0].shape[0] // 2 :]
    longest = max(
        np.diff(np.flatnonzero(np.diff(np.r_[0, row, 0]))).max(initial=0) for row in bottom
    )
    assert longest == pytest.approx(renderer.scale_bar * pixels_per_m, abs=2)
    renderer.close()


def test_learning_curve_from_evaluations(tmp_path):
    from PIL import Image

    from frog_env.agents.curves import evaluation_returns, learning_curve

    assert learning_curve(tmp_path) is None  # no evaluations yet: nothing written
    shutil.copy(CONFIGS / "ppo_peak_velocity.yaml", tmp_path / "config.yaml")
    timesteps = np.array([512, 1024, 1536])
    results = np.array([[0.5, 0.6], [0.8, 0.9], [1.0, 1.0]])
    np.savez(tmp_path / "evaluations.npz", timesteps=timesteps, results=results, ep_lengths=results)
    path = learning_curve(tmp_path)
    assert path == tmp_path / "learning_curve.png"
    assert Image.open(path).size == (720, 432)  # 6 x 3.6 in at 120 dpi
    read_timesteps, read_returns = evaluation_returns(tmp_path)
    np.testing.assert_array_equal(read_timesteps, timesteps)
    np.testing.assert_array_equal(read_returns, results)
    np.savez(tmp_path / "evaluations.npz", timesteps=timesteps, results=results * np.nan)
    with pytest.raises(ValueError, match="evaluations.npz: the logged evaluations are not all"):
        learning_curve(tmp_path)


def test_learning_curve_labels_the_return_in_its_rewards_unit(tmp_path):
    """The return is in the unit of the run's reward: efficiency's is a ratio of works,
    and a run whose env_kwargs name no reward has FrogSwim-v0's default, peak velocity."""
    from frog_env.agents.curves import return_label

    shutil.copy(CONFIGS / "ppo_efficiency.yaml", tmp_path / "config.yaml")
    assert return_label(tmp_path).endswith("efficiency (COM work / joint work)")
    text = (CONFIGS / "ppo_efficiency.yaml").read_text().replace("reward: efficiency", "")
    (tmp_path / "config.yaml").write_text(text)
    assert return_label(tmp_path).endswith("peak velocity (m/s)")
    rendered = text.replace("strokes: 1", "strokes: 1\n    render_mode: rgb_array")
    (tmp_path / "config.yaml").write_text(rendered)  # gym.make's own argument, not the env's
    assert return_label(tmp_path).endswith("peak velocity (m/s)")


@pytest.mark.slow
def test_each_variant_is_registered_with_098_of_its_grid_optimum(model):
    """Recomputed from the model over the 33 x 33 x 21 grid (the objectives' formulas, not
    the env): each registered threshold is 0.98 of its reward's grid optimum."""
    import gymnasium as gym

    from frog_env import objectives

    s = model.config.stroke
    trans, rot, phase = (
        a.ravel()
        for a in np.meshgrid(
            np.linspace(0, s.max_translational_velocity, 33),
            np.linspace(0, s.max_rotational_velocity, 33),
            np.linspace(-0.5, 0.5, 21),
            indexing="ij",
        )
    )
    res = model.simulate(trans, rot, phase, series=False, work=True)
    reference = objectives.reference_stroke(model)
    work = objectives.reference_work(model, reference)
    values = {
        "peak_velocity": res.peak_velocity,
        "glide_velocity": res.glide_velocity,
        "efficiency": res.efficiency,
        "distance": res.distance,
        "cost_peak_velocity": objectives.cost_weighted_speed(
            res.peak_velocity, res.joint_work, 1.0, work
        ),
        "cost_glide_velocity": objectives.cost_weighted_speed(
            res.glide_velocity, res.joint_work, 1.0, work
        ),
        "power_limited_peak_velocity": objectives.power_limited_speed(
            res.peak_velocity, res.peak_joint_power, 0.5 * float(reference.peak_joint_power)
        ),
    }
    assert set(frog_env.REWARD_THRESHOLDS) == {*values, "target_speed"}
    for reward, value in values.items():
        spec = gym.spec(frog_env.variant_id(reward))
        assert spec.kwargs == {"reward": reward}
        assert spec.reward_threshold == pytest.approx(0.98 * value.max(), rel=1e-3), (
            f"{reward}: rerun python benchmarks/grid_optima.py and update REWARD_THRESHOLDS"
        )
    # target_speed: the grid meets the 0.5 m/s target, and the threshold allows 2 % of it.
    assert np.abs(res.glide_velocity - 0.5).min() < 1e-3
    assert gym.spec("FrogSwimTargetSpeed-v0").reward_threshold == -0.01
    env = gym.make("FrogSwimGlideVelocity-v0")
    assert env.unwrapped.options.reward == "glide_velocity"
    assert gym.spec("FrogSwim-v0").reward_threshold is None  # its reward is an argument


def test_citation_license_and_changelog_agree_with_the_package():
    import re
    from pathlib import Path

    import yaml

    root = Path(__file__).resolve().parent.parent
    pyproject = (root / "pyproject.toml").read_text()
    version = re.search(r'^version = "([^"]+)"', pyproject, re.M).group(1)
    assert re.search(r'^license = "MIT"', pyproject, re.M)
    assert (root / "LICENSE").read_text().startswith("MIT License")
    citation = yaml.safe_load((root / "CITATION.cff").read_text())
    assert citation["cff-version"] == "1.2.0" and citation["type"] == "software"
    assert str(citation["version"]) == version and citation["license"] == "MIT"
    paper = citation["references"][0]
    assert paper["doi"] == "10.1242/jeb.019844" and paper["year"] == 2008
    assert (paper["volume"], paper["start"], paper["end"]) == (211, 3181, 3194)
    changelog = (root / "CHANGELOG.md").read_text()
    assert re.search(r"^## (\S+)", changelog, re.M).group(1) == version


@pytest.mark.slow
def test_the_readme_figure_holds_the_model_values(model):
    """The README's chart (python benchmarks/readme_figure.py): the frogs' and the grid
    optimum's bars are the model's peak velocities at their strokes, and PPO's is within
    the variant's threshold of the optimum."""
    import re
    from pathlib import Path

    from frog_env.research.frogs import live_frogs

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    block = re.search(r"<!-- figure: (.*?) -->\n```mermaid\n(.*?)```", readme, re.S)
    assert block.group(1) == "python benchmarks/readme_figure.py runs/ppo_peak_velocity"
    labels = re.findall(r'"([^"]+)"', re.search(r"x-axis \[(.*)\]", block.group(2)).group(1))
    values = re.search(r"bar \[(.*)\]", block.group(2)).group(1).split(",")
    bars = dict(zip(labels, map(float, values), strict=True))
    s = model.config.stroke
    trans, rot, phase = np.meshgrid(
        np.linspace(0, s.max_translational_velocity, 33),
        np.linspace(0, s.max_rotational_velocity, 33),
        np.linspace(-0.5, 0.5, 21),
        indexing="ij",
    )
    optimum = float(model.simulate(trans, rot, phase, series=False, work=False).peak_velocity.max())
    assert bars["grid optimum"] == pytest.approx(optimum, abs=5e-4)
    for frog in live_frogs():
        at_mean = model.simulate(frog.trans_mean, frog.rot_mean, frog.phase_mean)
        assert bars[f"frog {frog.frog}"] == pytest.approx(float(at_mean.peak_velocity), abs=5e-4)
    assert 0.98 * optimum <= bars["PPO (learned)"] <= optimum * 1.001
